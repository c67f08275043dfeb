"""The 2-D kitchen's operators: PickPlace, In, Clear, Park, Overlap, Wash, Cook.

The same operators, levels and regression as the 1-D kitchen (the placement
fluents and their regression through a pick-and-place are shared, from
:mod:`hpn.fluents.placement`); what differs is geometry, which the generators
of :mod:`hpn.generators.kitchen_2d` supply. PickPlace chooses where the
object starts and a route from the roadmap; its swept volume becomes the
level-1 precondition ``ClearX(sweep, {o})``, so the boxes a route hits are
moved out of the way by ``Clear`` before the carry. Wash and Cook postpone
being in the sink / on the stove to level 1; In, Clear, Park and Overlap are
definitional (no primitive).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from functools import lru_cache
from typing import Any

import shapely

from hpn.domain import Domain
from hpn.errors import InconsistentGoal, InvalidProblem
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen_2d import Clean, Cooked, HandEmpty, Holding, RobotAt
from hpn.fluents.placement import PICKPLACE_REGRESSORS, PLACEMENTS, ClearX, In, ObjLoc, Overlaps, pickplace_touches
from hpn.generators.kitchen_2d import (
    generate_overlapping_poses,
    generate_park_poses,
    generate_poses_in_region,
    generate_routes,
    generate_start_poses,
)
from hpn.generators.kitchen_2d_arm import (
    generate_carry_routes,
    generate_grasps,
    generate_moves,
    generate_pick_poses,
)
from hpn.geometry.plane import PLANE, Area, Box, sweep
from hpn.numbers import CLEAR, EPS, TOL
from hpn.operators.base import REJECT, Bindings, Choose, Operator, Pre, Reject
from hpn.operators.kitchen import kitchen_operators, work_visits
from hpn.world.kitchen_2d.arm import SIDES
from hpn.world.kitchen_2d.state import Carry, Drive, FloorPlan, Move, Pick, Place, State, base_fits, check_layout

__all__ = ["domain", "validate_kitchen_2d_goal", "validate_kitchen_2d_state"]


def _offenders(b: Bindings, state: State, goal: Goal) -> Iterable[tuple[Box, ...]]:
    """Choose P for Clear(r, X): the boxes in r now and not in X; second, also those the goal's
    unfinished washing or cooking will put there (a flat plan has no later refinement to see them)."""
    p = ClearX(b.span, b.excluded).offenders(state)
    now = tuple(state[n].obj for n in p)
    later = set()
    for f in goal:
        if isinstance(f, (Clean, Cooked)) and f.obj.name in state and f.obj.name not in p \
                and f.obj.name not in b.excluded:
            o = state[f.obj.name]
            work = "stove" if isinstance(f, Cooked) and not o.cooked else ("sink" if not o.clean else None)
            if work in state.region_names and _meets(b.span, state.region(work)):
                later.add(o.name)
    if not later:
        return [now]
    return [now, tuple(state[n].obj for n in sorted({*p, *later}))]


def _footprint(obj: Box, loc: tuple[float, float]) -> Area:
    """The area ``obj`` takes at ``loc``."""
    return sweep(obj.w, obj.h, [loc])


def _meets(a: Area, r: Area) -> bool:
    return bool(a.geom.intersects(r.geom)) and a.geom.intersection(r.geom).area > CLEAR * CLEAR



def regress_robot_through_pickplace(b: Bindings, f: Fluent) -> Fluent | None | Reject:
    """RobotAt(p) through a carry of o to ``loc``: the base ends under o, at ``loc``."""
    assert isinstance(f, RobotAt)
    return None if PLANE.pose_gap(f.pose, b.loc) <= EPS else REJECT


#: What abstract Wash and Cook may disturb: placements, and where the robot is.
MOVES = (*PLACEMENTS, RobotAt)
#: The same for the arm robot, which also grips boxes on the way (and lets them go: HandEmpty is kept).
ARM_MOVES = (*PLACEMENTS, RobotAt, Holding)


def regress_robot_through_place(b: Bindings, f: Fluent) -> Fluent | None | Reject:
    """RobotAt(p) through the arm's carry: the robot ends at the route's end (unknown before it is chosen)."""
    assert isinstance(f, RobotAt)
    path = dict(b.items).get("path")
    return None if path is not None and PLANE.pose_gap(f.pose, path[-1]) <= EPS else REJECT


def explain_arm(inst: Any, outcome: Any, state: State) -> tuple[Fluent, ...] | None:
    """What a refused move, pick or carry of the arm robot teaches: the boxes that stopped it must keep out
    of what it swept, ``Overlaps(box, volume, False)``, the volume named for what the robot was doing
    ("the way to pick b1 from its left side"). In the spirit of the interface layer (Srivastava et al.,
    ICRA 2014), where a refused pick becomes the fact that block2 obstructs block1's grasping pose; here
    the fact is a precondition of the refused instance, achieved by moving the obstructer away first."""
    arm = state.arm
    if arm is None or outcome.fault not in ("collision", "obstructed") or not outcome.contacts:
        return None
    cmd = inst.primitive()
    if isinstance(cmd, Move):
        vol, what = arm.swept(cmd.path), f"the way to {_purpose(state, cmd.path[-1])}"
    elif isinstance(cmd, Place) and cmd.obj in state:
        o = state[cmd.obj]
        side = state.grip[1] if state.grip is not None and state.grip[0] == o.name else None
        if side is None:
            return None
        vol, what = arm.swept(cmd.path, o.w, o.h, side), f"the way {o.name} is carried"
    elif isinstance(cmd, Pick) and cmd.obj in state:
        o = state[cmd.obj]
        vol, what = arm.swept((state.robot,), o.w, o.h, cmd.side), f"{o.name}'s {cmd.side} grasp"
    else:
        return None
    area = Area(vol.geom, what)
    return tuple(Overlaps(state[n].obj, area, False) for n in outcome.contacts if n in state)


def _purpose(state: State, pose: tuple[float, float]) -> str:
    """What the robot standing at ``pose`` is for: "pick b from its left side", else the point."""
    arm = state.arm
    assert arm is not None
    for o in state.objects:
        for side in SIDES:
            if PLANE.pose_gap(arm.grasp_pose(o.pose, o.w, o.h, side), pose) <= TOL + EPS:
                return f"pick {o.name} from its {side} side"
    return f"({pose[0]:g}, {pose[1]:g})"


def _arm_operators(state: State) -> tuple[Operator, ...]:
    """PickPlace, Pick, Move and Release for the arm robot (see :mod:`hpn.world.kitchen_2d.arm`).

    PickPlace(o → loc) is the carry the task is planned with: level 0, the
    destination clear; level 1, o at its start and the carry's swept volume
    clear (robot, gripper and box, from the grasping pose at the start to the
    one at the destination: so the robot makes room for its own approach);
    level 2, o gripped from the chosen side. Its primitive is the Place (the
    carry and the release). Pick(o, side) needs the hand empty, o where it
    is picked and the robot at the grasping pose; Move(→ p) needs the hand
    empty, and from level 1 a route from where the robot is then (Moves are
    refined when they are next) whose swept volume is clear.
    """
    arm = state.arm
    assert arm is not None

    def carry_sweep(b: Bindings) -> ClearX:
        w, h, cx, cy = arm.carry_box(b.obj.w, b.obj.h, b.side)
        return ClearX(sweep(w, h, [(p[0] + cx, p[1] + cy) for p in b.path]), frozenset({b.obj.name}))

    def at_grasp(b: Bindings) -> RobotAt:
        o = state[b.obj].obj
        return RobotAt(arm.grasp_pose(b.l, o.w, o.h, b.side))

    pick_place = Operator(
        name="PickPlace",
        target=ObjLoc,
        choose=(Choose("l_start", generate_start_poses, limit=3, level=1),
                Choose("side", generate_grasps, limit=2, level=1),
                Choose("path", generate_carry_routes, limit=2, level=1)),
        pre=(
            Pre(0, lambda b: ClearX(_footprint(b.obj, b.loc), frozenset({b.obj.name})), "destination clear"),
            Pre(1, lambda b: ObjLoc(b.obj, b.l_start), "at start"),
            Pre(1, carry_sweep, "carry clear"),
            Pre(2, lambda b: Holding(b.obj.name, b.side), "gripped"),
        ),
        primitive=lambda b: Place(b.obj.name, b.path),
        side_effects=lambda b: (HandEmpty(),),
        regressors={**PICKPLACE_REGRESSORS, RobotAt: regress_robot_through_place},
        touches=pickplace_touches,
        cost=1.0,
    )
    pick = Operator(
        name="Pick",
        target=Holding,
        applies=lambda f: f.obj is not None and f.side is not None,  # type: ignore[attr-defined]
        choose=(Choose("l", generate_pick_poses, limit=2),),
        pre=(
            Pre(0, lambda b: HandEmpty(), "hand empty"),
            Pre(0, lambda b: ObjLoc(state[b.obj].obj, b.l), "where it is picked"),
            Pre(0, at_grasp, "at the grasping pose"),
        ),
        primitive=lambda b: Pick(b.obj, b.side),
        cost=1.0,
    )
    move = Operator(
        name="Move",
        target=RobotAt,
        choose=(Choose("path", generate_moves, limit=6, level=1),),
        pre=(
            Pre(0, lambda b: HandEmpty(), "hand empty"),
            Pre(1, lambda b: RobotAt(b.path[0]), "at the start"),
            Pre(1, lambda b: ClearX(arm.swept(b.path), frozenset()), "route clear"),
        ),
        primitive=lambda b: Move(b.path),
        cost=1.0,
    )
    def gripped(b: Bindings, now: State, goal: Goal) -> list[tuple[str, tuple[float, float]]]:
        """Choose ``held`` for Release: the box the robot grips now and where the robot stands (none: nothing
        to let go of)."""
        return [(now.grip[0], now.robot)] if now.grip is not None else []

    release = Operator(
        name="Release",
        target=HandEmpty,
        # A robot left gripping a box (a shove moved another box before the carry; a refused place) lets
        # go of it where it is: the one way to an empty hand but a whole carry.
        choose=(Choose("held", gripped, limit=1),),
        pre=(Pre(0, lambda b: Holding(b.held[0], None), "gripping it"),
             Pre(0, lambda b: RobotAt(b.held[1]), "where it grips it")),
        primitive=lambda b: Place(b.held[0], (b.held[1], b.held[1])),
        cost=1.0,
    )
    return pick_place, pick, move, release


def domain(state: State) -> Domain:
    """Build the 2-D kitchen domain for the floor plan and robot of ``state`` (the arm's operators, or the carrier's).

    >>> from hpn.problems import kitchen_2d as problems_2d
    >>> d = domain(problems_2d.make("wash").state)
    >>> " ".join(op.name for op in d.operators)
    'PickPlace Pick In Clear Park Overlap Wash Cook Move Release'
    >>> d = domain(problems_2d.make("wash", robot="carrier").state)
    >>> " ".join(op.name for op in d.operators)
    'PickPlace In Clear Park Overlap Wash Cook Drive'
    """
    if not isinstance(state, State):
        raise InvalidProblem(f"the 2-D kitchen's domain needs a hpn.world.kitchen_2d.state.State, got {type(state).__name__}")
    sink = state.region("sink") if "sink" in state.region_names else None
    stove = state.region("stove") if "stove" in state.region_names else None
    if state.arm is not None:
        pick_place, pick, move, release = _arm_operators(state)
        shared = kitchen_operators(places=generate_poses_in_region, parking=generate_park_poses,
                                   overlapping=generate_overlapping_poses, offenders=_offenders, sink=sink,
                                   stove=stove, work_disturbs=ARM_MOVES, step_disturbs=(RobotAt, Holding))
        # Restoring a box's place takes the arm robot a move, a pick and a place (see Domain.reachieve_penalty).
        return Domain("kitchen_2d", (pick_place, pick, *shared, move, release), validate_goal=validate_kitchen_2d_goal,
                      validate_state=validate_kitchen_2d_state, explain=explain_arm, reachieve_penalty=3.0)

    pick_place = Operator(
        name="PickPlace",
        target=ObjLoc,
        # Start and route matter from level 1 (where the preconditions reading them are).
        choose=(Choose("l_start", generate_start_poses, limit=3, level=1),
                Choose("path", generate_routes, limit=2, level=1)),
        pre=(
            # Where the box ends must be clear already at the abstract level, so that a place chosen
            # for another box earlier in the plan keeps off it (the route waits for level 1).
            Pre(0, lambda b: ClearX(_footprint(b.obj, b.loc), frozenset({b.obj.name})), "destination clear"),
            Pre(1, lambda b: ObjLoc(b.obj, b.l_start), "at start"),
            Pre(1, lambda b: ClearX(sweep(b.obj.w, b.obj.h, b.path), frozenset({b.obj.name})), "route clear"),
        ),
        primitive=lambda b: Carry(b.obj.name, b.path),
        regressors={**PICKPLACE_REGRESSORS, RobotAt: regress_robot_through_pickplace},
        touches=pickplace_touches,
        cost=1.0,
    )
    shared = kitchen_operators(places=generate_poses_in_region, parking=generate_park_poses,
                               overlapping=generate_overlapping_poses, offenders=_offenders, sink=sink, stove=stove,
                               work_disturbs=MOVES,  # refining Wash / Cook carries objects around
                               step_disturbs=(RobotAt,))  # refining In / Clear / Park / Overlap drives the robot
    drive = Operator(
        name="Drive",
        target=RobotAt,
        primitive=lambda b: Drive(b.pose),
        cost=1.0,
    )
    return Domain(
        "kitchen_2d",
        (pick_place, *shared, drive),
        validate_goal=validate_kitchen_2d_goal,
        validate_state=validate_kitchen_2d_state,
    )


def validate_kitchen_2d_state(state: State, deadline: float = math.inf) -> None:
    """The worlds' start check (:func:`~hpn.world.kitchen_2d.state.check_layout`), once per state object."""
    if not isinstance(state, State):
        # A TypeError, as reading a state of another shape raises: the executive blames the world.
        raise TypeError(f"the 2-D kitchen plans on a hpn.world.kitchen_2d.state.State, got {type(state).__name__}")

    def check(s: State) -> bool:
        check_layout(s, deadline)
        return True

    state.memo("layout checked", check)


