"""The heuristic alone: its incremental form equals its full one, and a user's heuristic replaces it.

The planner scores a successor with ``h_child(child, parent)``, visiting only
the fluents its pre-image changed; that must equal ``h(child)``, the full
evaluation, on every node a real search creates (checked by instrumenting
every PLAN call of HPN runs, 1-D and 2-D) and on drawn regression cases.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest
from hypothesis import given, settings

from hpn import HPNConfig, Levels, PlannerConfig, hpn, plan
from hpn import planner as planner_module
from hpn.errors import HPNError, InvalidConfig, InvalidDomain
from hpn.heuristic import (
    HEURISTICS,
    CountFalse,
    Evaluations,
    GoalRegressionHeuristic,
    Heuristic,
    HeuristicFactory,
    HeuristicInputs,
    RelaxedAdd,
    SearchNode,
    make_heuristic,
)
from hpn.problems import kitchen_1d as problems
from hpn.problems import kitchen_2d as problems_2d
from hpn.regression import Rejected, pre_image
from hpn.world.kitchen_1d.kinematic import KinematicWorld
from hpn.world.kitchen_2d import kinematic as kinematic_2d
from tests.strategies import Case, kitchen_cases


def _fresh(node: SearchNode) -> SearchNode:
    """A copy of ``node`` with nothing the heuristic notes (what ``h`` sees as a root)."""
    return SearchNode(node.goal, node.g, 0.0, node.parent, node.op, node.new)


def _same_score(h: Heuristic, child: SearchNode, parent: SearchNode) -> None:
    """Assert that ``h_child(child, parent)`` gives what a full ``h`` gives, notes included."""
    full = _fresh(child)
    expected = h.h(full)
    got = h.h_child(child, parent)
    assert math.isclose(got, expected, abs_tol=1e-9), (child.goal, got, expected)
    assert (child.false, child.dooming) == (full.false, full.dooming), child.goal
    assert math.isclose(child.base, full.base, abs_tol=1e-9), child.goal


def _checking(cls: type[Heuristic]) -> type[Heuristic]:
    """``cls``, checking every successor it scores against its own full evaluation."""

    class Checking(cls):  # type: ignore[valid-type, misc]
        __slots__ = ()

        def h_child(self, child: SearchNode, parent: SearchNode) -> float:
            full = _fresh(child)
            expected = cls.h(self, full)
            got = super().h_child(child, parent)
            assert math.isclose(got, expected, abs_tol=1e-9), (cls.__name__, child.goal, got, expected)
            assert (child.false, child.dooming) == (full.false, full.dooming), child.goal
            assert math.isclose(child.base, full.base, abs_tol=1e-9), child.goal
            _CHECKED.append(1)
            return got

    return Checking


_CHECKED: list[int] = []  # one entry per successor checked
#: Every built-in heuristic, by its registered name (None: the default).
BUILT_IN = sorted(HEURISTICS)


@pytest.fixture
def checking(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[int]]:
    """Make every PLAN call's built-in heuristic (default or named) check itself; yield the tally of checks."""
    real = planner_module.make_heuristic

    def make(factory: HeuristicFactory | str | None, inputs: HeuristicInputs) -> Any:
        if factory is None:
            return _checking(GoalRegressionHeuristic)(inputs)
        if isinstance(factory, str):
            return _checking(HEURISTICS[factory])(inputs)
        return real(factory, inputs)

    monkeypatch.setattr(planner_module, "make_heuristic", make)
    _CHECKED.clear()
    yield _CHECKED


@pytest.mark.parametrize("heuristic", [None, "count_false", "h_add"])
@pytest.mark.parametrize(("name", "params"), [
    ("cook", {"objects": 6, "cook": 3, "seed": 0}),
    ("cook", {"objects": 6, "cook": 3, "seed": 1}),
    ("cook", {"objects": 8, "cook": 4, "seed": 2}),
    ("wash_all", {}),
    ("pack", {"objects": 4, "seed": 1}),
])
def test_incremental_h_equals_full_h_in_kitchen_runs(checking: list[int], name: str, params: dict[str, int],
                                                     heuristic: str | None) -> None:
    p = problems.make(name, **params)
    r = hpn(KinematicWorld(p.state), p.goal, p.domain(), HPNConfig(planner=PlannerConfig(heuristic=heuristic)))
    assert r.solved, r.failure
    assert len(checking) > 20  # the runs do create successors to check


