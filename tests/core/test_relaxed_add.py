"""The h_add heuristic (:class:`hpn.heuristic.RelaxedAdd`): the values it is documented to compute.

A small user domain of three switches, A needing B needing C, with a costly
shortcut to A and a cycle back from C to A, whose values can be worked out
by hand; and what it gives on the kitchens against the other built-ins.
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

from hpn import Bindings, Choose, Domain, Fluent, Goal, Levels, Operator, PlannerConfig, Pre, fluent_class, plan
from hpn.errors import PlanningFailure
from hpn.heuristic import CountFalse, Evaluations, HeuristicInputs, RelaxedAdd, SearchNode
from hpn.problems import kitchen_1d as problems


@fluent_class
class On(Fluent):
    """Switch ``name`` is on."""

    name: str

    def holds(self, state: dict) -> bool:
        return state[self.name]


@fluent_class
class Dirt(Fluent):
    """Switch ``name`` is free of dirt: violated once per speck (``state["dirt"]``)."""

    name: str

    def holds(self, state: dict) -> bool:
        return state["dirt"] == 0

    def violations(self, state: dict) -> int:
        return state["dirt"]


def _switches(level_of_b: int = 0) -> Domain:
    def on(n: str) -> Callable[[Bindings], Fluent]:
        return lambda b: On(n)

    return Domain("switches", (
        Operator("MakeA", On, applies=lambda f: f.name == "a", pre=(Pre(level_of_b, on("b"), "b on"),), cost=2.0),
        Operator("ShortA", On, applies=lambda f: f.name == "a", cost=10.0),
        Operator("MakeB", On, applies=lambda f: f.name == "b", pre=(Pre(0, on("c"), "c on"),), cost=3.0),
        Operator("MakeC", On, applies=lambda f: f.name == "c", cost=1.0),
        Operator("LoopC", On, applies=lambda f: f.name == "c", pre=(Pre(0, on("a"), "a on"),), cost=0.0),
        # Cost 0, and its precondition reads a choose variable: the relaxation leaves it out.
        Operator("Sweep", Dirt, cost=0.0, pre=(Pre(0, lambda b: On(b.tool), "tool on"),),
                 choose=(Choose("tool", lambda b, state, goal: ["c"]),)),
    ))


def _h(state: dict, *fluents: Fluent, domain: Domain | None = None, levels: Levels | None = None) -> float:
    d = domain or _switches()
    inputs = HeuristicInputs(state, Evaluations(state), d, Levels() if levels is None else levels, 1.0)
    return RelaxedAdd(inputs).h(SearchNode(Goal(frozenset(fluents)), 0.0, 0.0, None, None))


OFF = {"a": False, "b": False, "c": False, "dirt": 0}


def test_a_false_fluent_costs_its_cheapest_chain_of_achievers() -> None:
    # v(c) = 1 (MakeC; LoopC needs a, which needs c: a cycle), v(b) = 3 + v(c) = 4,
    # v(a) = min(2 + v(b), 10) = 6.
    assert _h(OFF, On("c")) == 1
    assert _h(OFF, On("b")) == 4
    assert _h(OFF, On("a")) == 6
    assert _h(OFF, On("a"), On("c")) == 7  # no deletes, no sharing: c is paid for twice


def test_true_preconditions_cost_nothing_and_a_true_fluent_is_free() -> None:
    assert _h({**OFF, "c": True}, On("a")) == 5
    assert _h({**OFF, "b": True}, On("a")) == 2
    assert _h({**OFF, "a": True}, On("a"), On("b")) == 4


def test_the_shortcut_wins_when_the_chain_costs_more() -> None:
    pricey = Domain("switches", tuple(
        op if op.name != "MakeB" else Operator("MakeB", On, applies=lambda f: f.name == "b",
                                               pre=(Pre(0, lambda b: On("c"), "c on"),), cost=30.0)
        for op in _switches().operators))
    assert _h(OFF, On("a"), domain=pricey) == 10


def test_postponed_preconditions_are_left_out_until_their_level() -> None:
    postponed = _switches(level_of_b=1)
    assert _h(OFF, On("a"), domain=postponed) == 2  # MakeA at level 0: b is not asked for yet
    assert _h(OFF, On("a"), domain=postponed, levels=Levels(flat=True)) == 6


def test_violations_are_the_floor_and_choose_reading_preconditions_are_left_out() -> None:
    # Sweep costs 0 and its precondition reads its choose variable: left out, the floor (3 specks) is h.
    assert _h({**OFF, "dirt": 3}, Dirt("a")) == 3
    inputs = HeuristicInputs({**OFF, "dirt": 3}, Evaluations({**OFF, "dirt": 3}), _switches(), Levels(), 1.0)
    node = SearchNode(Goal.of(Dirt("a"), On("b")), 0.0, 0.0, None, None)
    assert CountFalse(inputs).h(node) == 2
    assert RelaxedAdd(inputs).h(SearchNode(node.goal, 0.0, 0.0, None, None)) == 3 + 4


def test_a_plan_with_h_add_is_a_plan_of_the_chain() -> None:
    p = plan(OFF, Goal.of(On("a")), _switches(), config=PlannerConfig(heuristic="h_add"))
    assert [s.op.name for s in p.steps] == ["MakeC", "MakeB", "MakeA"]


@pytest.mark.parametrize("n", [4, 8])
def test_h_add_plans_cook_no_worse_than_count_false(n: int) -> None:
    """cook(n, n/2), top-level plan: h_add sees that a dirty object to cook needs a wash (2 steps), the
    plain count does not (measured: 8 and 32 expansions against 13 and 134)."""
    p = problems.make("cook", objects=n, cook=n // 2, seed=0)
    runs = {h: plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=h))
            for h in ("count_false", "h_add")}
    assert len(runs["h_add"]) == len(runs["count_false"])
    assert runs["h_add"].expansions < runs["count_false"].expansions


def _books(n: int) -> tuple[dict, Goal, Domain]:
    """Every book mended and shelved; Mend needs the book dusted at level 0 (Dusted is no goal fluent)."""
    def kind(attr: str) -> type[Fluent]:
        @fluent_class
        class Book(Fluent):
            book: str

            def holds(self, state: dict) -> bool:
                return state[self.book][attr]

        Book.__name__ = Book.__qualname__ = attr.capitalize()
        return Book

    mended, dusted, shelved = kind("mended"), kind("dusted"), kind("shelved")
    domain = Domain("books", (Operator("Mend", mended, pre=(Pre(0, lambda b: dusted(b.book), "dusted"),)),
                              Operator("Dust", dusted), Operator("Shelve", shelved)))
    state = {f"b{i}": {"mended": False, "dusted": False, "shelved": False} for i in range(n)}
    return state, Goal(frozenset(f for i in range(n) for f in (mended(f"b{i}"), shelved(f"b{i}")))), domain


@pytest.mark.parametrize("n", [2, 4, 8])
def test_h_add_counts_a_level_0_precondition_outside_the_goal(n: int) -> None:
    """The own-domain page's books: h_add plans them in one expansion per step; the default, which does
    not count the Dust a Mend needs, takes 46 and 2276 expansions for 2 and 4 books and fails from 5."""
    state, goal, domain = _books(n)
    p = plan(state, goal, domain, config=PlannerConfig(heuristic="h_add"))
    assert (len(p), p.expansions) == (3 * n, 3 * n)
    if n <= 4:
        assert plan(state, goal, domain).expansions == {2: 46, 4: 2276}[n]
    else:
        with pytest.raises(PlanningFailure):
            plan(state, goal, domain)