def validate_kitchen_2d_goal(goal: Goal, state: State, deadline: float = math.inf) -> None:
    """Refuse goals naming unknown objects or areas, wrong sizes, or placements that cannot fit.

    Raises :class:`~hpn.errors.InvalidProblem` for names and sizes (every
    area a fluent names, its ``region`` or ``span``, must be one of the floor
    plan's regions, or be unnamed, a swept volume, and meet the floor), and
    :class:`~hpn.errors.InconsistentGoal` for work that can never be done: an
    ``In`` whose object does not fit in the region, a pose off the free
    floor, washing (cooking) in a kitchen without a sink (stove) or with one
    too small for the object.

    The names and sizes of every fluent are checked first; then the free
    floor, one fluent at a time in canonical order, reading the clock before
    each: once ``time.perf_counter()`` passes ``deadline`` it raises
    :class:`TimeoutError` (the PLAN call reports its time budget spent).
    """
    fluents = sorted(goal, key=Fluent.sort_key)
    for f in fluents:
        _check_names(f, state)
    for f in fluents:
        if deadline < math.inf and time.perf_counter() > deadline:
            raise TimeoutError(f"validating the goal (at {f})")
        _check_free_floor(f, state)


def _check_names(f: Fluent, state: State) -> None:
    """The cheap part of :func:`validate_kitchen_2d_goal`: names, sizes, areas, what the kitchen lacks."""
    for name in sorted(f.objects()):
        if name not in state:
            raise InvalidProblem(f"goal fluent {f} names object {name!r}, which is not in the kitchen "
                                 f"(objects: {', '.join(state.names)})")
    if isinstance(f, Holding):
        if f.obj is not None:
            raise InconsistentGoal(f"{f} can never hold between primitives: a carry sets its box down", (f,))
        return
    obj = getattr(f, "obj", None)
    if obj is not None:
        if not isinstance(obj, Box):
            raise InvalidProblem(f"goal fluent {f}: {obj!r} is not a 2-D object (use problem.obj(name))")
        t = state[obj.name]
        if abs(obj.w - t.w) > EPS or abs(obj.h - t.h) > EPS:
            raise InvalidProblem(f"goal fluent {f}: {obj.name} is {t.w:g} × {t.h:g}, not {obj.w:g} × {obj.h:g}")
    for field in ("region", "span"):
        area = getattr(f, field, None)
        if area is not None:
            _check_area(f, field, area, state)
    if isinstance(f, In) and f._range() is None:
        raise InconsistentGoal(f"{f} can never hold: {f.obj} ({f.obj.w:g} × {f.obj.h:g}) does not fit in "
                               f"{f.region!r}", (f,))
    if isinstance(f, (Clean, Cooked)):
        o = state[f.obj.name]
        for where, _ in work_visits(f, o, state.region_names):
            if In(o.obj, state.region(where))._range() is None:
                raise InconsistentGoal(f"{f} can never hold: {o.name} does not fit in the {where}", (f,))


