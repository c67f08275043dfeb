"""The 2-D kitchen: its problems solved and executed, its world's semantics, its goal checks."""

from __future__ import annotations

import pytest

from hpn import HPNConfig, hpn
from hpn.planner import PlannerConfig
from hpn.errors import InconsistentGoal, InvalidProblem
from hpn.fluents.base import Goal
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc
from hpn.geometry.plane import PLANE, Area, Box, sweep
from hpn.problems import kitchen_2d as problems_2d
from hpn.world.commands import RunCook, RunWash
from hpn.world.kitchen_2d.kinematic import Faults, KinematicWorld, Nudge
from hpn.world.kitchen_2d.roadmap import roadmap
from hpn.world.kitchen_2d.state import Carry, Thing
from tests.kitchen_2d.carrier import State  # the carrier (these tests pin its behaviour)


def solve(p: problems_2d.Problem, faults: Faults | None = None, flat: bool = False):  # noqa: ANN201
    w = KinematicWorld(p.state, faults or Faults())
    r = hpn(w, p.goal, p.domain(), HPNConfig(flat=flat))
    return r, w


def check_solved(p: problems_2d.Problem, faults: Faults | None = None, flat: bool = False):  # noqa: ANN201
    """Solve, execute in the kinematic 2-D world, and check the goal holds there at the end."""
    r, w = solve(p, faults, flat)
    assert r.solved, r.failure
    assert p.goal.holds(w.observe()), p.goal.false_in(w.observe())
    if faults is None:
        bad = [(e.command, e.outcome) for e in w.trace if not e.outcome.ok]
        assert not bad, bad  # undisturbed: no primitive was refused (no collision, wash in the sink...)
    return r, w


@pytest.mark.parametrize("name", ["swap", "wash", "wash_all", "clean_house", "clean_and_tidy", "pass"])
def test_named_problems_are_solved_and_executed(name: str) -> None:
    p = problems_2d.make(name)
    r, w = check_solved(p)
    assert r.primitive_steps == len(w.trace)


def test_swap_exchanges_the_two_boxes_going_round() -> None:
    """On a line this is impossible without passing; here one box is put aside (3 carries: a move, a pick
    and a place each for the arm robot, one primitive each for the carrier)."""
    p = problems_2d.make("swap")
    a0, b0 = p.state["a"].pose, p.state["b"].pose
    r, w = check_solved(p)
    end = w.observe()
    assert PLANE.pose_gap(end["a"].pose, b0) <= 1e-6 and PLANE.pose_gap(end["b"].pose, a0) <= 1e-6
    assert r.primitive_steps == 9
    assert [type(e.command).__name__ for e in w.trace] == ["Move", "Pick", "Place"] * 3
    r, w = check_solved(problems_2d.make("swap", robot="carrier"))
    assert r.primitive_steps == 3 and all(type(e.command).__name__ == "Carry" for e in w.trace)


@pytest.mark.parametrize("n", [2, 4, 6, 8])
def test_mirror_reverses_the_row(n: int) -> None:
    p = problems_2d.make("mirror", objects=n)
    r, w = check_solved(p)
    # Each pair swapped with one box put aside (3 carries per pair, each a move, a pick and a place); at
    # n = 8 one box more is parked: the abstract plan clears each destination before its carry
    # (PickPlace's level-0 "destination clear"), and the middle pairs' parking spots block each other once.
    assert r.primitive_steps == {2: 9, 4: 18, 6: 27, 8: 39}[n]


@pytest.mark.parametrize("n,k", [(4, 2), (8, 4), (12, 6)])
def test_cook_with_clutter(n: int, k: int) -> None:
    check_solved(problems_2d.make("cook", objects=n, cook=k))


def test_same_problem_same_trace() -> None:
    """Deterministic: the same problem gives the same primitives, commands and all."""
    p = problems_2d.make("clean_and_tidy")
    _, w1 = solve(p)
    _, w2 = solve(problems_2d.make("clean_and_tidy"))
    assert [e.command for e in w1.trace] == [e.command for e in w2.trace]


