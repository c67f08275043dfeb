"""HPN end to end in the kinematic world: every plan found is executed and its goal checked."""

from __future__ import annotations

import pytest
from cases import FEASIBLE

from hpn import (
    Goal,
    HPNConfig,
    InconsistentGoal,
    InvalidProblem,
    Levels,
    PlannerConfig,
    PlanningFailure,
    hpn,
    plan,
)
from hpn.fluents.kitchen import Cooked
from hpn.geometry.line import swept_volume
from hpn.problems import kitchen_1d as problems
from hpn.world.commands import Outcome, Transfer
from hpn.world.kitchen_1d.kinematic import Faults, KinematicWorld, Nudge
from hpn.world.kitchen_1d.state import Obj, ObjectState


def run(p, config: HPNConfig = HPNConfig(), faults: Faults = Faults()):
    world = KinematicWorld(p.state, faults)
    r = hpn(world, p.goal, p.domain(), config)
    return r, world


@pytest.mark.parametrize(("name", "kw"), FEASIBLE)
def test_feasible_problems_are_solved(name: str, kw: dict) -> None:
    p = problems.make(name, **kw)
    r, world = run(p)
    assert r.solved, r.failure
    final = world.observe()
    for f in p.goal:
        assert f.holds(final), f"{f} false in the final observed state"
    assert all(e.outcome.ok for e in world.trace), "a primitive was refused: HPN planned a collision"
    assert r.primitive_steps == len(world.trace)


def test_plan_found_by_plan_executes_at_concrete_level() -> None:
    p = problems.make("wash", seed=0)
    flat = plan(p.state, p.goal, p.domain(), Levels(flat=True), PlannerConfig(max_expansions=20000))
    world = KinematicWorld(p.state)
    for step in flat.steps:
        assert step.op.is_concrete
        assert step.pre_image.holds(world.observe())
        if step.op.is_primitive:
            assert world.execute(step.op.primitive()).ok
        assert step.goal.holds(world.observe())
    assert p.goal.holds(world.observe())


def test_same_seed_same_plan_and_trajectory() -> None:
    p = problems.make("cook", objects=6, cook=3, seed=4)
    (r1, w1), (r2, w2) = run(p), run(p)
    assert [x.steps for x in r1.tree.records] == [x.steps for x in r2.tree.records]
    assert [e.state for e in w1.trace] == [e.state for e in w2.trace]


def test_hierarchy_is_real_flat_expands_ten_times_more() -> None:
    p = problems.make("cook", objects=4, cook=1, seed=0)
    hier, _ = run(p)
    flat_cfg = HPNConfig(planner=PlannerConfig(max_expansions=3000), flat=True)
    flat, _ = run(p, flat_cfg)
    assert hier.solved
    # Flat either solves with >= 10x the expansions or exhausts a budget that is >= 10x.
    assert flat.expansions >= 10 * hier.expansions


def test_recovery_from_a_nudge() -> None:
    p = problems.make("cook", objects=4, cook=1, seed=0)
    clean, clean_world = run(p)
    stove = p.region("stove")
    # The step after which t0 first sits on the stove, read off the undisturbed run.
    k = next(e.step for e in clean_world.trace if stove.contains(e.state["t0"].x, e.state["t0"].hi))
    # Push it off the stove before it is cooked: the next step's pre-image no longer holds.
    faults = Faults(nudges=(Nudge(after_step=k, obj="t0", dx=-(stove.length + 0.05)),))
    r, world = run(p, faults=faults)
    assert world.trace[k - 1].disturbed == ("t0",)
    assert not stove.contains(world.trace[k - 1].state["t0"].x, world.trace[k - 1].state["t0"].hi)
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())
    assert all(e.outcome.ok for e in world.trace)
    assert r.primitive_steps > clean.primitive_steps  # the object had to be put back
    assert r.plan_calls > clean.plan_calls  # ... which took new PLAN calls