def _check_area(f: Fluent, field: str, area: object, state: State) -> None:
    """A fluent's ``region`` or ``span``: one of the plan's regions, or an unnamed area on the floor."""
    if not isinstance(area, Area):
        raise InvalidProblem(f"goal fluent {f}: {field} {area!r} is not a 2-D area (use problem.region(name))")
    if area.name:
        if area not in state.plan.regions:
            raise InvalidProblem(f"goal fluent {f} names region {area!r}, which is not in the kitchen "
                                 f"(regions: {', '.join(state.region_names)})")
    elif not _on_floor(state.plan, area):
        raise InvalidProblem(f"goal fluent {f}: its {field} {area!r} is not on the floor "
                             f"(floor: {_bounds(state.plan.floor)})")


@lru_cache(maxsize=4096)
def _on_floor(plan: FloorPlan, area: Area) -> bool:
    """Whether ``area`` meets the floor of ``plan`` (by more than the contact tolerance squared): an area
    wholly elsewhere is a mistake; one that only reaches past the floor's edge or over a hole in it is
    not (the arm robot's carry footprint is a bounding box, whose notches may), and a ClearX or
    ¬Overlaps of it means what it says."""
    g = area.geom
    return bool(g.intersects(plan.floor.geom)) and g.intersection(plan.floor.geom).area > CLEAR * CLEAR


