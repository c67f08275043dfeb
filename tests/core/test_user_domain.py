"""A user's own domain: the generic FunctionWorld, and side effects the heuristic charges (the dish rack)."""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from hpn import (
    REJECT,
    Domain,
    ExecutionFault,
    Fluent,
    FunctionWorld,
    Goal,
    InvalidDomain,
    Operator,
    Outcome,
    Pre,
    fluent_class,
    hpn,
    plan,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "dish_rack"))
import dish_rack  # noqa: E402

sys.path.pop(0)


@pytest.mark.parametrize("side_effects", [False, True], ids=["regression rule", "side effect"])
@pytest.mark.parametrize("n", [1, 3, 5, 8])
def test_dish_rack_plans_linearly_and_executes_the_shortest_plan(n: int, side_effects: bool) -> None:
    """Rinsing wets a dish: written as a rule or a side effect, the heuristic charges the re-drying, so
    the top-level plan needs one expansion per step (it took 3^n before, and failed at n = 8)."""
    d = dish_rack.domain(side_effects)
    top = plan(dish_rack.world(n).observe(), dish_rack.goal(n), d)
    assert (top.expansions, len(top.steps)) == (3 * n, 3 * n)
    w = dish_rack.world(n)
    r = hpn(w, dish_rack.goal(n), d)
    assert r.solved and r.primitive_steps == 5 * n  # the minimum: to sink, rinse, to rack, dry, to cupboard
    assert dish_rack.goal(n).holds(w.observe())
    assert [c[0] for c, _ in w.trace[:5]] == ["move", "rinse", "move", "dry", "move"]


def test_function_world_applies_primitives_to_a_copy() -> None:
    def push(state: dict, k: str) -> None:
        state["items"].append(k)

    def half_done(state: dict) -> str:
        state["items"].append("z")  # changes its copy, then refuses: the change must not stick
        return "jammed"

    w = FunctionWorld({"items": []}, {"push": push, "fail": lambda s: "jammed", "half": half_done,
                                      "reset": lambda s: {"items": []}, "odd": lambda s: 42,
                                      "meh": lambda s: Outcome(False, "slipped")})
    seen = w.observe()
    assert w.execute(("push", "a")).ok and w.observe() == {"items": ["a"]} and seen == {"items": []}
    seen["items"].append("x")  # what observe returned is a copy
    assert w.observe() == {"items": ["a"]}
    mine = w.observe()
    mine["items"].append("x")  # no execute in between: observe() hands out copies
    assert w.observe() == {"items": ["a"]}
    bad = w.execute(("fail",))
    assert not bad.ok and bad.fault == "jammed" and w.observe() == {"items": ["a"]}
    assert not w.execute(("half",)).ok and w.observe() == {"items": ["a"]}
    assert not w.execute(("meh",)).ok and w.observe() == {"items": ["a"]}
    assert w.execute("reset").ok and w.observe() == {"items": []}
    with pytest.raises(InvalidDomain, match="returned 42"):
        w.execute(("odd",))
    with pytest.raises(InvalidDomain, match="tuples"):
        w.execute(["push", "a"])
    with pytest.raises(InvalidDomain, match="non-empty mapping"):
        FunctionWorld({}, {})
    assert [c for c, _ in w.trace] == [("push", "a"), ("fail",), ("half",), ("meh",), ("reset",)]


def test_function_world_holds_dataclass_states_and_an_unknown_primitive_is_a_fault() -> None:
    @dataclass(frozen=True)
    class Counter:
        n: int

    w = FunctionWorld(Counter(0), {"inc": lambda s: Counter(s.n + 1)})
    assert w.execute(("inc",)).ok and w.observe() == Counter(1)
    d = dish_rack.domain()
    broken = FunctionWorld(dish_rack.world(1).observe(), {"move": dish_rack.move})  # no "rinse"
    with pytest.raises(ExecutionFault) as e:
        hpn(broken, dish_rack.goal(1), d)
    assert "no primitive named 'rinse'" in str(e.value) and e.value.result is not None
    # The move to the sink ran and the rinse was attempted; the last observed state is kept.
    assert e.value.result.primitive_steps == 2 and e.value.result.state["d0"]["at"] == "sink"


def test_a_state_deepcopy_cannot_copy_is_refused_at_construction_pointing_at_copy_state() -> None:
    """Before: ``TypeError: cannot pickle 'generator' object`` out of the constructor, naming nothing."""
    from hpn import InvalidProblem

    def feed():  # type: ignore[no-untyped-def]
        yield from range(3)

    with pytest.raises(InvalidProblem, match="FunctionWorld cannot copy its start state \\(a Hopper\\) with "
                                             "copy.deepcopy: TypeError: cannot pickle 'generator' object; "
                                             "pass copy_state="):
        FunctionWorld(Hopper(feed()), {"take": lambda s: None})
    with pytest.raises(InvalidProblem, match="copy_state must be a function"):
        FunctionWorld({"n": 0}, {"inc": lambda s: None}, copy_state="deep")  # type: ignore[arg-type]
    # With a copy_state that shares the generator the world works.
    w = FunctionWorld(Hopper(feed()), {"take": lambda s: Hopper(s.source, s.taken + 1)},
                      copy_state=lambda s: Hopper(s.source, s.taken))
    assert w.execute(("take",)).ok and w.observe().taken == 1


