"""Fluents: geometric inference (entails, contradicts, holds), and its properties under Hypothesis."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hpn import ClearX, Fluent, Goal, In, Interval, ObjLoc, Overlaps
from hpn.checks import _place
from hpn.fluents.kitchen_1d import OrderingChecker
from hpn.numbers import CLEAR, TOL, snap
from hpn.world.kitchen_1d.state import Obj, ObjectState, State
from tests.strategies import (
    COUNTER,
    KINDS,
    REGIONS,
    fluents_for,
    mentions,
    offset,
    related_pairs,
    states,
    subsets,
    witnesses,
)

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


def check_symmetric(s: State, f: Fluent, g: Fluent) -> None:
    assert f.contradicts(g) == g.contradicts(f), (f, g)


def check_entails(s: State, f: Fluent, g: Fluent) -> None:
    """If f entails g, g holds wherever f does: in the drawn state and at the edges of f's tolerance."""
    if not f.entails(g):
        return
    for w in witnesses(f, s):
        if mentions(g, w):
            assert g.holds(w), f"{f} holds and entails {g}, but {g} is false in {w.objects}"


def check_contradicts(s: State, f: Fluent, g: Fluent) -> None:
    """If f and g contradict, no layout satisfies both: not the drawn one, nor one at the edge of either."""
    if not f.contradicts(g):
        return
    for a, b in ((f, g), (g, f)):
        for w in witnesses(a, s):
            if mentions(b, w):
                assert not b.holds(w), f"{f} and {g} contradict but both hold in {w.objects}"


PAIRS = [(a, b) for a in KINDS for b in KINDS]


@pytest.mark.parametrize("kinds", PAIRS, ids=[f"{a}-{b}" for a, b in PAIRS])
def test_inference_agrees_with_holds(kinds: tuple[str, str]) -> None:
    """For every pair of fluent kinds: contradiction is symmetric, entailment and contradiction agree with holds."""

    @settings(max_examples=60, deadline=None)
    @given(related_pairs(kinds))
    def check(case: tuple) -> None:
        s, f, g = case
        check_symmetric(s, f, g)
        check_entails(s, f, g)
        check_contradicts(s, f, g)

    check()


def test_the_pair_strategy_makes_related_pairs() -> None:
    """The pairs are about the same object / nearby spans, and often entail or contradict (not f == g),
    with layouts at the edges of the first fluent's tolerance to check them on."""
    seen: dict[str, int] = {}

    @settings(max_examples=300, deadline=None, database=None, derandomize=True)
    @given(related_pairs())
    def collect(case: tuple) -> None:
        s, f, g = case
        for key, hit in (("distinct", f != g), ("entails", f != g and f.entails(g) and len(witnesses(f, s)) >= 2),
                         ("contradicts", f.contradicts(g) and len(witnesses(f, s)) >= 2),
                         ("same object", getattr(f, "obj", None) is not None and getattr(f, "obj", 0) == getattr(g, "obj", 1))):
            seen[key] = seen.get(key, 0) + bool(hit)

    collect()
    assert seen["distinct"] >= 240 and seen["same object"] >= 120, seen
    assert seen["entails"] >= 30 and seen["contradicts"] >= 30, seen


def test_overlaps_and_not_overlaps_never_both_hold() -> None:
    s = State(Interval(0.0, 10.0), REGIONS, (ObjectState("a", 4.904, 0.2),))
    a = s["a"].obj
    span = Interval(4.9, 4.908)  # 4.908 - 4.9 is a hair above CLEAR in floating point
    f = Overlaps(a, span, True)
    for g in (Overlaps(a, span, False), ClearX(span)):
        assert f.contradicts(g)
        assert not (f.holds(s) and g.holds(s)), g


@pytest.mark.parametrize("which", ["ObjLoc/ObjLoc", "In/In", "ObjLoc/In"])
def test_fluents_that_both_hold_are_not_called_contradictory(which: str) -> None:
    x = 3.2
    s = State(Interval(0.0, 10.0), REGIONS, (ObjectState("a", x, 0.2),))
    a = s["a"].obj
    right, left = Interval(x + TOL, x + TOL + 0.2), Interval(x - TOL - 0.5, x - TOL + 0.2)
    f, g = {"ObjLoc/ObjLoc": (ObjLoc(a, x + TOL), ObjLoc(a, x - TOL)),
            "In/In": (In(a, right), In(a, left)),
            "ObjLoc/In": (ObjLoc(a, x + TOL), In(a, left))}[which]
    assert f.holds(s) and g.holds(s)
    assert not f.contradicts(g)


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