def _bounds(a: Area) -> str:
    x0, y0, x1, y1 = a.bounds
    return f"{x0:g}..{x1:g} × {y0:g}..{y1:g}"


def _check_free_floor(f: Fluent, state: State) -> None:
    """The geometric part of :func:`validate_kitchen_2d_goal`: can the fluent hold on the free floor?

    One that holds now can (the named problems' ``In(o, pantry)`` for boxes in
    the pantry): it costs no free-space geometry.
    """
    from hpn.world.kitchen_2d.roadmap import roadmap

    if isinstance(f, (In, ObjLoc, RobotAt)) and f.holds(state):
        return
    # Exact geometry proves most placements possible at once; only where it finds no place does the
    # free-floor search (which builds the box size's roadmap, seconds on a large floor) decide.
    if isinstance(f, In) and not _fits_inside(state.plan, f.obj, f.region) \
            and not _reachable_inside(state, f.obj, f.region):
        raise InconsistentGoal(f"{f} can never hold: no place for {f.obj} in {f.region!r} is on the free floor "
                               "(walls or fixed furniture cover it)", (f,))
    if isinstance(f, ObjLoc) and not _fits_at(state.plan, f.obj, f.loc) \
            and not roadmap(state.plan, f.obj.w, f.obj.h).reachable(f.loc):
        raise InconsistentGoal(f"{f} can never hold: the pose is off the free floor for {f.obj}", (f,))
    if isinstance(f, RobotAt) and not base_fits(state.plan.free(), f.pose):
        raise InconsistentGoal(f"{f} can never hold: the base cannot stand there", (f,))