@pytest.mark.parametrize("heuristic", [None, "count_false", "h_add"])
@pytest.mark.parametrize("name", ["wash", "swap"])
def test_incremental_h_equals_full_h_in_2d_runs(checking: list[int], name: str, heuristic: str | None) -> None:
    p = problems_2d.make(name, seed=0)
    r = hpn(kinematic_2d.KinematicWorld(p.state, kinematic_2d.Faults()), p.goal, p.domain(),
            HPNConfig(planner=PlannerConfig(heuristic=heuristic)))
    assert r.solved, r.failure
    assert len(checking) > 10


@pytest.mark.parametrize("heuristic", [None, "count_false", "h_add"])
def test_incremental_h_equals_full_h_in_flat_search(checking: list[int], heuristic: str | None) -> None:
    """Flat: every operator concrete, so nothing dooms through ``disturbs``; side effects and rules still do."""
    for name, params in (("wash", {"seed": 0}), ("pack", {"objects": 4, "seed": 1}), ("cook", {"objects": 2, "cook": 1})):
        p = problems.make(name, **params)
        config = PlannerConfig(max_expansions=3000, heuristic=heuristic)
        assert plan(p.state, p.goal, p.domain(), Levels(flat=True), config).steps
    assert len(checking) > 500


@pytest.mark.parametrize("heuristic", BUILT_IN)
@settings(max_examples=100, deadline=None)
@given(case=kitchen_cases())
def test_incremental_h_equals_full_h_on_drawn_regressions(case: Case, heuristic: str) -> None:
    r = pre_image(case.goal, case.inst, canonical=True)
    if isinstance(r, Rejected):
        return
    inputs = HeuristicInputs(case.state, Evaluations(case.state), case.domain, Levels(), 1.0)
    h = HEURISTICS[heuristic](inputs)
    parent = SearchNode(case.goal.simplified(), 0.0, 0.0, None, None)
    parent.h = h.h(parent)
    child = SearchNode(r[0], 1.0, 0.0, parent, case.inst, r[1])
    _same_score(h, child, parent)
    # A second generation, from a parent scored incrementally (as most parents are).
    grandchild_goal = pre_image(child.goal, case.inst, canonical=True)
    if not isinstance(grandchild_goal, Rejected):
        _same_score(h, SearchNode(grandchild_goal[0], 2.0, 0.0, child, case.inst), child)


class Blind(Heuristic):
    """h = 0: uniform-cost search."""

    __slots__ = ()

    def estimate(self, node: SearchNode) -> float:
        return 0


def test_a_zero_heuristic_turns_a_star_into_uniform_cost_search() -> None:
    p = problems.make("cook", objects=6, cook=3, seed=0)
    informed = plan(p.state, p.goal, p.domain())
    blind = plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=Blind))
    assert blind.expansions > 2 * informed.expansions  # the user's heuristic is the one used
    assert sum(s.op.op.cost for s in blind.steps) <= sum(s.op.op.cost for s in informed.steps)


def test_the_default_is_the_goal_regression_heuristic() -> None:
    p = problems.make("cook", objects=6, cook=3, seed=0)
    default = plan(p.state, p.goal, p.domain())
    explicit = plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=GoalRegressionHeuristic))
    assert (default.expansions, default.steps) == (explicit.expansions, explicit.steps)


def test_count_false_solves_a_small_problem() -> None:
    p = problems.make("cook", objects=4, cook=2, seed=0)
    world = KinematicWorld(p.state)
    r = hpn(world, p.goal, p.domain(), HPNConfig(planner=PlannerConfig(heuristic=CountFalse)))
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())


def test_count_false_counts_false_fluents() -> None:
    p = problems.make("cook", objects=4, cook=2, seed=0)
    inputs = HeuristicInputs(p.state, Evaluations(p.state), p.domain(), Levels(), 1.0)
    node = SearchNode(p.goal, 0.0, 0.0, None, None)
    assert CountFalse(inputs).h(node) == len(p.goal.false_in(p.state)) > 0


class Raising(Heuristic):
    __slots__ = ()

    def estimate(self, node: SearchNode) -> float:
        raise ZeroDivisionError("oops")


class Wordy(Heuristic):
    __slots__ = ()

    def estimate(self, node: SearchNode) -> float:
        return "far"  # type: ignore[return-value]


class NotANumber(Heuristic):
    __slots__ = ()

    def estimate(self, node: SearchNode) -> float:
        return math.nan


def _no_heuristic(inputs: HeuristicInputs) -> object:
    return object()


