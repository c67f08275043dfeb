"""Properties of the shared placement fluents on the plane (the line's are in test_fluents.py).

The same classes serve both geometries, so these are the same properties on
the second space: contradiction is symmetric; if f entails g, g holds in every
state where f holds; if f contradicts g, no valid state (boxes overlapping by
at most the perception tolerance) satisfies both; and regression through a
pick-and-place is sound (if the regressed fluent holds before the move, the
fluent holds after it; "achieved" means it holds after it whatever came
before). States are built at the edges of the tolerances, where the rules
switch: poses TOL off a fluent's pose, boxes CLEAR into a span, placements at
the corners of a region.
"""

from __future__ import annotations

import itertools

import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from hpn.fluents.base import Fluent
from hpn.fluents.placement import PICKPLACE_REGRESSORS, ClearX, In, ObjLoc, Overlaps
from hpn.geometry.plane import PLANE, Area, Box, sweep
from hpn.numbers import CLEAR, EPS, SEP, TOL, snap
from hpn.operators.base import REJECT, Bindings
from hpn.world.kitchen_2d.state import FloorPlan, Thing
from tests.kitchen_2d.carrier import State  # the carrier (these tests pin its behaviour)
from tests.strategies import assert_inference_sound

PLAN = FloorPlan(Area.rect(0, 0, 4, 3, "floor"), (), (
    Area.rect(0.2, 0.2, 1.4, 1.0, "table"),
    Area.rect(1.0, 0.6, 1.8, 1.4, "sink"),
    Area(shapely.Polygon([(2.0, 0.2), (3.8, 0.2), (3.8, 2.8), (3.0, 2.8), (3.0, 1.0), (2.0, 1.0)]), "ell"),
))
REGIONS = PLAN.regions
_EDGES = (0.0, EPS, TOL, SEP, CLEAR, CLEAR + TOL, CLEAR + TOL + 2e-6, 2 * CLEAR, 0.05)

size = st.integers(14, 24).map(lambda i: snap(i * 0.025))
coord_x = st.integers(8, 152).map(lambda i: snap(i * 0.025))
coord_y = st.integers(8, 112).map(lambda i: snap(i * 0.025))
edge = st.sampled_from(sorted({s * e for e in _EDGES for s in (1.0, -1.0)}))


@st.composite
def boxes(draw: st.DrawFn) -> tuple[Box, Box]:
    return Box("a", draw(size), draw(size)), Box("b", draw(size), draw(size))


@st.composite
def spans(draw: st.DrawFn, obj: Box) -> Area:
    """A region, a random box, or a sweep; often near where ``obj`` would rest."""
    kind = draw(st.sampled_from(("region", "rect", "sweep")))
    if kind == "region":
        return draw(st.sampled_from(REGIONS))
    x, y = draw(coord_x), draw(coord_y)
    if kind == "rect":
        w, h = draw(st.integers(4, 40)) * 0.025, draw(st.integers(4, 40)) * 0.025
        return Area.rect(x, y, snap(x + w), snap(y + h))
    return sweep(obj.w, obj.h, [(x, y), (draw(coord_x), draw(coord_y))])


@st.composite
def fluents(draw: st.DrawFn, a: Box, b: Box) -> Fluent:
    o = draw(st.sampled_from((a, a, b)))
    kind = draw(st.sampled_from(("ObjLoc", "In", "Overlaps", "ClearX")))
    if kind == "ObjLoc":
        return ObjLoc(o, (draw(coord_x), draw(coord_y)))
    if kind == "In":
        return In(o, draw(st.sampled_from(REGIONS)))
    if kind == "Overlaps":
        return Overlaps(o, draw(spans(o)), draw(st.booleans()))
    ex = draw(st.sampled_from((frozenset(), frozenset({"a"}), frozenset({"b"}))))
    return ClearX(draw(spans(o)), ex)


def _grow(area: Area, d: float) -> Area:
    x0, y0, x1, y1 = area.bounds
    if x1 - x0 <= -2 * d + 0.01 or y1 - y0 <= -2 * d + 0.01:
        d = 0.0
    return Area.rect(x0 - d, y0 - d, x1 + d, y1 + d)


def _around(f: ObjLoc, d: float) -> Area:
    x0, y0, x1, y1 = f.footprint
    return Area.rect(x0 - d, y0 - d, x1 + d, y1 + d)