def test_a_nudge_back_into_a_cleared_path_is_survived() -> None:
    """Clutter pushed back into the path it was cleared from: monitoring must see it and clear it again.

    Read off the undisturbed run: the transfer that finished clearing t0's way
    (the last one before t0's first move), and t0's path. Right after it, the
    cleared object is pushed back to where it came from (into the path), so
    the next step's pre-image (its path clear) no longer holds.
    """
    p = problems.make("wash", objects=4, seed=1)
    clean, clean_world = run(p)
    first_t0 = next(e for e in clean_world.trace if isinstance(e.command, Transfer) and e.command.obj == "t0")
    k = first_t0.step - 1  # the transfer that cleared t0's way
    cleared = clean_world.trace[k - 1].command
    assert isinstance(cleared, Transfer) and cleared.obj != "t0"
    nudge = Nudge(after_step=k, obj=cleared.obj, dx=cleared.start - cleared.target)
    r, world = run(p, faults=Faults(nudges=(nudge,)))
    # The nudge happened, and put the object on t0's path.
    assert world.trace[k - 1].disturbed == (cleared.obj,)
    pushed = world.trace[k - 1].state[cleared.obj]
    path = swept_volume(first_t0.command.start, first_t0.command.target, p.state["t0"].width)
    assert path.overlap(pushed.x, pushed.hi) > 0.1, (path, pushed)
    # Blind replay of the undisturbed primitives with the same nudge collides.
    blind = KinematicWorld(p.state, Faults(nudges=(nudge,)))
    outcomes = [blind.execute(e.command) for e in clean_world.trace]
    assert any(o.fault == "collision" for o in outcomes)
    # HPN notices before moving t0, clears the path again and reaches the goal.
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())
    assert all(e.outcome.ok for e in world.trace), "a primitive was refused: the nudge went unnoticed"
    assert [e.command for e in world.trace] != [e.command for e in clean_world.trace]
    assert r.primitive_steps > clean.primitive_steps
    assert world.trace[k].command.obj == cleared.obj  # the very next primitive moves it out again


def test_swap_is_refused_fast_naming_the_order() -> None:
    p = problems.make("swap")
    with pytest.raises(InconsistentGoal, match="never pass"):
        run(p)


def test_contradictory_goal_is_refused() -> None:
    p = problems.make("wash")
    t0 = p.obj("t0")
    goal = Goal.of(problems.In(t0, p.region("sink")), problems.In(t0, p.region("stove")))
    with pytest.raises(InconsistentGoal, match="contradicts"):
        hpn(KinematicWorld(p.state), goal, p.domain())


def test_unknown_object_or_region_is_refused() -> None:
    p = problems.make("wash")
    with pytest.raises(InvalidProblem, match="'ghost'"):
        hpn(KinematicWorld(p.state), Goal.of(Cooked(Obj("ghost", 0.5))), p.domain())
    with pytest.raises(InvalidProblem, match="no region 'oven'"):
        p.region("oven")
    bogus = problems.Interval(0.0, 1.0, "oven")
    with pytest.raises(InvalidProblem, match="oven"):
        hpn(KinematicWorld(p.state), Goal.of(problems.In(p.obj("t0"), bogus)), p.domain())


def test_object_wider_than_the_stove_fails_quickly_naming_it() -> None:
    p = problems.make("wash", objects=2)
    stove = p.region("stove")
    # Already clean, so the stove (not the equally wide sink) is what cannot be reached.
    big = ObjectState("big", p.state.counter.hi - stove.length - 0.3, stove.length + 0.2, clean=True)
    state = p.state.with_object(big) if "big" in p.state else type(p.state)(
        p.state.counter, p.state.regions, (*p.state.objects, big))
    world = KinematicWorld(state)
    # Refused before any work: the object can never lie on the stove.
    with pytest.raises(InconsistentGoal, match="Cooked\\(big\\) can never hold: big must be in the stove") as e:
        hpn(world, Goal.of(Cooked(big.obj)), problems.kitchen_domain(state))
    assert e.value.fluents == (Cooked(big.obj),)
    assert world.trace == []


def test_planner_budget_gives_structured_failure() -> None:
    p = problems.make("cook", objects=6, cook=3)
    with pytest.raises(PlanningFailure) as e:
        plan(p.state, p.goal, p.domain(), Levels(flat=True), PlannerConfig(max_expansions=50))
    assert e.value.reason == "node budget"
    assert e.value.expansions == 50
    assert e.value.unachieved


