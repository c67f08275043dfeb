"""A suite of drawn 2-D floor plans, each with a hand-made witness plan: the measuring instrument for layouts.

Users draw their own floor plans; the named problems of
:mod:`hpn.problems.kitchen_2d` are one kitchen. :func:`layouts` returns a
deterministic list of :class:`Layout` values, each a
:class:`~hpn.problems.kitchen_2d.Problem` (a floor plan, boxes and a goal)
together with a *witness*: a sequence of :class:`~hpn.world.kitchen_2d.state.Carry`
commands built by hand (straight segments through door centres, into slots
computed from the region's size), which executes to the goal in
:class:`~hpn.world.kitchen_2d.kinematic.KinematicWorld`. The witness is what
makes a layout feasible, and its length (``hand_count``) is a plan length HPN
can be compared with. A layout whose witness fails is a bug in the suite.

==========  ====================================================================
family      what it draws
==========  ====================================================================
doorway     a wall across the room with one doorway 1.02×–1.6× the box's width,
            its centre at 20 offsets along the wall (some between the points of
            a 0.2 m lattice, 1.96–2.03 m), boxes 0.3–0.8 m; the box must end in a
            region on the other side
region      a region that is not a box: an L, a table with a hole, a region in
            two parts (only one of which holds a large box)
storage     a storage strip exactly k boxes long plus 2%, 5% or 10% slack, and
            an L of two such strips; every box must end in it
closet      a small room with one doorway: a box goes in, comes out, or two
            boxes (one inside) trade places
alcove      a dead end that holds two boxes with 0.1 m to spare; a third box is
            inside and must be parked elsewhere for two others to go in
island      an L-shaped island (a non-convex obstacle) with a box in its notch,
            which must come out, or a box that must go into the notch
touching    boxes flush against the walls (0 mm) and against each other
==========  ====================================================================

:func:`replay` executes a witness and :func:`unmet` checks a goal on a state;
``unmet`` checks ``In`` on a region that is not a box with shapely directly
(the region covers the box shrunk by the pose tolerance), so that the
suite's feasibility does not depend on the placement fluents' geometry.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import shapely
import shapely.affinity

from hpn.fluents.base import Fluent, Goal
from hpn.fluents.placement import In, ObjLoc
from hpn.geometry.plane import Area, Pose
from hpn.numbers import TOL, snap
from hpn.problems.kitchen_2d import Problem, _state
from hpn.world.commands import Outcome
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.state import Carry, FloorPlan, State, Thing

__all__ = ["DOOR_FACTORS", "DOOR_OFFSETS", "FAMILIES", "Layout", "Replay", "by_name", "layouts", "replay", "unmet"]

#: Wall thickness (m).
WALL = 0.1
#: Doorway widths as multiples of the box's width.
DOOR_FACTORS = (1.02, 1.05, 1.1, 1.2, 1.6)
#: Doorway centres along the wall (m): spread over it, and finely around 2 m (between lattice points).
DOOR_OFFSETS = (0.9, 1.2, 1.5, 1.8, 1.9, 1.96, 1.97, 1.98, 1.99, 2.0,
                2.01, 2.02, 2.03, 2.05, 2.1, 2.25, 2.5, 2.75, 3.0, 3.1)
#: Box sizes of the doorway family (m), cycled over the offsets.
DOOR_BOXES = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8)
#: The families, in the order :func:`layouts` lists them.
FAMILIES = ("doorway", "region", "storage", "closet", "alcove", "island", "touching")


@dataclass(frozen=True)
class Layout:
    """One drawn floor plan: its problem and a hand-made witness plan that solves it."""

    name: str
    family: str
    problem: Problem
    witness: tuple[Carry, ...]

    @property
    def hand_count(self) -> int:
        """The witness's length in primitives (one carry each)."""
        return len(self.witness)


@dataclass(frozen=True)
class Replay:
    """What executing a witness did: each carry's outcome, the end state, and the goal fluents left false."""

    outcomes: tuple[Outcome, ...]
    state: State
    unmet: tuple[Fluent, ...]

    @property
    def ok(self) -> bool:
        """Every carry succeeded and the goal holds at the end."""
        return all(o.ok for o in self.outcomes) and not self.unmet

    @property
    def message(self) -> str:
        """Why the witness failed ("" if it did not)."""
        for i, o in enumerate(self.outcomes):
            if not o.ok:
                return f"carry {i + 1} refused: {o.fault} ({o.detail})"
        return f"goal not met: {', '.join(map(str, self.unmet))}" if self.unmet else ""