@st.composite
def weaker_pairs(draw: st.DrawFn) -> tuple[Box, Box, Fluent, Fluent]:
    """Two fluents, the second usually a weaker or nearby form of the first, at a tolerance edge
    (``d``: grown by a tolerance, or shrunk by one, so entailment switches right there)."""
    a, b = draw(boxes())
    f = draw(fluents(a, b))
    d = draw(edge)
    other = b if getattr(f, "obj", a) == a else a
    how = draw(st.sampled_from(("free", "weaker", "weaker", "near")))
    if how == "free":
        return a, b, f, draw(fluents(a, b))
    if isinstance(f, ObjLoc):
        o, (x, y) = f.obj, f.loc
        cands = [In(o, _around(f, d)), Overlaps(o, _around(f, d - 0.05), True),
                 Overlaps(o, Area.rect(x + o.w / 2 + d, y - 0.2, x + o.w / 2 + d + 0.3, y + 0.2), False),
                 ClearX(_around(f, d), frozenset({o.name})), ObjLoc(o, (x + d, y - d)),
                 ObjLoc(other, (x + (o.w + other.w) / 2 + d, y)), In(other, _around(f, 0.3 + d)),
                 ClearX(Area.rect(x + o.w / 2 + d, y - 0.2, x + o.w / 2 + d + 0.3, y + 0.2), frozenset())]
        # strips entering the footprint from one side by about the contact tolerance
        fx0, fy0, fx1, fy1 = f.footprint
        c = draw(st.sampled_from((CLEAR, CLEAR + TOL, CLEAR + TOL + 2 * EPS, TOL, 2 * CLEAR))) + d
        strip = draw(st.sampled_from((Area.rect(fx1 - c, y - 0.5, fx1 - c + 0.3, y + 0.5),
                                      Area.rect(fx0 + c - 0.3, y - 0.5, fx0 + c, y + 0.5),
                                      Area.rect(x - 0.5, fy1 - c, x + 0.5, fy1 - c + 0.3))))
        cands += [Overlaps(o, strip, True), Overlaps(o, strip, False), ClearX(strip, frozenset())]
        # a region beside the footprint just wide (or not quite wide) enough for the other box
        hh = max(o.h, other.h) / 2 + 0.05
        cands.append(In(other, Area.rect(fx0, y - hh, fx1 + other.w + d + 2 * TOL, y + hh)))
    elif isinstance(f, In):
        o, r = f.obj, f.region
        cands = [In(o, _grow(r, d)), Overlaps(o, _grow(r, d), True), Overlaps(o, _grow(r, d), False),
                 In(other, r), ClearX(_grow(r, d), frozenset()),
                 Overlaps(o, Area.rect(r.bounds[2] + d, r.bounds[1], r.bounds[2] + d + 0.4, r.bounds[3]), False)]
        rx0, ry0, rx1, ry1 = r.bounds
        inner = draw(st.sampled_from((0.1, 0.02, CLEAR + TOL))) + d
        edge_span = draw(st.sampled_from((Area.rect(rx1 - inner, ry0, rx1 + 0.3, ry1),
                                          Area.rect(rx0 - 0.3, ry0, rx0 + inner, ry1),
                                          Area.rect(rx0, ry1 - inner, rx1, ry1 + 0.3))))
        cands += [Overlaps(o, edge_span, False), Overlaps(o, edge_span, True), ClearX(edge_span, frozenset())]
        if how == "near":  # shifted so that the placements of o in the two just meet (or just miss)
            x0, y0, x1, y1 = r.bounds
            shift = max(x1 - x0 - o.w, 0.0) + d
            cands.append(In(draw(st.sampled_from((o, other))), Area.rect(x0 + shift, y0 + d, x1 + shift, y1 + d)))
    elif isinstance(f, Overlaps):
        o, sp = f.obj, f.span
        cands = [Overlaps(o, _grow(sp, d), f.value), Overlaps(o, _grow(sp, -abs(d)), f.value),
                 ClearX(_grow(sp, d), frozenset()), In(o, _grow(sp, d))]
    else:
        sp = f.span
        cands = [ClearX(_grow(sp, d), f.excluded), ClearX(_grow(sp, -abs(d)), f.excluded | {"a"}),
                 Overlaps(draw(st.sampled_from((a, b))), _grow(sp, -abs(d)), draw(st.booleans())),
                 In(draw(st.sampled_from((a, b))), draw(st.sampled_from(REGIONS)))]
    return a, b, f, draw(st.sampled_from(cands))


