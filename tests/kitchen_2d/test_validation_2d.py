"""Refused up front in the 2-D kitchen: states the worlds refuse, disturbance configs of the wrong type,
goals on areas that are not in the kitchen; and where the robot starts when no pose is given."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import pytest
import shapely

from hpn import hpn, kitchens, plan
from hpn.domain import Domain
from hpn.errors import InconsistentGoal, InvalidConfig, InvalidProblem
from hpn.fluents.base import Goal
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.geometry.line import Interval
from hpn.geometry.plane import Area, Box, sweep
from hpn.operators.kitchen_2d import validate_kitchen_2d_goal
from hpn.problems import kitchen_1d as problems_1d
from hpn.problems import kitchen_2d as problems_2d
from hpn.world.commands import Outcome
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.state import ROBOT_RADIUS, FloorPlan, Thing, check_layout, free_spot
from tests.kitchen_2d.carrier import State  # the carrier (these tests pin its behaviour)

SWAP = problems_2d.make("swap")
PLAN = SWAP.state.plan  # 7 × 4.5 m, the island at x 3..4, y 1.7..2.4; the table at x 5.3..6.95, y 0.05..1.2


class Still:
    """A world that only observes ``state`` (whatever it is) and refuses every command."""

    def __init__(self, state: Any) -> None:
        self.state = state

    def observe(self) -> Any:
        return self.state

    def execute(self, command: Any) -> Outcome:
        return Outcome(False, "still", "this world does not move")


def _with(*things: Thing, robot: tuple[float, float] = (1.6, 2.0)) -> State:
    return State(PLAN, things, robot)


BAD_STATES = {
    # A box in the outer wall: half of it beyond the floor's left edge.
    "in a wall": (_with(Thing("a", 0.0, 1.0, 0.4, 0.4)), "object 'a' at \\(0, 1\\) is off the free floor"),
    "off the floor": (_with(Thing("a", 20.0, 1.0, 0.4, 0.4)), "object 'a' at \\(20, 1\\) is off the free floor"),
    "in the island": (_with(Thing("a", 3.5, 2.05, 0.4, 0.4)), "object 'a' at \\(3.5, 2.05\\) is off the free floor"),
    "robot off the floor": (_with(Thing("a", 6.0, 0.6, 0.4, 0.4), robot=(-1.0, 2.0)),
                            "the robot at \\(-1.0, 2.0\\) is not on the free floor"),
    "robot in the corner": (_with(Thing("a", 6.0, 0.6, 0.4, 0.4), robot=(0.0, 0.0)),
                            "the robot at \\(0.0, 0.0\\) is not on the free floor"),
    "overlapping": (_with(Thing("a", 6.0, 0.6, 0.4, 0.4), Thing("b", 6.3, 0.6, 0.4, 0.4)),
                    "objects 'a' and 'b' overlap at the start"),
    "zero width": (_with(Thing("a", 6.0, 0.6, 0.0, 0.4)), "object 'a': w must be positive, got 0"),
    "negative height": (_with(Thing("a", 6.0, 0.6, 0.4, -0.4)), "object 'a': h must be positive, got -0.4"),
}


@pytest.mark.parametrize("case", sorted(BAD_STATES))
def test_plan_and_hpn_refuse_a_state_the_worlds_refuse(case: str) -> None:
    """Before: plan() searched from such a state (and hpn() acted in a world that did not check it)."""
    state, message = BAD_STATES[case]
    with pytest.raises(InvalidProblem, match=message):
        check_layout(state)  # the worlds' own check: the same message
    goal = Goal.of(ClearX(PLAN.regions[-1]))  # the table clear
    domain = problems_2d.kitchen_2d_domain(state)
    with pytest.raises(InvalidProblem, match=message):
        plan(state, goal, domain)
    with pytest.raises(InvalidProblem, match=message):
        hpn(Still(state), goal, domain)
    with pytest.raises(InvalidProblem, match=message):
        KinematicWorld(state)


def test_a_valid_state_plans_and_check_state_false_skips_the_layout() -> None:
    state, _ = BAD_STATES["overlapping"]
    goal = Goal.of(ObjLoc(Box("a", 0.4, 0.4), (6.0, 0.6)))  # holds now: the plan is empty
    domain = problems_2d.kitchen_2d_domain(state)
    assert len(plan(state, goal, domain, check_state=False).steps) == 0
    ok = _with(Thing("a", 6.0, 0.6, 0.4, 0.4), Thing("b", 6.4, 0.6, 0.4, 0.4))  # touching: fine
    assert len(plan(ok, goal, domain).steps) == 0
    with pytest.raises(InvalidConfig, match="check_state must be True or False, got 'no'"):
        plan(ok, goal, domain, check_state="no")  # type: ignore[arg-type]


class Counting:
    """The domain of ``problem`` with its ``validate_state`` counting the states it is asked about."""

    def __init__(self, domain: Domain) -> None:
        self.seen: list[Any] = []
        assert domain.validate_state is not None

        def validate_state(state: Any, deadline: float) -> None:
            self.seen.append(state)
            domain.validate("validate_state", state, deadline=deadline)

        self.domain = replace(domain, validate_state=validate_state)


@pytest.mark.parametrize("kitchen", ["kitchen_1d", "kitchen_2d"])
def test_the_executive_validates_the_state_once_per_run_not_each_observation(kitchen: str) -> None:
    k = kitchens.get(kitchen)
    p = k.make_problem("wash")
    counting = Counting(p.domain())
    r = hpn(k.make_world(p.state), p.goal, counting.domain)
    assert r.solved and r.plan_calls > 3 and r.primitive_steps > 3
    assert len(counting.seen) == 1 and counting.seen[0] == p.state


def test_the_1d_kitchen_refuses_its_invalid_states_in_plan_too() -> None:
    p = problems_1d.make("wash", seed=0)
    a, b = p.state.objects[:2]
    bad = replace(p.state, objects=(replace(a, x=b.x), *p.state.objects[1:]))
    with pytest.raises(InvalidProblem, match=f"objects '{a.name}' and '{b.name}' overlap at the start"):
        plan(bad, p.goal, p.domain())
    assert len(plan(p.state, p.goal, p.domain()).steps) > 0


# ---------------------------------------------------------------- the registry's disturbance configs

@pytest.mark.parametrize("kitchen", ["kitchen_1d", "kitchen_2d"])
@pytest.mark.parametrize("world", ["kinematic", "physics"])
def test_make_world_takes_only_the_worlds_own_disturbance_config(kitchen: str, world: str) -> None:
    """Before: the worlds refused a wrong config naming only "a Faults"; the registry passed anything on."""
    k = kitchens.get(kitchen)
    other_kitchen = kitchens.get("kitchen_2d" if kitchen == "kitchen_1d" else "kitchen_1d")
    other_world = "physics" if world == "kinematic" else "kinematic"
    expected = k.disturbance_config(world)
    state = k.make_problem("wash").state
    name = f"{expected.__module__}.{expected.__qualname__}"
    for wrong in ("broken", ["nudge"], 0, k.disturbance_config(other_world)(),
                  other_kitchen.disturbance_config(world)()):
        with pytest.raises(InvalidConfig, match=f"faults: the {kitchen} {world} world takes a {name} "):
            k.make_world(state, world, faults=wrong)
    w = k.make_world(state, world, faults=expected.default(5))
    assert (w.faults if world == "kinematic" else w.disturb) == expected.default(5)  # type: ignore[attr-defined]
    with pytest.raises(InvalidConfig, match="disturb must be True or False, got 'yes'"):
        k.make_world(state, world, disturb="yes")  # type: ignore[arg-type]


# ---------------------------------------------------------------- areas a goal names

def _refused(fluent: Any, message: str) -> None:
    with pytest.raises(InvalidProblem, match=message):
        plan(SWAP.state, Goal.of(fluent), SWAP.domain())


def test_clear_and_keep_out_goals_on_areas_not_in_the_kitchen_are_refused() -> None:
    """Before: only a fluent's ``region`` was checked; ClearX and ¬Overlaps name a ``span``."""
    attic = Area.rect(1.5, 3.0, 2.5, 3.5, "attic")  # on the floor, but no region of the kitchen
    fake_sink = Area.rect(0.0, 0.0, 1.0, 1.0, "sink")  # the name of a region, not its area
    a = SWAP.obj("a")
    _refused(ClearX(attic), "goal fluent ClearX\\(attic, \\{\\}\\) names region attic, which is not in the kitchen")
    _refused(ClearX(fake_sink, frozenset({"a"})), "names region sink, which is not in the kitchen")
    _refused(Overlaps(a, attic, False), "goal fluent ¬Overlaps\\(a, attic\\) names region attic")
    _refused(Overlaps(a, attic), "goal fluent Overlaps\\(a, attic\\) names region attic")
    _refused(In(a, attic), "goal fluent In\\(a, attic\\) names region attic")
    far = Area.rect(30.0, 30.0, 31.0, 31.0)  # unnamed: a swept volume, off the floor
    _refused(ClearX(far), "goal fluent ClearX\\(sweep\\[30..31 × 30..31\\], \\{\\}\\): its span .* is not on the floor "
                          "\\(floor: 0..7 × 0..4.5\\)")
    _refused(Overlaps(a, far, False), "its span sweep\\[30..31 × 30..31\\] is not on the floor")
    _refused(ClearX(Interval(0.0, 1.0, "sink")), "goal fluent .*: span .* is not a 2-D area")