def _fits_at(plan: FloorPlan, obj: Box, pose: tuple[float, float]) -> bool:
    """Whether ``obj`` at ``pose`` lies on the free floor (the worlds' start check: within the pose tolerance)."""
    x0, y0, x1, y1 = PLANE.footprint(obj, pose)
    return bool(plan.free().covers(shapely.box(x0 + TOL, y0 + TOL, x1 - TOL, y1 - TOL)))


@lru_cache(maxsize=4096)
def _fits_inside(plan: FloorPlan, obj: Box, region: Area) -> bool:
    """Whether some place puts ``obj`` inside ``region`` and on the free floor (both within the pose
    tolerance): the part of the region on the free floor, eroded by the box (exact), is not empty."""
    from hpn.geometry.minkowski import erode_box

    room = region.geom.intersection(plan.free())
    return not room.is_empty and not erode_box(room, obj.w / 2 - TOL, obj.h / 2 - TOL).is_empty


def _reachable_inside(state: State, obj: Box, region: Area) -> bool:
    """Whether some place puts ``obj`` inside ``region`` with its centre on the free floor."""
    return _reachable_in_plan(state.plan, obj, region)


@lru_cache(maxsize=4096)
def _reachable_in_plan(plan: FloorPlan, obj: Box, region: Area) -> bool:
    from hpn.world.kitchen_2d.roadmap import roadmap

    return not roadmap(plan, obj.w, obj.h).placement_space(region).is_empty