@st.composite
def nearby_pairs(draw: st.DrawFn) -> tuple[Box, Box, Fluent, Fluent]:
    """Two fluents, the second often derived from the first at a tolerance edge (nearby places and areas)."""
    a, b = draw(boxes())
    f = draw(fluents(a, b))
    how = draw(st.sampled_from(("free", "near", "near")))
    dx, dy = draw(edge), draw(edge)
    if how == "free":
        g = draw(fluents(a, b))
    elif isinstance(f, (In, Overlaps, ClearX)):
        span = f.region if isinstance(f, In) else f.span
        x0, y0, x1, y1 = span.bounds
        o = draw(st.sampled_from((getattr(f, "obj", a), a, b)))
        if draw(st.booleans()):
            area = Area.rect(x0 - dx, y0 - dy, x1 + abs(dx), y1 + abs(dy))  # nested, at an edge
        else:
            # shifted so that the placements of o in the two just meet (or just miss)
            shift = max(x1 - x0 - o.w, 0.0) + dx
            area = Area.rect(x0 + shift, y0 + dy, x1 + shift, y1 + dy)
        other = b if o == a else a
        pose = draw(st.sampled_from(((x0 + other.w / 2 + dx, y0 + other.h / 2 + dy),
                                     (x1 - other.w / 2 + dx, (y0 + y1) / 2),
                                     ((x0 + x1) / 2 + dx, y1 - other.h / 2 + dy))))
        g = draw(st.sampled_from((In(o, area), Overlaps(o, area, True), Overlaps(o, area, False),
                                  ClearX(area, frozenset()), ObjLoc(other, pose), ObjLoc(o, pose))))
    else:
        x, y = f.loc
        o = draw(st.sampled_from((f.obj, f.obj, a, b)))
        fw, fh = f.obj.w / 2, f.obj.h / 2
        choice = draw(st.sampled_from(("pose", "span", "clear", "in")))
        if choice == "pose":
            g = ObjLoc(o, (x + dx, y + dy))
        elif choice == "in":
            g = In(o, Area.rect(x - fw + dx, y - fh + dy, x + fw + abs(dx) + 0.01, y + fh + abs(dy) + 0.01))
        else:
            span = Area.rect(x + fw + dx - 0.3, y - fh + dy, x + fw + dx, y + fh + dy)
            g = Overlaps(o, span, draw(st.booleans())) if choice == "span" else ClearX(span, frozenset())
    return a, b, f, g


#: Both kinds of pairs: the inference rules are exercised where entailment and contradiction switch.
related_pairs = lambda: st.one_of(weaker_pairs(), nearby_pairs())  # noqa: E731


def _poses_for(f: Fluent, obj: Box) -> list[tuple[float, float]]:
    """Poses of ``obj`` at the edges of ``f``'s geometry."""
    hw, hh = obj.w / 2, obj.h / 2
    out: list[tuple[float, float]] = []
    if isinstance(f, ObjLoc):
        x, y = f.loc
        if f.obj == obj:
            out += [(x + i * TOL, y + j * TOL) for i in (-1, 0, 1) for j in (-1, 0, 1)]
        else:
            fw, fh = f.obj.w / 2, f.obj.h / 2
            for d in (0.0, TOL, CLEAR):
                out += [(x + fw + hw - d, y), (x - fw - hw + d, y), (x, y + fh + hh - d), (x, y - fh - hh + d)]
        return out
    span = f.region if isinstance(f, In) else f.span
    x0, y0, x1, y1 = span.bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    if isinstance(f, In) and f.obj == obj:
        for d in (0.0, TOL):
            for px, py in itertools.product((x0 + hw - d, cx, x1 - hw + d), (y0 + hh - d, cy, y1 - hh + d)):
                out.append((px, py))
        return out
    for d in (0.0, CLEAR, CLEAR + TOL, 0.05):
        out += [(x0 - hw + d, cy), (x1 + hw - d, cy), (cx, y0 - hh + d), (cx, y1 + hh - d), (cx, cy)]
    return out


def witnesses(a: Box, b: Box, f: Fluent, g: Fluent, base: tuple[tuple[float, float], tuple[float, float]]) -> list[State]:
    """Valid states (no two boxes overlapping by more than TOL) with the boxes at edge poses of f and g."""
    pa = [base[0], *_poses_for(f, a), *_poses_for(g, a)]
    pb = [base[1], *_poses_for(f, b), *_poses_for(g, b)]
    out = []
    for qa, qb in itertools.product(pa[:40], pb[:12]):
        ta, tb = Thing("a", qa[0], qa[1], a.w, a.h), Thing("b", qb[0], qb[1], b.w, b.h)
        if PLANE.footprints_overlap(ta.rect, tb.rect, TOL):
            continue
        out.append(State(PLAN, (ta, tb), (0.5, 2.5)))
    return out


