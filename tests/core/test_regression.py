"""Regression soundness: what a pre-image promises about executing its step.

Concrete instances (one primitive). If ``s`` satisfies ``regress(g, ω)`` then
executing ω's primitive from ``s`` is accepted (a transfer starts where the
object is) and every fluent of ``g`` holds afterwards.

Abstract instances (PickPlace at level 0, Wash / Cook at level 0). Their
refinement is not one primitive: it first achieves the postponed
preconditions (PickPlace: a clear path; Wash: being in the sink; Cook: being
on the stove), which may move things. What the abstract pre-image promises is
this: let ``K`` be the goal fluents that ω's effects do not achieve, the ones
regression passed through the step (kept or rewritten). Then

1. no fluent of ``K`` is one that ω ``disturbs`` (regression rejects the
   instance if the goal needs such a fluent to survive it), and
2. if ``s`` satisfies ``regress(g, ω)`` and ω's target is achieved from ``s``
   (by HPN in the kinematic twin, asked for the target alone: a refinement
   that knows nothing of ``K``), every fluent of ``K`` holds afterwards.

When the target cannot be achieved from ``s`` at all (the refinement fails)
the case says nothing and is only counted.
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from hpn import (
    Bindings,
    Domain,
    Goal,
    In,
    Interval,
    ObjLoc,
    Operator,
    Overlaps,
    PlanningFailure,
    Pre,
    hpn,
    plan,
    regress,
)
from hpn.errors import InvalidProblem
from hpn.numbers import TOL
from hpn.operators.base import OperatorInstance
from hpn.operators.kitchen_1d import domain as kitchen_domain
from hpn.regression import Rejected
from hpn.world.commands import Transfer
from hpn.world.kitchen_1d.kinematic import KinematicWorld
from hpn.world.kitchen_1d.state import ObjectState, State
from tests.strategies import COUNTER, REGIONS, AtLeast, Case, ThermoCase, Thermostat, kitchen_cases, thermo_cases


def _pre_image(case: Case) -> Goal | Rejected:
    return regress(case.goal, case.inst, case.domain.checker(case.state) if case.domain.checker else None)


def check_concrete(case: Case) -> str:
    """The concrete soundness property; returns what the case exercised (for statistics)."""
    s, inst, goal = case.state, case.inst, case.goal
    pre = _pre_image(case)
    if isinstance(pre, Rejected):
        return "rejected"
    if not pre.holds(s):
        return "pre-image false in the state"
    command = inst.primitive()
    if isinstance(command, Transfer):
        # The kinematic twin moves the object from wherever it is; the physical world refuses a
        # transfer that does not start where the object lies, so the pre-image must put it there.
        assert abs(s[command.obj].x - command.start) <= TOL + 1e-9, (
            f"{inst}: pre-image {pre} held, but {command.obj} is at {s[command.obj].x:g}, "
            f"not at the transfer's start {command.start:g}")
    world = KinematicWorld(s)
    outcome = world.execute(command)
    assert outcome.ok, f"{inst} refused from a state satisfying its pre-image {pre}: {outcome}"
    after = world.observe()
    assert goal.holds(after), f"{inst}: pre-image {pre} held, but {goal.false_in(after)} false after"
    return "executed" if not goal.holds(s) else "executed (goal held before)"


def path_blocked(case: Case) -> bool:
    """An abstract PickPlace whose postponed precondition (its path clear) is false in the state.

    Its refinement then moves other objects out of the way, which PickPlace
    does not declare in ``disturbs``: a known gap, excused here only (so
    every other abstract case is still checked), and reproduced by
    :func:`test_known_gap_abstract_pickplace_keeps_what_clearing_moves`.
    """
    inst = case.inst
    if inst.name != "PickPlace":
        return False
    return not all(f.holds(case.state) for f in inst.preconditions(inst.op.max_level))


def check_abstract(case: Case) -> str:
    """The abstract soundness property (module docstring); returns what the case exercised."""
    s, inst, goal = case.state, case.inst, case.goal
    assert not inst.is_concrete
    effects = inst.effects()
    kept = [f for f in goal if not any(e.entails(f) for e in effects)]
    pre = _pre_image(case)
    if isinstance(pre, Rejected):
        return "rejected"
    if inst.op.disturbs is not None:
        bad = [f for f in kept if inst.op.may_disturb(inst.bindings, f)]
        assert not bad, f"{inst}: pre-image {pre} keeps {bad}, which the step may disturb"
    if not pre.holds(s):
        return "pre-image false in the state"
    if path_blocked(case):
        # Known gap (reported; reproduced by test_known_gap_abstract_pickplace_keeps_what_clearing_moves).
        return "path blocked (known gap)"
    world = KinematicWorld(s)
    try:
        r = hpn(world, Goal.of(inst.target), case.domain)
    except InvalidProblem:  # e.g. the target would need objects to pass each other
        return "target not achievable"
    if not r.solved:
        return "target not achievable"
    after = world.observe()
    false = [f for f in kept if not f.holds(after)]
    assert not false, (f"{inst}: pre-image {pre} held, the target was achieved in {r.primitive_steps} "
                       f"primitives, but {false} (kept by regression) are false after")
    return f"refined in {min(r.primitive_steps, 3)}{'+' if r.primitive_steps >= 3 else ''} primitives"


@settings(max_examples=250, deadline=None)
@given(kitchen_cases(abstract=False))
def test_regression_is_sound_for_concrete_steps(case: Case) -> None:
    event(f"{case.kind}: {check_concrete(case)}")


@settings(max_examples=150, deadline=None)
@given(kitchen_cases(abstract=True))
def test_regression_is_sound_for_abstract_steps(case: Case) -> None:
    event(f"{case.kind}: {check_abstract(case)}")


def check_thermo(case: ThermoCase) -> str:
    pre = regress(case.goal, case.inst)
    if isinstance(pre, Rejected):
        return "rejected"
    state = {"temp": case.temp}
    if not pre.holds(state):
        return "pre-image false in the state"
    world = Thermostat(case.temp)
    outcome = world.execute(case.inst.primitive())
    assert outcome.ok, f"{case.inst} (precondition {case.inst.preconditions()}) refused at temp {case.temp} " \
                       f"although its pre-image {pre} held: {outcome}"
    assert case.goal.holds(world.observe()), f"{case.inst}: pre-image {pre} held, {case.goal} false after"
    return "executed"


@settings(max_examples=200, deadline=None)
@given(thermo_cases())
def test_regression_is_sound_in_a_user_domain(case: ThermoCase) -> None:
    """Preconditions equal to, entailed by or entailing the operator's own target."""
    event(f"delta={case.delta:g}: {check_thermo(case)}")


