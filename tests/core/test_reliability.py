"""Reliability: failures are remembered, worlds that break the protocol keep the partial result,
budgets hold, malformed user domains and goals are refused naming the part."""

from __future__ import annotations

import itertools
import math
import re
import time
from dataclasses import dataclass

import pytest

import hpn as H
from hpn import (
    Choose,
    Domain,
    ExecutionFault,
    Fluent,
    Goal,
    HPNConfig,
    InvalidConfig,
    InvalidDomain,
    InvalidProblem,
    Operator,
    Outcome,
    PlannerConfig,
    PlanningFailure,
    Pre,
    hpn,
    plan,
)
from hpn.fluents.kitchen import Cooked
from hpn.problems import kitchen_1d as problems
from hpn.world.commands import Transfer
from hpn.world.kitchen_1d.kinematic import KinematicWorld
from hpn.world.kitchen_1d.state import Obj
from tests.strategies import AtLeast


class Jammed(KinematicWorld):
    """A kitchen whose gripper refuses every transfer."""

    def execute(self, command):  # type: ignore[no-untyped-def]
        if isinstance(command, Transfer):
            self.refused = getattr(self, "refused", 0) + 1
            return Outcome(False, "jammed", "the gripper is jammed")
        return super().execute(command)


def test_a_world_that_keeps_refusing_ends_quickly_quoting_its_reason() -> None:
    p = problems.make("wash", seed=0)
    world = Jammed(p.state)
    r = hpn(world, p.goal, p.domain())
    assert not r.solved
    # Each ground transfer is tried twice (a first refusal may be transient), then excluded;
    # without failure memory this ran 2000 primitives and ~1000 identical replans.
    refused = [f for f in r.failures if f.kind == "primitive"]
    tried = len({f.instance for f in refused})
    assert [f.learned.split(" ")[0] for f in refused] == ["retry", "excluded"] * tried  # each binding once
    assert r.primitive_steps == world.refused == 2 * tried
    assert tried <= 20 and r.plan_calls <= 150  # bounded by the alternatives, not by the budgets
    assert "jammed" in r.failure and "PickPlace(" in r.failure
    outline = r.tree.outline()
    assert "! failed after primitive 1: refused by the world: jammed" in outline
    assert "at every level" in outline
    assert "one level more concretely" not in outline  # concrete steps cannot be raised
    g = r.tree.to_networkx()
    assert sum(1 for n in g.nodes if n[0] == "failure") == len(r.failures)


def test_a_grasp_that_always_slips_ends_naming_the_slip() -> None:
    from hpn.world.kitchen_1d.physics import Disturbances, PhysicsConfig, PhysicsWorld

    p = problems.make("wash", objects=2, seed=0)
    world = PhysicsWorld(p.state, PhysicsConfig(frame_rate=0), Disturbances(slip_rate=1.0))
    r = hpn(world, p.goal, p.domain())
    assert not r.solved
    assert "grasp slipped" in r.failure
    assert r.primitive_steps < 40
    assert all(not e.outcome.ok for e in world.trace)


def test_a_transient_failure_is_retried_in_place() -> None:
    p = problems.make("wash", seed=0)

    class SlipsOnce(KinematicWorld):
        def execute(self, command):  # type: ignore[no-untyped-def]
            if isinstance(command, Transfer) and not getattr(self, "slipped", False):
                self.slipped = True
                self.trace.append(None)  # type: ignore[arg-type]
                return Outcome(False, "grasp slipped")
            return super().execute(command)

    clean = hpn(KinematicWorld(p.state), p.goal, p.domain())
    r = hpn(SlipsOnce(p.state), p.goal, p.domain())
    assert r.solved
    assert r.primitive_steps == clean.primitive_steps + 1  # the same transfer, once more
    assert r.plan_calls == clean.plan_calls  # no replanning for a transient failure
    assert [f.learned for f in r.failures] == ["retry (failure 1 of 2)"]


# A door that jams until it is unlocked: the domain turns the world's reason into a fluent.
@dataclass(frozen=True, slots=True)
class Open(Fluent):
    def holds(self, state: dict) -> bool:
        return bool(state["open"])


@dataclass(frozen=True, slots=True)
class Unlocked(Fluent):
    def holds(self, state: dict) -> bool:
        return bool(state["unlocked"])