@settings(max_examples=300, deadline=None)
@given(related_pairs(), st.tuples(coord_x, coord_y), st.tuples(coord_x, coord_y))
def test_plane_inference_agrees_with_holds(case: tuple, qa: tuple, qb: tuple) -> None:
    a, b, f, g = case
    assert_inference_sound(f, g, lambda: witnesses(a, b, f, g, (qa, qb)))


def test_the_pair_strategy_finds_entailments_and_contradictions() -> None:
    seen = {"entails": 0, "contradicts": 0}

    @settings(max_examples=300, deadline=None, database=None, derandomize=True)
    @given(related_pairs())
    def collect(case: tuple) -> None:
        _, _, f, g = case
        seen["entails"] += f != g and f.entails(g)
        seen["contradicts"] += f.contradicts(g)

    collect()
    assert seen["entails"] >= 10 and seen["contradicts"] >= 40, seen


@settings(max_examples=200, deadline=None)
@given(boxes(), st.tuples(coord_x, coord_y), st.tuples(coord_x, coord_y), st.tuples(coord_x, coord_y),
       st.data())
def test_regression_through_a_pick_and_place_is_sound(bx: tuple[Box, Box], qa: tuple, qb: tuple, loc: tuple,
                                                       data: st.DataObject) -> None:
    a, b = bx
    ta, tb = Thing("a", *qa, a.w, a.h), Thing("b", *qb, b.w, b.h)
    if PLANE.footprints_overlap(ta.rect, tb.rect, TOL):
        return
    before = State(PLAN, (ta, tb), (0.5, 2.5))
    o = data.draw(st.sampled_from((a, b)))
    moved = (ta if o == a else tb).at(loc)
    other = tb if o == a else ta
    if PLANE.footprints_overlap(moved.rect, other.rect, TOL):
        return  # the move would end in an invalid state (the world refuses it)
    after = before.with_object(moved)
    # Goal fluents about the moved box, the other one, its new place's neighbourhood, the path.
    extra = [ObjLoc(o, loc), In(o, data.draw(st.sampled_from(REGIONS))),
             Overlaps(o, sweep(o.w, o.h, [qa if o == a else qb, loc]), data.draw(st.booleans())),
             ClearX(Area.rect(loc[0] - 0.3, loc[1] - 0.3, loc[0] + 0.3, loc[1] + 0.3),
                    data.draw(st.sampled_from((frozenset(), frozenset({"b"}), frozenset({"a"})))))]
    g = data.draw(st.one_of(fluents(a, b), st.sampled_from(extra)))
    rule = PICKPLACE_REGRESSORS[type(g)]
    r = rule(Bindings.of(obj=o, loc=loc), g)
    if r is REJECT:
        return
    if r is None:
        assert g.holds(after), f"{g} is said achieved by moving {o} to {loc} but fails after it"
    elif r.holds(before):
        assert g.holds(after), f"{g} regresses to {r}, which holds before moving {o} to {loc}, but {g} fails after"


# ------------------------------------------------------------------ each rule at the edge where it switches

A, B = Box("a", 0.4, 0.4), Box("b", 0.4, 0.4)


def _at(qa: tuple[float, float], qb: tuple[float, float] = (3.5, 2.5)) -> State:
    return State(PLAN, (Thing("a", *qa, 0.4, 0.4), Thing("b", *qb, 0.4, 0.4)), (0.5, 2.5))


def _agree(f: Fluent, g: Fluent, s: State) -> None:
    """In ``s`` both f and g hold: so f must not contradict g (and the example is a real one)."""
    assert f.holds(s) and g.holds(s), (f.holds(s), g.holds(s))
    assert not f.contradicts(g) and not g.contradicts(f), (f, g)


def test_two_poses_within_both_tolerances_agree() -> None:
    s = _at((1.0 + TOL, 1.0 + TOL))
    _agree(ObjLoc(A, (1.0, 1.0)), ObjLoc(A, (1.0 + 2 * TOL, 1.0 + 2 * TOL)), s)
    assert ObjLoc(A, (1.0, 1.0)).contradicts(ObjLoc(A, (1.0 + 2 * TOL + 1e-6, 1.0)))