def test_shoved_boxes_are_replanned_for() -> None:
    """A box shoved after a step is seen where it is and the goal is still reached."""
    p = problems_2d.make("wash_all")
    faults = Faults(nudges=(Nudge(1, "d1", 0.4, -0.2), Nudge(3, "d2", 0.5, 0.3)))
    r, w = check_solved(p, faults)
    assert any(e.disturbed for e in w.trace)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_shoves_with_monitoring(seed: int) -> None:
    check_solved(problems_2d.make("cook", objects=6, cook=3, seed=seed), Faults(nudge_rate=0.2, seed=seed))


def test_flat_planning_solves_swap() -> None:
    # One long flat search (about 600 expansions, some 10 s of CPU): a roomy time budget, so that the node
    # budget decides and a loaded machine cannot fail it.
    p = problems_2d.make("swap")
    w = KinematicWorld(p.state)
    r = hpn(w, p.goal, p.domain(), HPNConfig(flat=True, planner=PlannerConfig(max_seconds=300.0)))
    assert r.solved, r.failure
    assert p.goal.holds(w.observe())
    assert all(e.outcome.ok for e in w.trace)


# ------------------------------------------------------------------ the world's semantics


def _two_boxes() -> State:
    p = problems_2d.make("swap", robot="carrier")
    return p.state


def test_carry_through_a_box_is_a_collision_naming_it() -> None:
    s = _two_boxes()
    a, b = s["a"], s["b"]
    w = KinematicWorld(s)
    out = w.execute(Carry("b", (b.pose, (a.x - 0.6, a.y))))
    assert not out.ok and out.fault == "collision" and out.contacts == ("a",)
    assert w.observe() == s  # nothing moved


def test_carry_into_a_wall_is_refused() -> None:
    s = _two_boxes()
    a = s["a"]
    out = KinematicWorld(s).execute(Carry("a", (a.pose, (a.x, -1.0))))
    assert not out.ok and "wall" in out.detail


def test_carry_from_the_wrong_place_is_refused() -> None:
    s = _two_boxes()
    a = s["a"]
    out = KinematicWorld(s).execute(Carry("a", ((a.x + 0.3, a.y), (a.x + 0.3, a.y + 1.0))))
    assert not out.ok and out.fault == "not at start"


def test_wash_only_in_the_sink_and_cook_only_clean_on_the_stove() -> None:
    p = problems_2d.make("wash")
    w = KinematicWorld(p.state)
    assert not w.execute(RunWash("a")).ok  # a is in the pantry
    assert w.observe()["e"].clean  # e is in the sink: running the sink washes it
    assert not w.execute(RunCook("a")).ok
    s = p.state
    stove = s.region("stove")
    cx, cy = (stove.bounds[0] + stove.bounds[2]) / 2, (stove.bounds[1] + stove.bounds[3]) / 2
    dirty = s.with_object(s["e"].at((cx, cy)))
    w = KinematicWorld(dirty)
    out = w.execute(RunCook("e"))
    assert not out.ok and out.fault == "not clean" and not w.observe()["e"].cooked


def test_layouts_are_checked() -> None:
    s = _two_boxes()
    with pytest.raises(InvalidProblem, match="overlap"):
        KinematicWorld(s.with_object(s["b"].at(s["a"].pose)))
    with pytest.raises(InvalidProblem, match="off the free floor"):
        KinematicWorld(s.with_object(s["a"].at((-1.0, 0.5))))
    with pytest.raises(InvalidProblem, match="smaller than the robot"):
        KinematicWorld(State(s.plan, (Thing("tiny", 3.0, 1.0, 0.1, 0.1),), s.robot))
    with pytest.raises(InvalidProblem, match="robot"):
        KinematicWorld(State(s.plan, s.objects, (3.5, 2.0)))  # in the island


