"""A declared side effect that achieves another fluent of the goal is credited whatever the goal order.

The books domain: labelling a book also dusts it (a side effect). With
Dusted tried first, the planner used to plan a Dust for every book and then
a Label for it: 2n steps where n do. The search now offers the Label as a
way of achieving Dusted too, so the plan is the same whichever is tried first.
"""

from __future__ import annotations

import pytest

from hpn import Domain, Fluent, FunctionWorld, Goal, Operator, PlannerConfig, fluent_class, hpn, plan
from hpn.heuristic import HEURISTICS


@fluent_class
class Labelled(Fluent):
    book: str

    def holds(self, state: dict) -> bool:
        return state[self.book]["label"]


@fluent_class
class Dusted(Fluent):
    book: str

    def holds(self, state: dict) -> bool:
        return state[self.book]["dust"]


def books(first: type[Fluent], label_cost: float = 1.0) -> Domain:
    """Label (which also dusts) and Dust; ``first``'s fluents are tried first (the domain's goal order)."""
    label = Operator("Label", Labelled, side_effects=lambda b: [Dusted(b.book)], cost=label_cost,
                     primitive=lambda b: ("label", b.book))
    dust = Operator("Dust", Dusted, primitive=lambda b: ("dust", b.book))
    return Domain("books", (label, dust), goal_order=lambda state: lambda f: 0 if isinstance(f, first) else 1)


def start(n: int) -> dict:
    return {f"b{i}": {"label": False, "dust": False} for i in range(n)}


def goal(n: int) -> Goal:
    return Goal(frozenset(f for i in range(n) for f in (Labelled(f"b{i}"), Dusted(f"b{i}"))))


@pytest.mark.parametrize("heuristic", sorted(HEURISTICS))
@pytest.mark.parametrize("n", [1, 2, 4])
def test_the_goal_order_does_not_change_the_plan_length(n: int, heuristic: str) -> None:
    config = PlannerConfig(heuristic=heuristic)
    plans = {first: plan(start(n), goal(n), books(first), config=config) for first in (Labelled, Dusted)}
    assert [len(p) for p in plans.values()] == [n, n]
    assert all(s.op.name == "Label" for p in plans.values() for s in p.steps)


def test_a_dearer_step_with_the_side_effect_is_still_the_cheaper_plan() -> None:
    """Label costs 1.5 and dusts; Label + Dust costs 2.5: the single Label wins from either order."""
    for first in (Labelled, Dusted):
        p = plan(start(2), goal(2), books(first, label_cost=1.5))
        assert sum(s.op.op.cost for s in p.steps) == 3.0 and len(p) == 2


def test_hpn_executes_one_primitive_per_book_from_either_order() -> None:
    def do_label(state: dict, book: str) -> None:
        state[book].update(label=True, dust=True)

    def do_dust(state: dict, book: str) -> None:
        state[book]["dust"] = True

    for first in (Labelled, Dusted):
        w = FunctionWorld(start(3), {"label": do_label, "dust": do_dust})
        r = hpn(w, goal(3), books(first))
        assert r.solved and r.primitive_steps == 3
        assert [c[0] for c, _ in w.trace] == ["label"] * 3


def test_a_side_effect_outside_the_goal_is_not_credited() -> None:
    """Only Dusted is wanted: Dust (1 step) is the plan, not a Label whose target nobody asked for."""
    p = plan(start(2), Goal.of(Dusted("b0"), Dusted("b1")), books(Dusted))
    assert [s.op.name for s in p.steps] == ["Dust", "Dust"]