def test_two_regions_whose_placements_meet_agree() -> None:
    r1 = Area.rect(0.0, 0.0, 1.0, 0.5)
    r2 = Area.rect(0.6 + 2 * TOL, 0.0, 1.6, 0.5)  # exact placements 0.2..0.8 and 0.8 + 2 TOL..1.4
    s = _at((0.8 + TOL, 0.25))
    _agree(In(A, r1), In(A, r2), s)
    assert In(A, r1).contradicts(In(A, Area.rect(0.6 + 2 * TOL + 1e-5, 0.0, 1.6, 0.5)))


def test_a_box_beside_another_in_a_region_just_wide_enough_agrees() -> None:
    room = Area.rect(0.5, 0.5, 1.3, 0.95)  # room for two 0.4 boxes side by side, exactly
    s = _at((0.7, 0.7), (1.1, 0.7))
    _agree(ObjLoc(A, (0.7, 0.7)), In(B, room), s)
    _agree(In(A, room), In(B, room), s)
    beside = Area.rect(0.9, 0.5, 1.35, 0.95)  # wholly right of a: b fits there beside it
    _agree(ObjLoc(A, (0.7, 0.7)), In(B, beside), s)
    _agree(ObjLoc(B, (1.1, 0.7)), In(A, Area.rect(0.45, 0.5, 0.9, 0.95)), s)  # and the mirror image
    tight = Area.rect(0.5, 0.5, 1.25, 0.95)  # 5 cm short: the boxes would overlap by more than CLEAR
    assert ObjLoc(A, (0.7, 0.7)).contradicts(In(B, tight)) and In(A, tight).contradicts(In(B, tight))


def test_a_region_does_not_promise_to_keep_out_of_a_span_at_its_edge() -> None:
    r = Area.rect(0.2, 0.2, 1.4, 1.0)
    span = Area.rect(1.3, 0.2, 1.7, 1.0)  # enters r by 0.1 at its right edge
    s = _at((1.2, 0.6))  # in r, and over the span by 0.1
    assert In(A, r).holds(s) and Overlaps(A, span, True).holds(s)
    assert not In(A, r).entails(Overlaps(A, span, False))
    assert not In(A, r).contradicts(Overlaps(A, span, True))
    # beyond where a box that is in r within the pose tolerance can reach: kept out, for sure
    assert In(A, r).entails(Overlaps(A, Area.rect(1.4 + TOL + 1e-6, 0.2, 1.7, 1.0), False))


def test_a_region_covering_every_centre_is_always_overlapped() -> None:
    r = Area.rect(0.2, 0.2, 1.4, 1.0)
    assert In(A, r).entails(Overlaps(A, Area.rect(0.3, 0.3, 1.3, 0.9), True))  # covers every centre
    s = _at((0.4 + TOL, 0.4))  # a corner placement: the box barely reaches into this span
    span = Area.rect(0.62, 0.3, 1.3, 0.9)
    assert In(A, r).holds(s) and not Overlaps(A, span, True).holds(s)
    assert not In(A, r).entails(Overlaps(A, span, True))


def test_overlap_is_a_depth_with_the_tolerances_of_holds() -> None:
    f = ObjLoc(A, (1.0, 1.0))  # footprint 0.8..1.2
    for side in (1, -1):  # a strip entering the footprint from the right, then from the left
        for depth, entailed in ((CLEAR + TOL / 2, False), (CLEAR + TOL + 1e-6, True)):
            edge = 1.0 + side * 0.2
            strip = Area.rect(edge - depth, 0.5, 1.6, 1.5) if side > 0 else Area.rect(0.4, 0.5, edge + depth, 1.5)
            assert f.entails(Overlaps(A, strip, True)) == entailed, (side, depth)
            s = _at((1.0 - side * TOL, 1.0))  # f holds, the box TOL further from the strip
            assert f.holds(s)
            # where the rule promised the overlap it holds; where it did not, it indeed fails here
            assert Overlaps(A, strip, True).holds(s) == entailed, (side, depth)


def test_a_placement_tol_outside_the_exact_ones_still_counts_as_in() -> None:
    r = Area.rect(0.2, 0.2, 1.4, 1.0)
    s = _at((1.2 + TOL, 0.6))  # TOL beyond the last exact placement
    near = Area.rect(1.2 + 2 * TOL - 0.2, 0.2, 2.0, 1.0)  # its exact placements start 2 TOL on
    _agree(In(A, r), In(A, near), s)
    # an area is kept to within EPS of what it was given: 1e-7 further on, the two cannot both hold
    further = Area.rect(1.2 + 2 * TOL - 0.2 + 1e-7, 0.2, 2.0, 1.0)
    assert not In(A, further).holds(s) and In(A, r).contradicts(In(A, further))