# ------------------------------------------------------------------ the strategies make the cases that matter
@dataclass
class _Tally:
    counts: dict[str, int]

    def add(self, key: str) -> None:
        self.counts[key] = self.counts.get(key, 0) + 1


def _tally(strategy: st.SearchStrategy, check, n: int) -> dict[str, int]:  # type: ignore[no-untyped-def]
    tally = _Tally({})

    @settings(max_examples=n, deadline=None, database=None, derandomize=True)
    @given(strategy)
    def collect(case) -> None:  # type: ignore[no-untyped-def]
        tally.add(f"{case.kind}: {check(case)}" if hasattr(case, "kind") else check(case))

    collect()
    return tally.counts


@pytest.mark.parametrize("operator", ["PickPlace", "Wash", "Cook"])
def test_the_kitchen_strategy_reaches_executions_not_only_rejections(operator: str) -> None:
    """For each operator, concrete and abstract, a good share of the drawn cases get executed (the
    pre-image holds in the state): few are wasted on rejections or false pre-images."""
    n = 40
    counts = _tally(kitchen_cases(abstract=False, operator=operator), check_concrete, n)
    executed = sum(v for k, v in counts.items() if "executed" in k and "held before" not in k)
    assert executed >= 0.2 * n, counts
    if operator == "PickPlace":
        assert any("start=target" in k for k in counts), counts
    abstract = _tally(kitchen_cases(abstract=True, operator=operator), check_abstract, n)
    refined = sum(v for k, v in abstract.items() if "refined in" in k and "in 0 " not in k)
    assert refined >= 0.2 * n, abstract


def test_the_thermo_strategy_draws_preconditions_equal_to_the_target() -> None:
    counts = _tally(thermo_cases(), lambda c: f"delta={c.delta:g}: {check_thermo(c)}", 100)
    assert counts.get("delta=0: executed", 0) >= 5, counts
    assert counts.get("delta=1: executed", 0) + counts.get("delta=0.5: executed", 0) >= 5, counts


# ------------------------------------------------------------------ plain tests
def test_a_precondition_equal_to_the_target_is_kept() -> None:
    """H achieves AtLeast(t) and needs AtLeast(t) itself at level 0: the pre-image must keep it.

    (Regression used to drop the precondition together with the achieved
    target, so ``plan`` returned a one-step plan with an empty pre-image from
    any temperature, and that step could never run.)
    """
    h = Operator(name="H", target=AtLeast, pre=(Pre(0, lambda b: AtLeast(b.t), "warm enough"),),
                 primitive=lambda b: ("heat", b.t, b.t))
    inst = OperatorInstance(h, AtLeast(3.0), Bindings.of(t=3.0), 0)
    assert regress(Goal.of(AtLeast(3.0)), inst) == Goal.of(AtLeast(3.0))
    domain = Domain("thermo", (h,))
    with pytest.raises(PlanningFailure):  # from 0 degrees, nothing achieves AtLeast(3)
        p = plan({"temp": 0.0}, Goal.of(AtLeast(3.0)), domain)
        pytest.fail(f"plan returned {p.steps}; its first pre-image {p.steps[0].pre_image} holds at 0 degrees")
    # A precondition entailed by the target (a weaker one) replaces it in the pre-image.
    h1 = Operator(name="H", target=AtLeast, pre=(Pre(0, lambda b: AtLeast(b.t - 1.0)),),
                  primitive=lambda b: ("heat", b.t, b.t - 1.0))
    inst1 = OperatorInstance(h1, AtLeast(3.0), Bindings.of(t=3.0), 0)
    assert regress(Goal.of(AtLeast(3.0)), inst1) == Goal.of(AtLeast(2.0))