@dataclass
class Hopper:
    """A state holding a generator (which copy.deepcopy cannot copy)."""

    source: object
    taken: int = 0


def test_disturbs_is_charged_only_for_abstract_instances() -> None:
    """``disturbs`` describes what refining an abstract instance may do; a concrete one is exact."""
    from hpn import Bindings, Operator, Pre
    from hpn.heuristic import _makes_false

    op = Operator("Rinse", dish_rack.Rinsed, pre=(Pre(1, lambda b: dish_rack.At(b.dish, "sink")),),
                  disturbs=(dish_rack.At,))
    b, f = Bindings.of(dish="d0"), dish_rack.At("d1", "cupboard")
    assert _makes_false(op, 0, b, f) and not _makes_false(op, op.max_level, b, f)


@pytest.mark.parametrize(("hook", "value", "expect"), [
    ("validate_goal", lambda g, s: {}["missing"], "validate_goal raised KeyError"),
    ("checker", lambda s: 1 / 0, "checker raised ZeroDivisionError"),
    ("checker", lambda s: (lambda fl: False), "the checker returned False"),
    ("checker", lambda s: "not a function", "expected a function"),
    ("goal_order", lambda s: 1 / 0, "goal_order raised ZeroDivisionError"),
])
def test_a_broken_domain_hook_is_an_invalid_domain_naming_it(hook: str, value: object, expect: str) -> None:
    from dataclasses import replace

    d = replace(dish_rack.domain(), **{hook: value})
    with pytest.raises(InvalidDomain, match=expect):
        hpn(dish_rack.world(2), dish_rack.goal(2), d)


def test_unhashable_fluents_and_empty_goals_are_refused_clearly() -> None:
    from hpn import Fluent, Goal, InvalidProblem, fluent_class

    @dataclass(frozen=True)
    class Plain(Fluent):
        xs: list

        def holds(self, state: object) -> bool:
            return True

    with pytest.raises(InvalidDomain, match="hashable"):
        Goal.of(Plain([1]))

    @fluent_class
    class Cached(Fluent):
        xs: list

        def holds(self, state: object) -> bool:
            return True

    with pytest.raises(InvalidDomain, match="field 'xs' holds an unhashable list"):
        Cached([1])
    for empty in ([], Goal.of()):
        with pytest.raises(InvalidProblem, match="the goal is empty"):
            hpn(dish_rack.world(1), empty, dish_rack.domain())


# ------------------------------------------------------------------ Operator.touches in a user domain
@fluent_class
class DryDish(Fluent):
    """``dish_rack.Dry`` with a subject (its dish), so that a ``touches`` bound applies to it."""

    dish: str

    def holds(self, state: dict) -> bool:
        return not state[self.dish]["wet"]

    @property
    def subject(self) -> str:
        return self.dish


def _dish_rack_with_subjects() -> Domain:
    At, Rinsed = dish_rack.At, dish_rack.Rinsed
    move = Operator("Move", At, primitive=lambda b: ("move", b.dish, b.place))
    rinse = Operator("Rinse", Rinsed, pre=(Pre(1, lambda b: At(b.dish, "sink")),),
                     primitive=lambda b: ("rinse", b.dish),
                     regressors={DryDish: lambda b, f: REJECT if f.dish == b.dish else f})
    dry = Operator("DryOff", DryDish, pre=(Pre(0, lambda b: Rinsed(b.dish)), Pre(1, lambda b: At(b.dish, "rack"))),
                   primitive=lambda b: ("dry", b.dish))
    return Domain("dish rack, Dry about its dish", (move, rinse, dry))


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("subjects", [False, True], ids=["Dry about no one", "Dry about its dish"])
def test_touches_spares_work_and_keeps_the_dish_rack_linear(n: int, subjects: bool) -> None:
    """Rinse declares it touches its dish: the heuristic still charges re-drying (a subject-less Dry is
    always a candidate; several dooming fluents unite their subjects; a fluent regressed away is not
    charged), so plans and expansions equal those without the declaration: 3n, one per step."""
    if subjects:
        d = _dish_rack_with_subjects()
        g = Goal(frozenset(f for i in range(n) for f in (
            dish_rack.Rinsed(f"d{i}"), DryDish(f"d{i}"), dish_rack.At(f"d{i}", "cupboard"))))
    else:
        d, g = dish_rack.domain(), dish_rack.goal(n)
    told = dataclasses.replace(d, operators=tuple(
        dataclasses.replace(op, touches=lambda b: (b.dish,)) for op in d.operators))
    s = dish_rack.world(n).observe()
    blind, fast = plan(s, g, d), plan(s, g, told)
    assert (fast.expansions, len(fast.steps)) == (blind.expansions, len(blind.steps)) == (3 * n, 3 * n)
    assert [repr(x.op) for x in fast.steps] == [repr(x.op) for x in blind.steps]
