"""A proved lower bound on the primitive steps of any 2-D kitchen problem, for either robot.

:func:`lower_bound` reads the goal's fluents and the initial state, never the
problem's name, so it serves the named problems, drawn layouts and problem
files alike (0 where it proves nothing). :func:`bound_parts` gives the same
bound split into the primitives it counts. The proof is in
:func:`bound_parts`'s docstring; every geometric test in it errs on the side
that lowers the bound.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import shapely
from shapely.geometry.base import BaseGeometry

from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.geometry.minkowski import erode_box
from hpn.geometry.plane import PLANE, Area
from hpn.numbers import CLEAR, EPS, TOL
from hpn.world.kitchen_2d.arm import SIDES
from hpn.world.kitchen_2d.state import State, Thing

__all__ = ["Bound", "bound_parts", "lower_bound"]

#: How much every geometric test gives away in the bound's favour (m): far above shapely's rounding,
#: far below the pose tolerance, so it loosens the bound by nothing a real layout notices.
SLACK = 1e-6


@dataclass(frozen=True)
class Bound:
    """A lower bound on primitive steps, by primitive; ``places`` per box (carries, for the carrier)."""

    robot: str
    places: dict[str, int] = field(default_factory=dict)
    picks: int = 0
    moves: int = 0
    washes: int = 0
    cooks: int = 0
    #: Boxes that must move only because their start pose leaves another box no room ("clutter").
    clutter: tuple[str, ...] = ()
    #: Boxes that must move twice because boxes that move once each wait for one another (a cycle).
    cycles: tuple[tuple[str, ...], ...] = ()
    #: (box, boxes around it): the box (or the robot, to grasp it) is shut in by them, one of which must move.
    shut_in: tuple[tuple[str, tuple[str, ...]], ...] = ()

    @property
    def total(self) -> int:
        """The bound: every counted primitive."""
        return sum(self.places.values()) + self.picks + self.moves + self.washes + self.cooks


def lower_bound(p: Any) -> int:
    """A proved lower bound on the primitive steps of any plan solving 2-D problem ``p`` (see :func:`bound_parts`)."""
    return bound_parts(p).total


def bound_parts(p: Any) -> Bound:
    """The lower bound of :func:`lower_bound`, by primitive, for the robot ``p.state`` has.

    The world is the kinematic one without disturbances: a box's pose changes
    only by a successful carry of that box (the carrier's ``Carry``, the arm's
    ``Place``), one box per primitive. A refused primitive changes nothing
    and only adds a step. Washing cleans what lies in the sink (inside it
    within the pose tolerance) when a ``Wash`` runs; cooking cooks what lies
    on the stove, and only if it is clean then.

    **Carries of one box.** For box ``b`` take, in time order, the sets its
    centre must lie in: the sink's placements when a wash runs (if the goal
    wants ``b`` clean, or cooked, and it is not clean), the stove's when a
    cook runs (if the goal wants it cooked and it is not), and its final set
    (the intersection of its ``In`` regions' placements and its ``ObjLoc``
    poses). Its pose is constant between its carries, so the carries are at
    least the number of groups of consecutive sets sharing a point, less one,
    the first group also holding the start pose; grouping greedily from the
    start gives the fewest groups (feasibility of a group is inherited by its
    sub-runs). Membership of the start pose is the world's own test; every
    other set is a superset of the exact one, grown by :data:`SLACK`, so
    groups only get longer and the count only smaller. A box whose start
    breaks any goal fluent about its place (``In``, ``ObjLoc``,
    ``Overlaps``, a ``ClearX`` it is not excluded from) moves at least once.

    **Clutter.** Boxes are never set down overlapping another by more than
    CLEAR (the carry's sweep is checked, its end included). If every centre
    of a set another box ``t`` must lie in (as above) puts ``t`` more than
    CLEAR into box ``k`` at ``k``'s start pose, then ``k`` is not there when
    ``t`` is in that set: ``k`` moves at least once (counted only for a box
    not already counted).

    **Boxes waiting for one another.** Take the boxes counted exactly one
    carry. Should such a box ``t`` make exactly one carry, it lands in the
    intersection ``G`` of the sets from its first set its start is not in (at
    least its final set); when ``k``'s start pose leaves ``t`` no centre in
    ``G`` (as for clutter), ``k`` must have moved first. If these "first"
    relations form a cycle, not every box on it makes just one carry, so
    vertex-disjoint cycles each add one carry to a different box. The cycles
    are found greedily, shortest first; any disjoint set of them is a bound.

    **Washes and cooks.** Each is one primitive, and the boxes that need one
    must all be in the sink (the stove) for some wash (cook). Boxes at rest
    overlap each other by at most CLEAR, so, each shrunk by CLEAR + EPS on
    every side, they are disjoint and lie in the region grown by EPS: one
    wash cleans at most the largest number of those boxes whose smallest
    shrunk areas fit in that area; and two disjoint boxes in a region lie
    side by side along x or along y, so two whose shrunk widths and heights
    both add up to more than the region's are never in it together. The
    washes are at least the count over that number, rounded up, and at least
    the size of a set of boxes no two of which are ever in the sink together.
    Take such a set among the boxes whose counted carries may leave them in
    the sink to the end (its set is in their last group) and to which no
    argument above added a carry (nor could have: none on a cycle). Ordered
    by when each first enters the sink, each but the last must leave before
    the next enters; leaving is a set the box's own sets do not serve (the
    sink's follows it, or it follows the sink's), so each of them makes one
    carry more than counted. Likewise the stove, for boxes not in that set.

    **Shut in.** If a box ``t`` must reach a set its start is not in, and
    the boxes ``S`` around it, standing where they are, leave its centre no
    way there (its carries keep it on the free floor and out of each box of
    ``S`` beyond CLEAR: the exact sets, grown by SLACK, in which the
    component of its start misses the set), then a box of ``S`` moves
    first. The same holds for the arm robot's base (an obstacle, on the
    floor, moved only by Moves and Places avoiding every other box) and the
    four grasp poses of a box it must pick, its hand empty at the start:
    until a box of ``S`` moves, the box is never picked. Counted when every
    box of ``S`` has no carry counted and is on no cycle and in no set of
    the sink or stove argument, and only for sets ``S`` disjoint from each
    other: each adds one carry of a different box.

    **The carrier** has no other primitive the bound counts (its ``Drive``
    is never forced: a ``Carry`` starts wherever the base is).

    **The arm.** Only a ``Place`` of ``b`` moves ``b``; it needs ``b``
    gripped, only a ``Pick`` grips, and a ``Place`` lets go: so before every
    carry of ``b`` there is a ``Pick`` of ``b``, but for the first when ``b``
    is gripped at the start. A ``Pick`` needs the robot at a grasp pose of
    the box, and only a ``Move`` or a ``Place`` moves the robot: so if some
    box must be picked, the hand is empty at the start and the robot stands
    at no grasp pose of any box (whose poses cannot change before the first
    pick), the first ``Pick`` follows at least one ``Move``. No other Move is
    counted: a place can leave the robot at another box's grasp pose.
    """
    s = p.state
    if not isinstance(s, State):
        raise InvalidProblem(f"problem state: the 2-D bound needs a kitchen_2d State, got {type(s).__name__}")
    goal = tuple(p.goal)
    needs = {o.name: _Needs.of(o, goal, s) for o in s.objects}
    places = {o.name: needs[o.name].carries() for o in s.objects}
    clutter = tuple(k.name for k in s.objects if places[k.name] == 0
                    and any(_blocks(k, t, r) for t in s.objects if t.name != k.name for r in needs[t.name].sets))
    for name in clutter:
        places[name] = 1
    once = [o for o in s.objects if places[o.name] == 1]
    edges = {t.name: [k.name for k in once if k.name != t.name and _blocks(k, t, needs[t.name].landing())]
             for t in once}
    cycles = _disjoint_cycles(edges)
    for c in cycles:
        places[c[0]] += 1
    # Boxes whose count is still that of their own sets (no argument above may have added a carry to
    # them: not on a cycle, whichever of it carries twice), and may end in the sink (the stove) with it.
    shared = {n for c in cycles for n in c}
    untouched = {o.name for o in s.objects if places[o.name] == needs[o.name].groups()[0] and o.name not in shared}
    washing = [o for o in s.objects if needs[o.name].wash]
    cooking = [o for o in s.objects if needs[o.name].cook]
    washes, in_turn = _region_use(s, "sink", washing, [o for o in washing if o.name in untouched
                                                       and needs[o.name].may_end_in("sink")])
    shared |= set(in_turn)
    cooks, on_stove = _region_use(s, "stove", cooking, [o for o in cooking if o.name in untouched - shared
                                                        and needs[o.name].may_end_in("stove")])
    shared |= set(on_stove)
    for name in (*in_turn[:-1], *on_stove[:-1]):
        places[name] += 1
    free = [o for o in s.objects if places[o.name] == 0 and o.name not in shared]
    shut = _shut_in(s, needs, places, free)
    for _, around in shut:
        places[around[0]] += 1
    if s.arm is None:
        return Bound("carrier", places, washes=washes, cooks=cooks, clutter=clutter, cycles=cycles, shut_in=shut)
    gripped = s.grip[0] if s.grip is not None else None
    picks = sum(max(0, n - (name == gripped)) for name, n in places.items())
    moves = int(picks > 0 and gripped is None and not _at_a_grasp(s))
    return Bound("arm", places, picks, moves, washes, cooks, clutter, cycles, shut)


@dataclass(frozen=True)
class _Needs:
    """What the goal asks of one box: a wash, a cook, its final set, and whether its start breaks a goal."""

    wash: bool
    cook: bool
    final: BaseGeometry | None
    #: The goal fluents about the box's place (their ``holds`` is the world's own test of the start).
    placed: tuple[Fluent, ...]
    start_breaks: bool
    #: The sets in time order, each with the world's test of the start pose: (geometry, holds at start).
    steps: tuple[tuple[BaseGeometry, bool], ...]
    #: What each set is: "sink", "stove" or "final".
    kinds: tuple[str, ...] = ()

    @property
    def sets(self) -> tuple[BaseGeometry, ...]:
        return tuple(g for g, _ in self.steps)

    @staticmethod
    def of(o: Thing, goal: tuple[Fluent, ...], s: State) -> _Needs:
        mine = [f for f in goal if getattr(getattr(f, "obj", None), "name", None) == o.name]
        clean = any(isinstance(f, Clean) for f in mine)
        cooked = any(isinstance(f, Cooked) for f in mine)
        cook = cooked and not o.cooked
        wash = (clean or cook) and not o.clean
        placed = tuple(f for f in mine if isinstance(f, (In, ObjLoc, Overlaps)))
        breaks = any(not f.holds(s) for f in placed) or any(
            isinstance(f, ClearX) and o.name in f.offenders(s) for f in goal)
        steps: list[tuple[BaseGeometry, bool]] = []
        kinds: list[str] = []
        for want, name in ((wash, "sink"), (cook, "stove")):
            if want and name in s.region_names:
                region = s.region(name)
                g = _placements(o, region)
                if g is not None:
                    steps.append((g, PLANE.inside(region, o.rect, TOL + EPS)))
                    kinds.append(name)
        final = _final(o, [f for f in placed if isinstance(f, (In, ObjLoc))])
        if final is not None:
            steps.append((final, all(f.holds(s) for f in placed if isinstance(f, (In, ObjLoc)))))
            kinds.append("final")
        return _Needs(wash, cook, final, placed, breaks, tuple(steps), tuple(kinds))

    def groups(self) -> tuple[int, int]:
        """The fewest carries the sets alone force, and the index of the first set of the last group (0
        when the start pose serves them all): see :func:`bound_parts`, "Carries of one box"."""
        carries, last, cur, at_start = 0, 0, None, True
        for i, (g, holds) in enumerate(self.steps):
            if at_start and holds:
                continue
            meet = None if at_start else _meet(cur, g)
            if meet is None:
                at_start, carries, last, cur = False, carries + 1, i, g
            else:
                cur = meet
        return carries, last

    def carries(self) -> int:
        """The fewest carries of the box: those its sets force, and one if its start breaks a goal fluent."""
        n = self.groups()[0]
        return max(n, 1) if self.start_breaks else n

    def may_end_in(self, kind: str) -> bool:
        """Whether the box's set ``kind`` ("sink", "stove") lies in its last group: the counted carries
        may leave it there to the end."""
        if kind not in self.kinds:
            return False
        return self.kinds.index(kind) >= self.groups()[1]

    def landing(self) -> BaseGeometry | None:
        """Where a box that is carried exactly once lands: the sets from the first its start is not in (at
        least the final set), intersected; None when nothing constrains it (or the sets share no point)."""
        first = next((i for i, (_, holds) in enumerate(self.steps) if not holds), None)
        if first is None:
            return self.final
        cur: BaseGeometry | None = self.steps[first][0]
        for g, _ in self.steps[first + 1:]:
            cur = _meet(cur, g) if cur is not None else None
        return cur


def _placements(o: Thing, region: Area) -> BaseGeometry | None:
    """A superset of the centres at which ``o`` lies in ``region`` (None: nowhere)."""
    pl = PLANE.placements(o.obj, region)
    return None if pl is None else _grow(pl.shape)


def _final(o: Thing, fluents: Iterable[Fluent]) -> BaseGeometry | None:
    """The centres at which every ``In`` and ``ObjLoc`` of ``fluents`` may hold (a superset), or None."""
    cur: BaseGeometry | None = None
    for f in fluents:
        if isinstance(f, In):
            g = _placements(o, f.region)
        elif isinstance(f, ObjLoc):
            a = TOL + 2 * EPS
            g = _grow(shapely.box(f.loc[0] - a, f.loc[1] - a, f.loc[0] + a, f.loc[1] + a))
        else:
            continue
        if g is None:
            return None  # the goal cannot hold: nothing to prove
        cur = g if cur is None else _meet(cur, g)
        if cur is None:
            return None
    return cur


def _grow(g: BaseGeometry) -> BaseGeometry:
    return g.buffer(SLACK, cap_style="square", join_style="mitre")


def _meet(a: BaseGeometry, b: BaseGeometry) -> BaseGeometry | None:
    """The intersection of ``a`` grown by SLACK with ``b`` (a superset of the exact one), None if empty."""
    m = _grow(a).intersection(b)
    return None if m.is_empty else m


def _blocks(k: Thing, t: Thing, region: BaseGeometry | None) -> bool:
    """Whether ``t`` centred anywhere in ``region`` would overlap ``k`` (at its pose) by more than CLEAR."""
    if region is None:
        return False
    ax = (t.w + k.w) / 2 - CLEAR - EPS - SLACK
    ay = (t.h + k.h) / 2 - CLEAR - EPS - SLACK
    if ax <= 0 or ay <= 0:
        return False
    return bool(shapely.box(k.x - ax, k.y - ay, k.x + ax, k.y + ay).covers(region))


def _disjoint_cycles(edges: dict[str, list[str]]) -> tuple[tuple[str, ...], ...]:
    """Vertex-disjoint directed cycles of ``edges`` (node -> nodes that must come first), shortest first."""
    alive = set(edges)
    found: list[tuple[str, ...]] = []
    while True:
        best: tuple[str, ...] | None = None
        for start in sorted(alive):
            c = _shortest_cycle(start, edges, alive)
            if c is not None and (best is None or len(c) < len(best)):
                best = c
        if best is None:
            return tuple(found)
        found.append(best)
        alive -= set(best)


def _shortest_cycle(start: str, edges: dict[str, list[str]], alive: set[str]) -> tuple[str, ...] | None:
    """The shortest cycle through ``start`` among ``alive`` nodes (breadth first), or None."""
    back: dict[str, str] = {}
    queue = deque([start])
    while queue:
        u = queue.popleft()
        for v in edges[u]:
            if v not in alive:
                continue
            if v == start:
                path = [u]
                while path[-1] != start:
                    path.append(back[path[-1]])
                return tuple(reversed(path))
            if v not in back:
                back[v] = u
                queue.append(v)
    return None


def _region_use(s: State, region: str, boxes: list[Thing], stay: list[Thing]) -> tuple[int, tuple[str, ...]]:
    """The fewest washes (cooks) that can have every box of ``boxes`` in ``region`` during one of them, and
    boxes of ``stay`` (those of ``boxes`` whose counted carries may leave them there) never in it together,
    all but one of which must also leave it: see :func:`bound_parts`, "Washes and cooks"."""
    if not boxes or region not in s.region_names:
        return 0, ()
    geom = s.region(region).geom
    grown = shapely.buffer(geom, EPS + SLACK, join_style="mitre")
    room = float(grown.area)
    x0, y0, x1, y1 = grown.bounds
    c = CLEAR + EPS

    def shrunk(o: Thing) -> tuple[float, float]:
        return max(0.0, o.w - 2 * c), max(0.0, o.h - 2 * c)

    def apart(a: Thing, b: Thing) -> bool:  # never both inside at once
        (aw, ah), (bw, bh) = shrunk(a), shrunk(b)
        return aw + bw > x1 - x0 and ah + bh > y1 - y0

    areas = sorted(w * h for w, h in map(shrunk, boxes))
    fit, used = 0, 0.0
    for a in areas:
        used += a
        if used > room:
            break
        fit += 1
    runs = max(-(-len(boxes) // max(fit, 1)), len(_apart_set(boxes, apart)))
    # All but the last of these, in the order they first enter, must leave before the next comes in.
    return runs, tuple(o.name for o in _apart_set(stay, apart))


def _apart_set(boxes: list[Thing], apart: Callable[[Thing, Thing], bool]) -> list[Thing]:
    """A set of ``boxes`` no two of which are ever in the region together (greedily, in name order)."""
    chosen: list[Thing] = []
    for o in boxes:
        if all(apart(o, other) for other in chosen):
            chosen.append(o)
    return chosen


def _shut_in(s: State, needs: dict[str, _Needs], places: dict[str, int],
             free: list[Thing]) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """Boxes shut in (or, to be picked, whose grasp poses the robot cannot reach) by boxes of ``free`` alone,
    each with those boxes, taken so that no box is in two sets: see :func:`bound_parts`, "Shut in"."""
    movable = {o.name for o in free}
    taken: set[str] = set()
    out = []
    for t in s.objects:
        goals = [g for g, holds in needs[t.name].steps if not holds]
        around = _enclosure(s, t.w / 2, t.h / 2, t.pose, [k for k in s.objects if k.name != t.name], goals, True)
        if around is None and s.arm is not None and s.grip is None and places[t.name] > 0:
            arm = s.arm
            grasps = [shapely.Point(arm.grasp_pose(t.pose, t.w, t.h, side)) for side in SIDES]
            around = _enclosure(s, arm.base, arm.base, s.robot, list(s.objects), grasps, False)
            around = None if around is None else tuple(n for n in around if n != t.name)
        if around and set(around) <= movable and not taken & set(around):
            taken |= set(around)
            out.append((t.name, around))
    return tuple(out)


def _enclosure(s: State, hx: float, hy: float, start: tuple[float, float], others: list[Thing],
               targets: list[BaseGeometry], every: bool) -> tuple[str, ...] | None:
    """The boxes of ``others`` that, at their poses, shut a ``2 hx`` × ``2 hy`` footprint at ``start`` away
    from ``every`` target (``every`` False: from all of them), or None if it reaches them.

    The footprint's centre moves in the free floor eroded by its half sizes less CLEAR, outside the open
    box of centres that put it more than CLEAR into each other box: both grown by SLACK, so that a
    component here holds the exact one."""
    if not targets:
        return None
    room = _room(s.plan, hx, hy)
    blocks = {}
    for k in others:
        ax, ay = hx + k.w / 2 - CLEAR - EPS - SLACK, hy + k.h / 2 - CLEAR - EPS - SLACK
        if ax > 0 and ay > 0:
            blocks[k.name] = shapely.box(k.x - ax, k.y - ay, k.x + ax, k.y + ay)

    def reaches(names: Iterable[str]) -> tuple[bool, BaseGeometry | None]:
        chosen = [blocks[n] for n in names]
        space = room.difference(shapely.union_all(chosen)) if chosen else room
        comp = _component(space, start)
        if comp is None:
            return True, None
        hit = [comp.distance(g) <= SLACK for g in targets]
        return (all(hit) if every else any(hit)), comp

    ok, comp = reaches(blocks)
    if ok or comp is None:
        return None
    around = tuple(sorted(n for n, b in blocks.items() if b.distance(comp) <= SLACK))
    return None if reaches(around)[0] else around


_ROOMS: dict[tuple[int, float, float], tuple[Any, BaseGeometry]] = {}


def _room(plan: Any, hx: float, hy: float) -> BaseGeometry:
    """The free floor of ``plan`` eroded by ``hx``, ``hy`` less CLEAR and SLACK (cached per plan and size)."""
    key = (id(plan), hx, hy)
    hit = _ROOMS.get(key)
    if hit is not None and hit[0] is plan:
        return hit[1]
    g = erode_box(plan.free(), max(0.0, hx - CLEAR - SLACK), max(0.0, hy - CLEAR - SLACK))
    if len(_ROOMS) > 256:
        _ROOMS.clear()
    _ROOMS[key] = (plan, g)
    return g


def _component(space: BaseGeometry, start: tuple[float, float]) -> BaseGeometry | None:
    """The parts of ``space`` connected to ``start`` (parts within SLACK of each other count as one), or None
    if ``start`` is not within SLACK of it."""
    parts = [g for g in getattr(space, "geoms", [space]) if not g.is_empty]
    p = shapely.Point(start)
    comp = [g for g in parts if g.distance(p) <= SLACK]
    if not comp:
        return None
    rest = [g for g in parts if all(g is not c for c in comp)]
    grew = True
    while grew:
        grew = False
        for g in list(rest):
            if any(g.distance(c) <= SLACK for c in comp):
                comp.append(g)
                rest.remove(g)
                grew = True
    return shapely.union_all(comp)


def _at_a_grasp(s: State) -> bool:
    """Whether the arm robot stands (within twice the pose tolerance) at a grasp pose of any box."""
    arm = s.arm
    assert arm is not None
    return any(PLANE.pose_gap(arm.grasp_pose(o.pose, o.w, o.h, side), s.robot) <= 2 * TOL
               for o in s.objects for side in SIDES)
