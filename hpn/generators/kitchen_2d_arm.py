"""Generators for the arm robot of the 2-D kitchen: grasps, carry routes, the robot's own moves, pick poses.

**Grasps** (the ``side`` choice of a PickPlace): every side whose grasping
pose at the start and at the destination leaves room for the robot (the carry
footprint's bounding box, :meth:`~hpn.world.kitchen_2d.arm.Arm.carry_box`, on
its free configuration space), ordered by the carry route each gives: fewest
boxes hit first, then shortest. So the grasp is chosen for the route: through
a doorway the box is carried grasped from behind, and a box in a corner is
grasped from a side that is open.

**Carry routes** (``path``): the roadmap's routes
(:meth:`~hpn.world.kitchen_2d.roadmap.Roadmap.routes`) for the carry
footprint's bounding box, returned as the robot's poses: a clear route first,
then the one hitting the fewest boxes, whose hits become the PickPlace's
``ClearX`` precondition.

**Moves** (``path`` of a Move): the robot alone (its base) from where it is
now to the wanted pose: a Move is refined only when it is the next thing to
do, so "now" is where it starts. The goal's taboos do not apply: the robot
may drive through places other boxes are to go (they constrain placements
only).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import shapely

from hpn.fluents.base import Goal
from hpn.fluents.placement import ObjLoc
from hpn.geometry.plane import PLANE, Box, Pose, sweep
from hpn.numbers import CLEAR, EPS, snap
from hpn.operators.base import Bindings
from hpn.world.kitchen_2d.arm import SIDES, Arm
from hpn.world.kitchen_2d.roadmap import new_memo, roadmap
from hpn.world.kitchen_2d.state import State

__all__ = ["avoid_for", "carry_hits", "carry_routes", "clear_carry", "generate_carry_routes", "generate_grasps", "generate_moves",
           "generate_pick_poses"]


def _arm(state: State) -> Arm:
    arm = state.arm
    if arm is None:
        raise TypeError("the arm generators need a state with an arm")
    return arm


def _shift(path: Iterable[Pose], dx: float, dy: float) -> tuple[Pose, ...]:
    return tuple((snap(p[0] + dx), snap(p[1] + dy)) for p in path)


def carry_routes(state: State, obj: Box, start: Pose, loc: Pose, side: str,
                 avoid: tuple[Any, ...] = ()) -> list[tuple[Pose, ...]]:
    """Routes of the robot (its poses) carrying ``obj`` gripped from ``side`` from ``start`` to ``loc``
    (the box's poses); empty when the robot has no room at either end. Cached per state."""
    memo = state.memo("arm routes", new_memo)
    key = (obj, start, loc, side, avoid)
    r = memo.get(key)
    if r is None:
        arm = _arm(state)
        rm, a, ca, cb, (cx, cy) = _carry_ends(state, obj, start, loc, side)
        r = []
        # The box at the start may be pressed a little into a wall (a shove): the roadmap's routes leave
        # such a contact; the robot's own base and gripper there must be on the free floor, and the
        # destination on the free configuration space.
        if rm.reachable(cb) and _robot_fits(state, arm.parts(a, obj.w, obj.h, side)[:2]):
            r = [_shift(p, -cx, -cy) for p in rm.routes(state, obj.name, ca, cb, avoid)]
        memo[key] = r
    return r


def _carry_ends(state: State, obj: Box, start: Pose, loc: Pose,
                side: str) -> tuple[Any, Pose, Pose, Pose, tuple[float, float]]:
    """The roadmap of the carry footprint for ``side``, the robot's grasping pose at ``start``, the
    footprint's centres at ``start`` and at ``loc`` (the box's poses), and that centre's offset from the
    robot's."""
    arm = _arm(state)
    w, h, cx, cy = arm.carry_box(obj.w, obj.h, side)
    a, b = arm.grasp_pose(start, obj.w, obj.h, side), arm.grasp_pose(loc, obj.w, obj.h, side)
    return roadmap(state.plan, w, h), a, (a[0] + cx, a[1] + cy), (b[0] + cx, b[1] + cy), (cx, cy)


def _robot_fits(state: State, rects: Iterable[tuple[float, float, float, float]]) -> bool:
    """Whether these parts of the robot stand on the free floor (within the contact tolerance)."""
    free = state.plan.free()
    return all(free.covers(shapely.box(x0 + CLEAR, y0 + CLEAR, x1 - CLEAR, y1 - CLEAR)) for x0, y0, x1, y1 in rects)


def avoid_for(obj: Box, goal: Goal) -> tuple[Any, ...]:
    """Where the goal wants other boxes to end up: no way through (they cannot be cleared away)."""
    return tuple(sorted(f.footprint for f in goal if isinstance(f, ObjLoc) and f.obj != obj))


def carry_hits(state: State, obj: Box, side: str, path: tuple[Pose, ...]) -> int:
    w, h, cx, cy = _arm(state).carry_box(obj.w, obj.h, side)
    vol = sweep(w, h, _shift(path, cx, cy))
    return sum(1 for n in PLANE.offenders(state, vol, CLEAR + EPS) if n != obj.name)


def _length(path: tuple[Pose, ...]) -> float:
    return sum(PLANE.pose_gap(a, b) for a, b in zip(path, path[1:]))


def generate_grasps(b: Bindings, state: State, goal: Goal) -> Iterable[str]:
    """Choose ``side`` for PickPlace(obj: l_start → loc): the sides with a carry route, the route hitting
    the fewest boxes first, then the shortest. (Ordering by the straight carry instead, computing routes
    only as the planner asks for them, was measured worse: pass 16 primitives instead of 9, mirror(4)
    21 instead of 18.)"""
    obj: Box = b.obj
    avoid = avoid_for(obj, goal)
    # Sides whose carry can hit nothing (a cheap connectivity test) are scored first; when two are clear
    # (the PickPlace tries two grasps), the others' routes, the costly searches, are not needed to order
    # the first two, and are searched only if a later choice asks for them.
    clear = [i for i, side in enumerate(SIDES) if clear_carry(state, obj, b.l_start, b.loc, side, avoid)]
    scored = []
    for i in clear if len(clear) >= 2 else range(len(SIDES)):
        side = SIDES[i]
        routes = carry_routes(state, obj, b.l_start, b.loc, side, avoid)
        if routes:
            scored.append((carry_hits(state, obj, side, routes[0]), round(_length(routes[0]), 3), i, side))
    out = [s for *_, s in sorted(scored)]
    return out + [side for side in SIDES if side not in out] if len(clear) >= 2 else out


def clear_carry(state: State, obj: Box, start: Pose, loc: Pose, side: str, avoid: tuple[Any, ...] = ()) -> bool:
    """Whether a carry of ``obj`` gripped from ``side`` from ``start`` to ``loc`` may hit no other box: its
    two ends in one part of the space of carries clear of every box
    (:meth:`~hpn.world.kitchen_2d.roadmap.Roadmap.clear_connected`). Cached per state."""
    memo = state.memo("clear carries", new_memo)
    key = (obj, start, loc, side, avoid)
    hit = memo.get(key)
    if hit is None:
        rm, _, ca, cb, _ = _carry_ends(state, obj, start, loc, side)
        hit = memo[key] = rm.clear_connected(state, obj.name, ca, cb, avoid)
    return hit


def generate_carry_routes(b: Bindings, state: State, goal: Goal) -> Iterable[tuple[Pose, ...]]:
    """Choose ``path`` for PickPlace(obj → loc) gripped from ``side``: a clear route first, then fewest hits."""
    return carry_routes(state, b.obj, b.l_start, b.loc, b.side, avoid_for(b.obj, goal))


def generate_moves(b: Bindings, state: State, goal: Goal) -> Iterable[tuple[Pose, ...]]:
    """Choose ``path`` for Move(→ pose): the robot alone from where it is now, a clear route first; then
    from where an earlier carry the goal still needs leaves it (the grasping poses of the goal's
    unachieved ``ObjLoc`` places), which only a flat plan, where every Move is planned at once, uses."""
    arm = _arm(state)
    starts = [state.robot]
    for f in goal:
        if isinstance(f, ObjLoc) and f.obj.name in state and not f.holds(state):
            starts += [g for side in SIDES if (g := arm.grasp_pose(f.loc, f.obj.w, f.obj.h, side)) not in starts]
    out: list[tuple[Pose, ...]] = []
    for start in starts:
        out += [p for p in _moves(state, start, b.pose) if p not in out]
    return out


def _moves(state: State, start: Pose, end: Pose) -> list[tuple[Pose, ...]]:
    arm = _arm(state)
    memo = state.memo("arm moves", new_memo)
    key = (start, end)
    r = memo.get(key)
    if r is None:
        rm = roadmap(state.plan, arm.size, arm.size)
        r = memo[key] = rm.routes(state, "", start, end) if start != end and rm.reachable(end) else []
    return r


def generate_pick_poses(b: Bindings, state: State, goal: Goal) -> Iterable[Pose]:
    """Choose ``l`` for Pick(obj, side): where the goal says the box is when picked, else where it is now."""
    name = b.obj
    out = [f.loc for f in goal if isinstance(f, ObjLoc) and f.obj.name == name]
    here = state[name].pose
    if here not in out:
        out.append(here)
    return out