class Door:
    def __init__(self) -> None:
        self.s = {"open": False, "unlocked": False}
        self.log: list[str] = []

    def observe(self) -> dict:
        return dict(self.s)

    def execute(self, command: str) -> Outcome:
        self.log.append(command)
        if command == "unlock":
            self.s["unlocked"] = True
        elif command == "open":
            if not self.s["unlocked"]:
                return Outcome(False, "jammed", "the door does not move")
            self.s["open"] = True
        return Outcome(True)


DOOR_OPS = (
    Operator(name="OpenDoor", target=Open, primitive=lambda b: "open"),
    Operator(name="Unlock", target=Unlocked, primitive=lambda b: "unlock"),
)


def test_a_domain_can_explain_a_refusal_as_a_missing_precondition() -> None:
    def explain(inst, outcome, state):  # type: ignore[no-untyped-def]
        return Unlocked() if outcome.fault == "jammed" else None

    door = Door()
    r = hpn(door, Goal.of(Open()), Domain("door", DOOR_OPS, explain=explain))
    assert r.solved
    assert door.log == ["open", "unlock", "open"]
    assert r.failures[0].learned == "requires Unlocked()"
    # Without the explanation the refusal is retried, then the only binding is excluded.
    door = Door()
    r = hpn(door, Goal.of(Open()), Domain("door", DOOR_OPS))
    assert not r.solved and door.log == ["open", "open"] and "jammed" in r.failure


def test_explain_returning_garbage_is_named() -> None:
    with pytest.raises(InvalidDomain, match="explain\\(\\) returned 'unlock'"):
        hpn(Door(), Goal.of(Open()), Domain("door", DOOR_OPS, explain=lambda i, o, s: "unlock"))


class NoneWorld(Door):
    def execute(self, command: str) -> Outcome:  # type: ignore[override]
        super().execute(command)
        return None  # type: ignore[return-value]


class RaisingWorld(Door):
    def execute(self, command: str) -> Outcome:
        raise RuntimeError("motor driver crashed")


@pytest.mark.parametrize(("world", "message"), [(NoneWorld(), "returned None"),
                                                (RaisingWorld(), "raised RuntimeError: motor driver crashed")])
def test_a_world_breaking_the_protocol_raises_with_the_partial_result(world: Door, message: str) -> None:
    domain = Domain("door", DOOR_OPS)
    with pytest.raises(ExecutionFault, match=message) as e:
        hpn(world, Goal.of(Unlocked(), Open()), domain)
    r = e.value.result
    assert isinstance(r, H.HPNResult) and not r.solved
    assert r.primitive_steps == 1 and len(r.tree) >= 1 and r.tree.records[0].ok
    assert r.state == world.observe()
    if isinstance(world, RaisingWorld):
        assert isinstance(e.value.__cause__, RuntimeError)


def test_a_primitive_that_raises_is_a_fault_with_the_partial_result() -> None:
    bad = Operator(name="OpenDoor", target=Open, primitive=lambda b: 1 / 0)
    with pytest.raises(ExecutionFault, match="ZeroDivisionError") as e:
        hpn(Door(), Goal.of(Open()), Domain("door", (bad,)))
    assert e.value.result.primitive_steps == 0 and len(e.value.result.tree) == 1


# --- regression: a precondition equal to the step's own target must stay in the pre-image ---
SELF_PRE = Operator(name="H", target=AtLeast, pre=(Pre(0, lambda b: AtLeast(b.t), "itself"),),
                    primitive=lambda b: ("noop",))


def test_a_precondition_equal_to_the_target_is_kept() -> None:
    from hpn.operators.base import Bindings, OperatorInstance

    inst = OperatorInstance(SELF_PRE, AtLeast(3.0), Bindings.of(t=3.0), 0)
    assert H.regress(Goal.of(AtLeast(3.0)), inst) == Goal.of(AtLeast(3.0))
    with pytest.raises(PlanningFailure) as e:
        plan({"temp": 0.0}, Goal.of(AtLeast(3.0)), Domain("d", (SELF_PRE,)))
    assert e.value.unachieved == (AtLeast(3.0),)