def _failing_factory(inputs: HeuristicInputs) -> Heuristic:
    raise KeyError("table")


@pytest.mark.parametrize(("factory", "message"), [
    (Raising, "heuristic 'Raising': h raised ZeroDivisionError: oops"),
    (Wordy, "heuristic 'Wordy': h returned 'far'; expected a number"),
    (NotANumber, "heuristic 'NotANumber': h returned nan; expected a number"),
    (_no_heuristic, "heuristic '_no_heuristic' made <object object"),
    (_failing_factory, "heuristic '_failing_factory': making it raised KeyError"),
])
def test_a_failing_user_heuristic_is_named(factory: Any, message: str) -> None:
    p = problems.make("cook", objects=4, cook=2, seed=0)
    with pytest.raises(InvalidDomain, match="^" + message.replace("(", r"\(").replace(")", r"\)")):
        plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=factory))


def test_a_user_heuristic_failing_on_a_successor_is_named() -> None:
    class LateFailure(CountFalse):
        __slots__ = ()

        def h_child(self, child: SearchNode, parent: SearchNode) -> float:
            raise RuntimeError("no incremental form")

    p = problems.make("cook", objects=4, cook=2, seed=0)
    with pytest.raises(InvalidDomain, match="LateFailure': h_child raised RuntimeError: no incremental form"):
        plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=LateFailure))


def test_an_hpn_error_from_a_user_heuristic_passes_through() -> None:
    """A fluent that cannot be evaluated is already named by :class:`Evaluations`: not wrapped twice."""
    class Refusing(CountFalse):
        __slots__ = ()

        def estimate(self, node: SearchNode) -> float:
            raise HPNError("told you")

    p = problems.make("cook", objects=4, cook=2, seed=0)
    with pytest.raises(HPNError, match="^told you$"):
        plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=Refusing))


@pytest.mark.parametrize("value", [3, ("h_add",), object()])
def test_a_heuristic_that_is_not_callable_is_refused_at_construction(value: Any) -> None:
    with pytest.raises(InvalidConfig, match="PlannerConfig.heuristic must be callable"):
        PlannerConfig(heuristic=value)


def test_a_heuristic_instance_is_refused_naming_its_class() -> None:
    made = GoalRegressionHeuristic(HeuristicInputs(None, Evaluations(None), problems.make("wash").domain(), Levels(), 1.0))
    with pytest.raises(InvalidConfig, match="an instance of GoalRegressionHeuristic, which is bound to one PLAN "
                                            "call's inputs: give its class"):
        PlannerConfig(heuristic=made)


def test_an_unknown_heuristic_name_is_refused_listing_the_known_ones() -> None:
    with pytest.raises(InvalidConfig, match=r"^PlannerConfig.heuristic: unknown heuristic 'hadd'; known: "
                                            r"'regression', 'count_false', 'h_add'$"):
        PlannerConfig(heuristic="hadd")


@pytest.mark.parametrize(("name", "cls"), [("regression", GoalRegressionHeuristic), ("count_false", CountFalse),
                                           ("h_add", RelaxedAdd)])
def test_a_heuristic_by_name_is_the_built_in_one(name: str, cls: type[Heuristic]) -> None:
    p = problems.make("cook", objects=6, cook=3, seed=0)
    inputs = HeuristicInputs(p.state, Evaluations(p.state), p.domain(), Levels(), 1.0)
    assert type(make_heuristic(name, inputs)) is cls  # not wrapped: a built-in is on the hot path
    by_name = plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=name))
    by_class = plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=cls))
    assert (by_name.expansions, by_name.steps) == (by_class.expansions, by_class.steps)


def test_only_user_heuristics_are_wrapped() -> None:
    p = problems.make("wash")
    inputs = HeuristicInputs(p.state, Evaluations(p.state), p.domain(), Levels(), 1.0)
    assert type(make_heuristic(None, inputs)) is GoalRegressionHeuristic  # the hot path has no extra layer
    assert not isinstance(make_heuristic(CountFalse, inputs), CountFalse)


def test_heuristic_without_estimate_says_so() -> None:
    p = problems.make("wash")
    inputs = HeuristicInputs(p.state, Evaluations(p.state), p.domain(), Levels(), 1.0)
    with pytest.raises(NotImplementedError, match="Heuristic must define estimate"):
        Heuristic(inputs).h(SearchNode(p.goal, 0.0, 0.0, None, None))