@pytest.mark.slow
@pytest.mark.parametrize(("n", "steps", "expansions"), [(20, 69, 273), (40, 139, 539), (100, 349, 1357)])
def test_cook_scales_linearly(n: int, steps: int, expansions: int) -> None:
    """cook(n, n/2): 6k - 1 + clutter primitives (each target but the last cooked leaves the stove once),
    under 4 expansions per primitive; exact, deterministic counts (pinned: a change must be deliberate)."""
    p = problems.make("cook", objects=n, cook=n // 2, seed=0)
    r, world = run(p)
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())
    assert all(e.outcome.ok for e in world.trace)
    k = n // 2
    assert r.primitive_steps == steps == 6 * k - 1 + (n - k)
    assert r.expansions == expansions and expansions < 4 * steps


@pytest.mark.parametrize(("name", "kw"), [("wash", {"seed": 0}), ("pack", {"seed": 1})])
def test_max_expansions_is_the_number_of_nodes_expanded(name: str, kw: dict) -> None:
    """A plan that took E expansions is found with max_expansions=E, and E - 1 is a node budget of E - 1."""
    p = problems.make(name, **kw)
    found = plan(p.state, p.goal, p.domain(), Levels(flat=True), PlannerConfig(max_expansions=20000))
    e = found.expansions
    again = plan(p.state, p.goal, p.domain(), Levels(flat=True), PlannerConfig(max_expansions=e))
    assert again.steps == found.steps and again.expansions == e
    with pytest.raises(PlanningFailure, match="node budget") as info:
        plan(p.state, p.goal, p.domain(), Levels(flat=True), PlannerConfig(max_expansions=e - 1))
    assert info.value.expansions == e - 1


# --- failure memory within a pose tolerance ---
def nudged_on_refusal():  # noqa: ANN201
    """The 2-D swap in a world that refuses every carry of a to where it first tried to put it, and nudges a
    by up to 2 mm each time (as a physics world's refused carry may): no two refusals have equal bindings."""
    import math

    from hpn.problems import kitchen_2d as problems_2d
    from hpn.world.kitchen_2d.kinematic import KinematicWorld as KinematicWorld2D
    from hpn.world.kitchen_2d.state import Carry

    class Nudging(KinematicWorld2D):
        refused = 0
        blocked: tuple[float, float] | None = None

        def _act(self, command):  # type: ignore[no-untyped-def]
            if isinstance(command, Carry) and command.obj == "a":
                self.blocked = self.blocked or command.target
                if math.dist(command.target, self.blocked) < 0.05:
                    self.refused += 1
                    a = self._state["a"]
                    x = round(self.initial["a"].x + 0.002 * math.sin(self.refused), 6)
                    self._state = self._state.with_object(a.at((x, a.y)))
                    return Outcome(False, "collision", "a would hit the wall")
            return super()._act(command)

    p = problems_2d.make("swap", robot="carrier")
    return p, Nudging(p.state)


def test_a_refusal_that_nudges_the_box_is_still_the_same_failure() -> None:
    p, world = nudged_on_refusal()
    r = hpn(world, p.goal, p.domain())
    assert r.solved, r.failure
    assert world.refused == 2  # tried, retried from 1.7 mm away, excluded with everything within 1 cm
    assert r.primitive_steps <= 6
    refused = [f for f in r.failures if f.kind == "primitive"]
    assert [f.learned.split(" ")[0] for f in refused] == ["retry", "excluded"]
    assert "and any within 0.01 of it" in refused[-1].learned


def test_exact_failure_memory_never_sees_a_nudged_box_fail_twice() -> None:
    """The same world with failure_tol=0: each refusal is a new binding. (On the 0.2 m lattice every
    retry went back to the refused place until the budget ended, 60 of 60 refused; the exact free space
    offers other places, so exact memory gets there too, but with twice the refusals.)"""
    p, world = nudged_on_refusal()
    r = hpn(world, p.goal, p.domain(), HPNConfig(failure_tol=0.0, max_primitive_steps=60))
    assert r.solved, r.failure
    assert world.refused == 4 and r.primitive_steps == 7
    refused = [f for f in r.failures if f.kind == "primitive"]
    assert [f.learned.split(" ")[0] for f in refused] == ["retry", "retry", "excluded", "retry"]
    assert not any("and any within" in f.learned for f in refused)