# --- budgets ---
def _slow_domain(calls: list[int], pause: float) -> Domain:
    def slow(b, state, goal):  # type: ignore[no-untyped-def]
        for i in itertools.count():  # endless: cut by the limit or the deadline
            calls.append(i)
            time.sleep(pause)
            yield b.t - 1.0 - i

    op = Operator(name="Heat", target=AtLeast, choose=(Choose("start", slow, limit=1000),),
                  pre=(Pre(1, lambda b: AtLeast(b.start), "warm"),), primitive=lambda b: ("heat",))
    return Domain("slow", (op,))


def test_an_endless_generator_is_cut_at_its_limit() -> None:
    calls: list[int] = []
    with pytest.raises(PlanningFailure):
        plan({"temp": 0.0}, Goal.of(AtLeast(1e6)), _slow_domain(calls, 0.0), H.Levels(flat=True),
             PlannerConfig(max_expansions=3))
    assert len(calls) <= 3 * 1000 + 3


def test_a_slow_generator_cannot_overrun_the_time_budget() -> None:
    calls: list[int] = []
    with pytest.raises(PlanningFailure) as e:
        plan({"temp": 0.0}, Goal.of(AtLeast(50.0)), _slow_domain(calls, 0.02), H.Levels(flat=True),
             PlannerConfig(max_seconds=0.2))
    assert e.value.reason == "time budget"
    assert len(calls) <= 0.2 / 0.02 + 2  # the clock is read between candidates


def test_a_slow_generator_whose_candidates_all_fail_later_is_cut_too() -> None:
    """No instance ever reaches the planner (the second choose has no candidate): the clock is read in binding."""
    calls: list[int] = []

    def slow(b, state, goal):  # type: ignore[no-untyped-def]
        for i in itertools.count():
            calls.append(i)
            time.sleep(0.02)
            yield float(i)

    op = Operator(name="Heat", target=AtLeast,
                  choose=(Choose("start", slow, limit=1000), Choose("other", lambda b, s, g: [], limit=1)),
                  pre=(Pre(1, lambda b: AtLeast(b.start), "warm"),), primitive=lambda b: ("heat",))
    with pytest.raises(PlanningFailure) as e:
        plan({"temp": 0.0}, Goal.of(AtLeast(50.0)), Domain("slow", (op,)), config=PlannerConfig(max_seconds=0.2))
    assert e.value.reason == "time budget"
    assert len(calls) <= 0.2 / 0.02 + 2


def test_the_run_budget_bounds_every_plan_call() -> None:
    calls: list[int] = []
    class Thermo:
        def observe(self) -> dict:
            return {"temp": 0.0}

        def execute(self, command: tuple) -> Outcome:
            return Outcome(True)

    r = hpn(Thermo(), Goal.of(AtLeast(50.0)), _slow_domain(calls, 0.02), HPNConfig(max_seconds=0.3, flat=True))
    assert not r.solved and "time budget" in r.failure
    assert len(calls) <= 0.3 / 0.02 + 3


def test_quadratic_goal_checks_watch_the_deadline() -> None:
    p = problems.make("cook", objects=400, cook=200, seed=0)
    with pytest.raises(PlanningFailure) as e:
        plan(p.state, p.goal, p.domain(), config=PlannerConfig(max_seconds=0.05))
    assert e.value.reason == "time budget"


# --- malformed user domains and goals ---
def _op(**kw) -> Operator:  # type: ignore[no-untyped-def]
    base = dict(name="Heat", target=AtLeast, choose=(Choose("start", lambda b, s, g: [b.t - 1.0]),),
                pre=(Pre(1, lambda b: AtLeast(b.start), "warm"),), primitive=lambda b: ("heat",))
    return Operator(**{**base, **kw})


@pytest.mark.parametrize(
    ("op", "message"),
    [
        (_op(pre=(Pre(0, lambda b: None, "warm"),)), "'Heat': precondition warm returned None"),
        (_op(pre=(Pre(0, lambda b: "AtLeast(1)", "warm"),)), "precondition warm returned 'AtLeast\\(1\\)'"),
        (_op(choose=(Choose("start", lambda b, s, g: [[1.0]]),)), "generator of 'start' yielded \\[1.0\\]"),
        (_op(side_effects=lambda b: 3), "'Heat': side_effects returned 3"),
    ],
)
def test_callbacks_returning_the_wrong_thing_are_named(op: Operator, message: str) -> None:
    with pytest.raises(InvalidDomain, match=message):
        plan({"temp": 0.0}, Goal.of(AtLeast(2.0)), Domain("d", (op,)))


