"""Where the arm robot puts things: a box that must make way goes where the run wants it anyway, a free place
is one a clear carry reaches and the robot can leave, and the run's goal is what generators may read."""

from __future__ import annotations

from dataclasses import replace

import pytest

from hpn import hpn
from hpn.domain import Domain
from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, Goal, fluent_class
from hpn.fluents.kitchen import Cooked
from hpn.fluents.placement import In
from hpn.generators.kitchen_2d import _clear_carry, _in_lanes, _lanes, _leaves, generate_park_poses
from hpn.geometry.plane import PLANE, Area
from hpn.intent import run_goal, running
from hpn.operators.base import Bindings, Choose, Operator
from hpn.problems import kitchen_2d as problems_2d
from hpn.world.generic import FunctionWorld
from hpn.world.kitchen_2d.arm import ARM
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.state import FloorPlan, Place, State, Thing


@fluent_class
class Lit(Fluent):
    lamp: str

    def holds(self, state: dict) -> bool:
        return bool(state[self.lamp])


def test_generators_read_the_goal_of_the_run_and_nothing_outside_one() -> None:
    assert run_goal() is None
    seen: list[object] = []

    def how(b: Bindings, state: dict, goal: Goal) -> list[str]:
        seen.append(run_goal())
        return ["switch"]

    def switch(state: dict, lamp: str) -> None:
        state[lamp] = True

    op = Operator(name="Switch", target=Lit, choose=(Choose("how", how),), primitive=lambda b: ("switch", b.lamp))
    goal = Goal.of(Lit("a"), Lit("b"))
    w = FunctionWorld({"a": False, "b": False}, {"switch": switch})
    r = hpn(w, goal, Domain("lamps", (op,)))
    assert r.solved and seen and all(g == goal for g in seen)
    assert run_goal() is None  # restored after the run
    with running(goal):
        with running(Goal.of()):
            assert run_goal() == Goal.of()
        assert run_goal() == goal


def _places_of(trace: list, names: set[str], state: State) -> list[str]:
    """The region (or "floor") each Place of one of ``names`` ends in."""
    out = []
    for e in trace:
        c = e.command
        if isinstance(c, Place) and c.obj in names:
            rect = e.state[c.obj].rect
            out.append(next((r.name for r in state.plan.regions if PLANE.inside(r, rect, 1e-6)), "floor"))
    return out


def test_a_cooked_box_that_must_make_way_is_put_away_not_parked() -> None:
    # cook(8, 4): each box goes pantry -> sink -> stove; when the next box needs the stove the cooked one
    # must leave it, and it goes straight back to the pantry (the run's goal), never to a counter.
    p = problems_2d.make("cook", objects=8, cook=4, seed=0)
    w = KinematicWorld(p.state)
    r = hpn(w, p.goal, p.domain())
    assert r.solved and p.goal.holds(w.observe())
    targets = {f"t{i}" for i in range(4)}
    ends = _places_of(w.trace, targets, p.state)
    assert set(ends) <= {"sink", "stove", "pantry"}, ends
    assert len(ends) == 3 * len(targets)  # three carries each: to the sink, to the stove, home


def test_outside_a_run_a_box_making_way_is_parked_nearby() -> None:
    p = problems_2d.make("cook", objects=8, cook=4, seed=0)
    s = p.state
    stove = s.region("stove")
    # c0 stands on the stove: what the planner asks when a target needs the stove.
    b = Bindings.of(obj=s["c0"].obj, span=stove, value=False)
    pantry = s.region("pantry")
    outside = list(generate_park_poses(b, s, Goal.of()))
    with running(Goal.of(In(s["c0"].obj, pantry))):
        inside = list(generate_park_poses(b, s, Goal.of()))
    box = s["c0"]
    assert outside and not any(PLANE.inside(pantry, box.at(q).rect, 1e-6) for q in outside)
    assert PLANE.inside(pantry, box.at(inside[0]).rect, 1e-6)  # put where the run wants it, first
    assert inside[1:] == outside  # then the same parking places


def _region_of(s: State, name: str, q: tuple[float, float]) -> str:
    return next((r.name for r in s.plan.regions if PLANE.inside(r, s[name].at(q).rect, 1e-6)), "floor")


def test_in_a_run_a_box_waits_out_of_the_regions_the_run_wants_other_boxes_in() -> None:
    # cook(8, 4): c3 stands on the floor by the pantry. Outside a run its nearest parking places are in the
    # pantry's free corner; in the run, which puts t0..t3 back in the pantry, it waits elsewhere.
    p = problems_2d.make("cook", objects=8, cook=4, seed=0)
    s = p.state
    b = Bindings.of(obj=s["c3"].obj, span=s.region("stove"), value=False)
    outside = list(generate_park_poses(b, s, Goal.of()))
    with running(p.goal):
        inside = list(generate_park_poses(b, s, Goal.of()))
    assert outside and _region_of(s, "c3", outside[0]) == "pantry"
    assert inside and "pantry" not in {_region_of(s, "c3", q) for q in inside}