def test_failure_tol_is_validated() -> None:
    from hpn import InvalidConfig

    with pytest.raises(InvalidConfig, match="HPNConfig.failure_tol must be >= 0"):
        HPNConfig(failure_tol=-0.001)


# --- faults about other objects ---
class Reporting(KinematicWorld):
    """A 1-D kitchen whose every observation carries the given faults."""

    def __init__(self, state, faults) -> None:  # type: ignore[no-untyped-def]
        super().__init__(state)
        self.reported = faults

    def observe(self):  # type: ignore[no-untyped-def]
        from dataclasses import replace

        return replace(super().observe(), faults=self.reported)


def test_a_fault_about_an_object_the_goal_never_mentions_or_leaves_usable_is_planned_around() -> None:
    from hpn.world.base import Fault

    p = problems.make("wash", seed=0)
    needed = set().union(*(f.objects() for f in p.goal))
    other = next(n for n in p.state.names if n not in needed)
    mine = sorted(needed)[0]
    clean = hpn(KinematicWorld(p.state), p.goal, p.domain())
    for fault in (Fault(f"{other} cracked", (other,)), Fault(f"{mine} is pressed into {other}", (mine, other),
                                                             usable=True)):
        r = hpn(Reporting(p.state, (fault,)), p.goal, p.domain())
        assert r.solved and r.primitive_steps == clean.primitive_steps, fault


@pytest.mark.parametrize("fault", ["goal object", "plain string", "no objects"])
def test_a_fault_about_the_goal_or_everything_ends_the_run_quoting_it(fault: str) -> None:
    from hpn.world.base import Fault

    p = problems.make("wash", seed=0)
    mine = sorted(set().union(*(f.objects() for f in p.goal)))[0]
    made = {"goal object": Fault(f"{mine} cracked", (mine, "zz")), "plain string": f"{mine} cracked",
            "no objects": Fault(f"{mine} cracked")}[fault]
    r = hpn(Reporting(p.state, (made,)), p.goal, p.domain())
    assert not r.solved and r.primitive_steps == 0
    assert r.failure == f"the world reports a fault, so the goal cannot hold: {mine} cracked"


def test_fault_values_are_checked_and_survive_pickling() -> None:
    import pickle

    from hpn import InvalidInput
    from hpn.world.base import Fault, concerns

    f = Fault("c2 and c1 are pressed into each other", ["c2", "c1"], usable=True)
    assert f == "c2 and c1 are pressed into each other" and f.objects == ("c1", "c2") and f.usable
    back = pickle.loads(pickle.dumps(f))
    assert type(back) is Fault and back.objects == f.objects and back.usable and concerns(back) == {"c1", "c2"}
    assert concerns("plain") is None and concerns(Fault("x")) is None and not Fault("x", usable=True).usable
    with pytest.raises(InvalidInput, match="Fault usable must be True or False"):
        Fault("x", ("c1",), usable=1)  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match="Fault objects must be a collection of object names"):
        Fault("x", "c1")
    with pytest.raises(InvalidInput, match="Fault text must be a non-empty message"):
        Fault("")


def test_a_run_that_fails_while_faults_are_planned_around_quotes_them() -> None:
    from hpn.world.base import Fault

    p = problems.make("wash", seed=0)
    other = next(n for n in p.state.names if n not in set().union(*(f.objects() for f in p.goal)))

    class JammedAndCracked(Reporting):
        def execute(self, command):  # type: ignore[no-untyped-def]
            if isinstance(command, Transfer):
                return Outcome(False, "jammed", "the gripper is jammed")
            return super().execute(command)

    r = hpn(JammedAndCracked(p.state, (Fault(f"{other} cracked", (other,)),)), p.goal, p.domain())
    assert not r.solved and "jammed" in r.failure
    assert r.failure.endswith(f"; the world reports faults it planned around: {other} cracked")