# ------------------------------------------------------------------ the ordering check's fast sweep
@st.composite
def _ordering_goals(draw: st.DrawFn) -> tuple[State, list[Fluent]]:
    """A state and geometric fluents, with ``ClearX`` and ``¬Overlaps`` spans placed at tolerance-sized
    distances from where the leftmost packing puts the objects (the edges of the fast path's
    "far from it" test)."""
    s = draw(states(1, 6))
    fl = draw(st.lists(fluents_for(s), max_size=6))
    x, packed = COUNTER.lo, []
    for i, o in enumerate(s.in_counter_order()):
        packed.append((x, o))
        x += o.width - (CLEAR if i else 0.0)
    for _ in range(draw(st.integers(0, 3))):
        x0, o = draw(st.sampled_from(packed))
        e = draw(offset)
        if draw(st.booleans()):  # the removed interval starts near x0: span.lo = x0 + w - CLEAR + e
            lo = snap(x0 + o.width - CLEAR + e)
            span = Interval(lo, lo + draw(st.sampled_from((0.1, 0.5, 2.0))))
        else:  # it ends near x0: span.hi = x0 + CLEAR + e
            hi = snap(x0 + CLEAR + e)
            span = Interval(hi - draw(st.sampled_from((0.1, 0.5, 2.0))), hi)
        if draw(st.booleans()):
            fl.append(ClearX(span, draw(subsets(s.names))))
        else:  # the same edge, for one object: its own removed interval
            fl.append(Overlaps(draw(st.sampled_from([p.obj for p in s.objects])), span, False))
    return s, fl


@settings(max_examples=400, deadline=None)
@given(_ordering_goals())
def test_ordering_fast_sweep_agrees_with_the_exact_one(case: tuple[State, list[Fluent]]) -> None:
    s, fl = case
    check = OrderingChecker.of(s.counter, [(o.name, o.width) for o in s.in_counter_order()])
    per_obj: dict[str, list[Fluent]] = {}
    clears = []
    for f in fl:
        if isinstance(f, ClearX):
            clears.append(f)
        elif isinstance(f, (ObjLoc, In, Overlaps)):
            per_obj.setdefault(f.obj.name, []).append(f)
    fast: list[float] = []
    feasible = check._feasible(per_obj, clears, fast)
    assert feasible == (check._explain(per_obj, clears) is None)
    exact, prev_end = [], COUNTER.lo  # the exact sweep, one _place step per object
    for i, o in enumerate(s.in_counter_order()):
        x = _place(o.name, o.width, per_obj.get(o.name, ()), clears, COUNTER, prev_end - (CLEAR if i else 0.0))[0]
        if x is None:
            break
        exact.append(x)
        prev_end = x + o.width
    assert fast == pytest.approx(exact[:len(fast)], abs=1e-12) and (not feasible or len(fast) == len(exact) == len(s.objects))


@settings(max_examples=300, deadline=None)
@given(related_pairs())
def test_contradiction_respects_declared_rivals(case: tuple[State, Fluent, Fluent]) -> None:
    """``Fluent.rivals`` is a promise the planner relies on to skip pairs: check it both ways."""
    from hpn.fluents.base import may_contradict

    _, f, g = case
    for a, b in ((f, g), (g, f)):
        if a._contradicts(b):
            assert type(a).rivals is None or isinstance(b, type(a).rivals)
    if f.contradicts(g):
        assert may_contradict(type(f), type(g))


def test_objloc_entails_overlaps_only_beyond_the_tolerance_window() -> None:
    """Found by the entailment property: an overlap of exactly CLEAR + TOL (plus float noise) at the
    commanded place may be CLEAR at the observed one (off by TOL), where Overlaps is false."""
    a = Obj("a", 0.2)
    at, span = ObjLoc(a, 1.000001), Interval(0.905001, 1.005001)
    s = State(Interval(0.0, 10.0), (), (ObjectState("a", 1.000001 + TOL, 0.2),))
    assert at.holds(s) and not Overlaps(a, span).holds(s)
    assert not at.entails(Overlaps(a, span))
    assert not In(a, Interval(1.000001, 1.200001, "r")).entails(Overlaps(a, span))