def test_named_regions_and_swept_volumes_on_the_floor_are_accepted() -> None:
    a = SWAP.obj("a")
    table = SWAP.state.region("table")
    route = sweep(0.4, 0.4, [(1.6, 3.0), (2.5, 3.0)])  # unnamed, on the floor
    wall_hugging = sweep(0.4, 0.4, [(0.2, 0.5), (0.2, 1.5)])  # touching the outer wall, as boxes may
    goal = Goal.of(ClearX(route), Overlaps(a, wall_hugging, False), ClearX(SWAP.state.region("sink")),
                   Overlaps(a, table))
    validate_kitchen_2d_goal(goal, SWAP.state)
    assert plan(SWAP.state, goal, SWAP.domain()).steps == ()  # every fluent holds now


# ---------------------------------------------------------------- the robot's default pose

def test_a_state_without_a_robot_pose_puts_the_base_on_a_free_spot() -> None:
    """Before: the default pose (0, 0) is the floor's corner, where the base does not fit."""
    things = SWAP.state.objects
    s = State(PLAN, things)
    assert s.robot == free_spot(PLAN) == State(PLAN, things).robot  # the same every time
    check_layout(s)  # the base stands on the free floor there
    assert KinematicWorld(s).observe().robot == s.robot
    with pytest.raises(InvalidProblem, match="the robot at \\(0.0, 0.0\\) is not on the free floor"):
        check_layout(State(PLAN, things, (0.0, 0.0)))
    # An L-shaped floor with an island in its corner: the spot is on its free part.
    ell = shapely.Polygon([(0, 0), (4, 0), (4, 1), (1, 1), (1, 4), (0, 4)])
    island = Area.rect(0.0, 0.0, 1.0, 1.0, "island")
    lplan = FloorPlan(Area(ell, "floor"), obstacles=(island,))
    spot = State(lplan, ()).robot
    free = lplan.free()
    assert free.covers(shapely.Point(spot).buffer(ROBOT_RADIUS))
    # replace() keeps the pose it was given.
    assert replace(s, held=None).robot == s.robot