def unmet(goal: Goal, state: State) -> tuple[Fluent, ...]:
    """The fluents of ``goal`` false in ``state``; ``In`` on a non-box region is checked with shapely directly."""
    out: list[Fluent] = []
    for f in goal:
        if isinstance(f, In) and not f.region.is_box:
            o = state[f.obj.name]
            x0, y0, x1, y1 = o.rect
            inside = bool(f.region.geom.covers(shapely.box(x0 + TOL, y0 + TOL, x1 - TOL, y1 - TOL)))
            if state.held == o.name or not inside:
                out.append(f)
        elif not f.holds(state):
            out.append(f)
    return tuple(out)


def replay(layout: Layout) -> Replay:
    """Execute ``layout``'s witness in the kinematic world, stopping at the first refused carry."""
    world = KinematicWorld(layout.problem.state)
    outcomes = []
    for cmd in layout.witness:
        out = world.execute(cmd)
        outcomes.append(out)
        if not out.ok:
            break
    end = world.observe()
    return Replay(tuple(outcomes), end, unmet(layout.problem.goal, end))


# ----------------------------------------------------------------------------------------------
# Drawing helpers


def _r(x0: float, y0: float, x1: float, y1: float, name: str = "") -> Area:
    return Area.rect(snap(x0), snap(y0), snap(x1), snap(y1), name)


def _plan(w: float, h: float, obstacles: Sequence[Area], regions: Sequence[Area]) -> FloorPlan:
    return FloorPlan(floor=_r(0.0, 0.0, w, h, "floor"), obstacles=tuple(obstacles), regions=tuple(regions))


def _box(name: str, pose: Pose, s: float) -> Thing:
    return Thing(name, pose[0], pose[1], s, s)


def _carry(name: str, *points: Pose) -> Carry:
    return Carry(name, tuple((snap(x), snap(y)) for x, y in points))


def _layout(family: str, name: str, plan: FloorPlan, things: list[Thing], robot: Pose,
            goal: Callable[[State], list[Fluent]], witness: Sequence[Carry], description: str) -> Layout:
    s = _state(plan, things, robot)
    return Layout(name, family, Problem(name, s, Goal.of(*goal(s)), description), tuple(witness))


def _in(box: str, region: str) -> Callable[[State], list[Fluent]]:
    return lambda s: [In(s[box].obj, s.region(region))]


def _g(x: float) -> str:
    return f"{x:g}"


# ----------------------------------------------------------------------------------------------
# doorway: a wall across a 6 × 4 m room at x = 3 with one doorway


def _doorway(factor: float, centre: float, size: float) -> Layout:
    w, h, x = 6.0, 4.0, 3.0
    d = snap(factor * size)
    lo, hi = snap(centre - d / 2), snap(centre + d / 2)
    walls = [_r(x - WALL / 2, 0.0, x + WALL / 2, lo, "wall_low"), _r(x - WALL / 2, hi, x + WALL / 2, h, "wall_high")]
    plan = _plan(w, h, walls, [_r(4.0, 1.3, 5.6, 2.7, "goal")])
    start = (1.2, 1.0)
    path = _carry("a", start, (1.2, centre), (4.8, centre), (4.8, 2.0))
    name = f"door_{_g(factor)}x_at{centre:.2f}_box{_g(size)}"
    return _layout("doorway", name, plan, [_box("a", start, size)], (0.4, 3.6), _in("a", "goal"), [path],
                   f"a {size:g} m box through a doorway {d:g} m wide ({factor:g}x) centred at y = {centre:g} m")


def _doorways() -> list[Layout]:
    return [_doorway(f, c, DOOR_BOXES[(i + j) % len(DOOR_BOXES)])
            for j, f in enumerate(DOOR_FACTORS) for i, c in enumerate(DOOR_OFFSETS)]


# ----------------------------------------------------------------------------------------------
# region: L-shaped, holed and two-part regions in an open 5 × 4 m room