def test_a_regressor_returning_a_list_is_named() -> None:
    @dataclass(frozen=True, slots=True)
    class Other(Fluent):
        def holds(self, state: dict) -> bool:
            return True

    op = _op(regressors={Other: lambda b, f: [f]})
    with pytest.raises(InvalidDomain, match="'Heat': regressor for Other returned \\[.*Other\\(\\)\\]"):
        plan({"temp": 0.0}, Goal.of(AtLeast(2.0), Other()), Domain("d", (op,)))


def test_goals_are_coerced_or_refused() -> None:
    p = problems.make("wash", seed=0)
    t0 = p.obj("t0")
    f = problems.In(t0, p.region("sink"))
    for g in (f, [f], {f}, (f,)):
        assert len(plan(p.state, g, p.domain()).steps) > 0
    for bad in (None, "In(t0, sink)", [f, 3], []):
        with pytest.raises(InvalidProblem, match="goal"):
            plan(p.state, bad, p.domain())  # type: ignore[arg-type]
        with pytest.raises(InvalidProblem, match="goal"):
            hpn(KinematicWorld(p.state), bad, p.domain())  # type: ignore[arg-type]


def test_plan_refuses_unknown_objects_and_wrong_widths() -> None:
    p = problems.make("wash", seed=0)
    with pytest.raises(InvalidProblem, match="'ghost'"):
        plan(p.state, Cooked(Obj("ghost", 0.5)), p.domain())
    with pytest.raises(InvalidProblem, match="t0 has width"):
        plan(p.state, Cooked(Obj("t0", p.obj("t0").width + 0.1)), p.domain())

    @dataclass(frozen=True, slots=True)
    class Broken(Fluent):
        def holds(self, state: dict) -> bool:
            return state["missing"]

    with pytest.raises(InvalidProblem, match="Broken\\(\\) cannot be evaluated on the state: KeyError"):
        plan({"temp": 0.0}, Broken(), Domain("d", (_op(),)))


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: HPNConfig(max_attempts=0), "max_attempts must be >= 1"),
        (lambda: HPNConfig(max_seconds=math.nan), "max_seconds must be a finite number"),
        (lambda: HPNConfig(planner=None), "planner must be a PlannerConfig"),  # type: ignore[arg-type]
        (lambda: PlannerConfig(max_seconds=math.nan), "max_seconds must be a finite number"),
        (lambda: PlannerConfig(max_expansions=2.5), "max_expansions must be an int"),  # type: ignore[arg-type]
        (lambda: PlannerConfig(reachieve_penalty=-1), "reachieve_penalty must be >= 0"),
    ],
)
def test_configs_are_validated(make, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InvalidConfig, match=message):
        make()


# --- physics perception never hides a fault ---
def test_a_box_in_the_wall_is_a_fault_not_a_success() -> None:
    from hpn.world.kitchen_1d.physics import PhysicsConfig, PhysicsWorld

    p = problems.make("wash", seed=0)
    world = PhysicsWorld(p.state, PhysicsConfig(frame_rate=0))
    t0 = world._bodies["t0"]
    t0.position = (p.state.counter.lo + p.state["t0"].width / 2 - 0.02, t0.position.y)  # 2 cm into the wall
    assert world.observe().faults[0].startswith("t0 is pressed into an end wall by 20.0 mm")
    r = hpn(world, p.goal, p.domain())
    assert not r.solved and r.primitive_steps == 0
    assert "t0 is pressed into an end wall" in r.failure


def test_a_violent_shove_into_the_wall_is_never_hidden() -> None:
    """At the largest shove speed the box sinks a few mm into the wall: read as against it, or a fault."""
    from hpn.world.kitchen_1d.physics import Disturbances, PhysicsConfig, PhysicsWorld, Shove

    p = problems.make("wash", seed=0)
    world = PhysicsWorld(p.state, PhysicsConfig(frame_rate=0), Disturbances(shoves=(Shove(1, "t0", -10.0),)))
    r = hpn(world, p.goal, p.domain())
    final = world.observe()
    assert r.solved == (not final.faults and p.goal.holds(final))