def test_a_floor_with_no_room_for_the_base_says_to_pass_the_robot_pose() -> None:
    narrow = FloorPlan(Area.rect(0.0, 0.0, 3.0, 2 * ROBOT_RADIUS - 0.01, "floor"))
    with pytest.raises(InvalidProblem, match="the robot base \\(radius 0.12\\) fits nowhere on the free floor; "
                                             "pass robot=\\(x, y\\)"):
        State(narrow, ())
    assert State(narrow, (), (1.0, 0.1)).robot == (1.0, 0.1)  # given: kept (check_layout judges it)


# ---------------------------------------------------------------- the free floor, without a roadmap

def test_placements_exact_geometry_proves_possible_build_no_roadmap(monkeypatch: Any) -> None:
    """Before: every In or ObjLoc goal built its box size's roadmap (11 s on a 180 × 120 m floor)."""
    import hpn.operators.kitchen_2d as ops
    import hpn.world.kitchen_2d.roadmap as rm

    asked: list[str] = []

    class NoPlace:
        def reachable(self, p: Any) -> bool:
            return False

    monkeypatch.setattr(rm, "roadmap", lambda *a: asked.append("roadmap") or NoPlace())
    monkeypatch.setattr(ops, "_reachable_inside", lambda *a: asked.append("search") or False)
    a = SWAP.obj("a")
    validate_kitchen_2d_goal(Goal.of(In(a, SWAP.state.region("counter")), ObjLoc(a, (1.6, 3.0))), SWAP.state)
    assert asked == []
    # A region that walls or furniture cover entirely: exact geometry finds no place, the search decides.
    nook = Area.rect(3.05, 1.75, 3.95, 2.35, "nook")  # inside the island
    plan_ = FloorPlan(PLAN.floor, PLAN.obstacles, (*PLAN.regions, nook))
    s = State(plan_, SWAP.state.objects, SWAP.state.robot)
    with pytest.raises(InconsistentGoal, match="In\\(a, nook\\) can never hold: no place for a in nook is on the "
                                               "free floor"):
        validate_kitchen_2d_goal(Goal.of(In(a, nook)), s)
    assert asked == ["search"]
    asked.clear()
    with pytest.raises(InconsistentGoal, match="the pose is off the free floor for a"):
        validate_kitchen_2d_goal(Goal.of(ObjLoc(a, (3.5, 2.0))), s)
    assert asked == ["roadmap"]
