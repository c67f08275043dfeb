"""Fluents: geometric inference from DESIGN §2, and its properties under Hypothesis."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from hpn import ClearX, Goal, In, Interval, Obj, ObjLoc, Overlaps
from hpn.state import ObjectState, State
from tests.strategies import REGIONS, fluents_for, states

STOVE = Interval(3.0, 4.0, "stove")
A, B = Obj("a", 0.5), Obj("b", 0.5)


def test_design_examples() -> None:
    assert ObjLoc(A, 3.2).entails(In(A, STOVE))
    assert ObjLoc(A, 3.0).contradicts(ObjLoc(A, 5.0))
    assert ObjLoc(A, 3.0).contradicts(ObjLoc(B, 3.1))
    assert ObjLoc(A, 3.0).contradicts(ClearX(Interval(3.2, 4.0), frozenset()))
    assert not ObjLoc(A, 3.0).contradicts(ClearX(Interval(3.2, 4.0), {"a"}))
    assert not ObjLoc(A, 1.0).contradicts(ObjLoc(B, 1.5))  # touching is fine
    assert In(A, STOVE).contradicts(Overlaps(A, STOVE, False))
    assert ClearX(STOVE, frozenset()).entails(Overlaps(A, Interval(3.2, 3.5), False))
    assert In(Obj("big", 1.5), STOVE).contradicts(In(Obj("big", 1.5), STOVE)) is False


def test_in_contradicts_other_object_that_fills_region() -> None:
    tight = Interval(0.0, 0.9, "shelf")
    assert In(A, tight).contradicts(In(B, tight))
    roomy = Interval(0.0, 1.0, "shelf")
    assert not In(A, roomy).contradicts(In(B, roomy))


def test_goal_canonical_form() -> None:
    g1 = Goal.of(ObjLoc(A, 0.1 + 0.2), In(B, STOVE))
    g2 = Goal.of(In(B, STOVE), ObjLoc(A, 0.3))
    assert g1 == g2 and hash(g1) == hash(g2)
    assert list(g1) == list(g2)
    assert ObjLoc(A, -0.0) == ObjLoc(A, 0.0) and repr(ObjLoc(A, -0.0)) == "ObjLoc(a, 0)"


@st.composite
def state_and_two(draw: st.DrawFn) -> tuple[State, object, object]:
    s = draw(states())
    return s, draw(fluents_for(s)), draw(fluents_for(s))


@settings(max_examples=400, deadline=None)
@given(state_and_two())
def test_contradicts_is_symmetric(case: tuple) -> None:
    _, f, g = case
    assert f.contradicts(g) == g.contradicts(f)


@settings(max_examples=400, deadline=None)
@given(state_and_two())
def test_entails_agrees_with_holds(case: tuple) -> None:
    s, f, g = case
    if f.holds(s) and f.entails(g):
        assert g.holds(s), f"{f} holds and entails {g}, but {g} is false"


@settings(max_examples=400, deadline=None)
@given(state_and_two())
def test_contradicting_fluents_never_hold_together(case: tuple) -> None:
    s, f, g = case
    if f.contradicts(g):
        assert not (f.holds(s) and g.holds(s)), f"{f} and {g} contradict but both hold"


@settings(max_examples=200, deadline=None)
@given(states(min_objects=2))
def test_fluents_read_from_state_hold_and_entail(s: State) -> None:
    for o in s.objects:
        loc = ObjLoc(o.obj, o.x)
        assert loc.holds(s)
        for r in REGIONS:
            assert In(o.obj, r).holds(s) == r.contains(o.x, o.hi, tol=1e-3 + 1e-9)
            if loc.entails(In(o.obj, r)):
                assert In(o.obj, r).holds(s)
        others = frozenset(p.name for p in s.objects if p.name != o.name)
        assert ClearX(Interval(o.x, o.hi), others).holds(s) is False or o.width <= 1e-3


def test_clearx_counts_each_offender() -> None:
    s = State(Interval(0, 10), REGIONS, (ObjectState("a", 1.0, 0.5), ObjectState("b", 2.0, 0.5)))
    assert ClearX(Interval(0.0, 3.0)).violations(s) == 2
    assert ClearX(Interval(0.0, 3.0), {"a"}).violations(s) == 1
