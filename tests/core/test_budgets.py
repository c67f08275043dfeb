"""Validation counts against the time budget: validators get the deadline, and running out is a budget failure.

No test reads the wall clock: a fake clock stands in for ``time`` in the module under test, and the
tests count the validation steps done (none after the deadline).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import pytest

from hpn import HPNConfig, PlannerConfig, hpn, plan
from hpn.domain import Domain
from hpn.errors import InvalidDomain, InvalidProblem, PlanningFailure
from hpn.fluents.base import Goal
from hpn.fluents.placement import ClearX, In, ObjLoc
from hpn.geometry.plane import Box
from hpn.operators import kitchen_2d as ops_2d
from hpn.problems import kitchen_1d as problems_1d
from hpn.problems import kitchen_2d as problems_2d
from hpn.world.kitchen_1d.kinematic import KinematicWorld
from hpn.world.kitchen_2d import state as state_2d


class FakeClock:
    """Stands in for the ``time`` module: ``perf_counter()`` reads ``now``, which advances by ``tick`` per read."""

    def __init__(self, now: float = 100.0, tick: float = 0.0) -> None:
        self.now, self.tick, self.reads = now, tick, 0

    def perf_counter(self) -> float:
        t = self.now
        self.now += self.tick
        self.reads += 1
        return t


WASH = problems_1d.make("wash", seed=0)


def _with(**hooks: Any) -> Domain:
    return replace(WASH.domain(), **hooks)


def test_validators_that_take_a_deadline_get_the_plan_calls_and_others_still_run(monkeypatch: Any) -> None:
    clock = FakeClock(now=1e9)  # far ahead of the real clock the search's own checks read
    monkeypatch.setattr("hpn.planner.time", clock)
    got: dict[str, Any] = {}

    def validate_state(state: Any, deadline: float) -> None:
        got["state"] = deadline

    def validate_goal(goal: Goal, state: Any, *, deadline: float) -> None:
        got["goal"] = deadline

    p = plan(WASH.state, WASH.goal, _with(validate_state=validate_state, validate_goal=validate_goal),
             config=PlannerConfig(max_seconds=5.0))
    assert got == {"state": 1e9 + 5.0, "goal": 1e9 + 5.0} and len(p.steps) > 0
    calls: list[str] = []
    plan(WASH.state, WASH.goal, _with(validate_state=lambda s: calls.append("state"),
                                      validate_goal=lambda g, s: calls.append("goal")))
    assert calls == ["state", "goal"]
    calls.clear()
    plan(WASH.state, WASH.goal, _with(validate_state=lambda s: calls.append("state")), check_state=False)
    assert calls == []


def test_validation_that_spends_the_budget_ends_the_call_before_any_expansion(monkeypatch: Any) -> None:
    """Before: validation ran outside the budget (2-D cook(60, 30) with max_seconds=0.01 took 1.7 s)."""
    clock = FakeClock(now=0.0)
    monkeypatch.setattr("hpn.planner.time", clock)
    steps: list[int] = []

    def slow(goal: Goal, state: Any) -> None:  # takes no deadline: the clock is read when it is done
        steps.append(1)
        clock.now += 10.0

    with pytest.raises(PlanningFailure) as e:
        plan(WASH.state, WASH.goal, _with(validate_goal=slow), config=PlannerConfig(max_seconds=1.0))
    assert steps == [1]
    assert e.value.reason == "time budget" and e.value.expansions == 0
    assert "time budget ran out while validating the state and the goal" in str(e.value)
    assert e.value.unachieved == WASH.goal.false_in(WASH.state)


def test_a_validator_that_stops_at_the_deadline_is_a_budget_failure_and_other_raises_blame_it() -> None:
    def watching(state: Any, deadline: float) -> None:
        raise TimeoutError("reading the map")

    with pytest.raises(PlanningFailure, match="time budget ran out while reading the map") as e:
        plan(WASH.state, WASH.goal, _with(validate_state=watching))
    # The goal was never validated, so it may not be readable: all of it is unachieved.
    assert e.value.reason == "time budget" and e.value.unachieved == tuple(WASH.goal)
    with pytest.raises(InvalidDomain, match="domain 'kitchen_1d': validate_state raised ZeroDivisionError"):
        plan(WASH.state, WASH.goal, _with(validate_state=lambda s: 1 / 0))
    with pytest.raises(InvalidDomain, match="validate_state must be callable"):
        _with(validate_state=42)
    with pytest.raises(KeyError, match="'checker' is not a validator"):
        WASH.domain().validate("checker", WASH.state)


def test_the_run_validates_against_its_own_budget_once(monkeypatch: Any) -> None:
    clock = FakeClock(now=50.0)
    monkeypatch.setattr("hpn.executive.time", clock)
    seen: list[float] = []

    def validate_state(state: Any, deadline: float) -> None:
        seen.append(deadline)

    r = hpn(KinematicWorld(WASH.state), WASH.goal, _with(validate_state=validate_state),
            HPNConfig(max_seconds=7.0))
    assert r.solved and r.plan_calls > 1 and seen == [57.0]  # the run's deadline, once

    def watching(state: Any, deadline: float) -> None:
        raise TimeoutError("reading the map")

    r = hpn(KinematicWorld(WASH.state), WASH.goal, _with(validate_state=watching), HPNConfig(max_seconds=7.0))
    assert not r.solved and (r.plan_calls, r.primitive_steps) == (0, 0)
    assert r.failure == "time budget (7 s) exhausted while reading the map"
    assert r.unachieved == WASH.goal.false_in(WASH.state)


# ---------------------------------------------------------------- the 2-D kitchen's validators

SWAP = problems_2d.make("swap")


def _far_goal(n: int) -> Goal:
    """``n`` placements of ``a`` that do not hold now: each needs the free-floor check."""
    a = SWAP.obj("a")
    return Goal.of(*(ObjLoc(a, (1.0 + 0.5 * i, 3.0)) for i in range(n)))


def test_2d_goal_validation_does_no_free_floor_step_after_the_deadline(monkeypatch: Any) -> None:
    done: list[Any] = []
    real = ops_2d._check_free_floor
    monkeypatch.setattr(ops_2d, "_check_free_floor", lambda f, s: (done.append(f), real(f, s)))
    goal = _far_goal(5)
    clock = FakeClock(now=1.0, tick=1.0)  # reads 1, 2, 3, ...
    monkeypatch.setattr(ops_2d, "time", clock)
    with pytest.raises(TimeoutError, match="validating the goal \\(at ObjLoc\\(a, 2, 3\\)\\)"):
        ops_2d.validate_kitchen_2d_goal(goal, SWAP.state, deadline=2.5)
    assert done == sorted(goal, key=lambda f: f.sort_key())[:2]  # read at 1 and 2; stopped at 3
    done.clear()
    with pytest.raises(TimeoutError):
        ops_2d.validate_kitchen_2d_goal(goal, SWAP.state, deadline=0.0)
    assert done == []
    ops_2d.validate_kitchen_2d_goal(goal, SWAP.state)  # no deadline: every step
    assert len(done) == 5
    # Names and sizes are checked in full first: a bad one is refused however little time is left.
    done.clear()
    bad = Goal.of(*goal, In(Box("ghost", 0.4, 0.4), SWAP.state.region("table")))
    with pytest.raises(InvalidProblem, match="names object 'ghost'"):
        ops_2d.validate_kitchen_2d_goal(bad, SWAP.state, deadline=0.0)
    assert done == []


def test_2d_layout_check_stops_at_the_deadline_and_plan_reports_the_budget(monkeypatch: Any) -> None:
    clock = FakeClock(now=0.0, tick=1.0)
    monkeypatch.setattr(state_2d, "time", clock)
    s = replace(SWAP.state)  # a new state object: its layout not checked yet
    with pytest.raises(TimeoutError, match="checking the layout"):
        state_2d.check_layout(s, deadline=0.5)
    assert clock.reads == 2  # read 0 before the first object, 1 (past 0.5) before the second: stopped
    state_2d.check_layout(s)  # no deadline: never reads the clock
    assert clock.reads == 2
    planner = FakeClock(now=0.0)
    monkeypatch.setattr("hpn.planner.time", planner)  # plan's deadline: 0 + 0.5
    with pytest.raises(PlanningFailure, match="time budget ran out while checking the layout") as e:
        plan(s, Goal.of(ClearX(s.region("sink"))), SWAP.domain(), config=PlannerConfig(max_seconds=0.5))
    assert e.value.expansions == 0


def test_plan_calls_cut_by_their_time_budget_are_counted_and_named_by_the_bench(monkeypatch: Any) -> None:
    from hpn.bench import summary
    from hpn.bench.episode import Row
    from hpn.world.kitchen_1d.kinematic import KinematicWorld as World1D

    w = World1D(WASH.state)
    calm = hpn(w, WASH.goal, WASH.domain())
    assert calm.solved and calm.timed_out == 0 and all(r.stop == "" for r in calm.tree.records if r.ok)
    monkeypatch.setattr("hpn.planner.time", FakeClock(now=1e9, tick=1.0))  # every read of the clock: 1 s
    w = World1D(WASH.state)
    r = hpn(w, WASH.goal, WASH.domain(), HPNConfig(planner=PlannerConfig(max_seconds=3.0), max_plan_calls=5))
    cut = [x for x in r.tree.records if x.stop == "time budget"]
    assert not r.solved and cut and r.timed_out == len(cut)
    assert all(not x.ok for x in cut)
    rows = [Row("wash", None, None, s, "hierarchical", True, 1, 1, 1, 1, 0.1, timed_out=t) for s, t in ((0, 0), (1, 2))]
    line = summary(rows)
    assert "2 PLAN calls cut by their time budget in 1 run (seed 1)" in line
    assert "cut by" not in summary(rows[:1])