def _l_region(corner: str, size: float) -> Layout:
    """An L with its elbow at one corner of the room (arms 1.8 m long, ``size`` + 0.1 m wide)."""
    w, h, arm = 5.0, 4.0, snap(size + 0.1)
    sx, sy = (1, 1) if corner in ("sw",) else (-1, 1) if corner == "se" else (-1, -1) if corner == "ne" else (1, -1)
    cx, cy = (0.5 if sx > 0 else w - 0.5), (0.5 if sy > 0 else h - 0.5)
    local = shapely.union_all([shapely.box(0, 0, 1.8, arm), shapely.box(0, 0, arm, 1.8)])
    geom = shapely.affinity.translate(shapely.affinity.scale(local, sx, sy, origin=(0, 0)), cx, cy)
    region = Area(geom, "nook")
    start = (2.5, 2.0)
    end = (cx + sx * (1.8 - size / 2 - 0.05), cy + sy * arm / 2)  # at the far end of the arm along x
    return _layout("region", f"l_region_{corner}_box{_g(size)}", _plan(w, h, [], [region]),
                   [_box("a", start, size)], (0.4, 3.6) if corner != "nw" else (4.6, 0.4), _in("a", "nook"),
                   [_carry("a", start, (end[0], start[1]), end)],
                   f"a {size:g} m box into an L-shaped region in the {corner} corner")


def _holed(size: float, hole: tuple[float, float, float, float]) -> Layout:
    """A 2.4 × 1.6 m table with a rectangular hole; a ``size`` box must end on it, off the hole."""
    w, h = 5.0, 4.0
    table = Area(shapely.Polygon(shapely.box(1.0, 1.0, 3.4, 2.6).exterior.coords,
                                 [shapely.box(*hole).exterior.coords]), "table")
    start = (4.3, 0.7)
    end = (snap((1.0 + hole[0]) / 2), 1.8)  # in the strip left of the hole
    name = f"holed_box{_g(size)}_hole{_g(hole[2] - hole[0])}x{_g(hole[3] - hole[1])}"
    return _layout("region", name, _plan(w, h, [], [table]), [_box("a", start, size)], (0.4, 3.6),
                   _in("a", "table"), [_carry("a", start, end)],
                   f"a {size:g} m box onto a table with a hole")


def _two_part(size: float) -> Layout:
    """A region in two parts, 1.2 × 0.9 m and 1.2 × 0.7 m: a box over 0.7 m fits only the first."""
    w, h = 5.0, 4.0
    region = Area(shapely.MultiPolygon([shapely.box(0.3, 2.8, 1.5, 3.7), shapely.box(3.5, 0.3, 4.7, 1.0)]), "shelf")
    start = (2.5, 1.8)
    end = (0.9, 3.25)
    return _layout("region", f"two_part_box{_g(size)}", _plan(w, h, [], [region]), [_box("a", start, size)],
                   (4.6, 3.6), _in("a", "shelf"), [_carry("a", start, (2.5, end[1]), end)],
                   f"a {size:g} m box into a region in two parts")


def _regions() -> list[Layout]:
    out = [_l_region(c, s) for c, s in (("sw", 0.4), ("se", 0.6), ("ne", 0.4), ("nw", 0.6))]
    out += [_holed(0.5, (1.6, 1.4, 2.8, 2.2)), _holed(0.35, (1.6, 1.4, 2.8, 2.2)), _holed(0.5, (1.7, 1.5, 3.0, 2.4))]
    out += [_two_part(0.8), _two_part(0.4)]
    return out


# ----------------------------------------------------------------------------------------------
# storage: a strip along the bottom wall, exactly k boxes long plus slack


def _row(k: int, size: float) -> list[Pose]:
    """Where the boxes to store start: a row across the top of the room."""
    return [(snap(0.8 + 0.9 * i), 3.2) for i in range(k)]


def _storage(k: int, slack: float, size: float = 0.5) -> Layout:
    w, h = 6.0, 4.0
    length, depth = snap(k * size * (1 + slack)), snap(size * (1 + slack))
    x0, y0 = 1.0, 0.05
    region = _r(x0, y0, x0 + length, y0 + depth, "storage")
    gap = (length - k * size) / (k + 1)
    starts = _row(k, size)
    things = [_box(f"b{i}", p, size) for i, p in enumerate(starts)]
    witness = []
    for i, (sx, sy) in enumerate(starts):
        tx, ty = x0 + gap * (i + 1) + size * (i + 0.5), y0 + depth / 2
        witness.append(_carry(f"b{i}", (sx, sy), (sx, 2.4), (tx, 2.4), (tx, ty)))
    return _layout("storage", f"storage_{k}_slack{round(100 * slack)}", _plan(w, h, [], [region]), things,
                   (5.5, 3.6), lambda s: [In(o.obj, s.region("storage")) for o in s.objects], witness,
                   f"{k} boxes of {size:g} m into a strip {length:g} m long ({round(100 * slack)}% slack)")