@pytest.mark.xfail(strict=True, reason="known gap (reported): abstract PickPlace declares no `disturbs`, but "
                                      "clearing its path moves other objects, whose placements regression keeps")
def test_known_gap_abstract_pickplace_keeps_what_clearing_moves() -> None:
    """a must go to 6.425, where b (on the stove) is in the way; the goal also wants b to stay on the stove.

    Regression through PickPlace(a)@0 keeps In(b, stove), and the pre-image
    holds; but achieving the target parks b off the stove (the refinement
    asked for the whole goal parks b and brings it back: 3 primitives for 2).
    """
    s = State(COUNTER, REGIONS, (ObjectState("a", 3.2, 0.2), ObjectState("b", 6.6, 0.2)))
    a, b = s["a"].obj, s["b"].obj
    d = kitchen_domain(s)
    op = d.operator("PickPlace")
    inst = OperatorInstance(op, ObjLoc(a, 6.425), Bindings.of(obj=a, loc=6.425, l_start=3.2), 0)
    goal = Goal.of(ObjLoc(a, 6.425), In(b, s.region("stove")))
    pre = regress(goal, inst, d.checker(s))
    assert isinstance(pre, Goal) and pre.holds(s)
    world = KinematicWorld(s)
    assert hpn(world, Goal.of(inst.target), d).solved
    assert In(b, s.region("stove")).holds(world.observe()), [e.command for e in world.trace]


@pytest.mark.parametrize("which", ["NotOverlaps", "In"])
def test_a_fluent_about_the_moved_object_is_not_kept_as_if_unaffected(which: str) -> None:
    """a moves from 3.2 to 1.0; the goal also wants a out of [0.5, 1.0045] (it will overlap it by 4.5 mm,
    more than CLEAR = 4 mm) or inside [1.0015, 3.5] (it will stick out by 1.5 mm, more than TOL).

    ObjLoc(a, 1.0) neither entails nor contradicts either fluent (both lie in
    the tolerance window), so regression keeps it, and then drops it as
    entailed by the precondition ObjLoc(a, 3.2): the pre-image holds, the
    step runs, and the fluent is false after it. (``plan`` refuses such a
    *top-level* goal through the kitchen's whole-goal checker.)
    """
    s = State(COUNTER, REGIONS, (ObjectState("a", 3.2, 0.2), ObjectState("b", 6.6, 0.2)))
    a = s["a"].obj
    d = kitchen_domain(s)
    inst = OperatorInstance(d.operator("PickPlace"), ObjLoc(a, 1.0), Bindings.of(obj=a, loc=1.0, l_start=3.2), 1)
    f = Overlaps(a, Interval(0.5, 1.0045), False) if which == "NotOverlaps" else In(a, Interval(1.0015, 3.5))
    case = Case(s, d, inst, Goal.of(ObjLoc(a, 1.0), f), "PickPlace@1")
    _check_concrete_strict(case)


def _check_concrete_strict(case: Case) -> None:
    """:func:`check_concrete` without the known-bug excuse."""
    pre = _pre_image(case)
    assert isinstance(pre, Rejected) or not pre.holds(case.state) or _runs_to_goal(case), (pre, case)


def _runs_to_goal(case: Case) -> bool:
    world = KinematicWorld(case.state)
    return world.execute(case.inst.primitive()).ok and case.goal.holds(world.observe())


def test_a_path_clear_by_clearx_is_no_collision_in_the_twin() -> None:
    """ClearX and the twin share the contact tolerance (CLEAR); the generators never choose such a place."""
    s = State(COUNTER, REGIONS, (ObjectState("a", 3.2, 0.2), ObjectState("b", 6.6, 0.2)))
    a = s["a"].obj
    d = kitchen_domain(s)
    inst = OperatorInstance(d.operator("PickPlace"), ObjLoc(a, 6.402), Bindings.of(obj=a, loc=6.402, l_start=3.2), 1)
    pre = regress(Goal.of(ObjLoc(a, 6.402)), inst, d.checker(s))
    assert isinstance(pre, Goal) and pre.holds(s)  # a would overlap b by 2 mm: within CLEAR
    assert KinematicWorld(s).execute(inst.primitive()).ok


def test_clearx_regression_rule() -> None:
    from hpn import REJECT, ClearX, Interval, ObjLoc
    from hpn.operators.kitchen_1d import regress_clearx_through_pickplace as rule
    from hpn.world.kitchen_1d.state import Obj

    a = Obj("a", 0.5)
    b = Bindings.of(obj=a, loc=3.0, l_start=1.0)
    r = Interval(2.0, 2.9)
    assert rule(b, ClearX(r, frozenset())) == ClearX(r, {"a"})  # a's old place no longer matters
    assert rule(b, ClearX(Interval(3.2, 4.0), frozenset())) is REJECT  # a lands in it
    assert rule(b, ClearX(r, {"a"})) == ClearX(r, {"a"})
    assert ObjLoc(a, 3.0).contradicts(ClearX(Interval(3.2, 4.0), frozenset()))