def test_boxes_pressed_into_each_other_are_a_fault() -> None:
    from hpn.world.kitchen_1d.physics import Disturbances, PhysicsConfig, PhysicsWorld, Shove

    p = problems.make("wash", seed=0)
    world = PhysicsWorld(p.state, PhysicsConfig(frame_rate=0), Disturbances(shoves=(Shove(1, "c2", 10.0),)))
    r = hpn(world, p.goal, p.domain())
    assert not r.solved and r.primitive_steps == 1
    assert "c2 and c0 are pressed into each other by" in r.failure


def test_perception_reports_a_box_below_the_counter_top() -> None:
    from hpn.world.kitchen_1d.physics import PhysicsConfig, PhysicsWorld

    p = problems.make("wash", seed=0)
    world = PhysicsWorld(p.state, PhysicsConfig(frame_rate=0))
    assert world.observe().faults == ()
    world._bodies["c1"].position = (-3.0, -0.5)  # as if it had fallen to the floor
    assert world.observe().faults[0].startswith("c1 left the counter (body at x=-3.")


def test_a_goal_that_becomes_impossible_mid_run_ends_the_run_not_the_program() -> None:
    """The domain's checker refuses the goal once the world has moved on: an unsolved result, no exception."""
    def checker(state):  # type: ignore[no-untyped-def]
        return lambda fluents: "the door is walled up" if state["walled"] else None

    class Walls(Door):
        def __init__(self) -> None:
            super().__init__()
            self.s["walled"] = False

        def execute(self, command: str) -> Outcome:
            if self.s["walled"]:
                return Outcome(False, "walled up")
            self.s["walled"] = True  # after the first primitive nothing works, nor can be planned
            return super().execute(command)

    world = Walls()
    r = hpn(world, Goal.of(Unlocked(), Open()), Domain("door", DOOR_OPS, checker=checker))
    assert not r.solved and "walled up" in r.failure
    assert r.primitive_steps >= 1


# --- worlds whose observe() misbehaves: a fault naming the world and what it returned ---
class Blind(KinematicWorld):
    """A kitchen whose ``observe()`` misbehaves (``how``) from observation ``after + 1`` on."""

    how = "raise"
    after = 0
    seen = 0

    def observe(self):  # type: ignore[no-untyped-def]
        state = super().observe()
        self.seen += 1
        if self.seen <= self.after:
            return state
        if self.how == "raise":
            raise RuntimeError("camera unplugged")
        from hpn.problems import kitchen_2d

        return {"None": None, "dict": {"t0": 1.0}, "2-D": kitchen_2d.make("wash", seed=0).state}[self.how]


@pytest.mark.parametrize("after", [0, 1], ids=["at the start", "after a primitive"])
@pytest.mark.parametrize(("how", "start", "later"), [
    ("raise", "observe\\(\\) raised RuntimeError at the start: camera unplugged",
     "observe\\(\\) raised RuntimeError after primitive 1: camera unplugged"),
    ("None", "observe\\(\\) returned None at the start", "observe\\(\\) returned None after primitive 1"),
    ("dict", ("Blind.observe\\(\\) returned a builtins.dict at the start .* which the domain cannot read: "
              "domain 'kitchen_1d': validate_state raised TypeError: the 1-D kitchen plans on a "
              "hpn.world.kitchen_1d.state.State, got dict"),
     "returned a builtins.dict after primitive 1 .* its first observation was a hpn.world.kitchen_1d.state.State"),
    ("2-D", "returned a hpn.world.kitchen_2d.state.State at the start .* cannot read",
     ("returned a hpn.world.kitchen_2d.state.State after primitive 1 .* first observation was a "
      "hpn.world.kitchen_1d.state.State")),
])
def test_a_world_observing_what_the_domain_cannot_read_is_a_fault_naming_it(
        how: str, start: str, later: str, after: int) -> None:
    """Before: the raw RuntimeError, an InvalidDomain blaming validate_goal, or an AttributeError /
    KeyError deep in the fluents."""
    p = problems.make("wash", seed=0)
    world = Blind(p.state)
    world.how, world.after = how, after
    with pytest.raises(ExecutionFault, match=later if after else start) as e:
        hpn(world, p.goal, p.domain())
    r = e.value.result
    assert isinstance(r, H.HPNResult) and not r.solved and r.primitive_steps == after
    assert r.unachieved and set(r.unachieved) <= set(p.goal)