def _storage_l(slack: float, size: float = 0.45) -> Layout:
    """An L of two strips in the bottom-left corner: 3 boxes along x, 2 along y, sharing the corner: 4 boxes."""
    w, h = 6.0, 4.0
    lx, ly, depth = snap(3 * size * (1 + slack)), snap(2 * size * (1 + slack)), snap(size * (1 + slack))
    o = 0.05
    region = Area(shapely.union_all([shapely.box(o, o, o + lx, o + depth), shapely.box(o, o, o + depth, o + ly)]),
                  "storage")
    gx, gy = (lx - 3 * size) / 4, (ly - 2 * size) / 3
    slots = [(o + gx + size / 2 + j * (size + gx), o + depth / 2) for j in range(3)]  # the corner first
    slots.append((o + depth / 2, o + ly - gy - size / 2))
    starts = _row(4, size)
    things = [_box(f"b{i}", p, size) for i, p in enumerate(starts)]
    witness = [_carry(f"b{i}", (sx, sy), (sx, 2.4), (tx, 2.4), (tx, ty))
               for i, ((sx, sy), (tx, ty)) in enumerate(zip(starts[:3], slots[:3]))]
    (sx, sy), (tx, ty) = starts[3], slots[3]
    witness.append(_carry("b3", (sx, sy), (sx, ty), (tx, ty)))  # into the upright arm from the side
    return _layout("storage", f"storage_l_slack{round(100 * slack)}", _plan(w, h, [], [region]), things,
                   (5.5, 3.6), lambda s: [In(t.obj, s.region("storage")) for t in s.objects], witness,
                   f"4 boxes of {size:g} m into an L-shaped storage ({round(100 * slack)}% slack)")


def _storages() -> list[Layout]:
    out = [_storage(k, sl) for k in (3, 4) for sl in (0.02, 0.05, 0.1)]
    return out + [_storage_l(sl) for sl in (0.02, 0.05, 0.1)]


# ----------------------------------------------------------------------------------------------
# closet: a small room in the top-right corner of a 6 × 4 m room, its doorway in its bottom wall


def _closet_plan(size: float, factor: float, outside: Sequence[Area] = ()) -> tuple[FloorPlan, float, float]:
    """The plan, the doorway's centre x and the closet's centre y."""
    w, h = 6.0, 4.0
    d = snap(factor * size)
    side = snap(max(1.6 * size, d + 0.2))
    x0, y0 = w - side, h - side
    dc = snap(w - side / 2)
    walls = [_r(x0 - WALL, y0 - WALL, x0, h, "closet_wall"),
             _r(x0 - WALL, y0 - WALL, dc - d / 2, y0, "closet_front_left"),
             _r(dc + d / 2, y0 - WALL, w, y0, "closet_front_right")]
    return _plan(w, h, walls, [_r(x0, y0, w, h, "closet"), *outside]), dc, snap(h - side / 2)


def _closet(kind: str, size: float, factor: float) -> Layout:
    table = _r(0.5, 0.3, 2.5, 1.5, "table")
    plan, dc, cy = _closet_plan(size, factor, [table])
    inside, room = (dc, cy), (1.5, 0.9)
    name = f"closet_{kind}_box{_g(size)}_door{_g(factor)}x"
    what = f"a {size:g} m box, closet door {factor:g}x its width"
    if kind == "in":
        return _layout("closet", name, plan, [_box("a", room, size)], (0.4, 3.6), _in("a", "closet"),
                       [_carry("a", room, (dc, room[1]), inside)], f"{what}: into the closet")
    if kind == "out":
        return _layout("closet", name, plan, [_box("a", inside, size)], (0.4, 3.6), _in("a", "table"),
                       [_carry("a", inside, (dc, room[1]), room)], f"{what}: out of the closet onto the table")
    park, lane = (3.2, room[1]), 1.9
    witness = [_carry("a", inside, (dc, room[1]), park),            # a out, put aside
               _carry("b", room, (room[0], lane), (dc, lane), inside),  # b in
               _carry("a", park, room)]                             # a where b was
    return _layout("closet", name, plan, [_box("a", inside, size), _box("b", room, size)], (0.4, 3.6),
                   lambda s: [ObjLoc(s["a"].obj, room), ObjLoc(s["b"].obj, inside)], witness,
                   f"{what}: a (inside) and b (outside) trade places")


