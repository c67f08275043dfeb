"""The 2-D kitchen's generators: a roadmap for carried boxes, routes, and places to put things.

**Roadmap.** For each box size, a lattice of centre points over the free
configuration space (the free floor eroded by the box's half sizes), joined to
its eight neighbours where the straight segment stays in that space, searched
with networkx. It is built against the static obstacles only, once per floor
plan and box size. A query joins its two ends to nearby lattice points.

**Routes** (the ``path`` choice of a pick-and-place), as the paper does it:
first the shortest route whose swept volume hits no movable box, if there is
one; then the route that hits the fewest boxes (each edge costs its length
plus a penalty per box its sweep hits). The boxes a route hits are not
avoided but become the ``ClearX(sweep, {o})`` precondition the planner must
achieve by moving them. Routes are shortened greedily (a shortcut is taken
when it is static-free and hits no box the route did not already hit).

**Places** (the ``l`` choice of ``In``, ``Park``, ``Overlap``): lattice poses
in the wanted area, nearest first, that the goal does not forbid (no goal
fluent contradicts the object being there, which keeps it out of every swept
volume the goal still needs clear) and that are free now; for ``In``, places
needing clutter moved come after the free ones.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from hpn.fluents.base import Goal
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc
from hpn.geometry.plane import PLANE, Area, Box, Pose, Rect
from hpn.numbers import CLEAR, EPS, TOL, snap
from hpn.operators.base import Bindings
from hpn.world.kitchen_2d.roadmap import roadmap
from hpn.world.kitchen_2d.state import State

__all__ = ["generate_routes", "generate_start_poses", "generate_poses_in_region",
           "generate_park_poses", "generate_overlapping_poses", "SURFACE_EXCLUDED"]

#: Gap (m) a chosen place keeps from other boxes: more than the contact tolerance, so
#: the planner never chooses a place that counts as touching (zero-slack regions excepted:
#: the gap then shrinks to what the region leaves).
GAP = 0.02
#: Regions that are never parking places: work happens there.
SURFACE_EXCLUDED = ("sink", "stove")


def _routes_memo(state: State) -> dict[Any, list[tuple[Pose, ...]]]:
    return {}


def generate_routes(b: Bindings, state: State, goal: Goal) -> Iterable[tuple[Pose, ...]]:
    """Choose ``path`` for PickPlace(obj → loc) from ``l_start``: a clear route first, then fewest hits."""
    obj: Box = b.obj
    # Where the goal wants other boxes to end up is no way through: they cannot be cleared away.
    avoid = tuple(sorted(f.footprint for f in goal if isinstance(f, ObjLoc) and f.obj != obj))
    memo = state.memo("routes", _routes_memo)
    key = (obj, b.l_start, b.loc, avoid)
    r = memo.get(key)
    if r is None:
        rm = roadmap(state.plan, obj.w, obj.h)
        r = memo[key] = rm.routes(state, obj.name, b.l_start, b.loc, avoid) if rm.reachable(b.loc) else []
    return r


# ---------------------------------------------------------------------------------------- places


def _grid(rect: Rect, spacing: float, cap: int = 900) -> list[Pose]:
    """Lattice points of ``rect`` (always including its centre), at most about ``cap`` of them."""
    x0, y0, x1, y1 = rect
    wx, wy = max(x1 - x0, 0.0), max(y1 - y0, 0.0)
    while (wx / spacing + 1) * (wy / spacing + 1) > cap:
        spacing *= 1.5
    nx_, ny_ = int(wx / spacing) + 1, int(wy / spacing) + 1
    ox, oy = x0 + (wx - (nx_ - 1) * spacing) / 2, y0 + (wy - (ny_ - 1) * spacing) / 2
    pts = {(snap(ox + i * spacing), snap(oy + j * spacing)) for i in range(nx_) for j in range(ny_)}
    pts.add((snap((x0 + x1) / 2), snap((y0 + y1) / 2)))
    return sorted(pts)


def _exact_placements(obj: Box, region: Area, gap: float = 0.0) -> Rect | None:
    """The bounding box of centres that put ``obj`` (grown by ``gap``) inside ``region``."""
    x0, y0, x1, y1 = region.bounds
    hw, hh = obj.w / 2 + gap, obj.h / 2 + gap
    if x1 - x0 < 2 * hw - EPS or y1 - y0 < 2 * hh - EPS:
        return None
    return (min(x0 + hw, (x0 + x1) / 2), min(y0 + hh, (y0 + y1) / 2),
            max(x1 - hw, (x0 + x1) / 2), max(y1 - hh, (y0 + y1) / 2))


def _free_now(obj: Box, p: Pose, state: State, gap: float) -> bool:
    fp = PLANE.footprint(obj, p)
    grown = (fp[0] - gap, fp[1] - gap, fp[2] + gap, fp[3] + gap)
    return not any(o.name != obj.name and PLANE.footprints_overlap(grown, o.rect, 0.0) for o in state.objects)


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
    asked; the goal's split is memoised per goal and object.
    """
    key = (goal if isinstance(goal, Goal) else tuple(goal), obj)
    rules = _RULES.get(key)
    if rules is None:
        if len(_RULES) > 20000:
            _RULES.clear()
        own, others = [], []
        for g in key[0]:
            b = None if obj.name in g.objects() and not isinstance(g, ClearX) else _bounds_of(g)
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