class Forgetful(Door):
    """Observes a dict that has lost ``unlocked`` after the first primitive: same type, unreadable."""

    def observe(self) -> dict:
        s = super().observe()
        if self.log:
            del s["unlocked"]
        return s


def test_a_state_of_the_right_type_the_goal_cannot_read_is_the_worlds_fault() -> None:
    with pytest.raises(ExecutionFault, match="Forgetful.observe\\(\\) returned a builtins.dict after primitive 1 "
                                             ".* goal fluent Unlocked\\(\\) raised KeyError: 'unlocked'") as e:
        hpn(Forgetful(), Goal.of(Unlocked(), Open()), Domain("door", DOOR_OPS))
    assert e.value.result.primitive_steps == 1 and isinstance(e.value.__cause__, KeyError)


class BlindAfterRaising(Door):
    def execute(self, command: str) -> Outcome:
        raise RuntimeError("motor driver crashed")

    def observe(self) -> dict:
        if self.log or getattr(self, "started", False):
            raise OSError("camera gone too")
        self.started = True
        return super().observe()


def test_an_execute_that_raises_is_the_fault_reported_even_if_observe_then_raises() -> None:
    with pytest.raises(ExecutionFault, match="execute\\('unlock'\\) raised RuntimeError") as e:
        hpn(BlindAfterRaising(), Goal.of(Unlocked()), Domain("door", DOOR_OPS))
    assert e.value.result.primitive_steps == 1 and e.value.result.state == {"open": False, "unlocked": False}


# --- user callbacks that raise or return the wrong thing: an InvalidDomain naming the part ---
@dataclass(frozen=True, slots=True)
class Shaky(Fluent):
    """temp >= t, whose inference hooks or violation count misbehave (``how``)."""

    t: float
    how: str = ""

    def holds(self, state: dict) -> bool:
        return bool(state["temp"] >= self.t)

    def violations(self, state: dict) -> int:
        return "3" if self.how == "violations" else int(not self.holds(state))  # type: ignore[return-value]

    def _entails(self, other: Fluent) -> bool:
        if self.how == "_entails":
            raise ValueError("no idea")
        return False

    def _contradicts(self, other: Fluent) -> bool:
        if self.how == "_contradicts":
            raise LookupError("no idea")
        return False


@dataclass(frozen=True)
class Listed(Fluent):
    """A plain frozen dataclass with a list field: not hashable."""

    xs: list

    def holds(self, state: dict) -> bool:
        return True


def _shaky_domain(how: str, **kw) -> Domain:  # type: ignore[no-untyped-def]
    parts = {"pre": (Pre(1, lambda b: AtLeast(0.0), "on"),), **kw}
    heat = Operator(name="Warm", target=Shaky, primitive=lambda b: ("heat",), **parts)
    return Domain("d", (heat, _op()), goal_order=lambda s: lambda f: 0 if isinstance(f, Shaky) else 1)


def _raise(*args: object) -> bool:
    raise ZeroDivisionError("division by zero")


@pytest.mark.parametrize(("how", "kw", "message"), [
    ("_entails", {}, "fluent Shaky: _entails raised ValueError on Shaky\\(t=1.0, how='_entails'\\) and AtLeast\\(t=3.0\\): no idea"),
    ("_contradicts", {}, "fluent Shaky: _contradicts raised LookupError on Shaky\\(t=.*, how='_contradicts'\\)"),
    ("violations", {}, "Shaky.violations returned '3' on Shaky\\(t=.*\\); expected a number >= 0"),
    ("", {"applies": _raise}, "operator 'Warm': applies\\(Shaky\\(t=.*\\)\\) raised ZeroDivisionError"),
    ("", {"disturbs": _raise}, "operator 'Warm': disturbs raised ZeroDivisionError"),
    ("", {"pre": (Pre(0, lambda b: Listed([1]), "listed"),)},
     "operator 'Warm': precondition listed made Listed\\(xs=\\[1\\]\\), which is not hashable"),
])
def test_user_callbacks_that_raise_are_named(how: str, kw: dict, message: str) -> None:
    """Before: the raw ValueError, LookupError, TypeError (summing '3'; hashing a list) or ZeroDivisionError
    (disturbs: from the heuristic; regression named it already)."""
    # Shaky(-1.0) holds: the heuristic asks disturbs whether achieving the others dooms it.
    goal = Goal.of(Shaky(2.0, how), Shaky(1.0, how), AtLeast(3.0), Shaky(-1.0))
    with pytest.raises(InvalidDomain, match=message):
        plan({"temp": 0.0}, goal, _shaky_domain(how, **kw))
    world = H.FunctionWorld({"temp": 0.0}, {"heat": lambda s: s.update(temp=s["temp"] + 1.0)})
    with pytest.raises(InvalidDomain, match=message):
        hpn(world, goal, _shaky_domain(how, **kw))


