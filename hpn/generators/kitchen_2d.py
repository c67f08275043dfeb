"""The 2-D kitchen's generators: routes and places to put things, from the exact free space.

**Routes** (the ``path`` choice of a pick-and-place), as the paper does it:
shortest paths in a visibility graph over the free configuration space
(:mod:`hpn.world.kitchen_2d.roadmap`): first the shortest route whose swept
volume hits no movable box, if there is one; then the one hitting the fewest
(each carry costs its length plus a penalty per box it hits). The boxes a
route hits are not avoided but become the ``ClearX(sweep, {o})``
precondition the planner must achieve by moving them.

**Places** (the ``l`` choice of ``In``, ``Park``, ``Overlap``): vertices of
exact placement sets (the wanted area eroded by the box, on the free floor,
minus the other boxes dilated by it), so that boxes are packed along edges;
inside a region deepest first (from the region's mouth), then nearest; only
places the goal does not forbid (no goal fluent contradicts the object being
there, which keeps it out of every swept volume the goal still needs clear);
for ``In``, places needing clutter moved come after the free ones. For the arm
robot a free place is also one a clear carry reaches and the robot can leave.
A box that must make way (``Park``) is first offered a place in the region the
*run's* goal wants it in (:func:`hpn.intent.run_goal`), out of the way of the
boxes there still to be worked on; otherwise it waits out of the regions the run
wants other boxes in, when there is room elsewhere.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from functools import lru_cache
from typing import Any

import shapely
import shapely.affinity
import shapely.ops

from hpn.fluents.base import Goal
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc
from hpn.generators.kitchen_2d_arm import avoid_for, carry_routes, clear_carry
from hpn.intent import run_goal
from hpn.geometry.minkowski import dilate_box, erode_box
from hpn.geometry.plane import PLANE, Area, Box, Pose, Rect, sweep
from hpn.numbers import CLEAR, EPS, SEP, TOL, snap
from hpn.operators.base import Bindings
from hpn.world.kitchen_2d.arm import SIDES
from hpn.world.kitchen_2d.roadmap import new_memo, roadmap, vertices
from hpn.world.kitchen_2d.state import FloorPlan, State

__all__ = [
    "SURFACE_EXCLUDED",
    "generate_overlapping_poses",
    "generate_park_poses",
    "generate_poses_in_region",
    "generate_routes",
    "generate_start_poses",
]

#: Gap (m) a parking place keeps from walls and other boxes when there is room (places inside
#: a region keep SEP, 2 mm: see ``_places``).
GAP = 0.02
#: Regions that are never parking places: work happens there.
SURFACE_EXCLUDED = ("sink", "stove")


def generate_routes(b: Bindings, state: State, goal: Goal) -> Iterable[tuple[Pose, ...]]:
    """Choose ``path`` for PickPlace(obj → loc) from ``l_start``: a clear route first, then fewest hits."""
    obj: Box = b.obj
    # Where the goal wants other boxes to end up is no way through: they cannot be cleared away.
    avoid = tuple(sorted(f.footprint for f in goal if isinstance(f, ObjLoc) and f.obj != obj))
    memo = state.memo("routes", new_memo)
    key = (obj, b.l_start, b.loc, avoid)
    r = memo.get(key)
    if r is None:
        rm = roadmap(state.plan, obj.w, obj.h)
        r = memo[key] = rm.routes(state, obj.name, b.l_start, b.loc, avoid) if rm.reachable(b.loc) else []
    return r


# ---------------------------------------------------------------------------------------- places


#: A hair (m) of overlap a touching place may have with another box's footprint (far under the pose
#: tolerance): a box that fits exactly between a wall and another box, each touching, has a place set
#: of zero width otherwise, which polygon arithmetic drops.
_TOUCH = 4e-6
#: Gaps (m) a chosen place keeps from walls and other boxes, tried in turn: a roomy one, then one
#: just over the contact tolerance's half, then touching (a region exactly as wide as its boxes).
GAPS = (GAP, SEP, -_TOUCH)


def _blocked(obj: Box, state: State, goal: Iterable[Any], gap: float, *, now: bool = True) -> Any:
    """Centres at which ``obj`` would come within ``gap`` of another box: of the boxes where they are
    now (``now``) and of every pose the goal gives another box (memoised per state)."""
    memo = state.memo("blocked", new_memo)
    key = (obj, gap, now, goal if isinstance(goal, Goal) else tuple(goal))
    hit = memo.get(key)
    if hit is None:
        hw, hh = obj.w / 2 + gap, obj.h / 2 + gap
        rects = [o.rect for o in state.objects if o.name != obj.name] if now else []
        rects += [f.footprint for f in goal if isinstance(f, ObjLoc) and f.obj != obj]
        boxes = [shapely.box(r[0] - hw, r[1] - hh, r[2] + hw, r[3] + hh) for r in rects]
        hit = memo[key] = shapely.union_all(boxes) if boxes else shapely.Polygon()
    return hit


def _candidates(space: Any, near: Pose) -> list[Pose]:
    """Poses of a placement set: its vertices (each puts the box against an edge, a wall or another
    box: packings along edges) and its point nearest ``near``, snapped into the set."""
    if space.is_empty:
        return []
    pts = set(vertices(space))
    pts.add(_nearest(space, near))
    return sorted(pts)


def _nearest(space: Any, near: Pose) -> Pose:
    q = shapely.ops.nearest_points(space, shapely.Point(near))[0]
    return (snap(q.x), snap(q.y))


def _packing(space: Any, near: Pose, depth: Any) -> list[Pose]:
    """Candidates of a placement set in a region: its vertices (packed against edges), deepest first,
    then its point nearest ``near`` (which may leave a gap too small for the next box). Without
    ``depth`` (over an area): vertices and nearest point, nearest first."""
    if space.is_empty:
        return []
    if depth is None:  # over an area, not in a region: nearest first
        return _order(_candidates(space, near), near)
    out = _order(vertices(space), near, depth)
    last = _nearest(space, near)
    return out if last in out else [*out, last]


def _order(pts: list[Pose], near: Pose, depth: Any = None) -> list[Pose]:
    """Nearest ``near`` first; with ``depth`` (a geometry: a region's mouth), deepest first."""
    if depth is None or depth.is_empty:
        return sorted(pts, key=lambda p: (math.dist(p, near), p))
    return sorted(pts, key=lambda p: (-round(depth.distance(shapely.Point(p)), 2), math.dist(p, near), p))


@lru_cache(maxsize=1024)
def mouth(plan: FloorPlan, region: Area, w: float, h: float) -> Any:
    """The part of ``region``'s boundary a ``w`` × ``h`` box can come in through.

    That is where the region's boundary is covered by a box standing with its centre on the free
    floor outside the region: not where walls, furniture, or a strip of floor too narrow for the
    box lie outside it. Placing the deepest places first (farthest from the mouth) leaves the way in
    open for the boxes that come after, whatever the order the planner puts them away in (an
    alcove fills from its back, an L-shaped shelf in a corner from its enclosed corner).
    """
    outside = shapely.difference(roadmap(plan, w, h).cfree, region.geom)
    if outside.is_empty:
        return outside
    g = shapely.intersection(region.geom.boundary, dilate_box(outside, w / 2, h / 2))
    shapely.prepare(g)
    return g


def _placeable(obj: Box, state: State, p: Pose) -> bool:
    """Whether the robot can set ``obj`` down at ``p``: always for the carrier; for the arm robot, when
    some grasp has room for the robot beside it (its carry footprint on the free floor)."""
    return state.arm is None or any(_stands(state, obj, p, side) for side in SIDES)


def _places(obj: Box, area: Area, state: State, goal: Iterable[Any], near: Pose, *, inside: bool,
            want: int = 3) -> tuple[list[Pose], list[Pose]]:
    """Poses for ``obj`` in ``area`` (inside it, or else clearly overlapping it): (free now, needing
    clutter moved; for the arm robot a free place is also one a carry from ``near``, where the box is,
    reaches without hitting a box). Inside a region, the deepest places first (see :func:`mouth`), then nearest
    ``near``; over an area, nearest first."""
    depth = mouth(state.plan, area, obj.w, obj.h) if inside else None
    rm = roadmap(state.plan, obj.w, obj.h)
    if not inside:
        # Overlapping the area by more than the contact tolerance: the area dilated by the box
        # shrunk by that tolerance, on the free floor.
        t = CLEAR + TOL + 4 * EPS
        over = dilate_box(area.geom, max(obj.w / 2 - t, 0.0), max(obj.h / 2 - t, 0.0))
        over = erode_box(over, _SNAP_INSET, _SNAP_INSET)
    pending = inside and any(isinstance(f, In) and f.region == area and f.obj != obj and not f.holds(state)
                             for f in goal)
    # Inside a region boxes are packed 2 mm (SEP) from walls and each other: a roomy gap for this box
    # may leave too little room for the ones after it, which the abstract plan, choosing this place
    # before or after theirs, does not know about.
    for gap in GAPS[1:] if inside else GAPS:
        space = rm.placement_space(area, gap) if inside else shapely.intersection(over, rm.space(gap))
        if space.is_empty:
            continue
        planned = shapely.difference(space, _blocked(obj, state, goal, gap, now=False))
        free_set = shapely.difference(planned, _blocked(obj, state, goal, gap))
        # The first ``want`` that pass (lazily: a crowded region's set has many vertices).
        free = list(itertools.islice((p for p in _packing(free_set, near, depth) if _fits(obj, area, p, inside)
                                      and _allowed(obj, p, goal) and _placeable(obj, state, p)
                                      and (state.arm is None or _clear_carry(obj, state, goal, near, p))), want))
        if not free and gap != GAPS[-1]:
            continue
        taken = set(free)
        blocked = [p for p in _packing(planned, near, depth)
                   if p not in taken and _fits(obj, area, p, inside) and _allowed(obj, p, goal)
                   and _placeable(obj, state, p)]
        if inside and blocked:
            # Moving a box the goal wants in this region is a carry there and one back: places whose
            # blockers are only clutter come first.
            wanted = {f.obj.name for f in goal if isinstance(f, In) and f.region == area and f.obj != obj}
            settled = [o for o in state.objects if o.name in wanted]
            def moves_settled(p: Pose) -> int:
                return sum(PLANE.footprints_overlap(_grow(PLANE.footprint(obj, p), gap), o.rect, 0.0) for o in settled)

            blocked.sort(key=moves_settled)
            if pending and free and depth is not None and not depth.is_empty:
                # More boxes are to come in: a deeper place that only clutter blocks (clutter that must
                # make room anyway) beats a free one nearer the mouth, which would wall the rest off.
                deep = [p for p in blocked if moves_settled(p) == 0
                        and _depth(depth, p) > _depth(depth, free[0]) + min(obj.w, obj.h) / 2]
                if deep:
                    return [deep[0], *free][:want], [p for p in blocked if p != deep[0]][:want]
        return free, blocked[:want]
    return [], []


def _depth(mouth_geom: Any, p: Pose) -> float:
    return float(mouth_geom.distance(shapely.Point(p)))


def _grow(r: Rect, d: float) -> Rect:
    return (r[0] - d, r[1] - d, r[2] + d, r[3] + d)


#: Inset (m) that keeps a vertex of a set inside it once snapped to the 1e-6 grid.
_SNAP_INSET = 2e-6


def _fits(obj: Box, area: Area, p: Pose, inside: bool) -> bool:
    fp = PLANE.footprint(obj, p)
    return PLANE.inside(area, fp, EPS) if inside else PLANE.overlaps(area, fp, CLEAR + TOL + 2 * EPS)


def _bounds_of(f: Any) -> Rect | None:
    """The bounding box of what a fluent about another object constrains (None: no geometry)."""
    if isinstance(f, ObjLoc):
        return f.footprint
    area = getattr(f, "region", None) or getattr(f, "span", None)
    return area.bounds if area is not None else None


_RULES: dict[tuple[Any, Box], tuple[tuple[Any, ...], tuple[tuple[Rect, Any], ...]]] = {}


def _allowed(obj: Box, p: Pose, goal: Iterable[Any]) -> bool:
    """Whether the goal lets ``obj`` rest at ``p`` (no goal fluent contradicts it).

    Fluents about other objects can only object when their geometry's bounding
    box meets the footprint (grown by the contact tolerance), so only those are
    asked (one about other objects and no place, as ``Cooked(b2)``, never);
    the goal's split is memoised per goal and object.
    """
    key = (goal if isinstance(goal, Goal) else tuple(goal), obj)
    rules = _RULES.get(key)
    if rules is None:
        if len(_RULES) > 20000:
            _RULES.clear()
        own, others = [], []
        for g in key[0]:
            names = g.objects()
            b = None if obj.name in names and not isinstance(g, ClearX) else _bounds_of(g)
            if b is None and names and obj.name not in names:
                continue  # about other objects only, and no place (Cooked(b2)): it forbids no place of obj
            if b is None:
                own.append(g)
            else:
                others.append((b, g))
        rules = _RULES[key] = (tuple(own), tuple(others))
    f = ObjLoc(obj, p)
    x0, y0, x1, y1 = f.footprint
    if any(f.contradicts(g) for g in rules[0]):
        return False
    for (a0, b0, a1, b1), g in rules[1]:
        if a0 < x1 + CLEAR and x0 - CLEAR < a1 and b0 < y1 + CLEAR and y0 - CLEAR < b1 and f.contradicts(g):
            return False
    return True


def generate_poses_in_region(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l`` for ``In(obj, region)``: where the box is now, if that is in the region (an
    abstract plan re-achieving ``In`` after washing or cooking puts it back where it was, a
    place that fitted with everything else); then free places of the exact placement set, deepest
    first (farthest from where the region is entered: filling it from its far side leaves the way in
    open for the boxes that come after), then nearest the box; then places that need clutter moved
    (the route's sweep then asks for it)."""
    obj: Box = b.obj
    here = state[obj.name].pose
    first = [here] if PLANE.inside(b.region, state[obj.name].rect, EPS) and _allowed(obj, here, goal) else []
    free, blocked = _places(obj, b.region, state, goal, here, inside=True)
    if state.arm is not None:
        # Places the box can be carried to with a grasp it can be picked up with here come first: the
        # others need it set down and grasped again on the way (stable: deepest first among each).
        here_sides = [s for s in SIDES if _stands(state, obj, here, s)]

        def regrasp(p: Pose) -> bool:
            return not any(_stands(state, obj, p, s) for s in here_sides)

        free.sort(key=regrasp)
        blocked.sort(key=regrasp)
    return first + [p for p in free if p != here] + [p for p in blocked[:2] if p != here]


def generate_overlapping_poses(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l`` for ``Overlaps(obj, span)``: places where ``obj`` overlaps the span clearly."""
    obj: Box = b.obj
    here = state[obj.name].pose
    free, blocked = _places(obj, b.span, state, goal, here, inside=False)
    return [p for p in free + blocked[:2] if p != here]


def _kept_out(obj: Box, areas: Iterable[Area]) -> Any:
    """Centres at which ``obj`` overlaps one of ``areas`` (beyond EPS)."""
    parts = [dilate_box(a.geom, obj.w / 2, obj.h / 2) for a in areas]
    return shapely.union_all(parts) if parts else shapely.Polygon()


def _waiting_places(obj: Box, state: State, goal: Iterable[Any], near: Pose, keep_out: Any,
                    surfaces: list[Area], want: int) -> list[Pose]:
    """Free places on the floor out of ``keep_out``, nearest ``near`` first, places on a surface region
    preferred to open floor (where a parked box stands in the aisles)."""
    rm = roadmap(state.plan, obj.w, obj.h)
    for gap in GAPS:
        space = shapely.difference(rm.space(gap), keep_out)
        space = shapely.difference(space, _blocked(obj, state, goal, gap, now=False))
        space = shapely.difference(space, _blocked(obj, state, goal, gap))
        if space.is_empty:
            continue
        cands: list[tuple[float, Pose]] = []
        for r in surfaces:
            on = shapely.intersection(space, rm.placement_space(r, gap))
            cands += [(math.dist(p, near), p) for p in _candidates(on, near)]
        cands += [(math.dist(p, near) + FLOOR_PENALTY, p) for p in _candidates(space, near)]
        out: list[Pose] = []
        for _, p in sorted(cands):
            if p not in out and rm.reachable(p) and _allowed(obj, p, goal) and _placeable(obj, state, p):
                out.append(p)
                if len(out) >= want:
                    return out
        if out:
            return out
    return []


#: Extra distance (m) charged to a parking place on open floor rather than on a surface region.
FLOOR_PENALTY = 1.5


def generate_park_poses(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l`` for ``¬Overlaps(obj, span)``: a free place out of the span and out of the way.

    Candidates are the vertices of the free placement set on the floor (the free configuration
    space minus the span, the sink and stove, regions where the goal wants other boxes, and the
    other boxes, each dilated by the box), nearest first, places on a surface region preferred.
    In an HPN run, places out of the regions the *run's* goal wants other boxes in come first: a
    box left waiting in a pantry's free corner takes the room the pantry's own boxes are put back
    in, and walls off the ones behind it (only when there is no room elsewhere does it wait there).
    """
    obj: Box = b.obj
    here = state[obj.name].pose
    home = _home_places(obj, b.span, state, goal, here)
    reserved = sorted({f.region for f in goal if isinstance(f, In) and f.obj != obj}, key=lambda r: r.name)
    work = [r for r in state.plan.regions if r.name in SURFACE_EXCLUDED]
    surfaces = [r for r in state.plan.regions if r.name not in SURFACE_EXCLUDED and r not in reserved]
    keep_out = _kept_out(obj, [b.span, *work, *reserved])
    # Where there is room elsewhere, a box does not wait in a region the *run* wants other boxes in (a
    # pantry its boxes come back to: a box parked in its free corner takes the room they are put
    # away in), nor, when the span is where another box is to end (PickPlace's "destination
    # clear"), on that box's way there.
    intent = run_goal()
    later = sorted({f.region for f in intent if isinstance(f, In) and f.obj != obj and f.region not in reserved
                    and f.region.name not in SURFACE_EXCLUDED}, key=lambda r: r.name) if intent is not None else []
    ways = _ways_in(b.span, obj, state, goal)
    out: list[Pose] = []
    tried: list[list[Area]] = []
    for extra in ([*later, *ways], ways, []):  # both rules, the ways alone, neither
        if extra in tried:
            continue
        tried.append(extra)
        out = _waiting_places(obj, state, goal, here,
                              shapely.union(keep_out, _kept_out(obj, extra)) if extra else keep_out, surfaces, 3)
        if out:
            break
    return [*home, *(p for p in out if p not in home)]


def _home_places(obj: Box, span: Area, state: State, goal: Goal, here: Pose) -> list[Pose]:
    """A place out of ``span`` in the region the *run* wants ``obj`` to end in (``In(obj, region)`` in
    :func:`~hpn.intent.run_goal`), free now and reached by a carry that hits nothing: a box that must make
    way and is to be put away anyway (a cooked box taken off the stove for the next) is put away now,
    which saves a carry and keeps the floor by the sink and stove clear for the boxes that come after.
    Empty outside an HPN run, when the region is where it is now, or when no such place is free."""
    intent = run_goal()
    if intent is None:
        return []
    regions = sorted({f.region for f in intent if isinstance(f, In) and f.obj == obj and f.region.name not in
                      SURFACE_EXCLUDED and f.region != span}, key=lambda r: r.name)
    if not regions:
        return []
    span_out = _kept_out(obj, [span])
    out: list[Pose] = []
    for region in regions:
        if PLANE.inside(region, state[obj.name].rect, EPS):
            continue
        lanes = _lanes(state, region, intent, obj)
        free, _ = _places(obj, region, state, goal, here, inside=True)
        for p in free:
            if not span_out.contains(shapely.Point(p)) and _clear_carry(obj, state, goal, here, p) \
                    and not _in_lanes(obj, p, lanes):
                out.append(p)
                break
    return out


def _lanes(state: State, region: Area, intent: Goal, obj: Box) -> Any:
    """The ways out of ``region`` of the boxes in it that the run still has work for (a ``Clean`` or
    ``Cooked`` of the run's goal that does not hold yet): each box's footprint swept straight to the
    nearest point of the region's mouth (:func:`mouth`). A box put away there now would be in the way
    when they are taken out (a cooked box put back in front of the next one to cook)."""
    memo = state.memo("lanes", new_memo)
    key = (region, intent, obj)
    hit = memo.get(key)
    if hit is None:
        parts = []
        for f in intent:
            if not isinstance(f, (Clean, Cooked)) or f.obj == obj or f.obj.name not in state or f.holds(state):
                continue
            o = state[f.obj.name]
            if not PLANE.inside(region, o.rect, EPS):
                continue
            m = mouth(state.plan, region, o.w, o.h)
            if m.is_empty:
                continue
            q = shapely.ops.nearest_points(m, shapely.Point(o.pose))[0]
            dx, dy = q.x - o.pose[0], q.y - o.pose[1]
            r = shapely.box(*o.rect)
            parts.append(shapely.convex_hull(shapely.union(r, shapely.affinity.translate(r, dx, dy))))
        hit = memo[key] = shapely.union_all(parts) if parts else shapely.Polygon()
        shapely.prepare(hit)
    return hit


def _in_lanes(obj: Box, p: Pose, lanes: Any) -> bool:
    if lanes.is_empty:
        return False
    x0, y0, x1, y1 = PLANE.footprint(obj, p)
    return bool(lanes.intersects(shapely.box(x0 + CLEAR, y0 + CLEAR, x1 - CLEAR, y1 - CLEAR)))


def _clear_carry(obj: Box, state: State, goal: Goal, here: Pose, p: Pose) -> bool:
    """Whether some carry of ``obj`` from ``here`` to ``p`` may hit no other box (its ends in one part of
    the clear space: :meth:`~hpn.world.kitchen_2d.roadmap.Roadmap.clear_connected`)."""
    avoid = avoid_for(obj, goal)
    if state.arm is None:
        return roadmap(state.plan, obj.w, obj.h).clear_connected(state, obj.name, here, p, avoid)
    return any(clear_carry(state, obj, here, p, side, avoid) and _leaves(state, obj, p, side) for side in SIDES)


def _leaves(state: State, obj: Box, p: Pose, side: str) -> bool:
    """Whether the arm robot, having set ``obj`` down at ``p`` from ``side``, can drive back to where it
    stands now without hitting a box (``obj`` at ``p`` among them): not, when it carried the box in
    ahead of itself into a place the box then walls off. Cached per state."""
    memo = state.memo("leaves", new_memo)
    key = (obj, p, side)
    hit = memo.get(key)
    if hit is None:
        arm = state.arm
        assert arm is not None
        there = state.with_object(state[obj.name].at(p))
        g = arm.grasp_pose(p, obj.w, obj.h, side)
        hit = memo[key] = roadmap(state.plan, arm.size, arm.size).clear_connected(there, "", g, state.robot)
    return hit


def _ways_in(span: Area, obj: Box, state: State, goal: Iterable[Any]) -> list[Area]:
    """The swept volumes of the routes by which the boxes the goal lets into ``span`` (a box's
    footprint) would come there from where they are now."""
    out = []
    for f in goal:
        if not isinstance(f, ClearX) or f.span != span:
            continue
        for name in sorted(f.excluded):
            if name == obj.name or name not in state:
                continue
            o = state[name]
            x0, y0, x1, y1 = span.bounds
            if abs((x1 - x0) - o.w) > EPS or abs((y1 - y0) - o.h) > EPS or PLANE.overlaps(span, o.rect, CLEAR):
                continue  # not this box's footprint, or it is there already
            routes = generate_routes(Bindings.of(obj=o.obj, l_start=o.pose, loc=(snap((x0 + x1) / 2), snap((y0 + y1) / 2))),
                                     state, Goal.of())
            out += [sweep(o.w, o.h, r) for r in list(routes)[:1]]
    return out


def regrasp_places(obj: Box, state: State, goal: Iterable[Any], here: Pose, loc: Pose, want: int = 2) -> list[Pose]:
    """Places where the arm robot can set ``obj`` down coming from ``here`` with one grasp and pick it up
    again with another to carry it to ``loc``, nearest ``loc`` first (if there are none, places from
    which a carry reaches ``loc``, nearest ``here``: getting there is then planned, with a regrasp of its
    own).

    For each pair of sides (s1 to bring it, s2 to take it on) the candidates are the vertices of the
    set of box poses where the robot has room for both grasps (each side's free configuration space of
    its carry footprint, moved to box poses), on the free floor and clear of the other boxes; each is
    kept only if both carries have a route.
    """
    arm = state.arm
    assert arm is not None
    stand = {}
    for side in SIDES:
        w, h, cx, cy = arm.carry_box(obj.w, obj.h, side)
        ox, oy = arm.offset(obj.w, obj.h, side)
        stand[side] = shapely.affinity.translate(roadmap(state.plan, w, h).space(), -(cx - ox), -(cy - oy))
    out: list[Pose] = []
    for gap in GAPS:  # room to spare first; a place the two grasps leave only a sliver for, else
        room = shapely.difference(roadmap(state.plan, obj.w, obj.h).space(max(gap, 0.0)),
                                  _blocked(obj, state, goal, gap))
        for s1 in SIDES:
            # s1 must grasp the box here: room for the robot, or (a box shoved a little into a wall, off
            # the free configuration space) a carry that leaves the contact.
            if not _stands(state, obj, here, s1) and not carry_routes(state, obj, here, here, s1):
                continue
            for s2 in SIDES:
                if s2 == s1:
                    continue
                both = shapely.intersection(shapely.intersection(stand[s1], stand[s2]), room)
                for p in _order(_candidates(both, loc), loc)[:6]:
                    if p in out or PLANE.pose_gap(p, here) <= TOL or PLANE.pose_gap(p, loc) <= TOL:
                        continue
                    if carry_routes(state, obj, p, loc, s2) and carry_routes(state, obj, here, p, s1) \
                            and _walks_round(state, obj, p, s1, s2):
                        out.append(p)
                        break
                if len(out) >= want:
                    return out
        if out:
            return out
    # No place one carry from here reaches: one from which the last carry goes on, nearest here, so that
    # the carry there is planned (and regrasped for) in turn: a box taken round a U-shaped corridor
    # changes grasps twice.
    room = shapely.difference(roadmap(state.plan, obj.w, obj.h).space(SEP), _blocked(obj, state, goal, SEP))
    for s2 in SIDES:
        for s1 in SIDES:
            if s1 == s2:
                continue
            both = shapely.intersection(shapely.intersection(stand[s1], stand[s2]), room)
            for p in _order(_candidates(both, here), here)[:4]:
                if p in out or PLANE.pose_gap(p, here) <= TOL or PLANE.pose_gap(p, loc) <= TOL:
                    continue
                if carry_routes(state, obj, p, loc, s2) and _walks_round(state, obj, p, s1, s2):
                    out.append(p)
                    break
            if len(out) >= want:
                return out
    return out


#: Margin (m) by which a cheap overlap test must exceed a tolerance to decide what the exact test would.
_CLEAR_CUT = 1e-6


def _walks_round(state: State, obj: Box, p: Pose, s1: str, s2: str) -> bool:
    """Whether the arm robot, having set ``obj`` down at ``p`` from side ``s1``, can drive to its grasping
    pose from ``s2`` without hitting a box (``obj`` at ``p`` among them): not, in a dead end the box fills."""
    arm = state.arm
    assert arm is not None
    there = state.with_object(state[obj.name].at(p))
    a, b = arm.grasp_pose(p, obj.w, obj.h, s1), arm.grasp_pose(p, obj.w, obj.h, s2)
    # Every route's sweep takes the base at both ends: standing on a box there (a crowded shelf) is
    # no way round, whatever the route (the cheap test first; the route search is the costly one).
    t = CLEAR + EPS + _CLEAR_CUT
    if any(PLANE.footprints_overlap(arm.parts(q)[0], o.rect, t) for q in (a, b) for o in there.objects):
        return False
    routes = roadmap(state.plan, arm.size, arm.size).routes(there, "", a, b)
    return bool(routes) and not PLANE.offenders(there, arm.swept(routes[0]), CLEAR + EPS)


def _stands(state: State, obj: Box, p: Pose, side: str) -> bool:
    """Whether the arm robot has room to grasp ``obj`` at ``p`` from ``side`` (walls only)."""
    arm = state.arm
    assert arm is not None
    w, h, cx, cy = arm.carry_box(obj.w, obj.h, side)
    g = arm.grasp_pose(p, obj.w, obj.h, side)
    return roadmap(state.plan, w, h).reachable((g[0] + cx, g[1] + cy))


def generate_start_poses(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l_start`` for PickPlace: here first; a place in the sink (stove) when the goal
    needs the object washed (cooked) first, so that the move is planned from there."""
    obj: Box = b.obj
    here = state[obj.name].pose
    out: list[Pose] = [here]  # abstractly, "put it back here" re-achieves a place something else disturbs
    wanted = []
    if Cooked(obj) in goal and not state[obj.name].cooked and "stove" in state.region_names:
        wanted.append("stove")
    if Clean(obj) in goal and not state[obj.name].clean and "sink" in state.region_names:
        wanted.append("sink")
    rest = tuple(f for f in goal if not (isinstance(f, (ObjLoc, In)) and f.obj == obj)
                 and not (isinstance(f, ClearX) and obj.name not in f.excluded))
    for name in wanted:
        free, blocked = _places(obj, state.region(name), state, rest, here, inside=True)
        for p in free[:1] or blocked[:1]:
            if PLANE.pose_gap(p, b.loc) > 1e-6 and p not in out:
                out.append(p)
    # The arm robot may have no grasp that carries the box from here to there (each side is blocked at
    # one end, as a box against a wall at the start and at the end of a dead-end corridor): put it
    # down somewhere in between and grasp it from another side (a regrasp).
    if state.arm is not None and not any(carry_routes(state, obj, here, b.loc, side, avoid_for(obj, goal))
                                         for side in SIDES):  # (the routes the grasp generator asks for next)
        for p in regrasp_places(obj, state, rest, here, b.loc):
            if p not in out:
                out.append(p)
    # Staying here contradicts the rest of the goal (another box must end where this one is):
    # the object must make way first, so offer the nearest free places it may wait at.
    stay = ObjLoc(obj, here)
    if any(stay.contradicts(f) for f in rest):
        target = shapely.box(*PLANE.footprint(obj, b.loc))
        keep_out = _kept_out(obj, [Area(target)])
        for p in _waiting_places(obj, state, rest, here, keep_out, [], 2):
            if PLANE.pose_gap(p, b.loc) > 1e-6 and p not in out:
                out.append(p)
    return out