def _closets() -> list[Layout]:
    return [_closet(kind, s, f) for kind in ("in", "out", "swap") for s in (0.4, 0.6) for f in (1.1, 1.5)]


# ----------------------------------------------------------------------------------------------
# alcove: a dead end in the top wall of a 6 m wide room, two boxes deep with 0.1 m to spare


def _alcove(blocker: str, size: float) -> Layout:
    w, room_h, cx = 6.0, 3.0, 3.0
    depth, width = snap(2 * size + 0.1), snap(size + 0.06)
    h = room_h + depth
    a0, a1 = cx - width / 2, cx + width / 2
    walls = [_r(0.0, room_h, a0, h, "wall_left"), _r(a1, room_h, w, h, "wall_right")]
    plan = _plan(w, h, walls, [_r(a0, room_h, a1, h, "alcove")])
    back, front = (cx, snap(h - size / 2)), (cx, snap(room_h + size / 2))
    pa, pb, park, lane = (1.0, 1.0), (2.2, 1.0), (4.8, 1.0), 2.0

    def goal(s: State) -> list[Fluent]:
        return [In(s["a"].obj, s.region("alcove")), In(s["b"].obj, s.region("alcove"))]

    if blocker == "back":  # c at the back: c out, then a to the back and b to the front
        things = [_box("a", pa, size), _box("b", pb, size), _box("c", back, size)]
        witness = [_carry("c", back, (cx, lane), park),
                   _carry("a", pa, (pa[0], lane), (cx, lane), back),
                   _carry("b", pb, (pb[0], lane), (cx, lane), front)]
    else:  # a already at the back, c at the front: c out, b in
        things = [_box("a", back, size), _box("b", pb, size), _box("c", front, size)]
        witness = [_carry("c", front, (cx, lane), park), _carry("b", pb, (pb[0], lane), (cx, lane), front)]
    return _layout("alcove", f"alcove_{blocker}_box{_g(size)}", plan, things, (0.4, 0.4), goal, witness,
                   f"an alcove two {size:g} m boxes deep with 0.1 m to spare; c (at the {blocker}) must be parked")


def _alcoves() -> list[Layout]:
    return [_alcove(b, s) for b in ("back", "front") for s in (0.4, 0.5)]


# ----------------------------------------------------------------------------------------------
# island: an L-shaped island in a 6 × 4.5 m room; its notch opens up and to the right


def _island(kind: str, size: float, turned: bool) -> Layout:
    """``turned``: the whole drawing turned half round the room's centre (the notch opens down-left)."""
    w, h = 6.0, 4.5

    def at(p: Pose) -> Pose:
        return (snap(w - p[0]), snap(h - p[1])) if turned else (snap(p[0]), snap(p[1]))

    def area(g: shapely.Geometry, name: str) -> Area:
        return Area(shapely.affinity.rotate(g, 180, origin=(w / 2, h / 2)) if turned else g, name)

    island = area(shapely.union_all([shapely.box(2.0, 1.5, 4.0, 2.1), shapely.box(2.0, 1.5, 2.6, 3.2)]), "island")
    table = area(shapely.box(4.6, 0.1, 5.9, 1.2), "table")
    notch = area(shapely.box(2.6, 2.1, 4.0, 3.2), "notch")
    tucked = (2.6 + 0.02 + size / 2, 2.1 + 0.02 + size / 2)  # in the notch's corner, 2 cm off both arms
    lane = tucked[1]
    outside = (5.2, 0.65)
    plan = _plan(w, h, [island], [notch, table])
    name = f"island_{kind}_box{_g(size)}" + ("_turned" if turned else "")
    robot = at((0.4, 4.1))
    if kind == "out":
        return _layout("island", name, plan, [_box("a", at(tucked), size)], robot, _in("a", "table"),
                       [_carry("a", at(tucked), at((outside[0], lane)), at(outside))],
                       f"a {size:g} m box out of the notch of an L-shaped island onto the table")
    return _layout("island", name, plan, [_box("a", at(outside), size)], robot, _in("a", "notch"),
                   [_carry("a", at(outside), at((outside[0], lane)), at(tucked))],
                   f"a {size:g} m box from the table into the notch of an L-shaped island")