@pytest.mark.parametrize("name", [3, None, ("start",), "", "two words"])
def test_a_choose_name_that_is_no_identifier_is_refused_at_construction(name: object) -> None:
    """Before: accepted, then a TypeError ("keywords must be strings") deep in the search."""
    with pytest.raises(InvalidDomain, match=f"Choose: the variable's name .* got {re.escape(repr(name))}"):
        _op(choose=(Choose(name, lambda b, s, g: [1.0]),))  # type: ignore[arg-type]


@pytest.mark.slow
@pytest.mark.parametrize("end", ["slow", "fast"])
def test_a_2d_physics_config_at_either_end_of_its_ranges_keeps_the_run_budget(end: str) -> None:
    """At the old slow end (0.1 ms steps, 1 cm/s, minute-long waits) a 2 s run took 28 s: a primitive
    cannot be interrupted. The ranges now bound a primitive to about a second."""
    from hpn.problems import kitchen_2d
    from hpn.world.kitchen_2d import physics as physics_2d

    lo = {name: low for name, low, _ in physics_2d._CONFIG_RANGES}
    hi = {name: high for name, _, high in physics_2d._CONFIG_RANGES}
    # Slow: the shortest step, the lowest speeds, the longest waits; fast: the other way round.
    low_is_slow = ("dt", "carry_speed", "drive_speed", "accel", "settle_speed")
    high_is_slow = ("max_settle", "wash_seconds", "cook_seconds")
    slow = {**{n: lo[n] for n in low_is_slow}, **{n: hi[n] for n in high_is_slow}}
    fast = {**{n: hi[n] for n in low_is_slow}, **{n: lo[n] for n in high_is_slow}}
    config = physics_2d.PhysicsConfig(frame_rate=0.0, **(slow if end == "slow" else fast))
    p = kitchen_2d.make("wash", seed=0)
    t0 = time.perf_counter()
    r = hpn(physics_2d.PhysicsWorld(p.state, config), p.goal, p.domain(), HPNConfig(max_seconds=2.0))
    assert time.perf_counter() - t0 < 2.0 + 4.0  # the budget, plus at most one primitive (and a loaded CI)
    if end == "fast":
        assert r.solved and p.goal.holds(r.state)
    else:
        assert r.solved or "time budget" in r.failure
    with pytest.raises(InvalidConfig, match="PhysicsConfig.dt"):
        physics_2d.PhysicsConfig(dt=lo["dt"] / 2)


def test_a_holds_that_returns_a_string_is_refused_whenever_it_is_first_read() -> None:
    """Not only on the start state: a fluent first evaluated on a later state must not read "no" as true."""
    from hpn import Domain, FunctionWorld, Goal, HPNConfig, Operator, Pre, fluent_class, hpn
    from hpn.fluents.base import Fluent

    @fluent_class
    class Sloppy(Fluent):  # first read while planning Done's precondition, on a state where it says "no"
        def holds(self, state: dict) -> bool:
            return "no"  # type: ignore[return-value]

    @fluent_class
    class Done(Fluent):
        def holds(self, state: dict) -> bool:
            return state["done"]

    prep = Operator("Prep", Sloppy, primitive=lambda b: "prep")
    finish = Operator("Finish", Done, pre=(Pre(0, lambda b: Sloppy(), "sloppy"),), primitive=lambda b: "finish")
    world = FunctionWorld({"done": False},
                          {"prep": lambda s, c: None, "finish": lambda s, c: s.update(done=True)})
    with pytest.raises(H.InvalidDomain, match=r"Sloppy.holds returned 'no'; expected a bool"):
        hpn(world, Goal.of(Done()), Domain("sloppy", (prep, finish)), HPNConfig())
