"""The planner's incremental bookkeeping equals what a fresh computation gives.

A pre-image differs from its goal by a few fluents, so the planner derives
its canonical order and its index from the parent's (``Goal.derived``), asks
regression rules only about the subjects an operator declares it touches
(``Operator.touches``), and shares fluent values between the PLAN calls that
see one state (``Evaluations``). Each shortcut is checked here against the
slow way it replaces.
"""

from __future__ import annotations

import dataclasses
import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hpn.fluents.base as fb
from hpn import Bindings, Fluent, Goal, Operator, Pre, fluent_class, plan
from hpn.errors import InvalidConfig, InvalidDomain
from hpn.fluents.base import GoalIndex
from hpn.fluents.kitchen import Clean, ClearX, Cooked, In, ObjLoc, Overlaps
from hpn.geometry.line import Interval
from hpn.numbers import snap
from hpn.planner import Evaluations
from hpn.problems import kitchen_1d as problems
from hpn.regression import Rejected, pre_image
from hpn.world.kitchen_1d.state import Obj
from tests.strategies import REGIONS, Case, kitchen_cases

OBJS = tuple(Obj(n, w) for n, w in (("a", 0.4), ("b", 0.5), ("c", 0.3), ("d", 0.6)))
_span = st.tuples(st.integers(0, 300), st.integers(1, 80)).map(
    lambda t: Interval(snap(t[0] * 0.025), snap(t[0] * 0.025 + t[1] * 0.025)))

fluents = st.one_of(
    st.builds(Clean, st.sampled_from(OBJS)),
    st.builds(Cooked, st.sampled_from(OBJS)),
    st.builds(In, st.sampled_from(OBJS), st.sampled_from(REGIONS)),
    st.builds(ObjLoc, st.sampled_from(OBJS), st.integers(0, 300).map(lambda i: snap(i * 0.025))),
    st.builds(Overlaps, st.sampled_from(OBJS), _span, st.booleans()),
    st.builds(ClearX, _span, st.frozensets(st.sampled_from(tuple(o.name for o in OBJS)), max_size=2)),
)


def _groups(idx: GoalIndex) -> dict[str, object]:
    """Everything an index answers, as plain data (dict order included where it is meaningful)."""
    return {
        "all": idx._all,
        "by_type": list(idx.by_type.items()),
        "by_subject": {k: list(v) for k, v in idx._by_subject.items()},
        "entailing": {k: list(v) for k, v in idx._entailing.items()},
        "entailing_any": list(idx._entailing_any),
        "no_subject": {k: list(v) for k, v in idx._no_subject.items()},
    }


@settings(max_examples=300, deadline=None)
@given(st.lists(fluents, min_size=1, max_size=14, unique=True), st.data())
def test_derived_order_and_index_equal_fresh_ones(pool: list[Fluent], data: st.DataObject) -> None:
    parent = Goal(frozenset(pool))
    parent.index  # the parent was expanded: its order and index exist  # noqa: B018
    kept = frozenset(data.draw(st.sets(st.sampled_from(pool))) if pool else ())
    added = data.draw(st.lists(fluents, max_size=5))
    saved = fb._DERIVE_FROM
    fb._DERIVE_FROM = 0  # always derive, whatever the size
    try:
        child = parent.derived(kept, added)
        fresh = Goal(kept.union(added))
        assert child == fresh and hash(child) == hash(fresh)
        assert tuple(child) == tuple(sorted(fresh.fluents, key=Fluent.sort_key))
        assert _groups(child.index) == _groups(GoalIndex(tuple(fresh)))
        grandchild = child.derived(frozenset(list(child.fluents)[::2]), added[:2])  # derived from a derived one
        assert _groups(grandchild.index) == _groups(GoalIndex(tuple(Goal(grandchild.fluents))))
    finally:
        fb._DERIVE_FROM = saved


@settings(max_examples=300, deadline=None)
@given(kitchen_cases(operator="PickPlace"))
def test_pickplace_touches_changes_no_pre_image(case: Case) -> None:
    """The kitchen's declaration (``pickplace_touches``) is true: pre-images are the same without it."""
    op = case.inst.op
    assert op.touches is not None
    blind = dataclasses.replace(op, touches=None)
    inst = dataclasses.replace(case.inst, op=blind)
    goal = case.goal.simplified()
    for canonical in (False, True):
        a = pre_image(goal, case.inst, canonical=canonical)
        b = pre_image(goal, inst, canonical=canonical)
        if isinstance(a, Rejected) or isinstance(b, Rejected):
            assert isinstance(a, Rejected) and isinstance(b, Rejected)
        else:
            assert a[0] == b[0] and set(a[1]) == set(b[1])
    # And the rules really leave fluents about untouched objects alone.
    touched = op.touched(case.inst.bindings)
    for f in case.goal:
        fn = op.regressors.get(type(f))
        if fn is not None and f.subject is not None and f.subject not in touched:
            assert fn(case.inst.bindings, f) == f