# ------------------------------------------------------------------ goals refused up front


def test_goals_naming_unknown_things_or_impossible_placements_are_refused() -> None:
    p = problems_2d.make("swap")
    a = p.obj("a")
    tiny = Area.rect(3.0, 1.0, 3.2, 1.2, "shelf")
    cases = [
        (Goal.of(In(Box("zz", 0.4, 0.4), p.region("table"))), InvalidProblem, "not in the kitchen"),
        (Goal.of(In(Box("a", 0.5, 0.4), p.region("table"))), InvalidProblem, "not 0.5"),
        (Goal.of(In(a, tiny)), InvalidProblem, "names region"),
        (Goal.of(ObjLoc(a, (3.5, 2.0))), InconsistentGoal, "off the free floor"),  # inside the island
    ]
    for goal, err, msg in cases:
        w = KinematicWorld(p.state)
        with pytest.raises(err, match=msg):
            hpn(w, goal, p.domain())
        assert not w.trace  # refused before anything ran


def test_a_region_too_small_for_the_object_is_refused() -> None:
    p = problems_2d.make("wash")
    a = p.obj("a")
    r, w = solve(problems_2d.Problem("x", p.state, Goal.of(In(a, p.region("sink")), Cooked(a))))
    assert r.solved  # fits: sanity
    big = Box("a", p.state["a"].w, p.state["a"].h)
    assert In(big, Area.rect(0, 0, 0.2, 0.2, "x"))._range() is None


# ------------------------------------------------------------------ routes and sweeps


def test_route_around_a_box_is_preferred_to_one_through_it() -> None:
    s = _two_boxes()
    a, b = s["a"], s["b"]
    rm = roadmap(s.plan, b.w, b.h)
    target = (a.x - 0.7, a.y)
    routes = rm.routes(s, "b", b.pose, target)
    assert len(routes) == 1 and len(routes[0]) > 2  # the straight line hits a: it goes round instead
    assert not sweep(b.w, b.h, routes[0]).geom.intersects(
        Area.rect(*(v + d for v, d in zip(a.rect, (0.01, 0.01, -0.01, -0.01)))).geom)


def test_shared_fluents_serve_both_kitchens() -> None:
    from hpn.fluents import kitchen

    assert kitchen.ObjLoc is ObjLoc and kitchen.In is In and kitchen.ClearX is ClearX
    assert Clean(Box("a", 0.4, 0.4)) != Clean(Box("a", 0.4, 0.5))


def test_robot_fluents_at_their_tolerance_edges() -> None:
    """RobotAt holds within the pose tolerance (TOL) and not beyond; two RobotAt contradict beyond 2 TOL;
    Holding holds for what the state holds and contradicts any other."""
    from dataclasses import replace

    from hpn.fluents.kitchen_2d import Holding, RobotAt
    from hpn.numbers import TOL

    s = problems_2d.make("swap").state
    x, y = s.robot
    for d, expect in ((TOL - 1e-5, True), (TOL + 1e-5, False), (-TOL + 1e-5, True), (-TOL - 1e-5, False)):
        assert RobotAt((x + d, y)).holds(s) is expect, d
        assert RobotAt((x, y + d)).holds(s) is expect, d
    assert not RobotAt((x, y)).contradicts(RobotAt((x + 2 * TOL - 1e-5, y)))
    assert RobotAt((x, y)).contradicts(RobotAt((x + 2 * TOL + 1e-5, y)))
    assert Holding(None).holds(s) and not Holding("a").holds(s)
    held = replace(s, held="a")
    assert Holding("a").holds(held) and not Holding(None).holds(held) and not Holding("b").holds(held)
    assert Holding("a").contradicts(Holding("b")) and Holding("a").contradicts(Holding(None))
    assert not Holding("a").contradicts(Holding("a"))