def _places(obj: Box, area: Area, state: State, goal: Iterable[Any], near: Pose, *, inside: bool,
            want: int = 3) -> tuple[list[Pose], list[Pose]]:
    """Poses for ``obj`` in ``area`` (inside it, or else just overlapping it), nearest ``near`` first:
    (free now, needing clutter moved)."""
    rm = roadmap(state.plan, obj.w, obj.h)
    gap = GAP
    rect = _exact_placements(obj, area, gap) if inside else None
    if inside and rect is None:
        gap = 0.0
        rect = _exact_placements(obj, area, 0.0)
    if rect is None:
        if inside:
            return [], []
        x0, y0, x1, y1 = area.bounds
        rect = (x0, y0, x1, y1)
    pts = _grid(rect, 0.05)
    pts.sort(key=lambda p: (math.dist(p, near), p))
    free: list[Pose] = []
    blocked: list[Pose] = []
    for p in pts:
        fp = PLANE.footprint(obj, p)
        if inside and not PLANE.inside(area, fp, EPS):
            continue
        if not inside and not PLANE.overlaps(area, fp, CLEAR + TOL + 2 * EPS):
            continue
        if not rm.reachable(p) or not _allowed(obj, p, goal):
            continue
        (free if _free_now(obj, p, state, gap) else blocked).append(p)
        if len(free) >= want:
            break
    return free, blocked


def generate_poses_in_region(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l`` for ``In(obj, region)``: where the box is now, if that is in the region (an
    abstract plan re-achieving ``In`` after washing or cooking puts it back where it was, a
    place that fitted with everything else); then free places in the region nearest the box;
    then places that need clutter moved (the route's sweep then asks for it)."""
    obj: Box = b.obj
    here = state[obj.name].pose
    first = [here] if PLANE.inside(b.region, state[obj.name].rect, EPS) and _allowed(obj, here, goal) else []
    free, blocked = _places(obj, b.region, state, goal, here, inside=True)
    return first + [p for p in free if p != here] + [p for p in blocked[:2] if p != here]


def generate_overlapping_poses(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l`` for ``Overlaps(obj, span)``: places where ``obj`` overlaps the span clearly."""
    obj: Box = b.obj
    here = state[obj.name].pose
    free, blocked = _places(obj, b.span, state, goal, here, inside=False)
    return [p for p in free + blocked[:2] if p != here]


def generate_park_poses(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l`` for ``¬Overlaps(obj, span)``: a free place out of the span and out of the way.

    Candidates are the roadmap's lattice points for the object's size, nearest
    first, with places on a surface region (not the sink or stove) preferred
    to open floor, where a parked box would stand in the aisles.
    """
    obj: Box = b.obj
    span: Area = b.span
    here = state[obj.name].pose
    rm = roadmap(state.plan, obj.w, obj.h)
    surfaces = [r for r in state.plan.regions if r.name not in SURFACE_EXCLUDED
                and not any(isinstance(f, In) and f.obj != obj and f.region == r for f in goal)]
    work = [r for r in state.plan.regions if r.name in SURFACE_EXCLUDED]

    def score(p: Pose) -> tuple[float, Pose]:
        fp = PLANE.footprint(obj, p)
        on_surface = any(PLANE.inside(r, fp, EPS) for r in surfaces)
        return (math.dist(p, here) + (0.0 if on_surface else 1.5), p)

    # Regions where the goal wants other boxes (the pantry the targets go back to) are no
    # parking places: a box parked there takes room the goal needs.
    reserved = {f.region for f in goal if isinstance(f, In) and f.obj != obj}
    keep_out = [*work, *sorted(reserved, key=lambda r: r.name)]
    cands = sorted(rm.points.values(), key=score)
    out: list[Pose] = []
    for p in cands:
        fp = PLANE.footprint(obj, p)
        if PLANE.overlaps(span, fp, EPS) or any(PLANE.overlaps(r, fp, EPS) for r in keep_out):
            continue
        if not _free_now(obj, p, state, GAP) or not _allowed(obj, p, goal):
            continue
        out.append(p)
        if len(out) >= 3:
            break
    return out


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
    # Staying here contradicts the rest of the goal (another box must end where this one is):
    # the object must make way first, so offer the nearest free places it may wait at.
    stay = ObjLoc(obj, here)
    if any(stay.contradicts(f) for f in rest):
        rm = roadmap(state.plan, obj.w, obj.h)
        spots = sorted(rm.points.values(), key=lambda p: (math.dist(p, here), p))
        n = 0
        for p in spots:
            if n >= 2:
                break
            if _free_now(obj, p, state, GAP) and _allowed(obj, p, rest) and PLANE.pose_gap(p, b.loc) > 1e-6 \
                    and not PLANE.footprints_overlap(PLANE.footprint(obj, p), PLANE.footprint(obj, b.loc), 0.0):
                out.append(p)
                n += 1
    return out