def test_touches_is_checked_at_construction_and_named_when_it_raises() -> None:
    with pytest.raises(InvalidDomain, match="touches must be None or callable"):
        Operator("Op", Clean, touches=3)  # type: ignore[arg-type]
    op = Operator("Op", Clean, touches=lambda b: (b.missing,))
    with pytest.raises(InvalidDomain, match="operator 'Op': touches raised"):
        op.touched(Bindings.of(obj=OBJS[0]))
    assert op.touched(Bindings.of(obj=OBJS[0]), partial=True) is None  # a choose variable: unknown yet
    boom = Operator("Boom", Clean, pre=(Pre(0, lambda b: Cooked(b.obj)),), touches=lambda b: 1 / 0)
    with pytest.raises(InvalidDomain, match="operator 'Boom': touches raised ZeroDivisionError"):
        boom.touched(Bindings.of(obj=OBJS[0]))


def test_plans_are_the_same_with_and_without_touches() -> None:
    """The declaration only spares work: same plan, same expansions."""
    p = problems.make("cook", objects=8, cook=4, seed=1)
    d = p.domain()
    blind = dataclasses.replace(d, operators=tuple(dataclasses.replace(op, touches=None) for op in d.operators))
    a, b = plan(p.state, p.goal, d), plan(p.state, p.goal, blind)
    assert [repr(s.op) for s in a.steps] == [repr(s.op) for s in b.steps]
    assert a.expansions == b.expansions


def test_evaluations_are_shared_and_checked() -> None:
    p = problems.make("wash", seed=0)
    ev = Evaluations(p.state)
    first = plan(p.state, p.goal, p.domain(), evaluations=ev)
    assert all(f in ev.holds for f in p.goal.fluents)  # the call left its values for the next one
    again = plan(p.state, p.goal, p.domain(), evaluations=ev)
    assert [repr(s.op) for s in first.steps] == [repr(s.op) for s in again.steps]
    other = problems.make("wash", seed=1).state
    with pytest.raises(InvalidConfig, match="made for this very state"):
        plan(p.state, p.goal, p.domain(), evaluations=Evaluations(other))
    with pytest.raises(InvalidConfig, match="made for this very state"):
        plan(p.state, p.goal, p.domain(), evaluations={})  # type: ignore[arg-type]


@fluent_class
class Mark(Fluent):
    """A fluent kind whose subject may be None (about no one) or a name."""

    who: str | None

    def holds(self, state: object) -> bool:
        return True

    @property
    def subject(self) -> str | None:
        return self.who


MARKS = tuple(Mark(s) for s in (None, "a", "b", "c"))
SUBJECT_SETS = [frozenset(c) for k in range(4) for c in itertools.combinations(("a", "b", "c", "z"), k)]


def test_a_derived_goal_forgets_its_parent_once_indexed() -> None:
    """The delta is only needed until the order and index exist; kept, it holds every ancestor alive."""
    pool = [Clean(Obj(f"o{i}", 0.1)) for i in range(40)]  # above _DERIVE_FROM: the derived path
    parent = Goal(frozenset(pool))
    parent.index  # noqa: B018
    child = parent.derived(frozenset(pool[1:]), [Cooked(pool[0].obj)])
    assert tuple(child) == tuple(Goal(child.fluents))
    child.index  # noqa: B018
    assert child._delta is None


@settings(max_examples=100, deadline=None)
@given(st.lists(fluents, max_size=10, unique=True), st.sets(st.sampled_from(MARKS), min_size=1))
def test_about_and_subjects_are_a_filter_of_the_goal(pool: list[Fluent], marks: set[Mark]) -> None:
    """``about``/``subjects``: the fluents whose subject is None or in ``subjects`` (``about`` in canonical order)."""
    idx = Goal(frozenset(pool) | marks).index
    for subjects in SUBJECT_SETS:
        near = [f for f in idx._all if f.subject is None or f.subject in subjects]
        for cls in idx.by_type:
            assert idx.about(cls, subjects) == [f for f in near if type(f) is cls], (cls, subjects)
            assert idx.about(cls, None) == idx.by_type[cls]
        assert sorted(idx.subjects(subjects), key=Fluent.sort_key) == near


def test_the_kitchens_abstract_move_is_one_instance() -> None:
    """``Choose(level=1)``: at level 0 a move is "get o to loc" (no start, no route), one instance;
    at level 1 the start (and on the plane the route) candidates appear."""
    from hpn.problems import kitchen_2d as problems_2d

    line, plane = problems.make("wash", seed=0), problems_2d.make("wash", seed=0)
    a, b = line.obj("t0"), next(iter(plane.goal.fluents)).obj
    bx, by = plane.state[b.name].pose
    for p, target in ((line, ObjLoc(a, line.state["t0"].x + 0.3)), (plane, ObjLoc(b, (bx + 0.3, by)))):
        op = p.domain().operator("PickPlace")
        abstract = list(op.instances(target, p.state, Goal.of(target), 0))
        assert len(abstract) == 1 and "l_start" not in dict(abstract[0].bindings.items)
        concrete = list(op.instances(target, p.state, Goal.of(target), 1))
        assert concrete and all("l_start" in dict(i.bindings.items) for i in concrete)