def test_with_no_room_elsewhere_a_box_still_waits_in_a_region_the_run_wants_other_boxes_in() -> None:
    # A room whose right half must be cleared and whose left half is a shelf the run wants b on: the
    # shelf is the only place left, and it is offered.
    plan = FloorPlan(Area.rect(0, 0, 3, 1, "floor"), (), (Area.rect(0.0, 0.0, 1.5, 1.0, "shelf"),))
    s = State(plan, (Thing("a", 2.25, 0.5, 0.3, 0.3), Thing("b", 2.7, 0.5, 0.2, 0.2)), (1.8, 0.2), arm=None)
    bind = Bindings.of(obj=s["a"].obj, span=Area.rect(1.5, 0.0, 3.0, 1.0, "right"), value=False)
    with running(Goal.of(In(s["b"].obj, s.region("shelf")))):
        places = list(generate_park_poses(bind, s, Goal.of()))
    assert places and all(_region_of(s, "a", q) == "shelf" for q in places)


def _corridor(*things: Thing, robot: tuple[float, float]) -> State:
    # A dead-end corridor 0.5 m wide, open to a room on its right.
    walls = (Area.rect(0.0, 0.0, 2.0, 1.0, "w1"), Area.rect(0.0, 1.5, 2.0, 3.0, "w2"))
    plan = FloorPlan(Area.rect(0, 0, 4, 3, "floor"), walls, (Area.rect(0.0, 1.0, 2.0, 1.5, "closet"),))
    return State(plan, things, robot, arm=ARM)


def test_a_free_place_is_one_the_robot_can_leave() -> None:
    # Carried in ahead of the robot (grasped from the right), a box set at the corridor's end leaves the
    # robot room to back out; carried in behind it (grasped from the left, the robot leading), the box
    # would wall the robot in at the end.
    s = _corridor(Thing("a", 3.0, 2.2, 0.4, 0.4), robot=(3.0, 0.6))
    box = s["a"].obj
    end = (0.25, 1.25)
    assert _leaves(s, box, end, "right")
    assert not _leaves(s, box, end, "left")
    assert _clear_carry(box, s, Goal.of(), (3.0, 2.2), end)  # the right grasp does it
    # With a second box in the corridor's mouth no carry reaches the end without moving it.
    blocked = _corridor(Thing("a", 3.0, 2.2, 0.4, 0.4), Thing("b", 1.75, 1.25, 0.4, 0.4), robot=(3.0, 0.6))
    assert not _clear_carry(blocked["a"].obj, blocked, Goal.of(), (3.0, 2.2), end)


def test_the_sized_problems_grow_with_their_objects() -> None:
    p = problems_2d.make("cook", objects=64, cook=32)
    assert len(p.state.objects) == 64 and p.state.plan.floor.bounds[2] > problems_2d.make("cook", objects=32).state.plan.floor.bounds[2]
    t = problems_2d.make("clean_and_tidy", objects=18)
    pantry = t.state.region("pantry")
    assert len(t.state.objects) == 18 and In(t.state["d17"].obj, pantry) in t.goal
    # The pantry has room for every dish (a slot each, 0.6 m apart).
    assert len(problems_2d._pantry_slots(t.state.plan, 18)) >= 18
    assert problems_2d.make("clean_and_tidy").state.plan.floor.bounds == (0.0, 0.0, 7.0, 4.5)  # as before
    with pytest.raises(InvalidProblem, match="objects"):
        problems_2d.make("cook", objects=problems_2d.MAX_OBJECTS + 1)


def test_a_box_is_not_put_away_in_front_of_one_still_to_be_worked_on() -> None:
    # A pantry against the left wall, entered from the right; b stands at its back, still to be cooked.
    plan = FloorPlan(Area.rect(0, 0, 4, 3, "floor"), (), (Area.rect(0.0, 0.0, 1.4, 3.0, "pantry"),))
    s = State(plan, (Thing("a", 3.0, 2.5, 0.4, 0.4), Thing("b", 0.25, 1.5, 0.4, 0.4)), (2.5, 0.6), arm=ARM)
    a, b, pantry = s["a"].obj, s["b"].obj, s.region("pantry")
    lanes = _lanes(s, pantry, Goal.of(In(a, pantry), Cooked(b)), a)
    assert _in_lanes(a, (0.9, 1.5), lanes)        # between b and the way out
    assert not _in_lanes(a, (0.25, 2.0), lanes)   # beside it, out of its way
    # Once b is cooked (its work done) it has no lane.
    s2 = s.with_object(replace(s["b"], cooked=True, clean=True))
    assert _lanes(s2, pantry, Goal.of(In(a, pantry), Cooked(b)), a).is_empty