def _islands() -> list[Layout]:
    return [_island(k, s, t) for k in ("out", "in") for s in (0.4, 0.6) for t in (False, True) if k == "out" or not t]


# ----------------------------------------------------------------------------------------------
# touching: boxes flush against the walls of a 5 × 4 m room and against each other


def _touching(kind: str, size: float) -> Layout:
    w, h, s = 5.0, 4.0, size
    goal_region = _r(3.2, 2.4, 4.9, 3.9, "goal")
    name = f"touch_{kind}_box{_g(size)}"
    if kind == "corner":  # a in the bottom-left corner, b flush against it and the bottom wall
        pa, pb = (s / 2, s / 2), (1.5 * s, s / 2)
        things = [_box("a", pa, s), _box("b", pb, s)]
        witness = [_carry("a", pa, (s / 2, 3.0), (4.0, 3.0))]  # up along the left wall
        return _layout("touching", name, _plan(w, h, [], [goal_region]), things, (2.5, 2.0), _in("a", "goal"),
                       witness, f"a {s:g} m box in a corner, flush against the walls and b, into the goal")
    if kind == "row":  # three boxes flush against each other and the bottom wall: the middle one leaves
        ps = [(snap(1.0 + i * s), s / 2) for i in range(3)]
        things = [_box(n, p, s) for n, p in zip("abc", ps)]
        witness = [_carry("b", ps[1], (ps[1][0], 3.0), (4.0, 3.0))]  # up between its neighbours
        return _layout("touching", name, _plan(w, h, [], [goal_region]), things, (2.5, 2.0), _in("b", "goal"),
                       witness, f"the middle of three {s:g} m boxes flush in a row, into the goal")
    if kind == "swap":  # a and b flush against each other and the bottom wall exchange places
        pa, pb, park = (1.0, s / 2), (snap(1.0 + s), s / 2), (1.0, 2.5)
        things = [_box("a", pa, s), _box("b", pb, s)]
        witness = [_carry("a", pa, park), _carry("b", pb, pa), _carry("a", park, (pb[0], park[1]), pb)]
        return _layout("touching", name, _plan(w, h, [], []), things, (2.5, 2.0),
                       lambda st: [ObjLoc(st["a"].obj, pb), ObjLoc(st["b"].obj, pa)], witness,
                       f"two {s:g} m boxes flush against each other and the wall exchange places")
    # door: a box flush against the wall beside a doorway 1.1x its width, which it must pass
    centre, d, x = 2.0, snap(1.1 * s), 2.5
    walls = [_r(x - WALL / 2, 0.0, x + WALL / 2, centre - d / 2, "wall_low"),
             _r(x - WALL / 2, centre + d / 2, x + WALL / 2, h, "wall_high")]
    pa = (snap(x - WALL / 2 - s / 2), snap(centre - d / 2 - s / 2))  # flush against the wall below the door
    end = (4.0, 3.1)
    return _layout("touching", name, _plan(w, h, walls, [goal_region]), [_box("a", pa, s)], (0.4, 3.6),
                   _in("a", "goal"), [_carry("a", pa, (pa[0] - 0.1, pa[1]), (pa[0] - 0.1, centre),
                                             (end[0], centre), end)],
                   f"a {s:g} m box flush against a wall, through the doorway beside it")


def _touchings() -> list[Layout]:
    return [_touching(k, s) for k in ("corner", "row") for s in (0.4, 0.6)] + [_touching("swap", 0.5),
                                                                              _touching("door", 0.5)]


# ----------------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def _all() -> tuple[Layout, ...]:
    out = [*_doorways(), *_regions(), *_storages(), *_closets(), *_alcoves(), *_islands(), *_touchings()]
    return tuple(out)


def layouts() -> list[Layout]:
    """Every layout of the suite, family by family (the same list on every call).

    >>> ls = layouts()
    >>> len({x.name for x in ls}) == len(ls), sorted({x.family for x in ls}) == sorted(FAMILIES)
    (True, True)
    """
    return list(_all())


def by_name(name: str) -> Layout:
    """The layout called ``name`` (InvalidProblem listing a few names if there is none)."""
    from hpn.errors import InvalidProblem

    for x in _all():
        if x.name == name:
            return x
    raise InvalidProblem(f"no layout {name!r} in the suite (e.g. {', '.join(x.name for x in _all()[:3])} ...)")
