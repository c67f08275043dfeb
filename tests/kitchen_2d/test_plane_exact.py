"""The plane's geometry is exact on any polygon: convex or not, with holes, in several parts.

Three kinds of check:

* agreement: ``PLANE.inside`` / ``PLANE.overlaps`` and the fluents' ``holds``
  give what shapely's own predicates give on the box shrunk (or grown) by the
  tolerance, except where the answer changes within a few EPS of it;
* soundness of inference on such areas: whenever ``f.entails(g)`` no witness
  state has f true and g false, whenever ``f.contradicts(g)`` none has both;
* fixed cases at every tolerance's edge (not random), on an L, a holed area,
  a two-part area and a triangle.
"""

from __future__ import annotations

import itertools
import warnings
from typing import Any

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.geometry.minkowski import dilate_box, erode_box
from hpn.geometry.plane import PLANE, Area, Box, Placements, sweep
from hpn.numbers import CLEAR, EPS, SEP, TOL, snap
from hpn.world.kitchen_2d.roadmap import _sweep_hits_rect
from hpn.world.kitchen_2d.state import FloorPlan, Thing, check_layout
from tests.kitchen_2d.carrier import State  # the carrier (these tests pin its behaviour)
from tests.strategies import POLYGON_KINDS, area_vertices, assert_inference_sound, plane_boxes_near, plane_polygons

#: The answer may go either way only where it changes within this much of the tolerance asked.
BAND = 4 * EPS
#: A floor under every drawn area (fluents read their own areas, not the plan's).
PLAN = FloorPlan(Area.rect(-2, -2, 5, 5, "floor"))


def _shrink(r: tuple[float, ...], t: float) -> shapely.Polygon:
    return shapely.box(r[0] + t, r[1] + t, r[2] - t, r[3] - t)


def _state(*things: Thing) -> State:
    return State(PLAN, things, (4.5, 4.5))


def _thing(name: str, r: tuple[float, ...]) -> Thing:
    return Thing(name, (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, r[2] - r[0], r[3] - r[1])


def _covered(area: Area, r: tuple[float, ...], t: float) -> bool | None:
    """Shapely's answer to "r lies in the area within t" where it is the same at t - BAND and t + BAND."""
    if min(r[2] - r[0], r[3] - r[1]) <= 2 * (t + BAND):
        return None
    hard, easy = area.geom.covers(_shrink(r, t - BAND)), area.geom.covers(_shrink(r, t + BAND))
    return hard if hard == easy else None


def _met(area: Area, r: tuple[float, ...], t: float) -> bool | None:
    """Shapely's answer to "r overlaps the area by more than t" where the same at t - BAND and t + BAND.

    Touching the box shrunk by t + BAND means the interiors meet once it is shrunk by t only.
    """
    if min(r[2] - r[0], r[3] - r[1]) <= 2 * (t + BAND):
        return None
    deep, shallow = area.geom.intersects(_shrink(r, t + BAND)), area.geom.intersects(_shrink(r, t - BAND))
    return deep if deep == shallow else None


TOLERANCES = (0.0, EPS, TOL, TOL + EPS, SEP, CLEAR, CLEAR + EPS, CLEAR + TOL, 0.05)


@st.composite
def area_and_box(draw: st.DrawFn) -> tuple[Area, tuple[float, float, float, float]]:
    area = draw(plane_polygons())
    return area, draw(plane_boxes_near(area))


# ------------------------------------------------------------------ agreement with shapely

@settings(max_examples=600, deadline=None)
@given(area_and_box(), st.sampled_from(TOLERANCES))
def test_inside_and_overlaps_agree_with_shapely(case: tuple, t: float) -> None:
    area, r = case
    want = _covered(area, r, t)
    if want is not None:
        assert PLANE.inside(area, r, t) == want, (area.geom.wkt, r, t)
    want = _met(area, r, t)
    if want is not None:
        assert PLANE.overlaps(area, r, t) == want, (area.geom.wkt, r, t)


@settings(max_examples=500, deadline=None)
@given(area_and_box())
def test_the_fluents_agree_with_shapely(case: tuple) -> None:
    area, r = case
    thing = _thing("a", r)
    s = _state(thing)
    obj = thing.obj
    inside = _covered(area, thing.rect, TOL)
    if inside is not None:
        assert In(obj, area).holds(s) == inside
    over = _met(area, thing.rect, CLEAR)
    if over is not None:
        assert Overlaps(obj, area, True).holds(s) == over
        assert Overlaps(obj, area, False).holds(s) == (not over)
        assert ClearX(area).holds(s) == (not over)
        assert ClearX(area, frozenset({"a"})).holds(s)


def test_the_agreement_cases_decide_both_ways_on_every_kind() -> None:
    """The drawn boxes are where it matters: both answers occur, on every kind of polygon."""
    seen: dict[tuple[str, str, bool], int] = {}

    def collect(kind: str) -> None:
        @settings(max_examples=150, deadline=None, database=None, derandomize=True)
        @given(plane_polygons(kind).flatmap(lambda a: st.tuples(st.just(a), plane_boxes_near(a))))
        def run(case: tuple) -> None:
            area, r = case
            for what, ask in (("in", _covered(area, r, TOL)), ("over", _met(area, r, CLEAR))):
                if ask is not None:
                    seen[kind, what, ask] = seen.get((kind, what, ask), 0) + 1

        run()

    for kind in POLYGON_KINDS:
        collect(kind)
    missing = [(k, w, v) for k in POLYGON_KINDS for w in ("in", "over") for v in (True, False) if not seen.get((k, w, v))]
    assert not missing, missing


@settings(max_examples=300, deadline=None)
@given(area_and_box(), st.integers(0, 1000), st.integers(0, 1000))
def test_placements_hold_every_centre_where_in_holds(case: tuple, i: int, j: int) -> None:
    """Placements is a superset of the centres at which In holds, tested at the placements' own
    vertices (shifted by the tolerances) and at a point of the region's bounding box."""
    area, r = case
    obj = Box("a", r[2] - r[0], r[3] - r[1])
    p = PLANE.placements(obj, area)
    x0, y0, x1, y1 = area.bounds
    centres = [(x0 + (x1 - x0) * i / 1000, y0 + (y1 - y0) * j / 1000), ((r[0] + r[2]) / 2, (r[1] + r[3]) / 2)]
    exact = erode_box(area.geom, obj.w / 2 - 1e-6, obj.h / 2 - 1e-6)
    for vx, vy in shapely.get_coordinates(exact) if not exact.is_empty else ():
        centres += [(vx + dx, vy + dy) for dx in (-TOL, 0.0, TOL) for dy in (-TOL, 0.0, TOL)]
    for c in centres:
        thing = Thing("a", c[0], c[1], obj.w, obj.h)
        if In(obj, area).holds(_state(thing)):
            assert p is not None, (area.geom.wkt, obj, c)
            assert p.shape.distance(shapely.Point(thing.x, thing.y)) <= EPS, (area.geom.wkt, obj, c)


# ------------------------------------------------------------------ soundness of inference

A, B = Box("a", 0.4, 0.3), Box("b", 0.3, 0.5)


@st.composite
def area_pairs(draw: st.DrawFn) -> tuple[Area, Area]:
    """An area and a second one: another drawn area, or the first grown, shrunk or shifted at a tolerance."""
    a = draw(plane_polygons())
    how = draw(st.sampled_from(("other", "grown", "shrunk", "shifted", "same", "corner")))
    if how == "other":
        return a, draw(plane_polygons())
    if how == "corner":  # a box over one corner of its bounding box: meets part of it
        x0, y0, x1, y1 = a.bounds
        fx, fy = draw(st.sampled_from((0.3, 0.5, 0.7))), draw(st.sampled_from((0.3, 0.5, 0.7)))
        return a, Area.rect(x0 - 0.1, y0 - 0.1, snap(x0 + fx * (x1 - x0)), snap(y0 + fy * (y1 - y0)))
    if how == "same":
        return a, a
    d = draw(st.sampled_from((TOL, SEP, CLEAR, CLEAR + TOL, 0.05, 0.2)))
    if how == "grown":
        return a, Area(dilate_box(a.geom, d, d))
    if how == "shrunk":
        g = erode_box(a.geom, d, d)
        return a, Area(g) if not g.is_empty and g.area > 1e-4 else a
    dx, dy = draw(st.sampled_from((d, -d, 0.0))), draw(st.sampled_from((d, -d, 0.0)))
    return a, Area(shapely.affinity.translate(a.geom, dx, dy))


def _fluent(draw: st.DrawFn, area: Area) -> Fluent:
    o = draw(st.sampled_from((A, A, B)))
    kind = draw(st.sampled_from(("ObjLoc", "In", "In", "Overlaps", "NotOverlaps", "ClearX")))
    if kind == "ObjLoc":
        vx, vy = draw(st.sampled_from(area_vertices(area)))
        sx, sy = draw(st.sampled_from((-1, 0, 1))), draw(st.sampled_from((-1, 0, 1)))
        d = draw(st.sampled_from((0.0, TOL, CLEAR, -TOL, -CLEAR)))
        return ObjLoc(o, (snap(vx + sx * (o.w / 2 + d)), snap(vy + sy * (o.h / 2 + d))))
    if kind == "In":
        return In(o, area)
    if kind in ("Overlaps", "NotOverlaps"):
        return Overlaps(o, area, kind == "Overlaps")
    return ClearX(area, draw(st.sampled_from((frozenset(), frozenset({"a"}), frozenset({"b"})))))


@st.composite
def fluent_pairs(draw: st.DrawFn) -> tuple[Fluent, Fluent]:
    a1, a2 = draw(area_pairs())
    return _fluent(draw, a1), _fluent(draw, a2)


def _centres(f: Fluent, obj: Box) -> list[tuple[float, float]]:
    """Centres of ``obj`` where ``f`` switches: at its pose within the tolerance, at the vertices of
    its area (corner or centre there, at the tolerances), at the vertices of its placements."""
    if isinstance(f, ObjLoc):
        x, y = f.loc
        if f.obj == obj:
            return [(x + i * TOL, y + j * TOL) for i in (-1, 0, 1) for j in (-1, 0, 1)]
        fw, fh = (f.obj.w + obj.w) / 2, (f.obj.h + obj.h) / 2
        return [(x + sx * (fw - d), y + sy * (fh - d)) for d in (0.0, TOL) for sx in (-1, 1) for sy in (-1, 0, 1)]
    area = f.region if isinstance(f, In) else f.span
    out = []
    if isinstance(f, In) and f.obj == obj:
        exact = erode_box(area.geom, obj.w / 2 - 1e-6, obj.h / 2 - 1e-6)
        if not exact.is_empty:
            out += [(x + dx, y + dy) for x, y in shapely.get_coordinates(exact)
                    for dx, dy in ((0.0, 0.0), (TOL, TOL), (-TOL, -TOL), (TOL, -TOL), (-TOL, TOL))]
    for vx, vy in area_vertices(area):
        out.append((vx, vy))
        for d in (0.0, CLEAR, CLEAR + TOL):
            out += [(vx + sx * (obj.w / 2 - d), vy + sy * (obj.h / 2 - d)) for sx in (-1, 1) for sy in (-1, 1)]
    return out


def _witnesses(f: Fluent, g: Fluent, extra: tuple[float, float]) -> list[State]:
    """Valid states (the two boxes overlapping by at most TOL) with the boxes at the switching centres."""
    ca = [extra, *_centres(f, A), *_centres(g, A)]
    cb = [(4.0, 4.0), *_centres(f, B), *_centres(g, B)]
    out = []
    for qa, qb in itertools.product(ca[::max(1, len(ca) // 60)], cb[::max(1, len(cb) // 12)]):
        ta, tb = Thing("a", *qa, A.w, A.h), Thing("b", *qb, B.w, B.h)
        if not PLANE.footprints_overlap(ta.rect, tb.rect, TOL):
            out.append(_state(ta, tb))
    return out


@settings(max_examples=400, deadline=None)
@given(fluent_pairs(), st.tuples(st.integers(0, 60), st.integers(0, 60)))
def test_inference_on_any_polygon_is_sound(pair: tuple[Fluent, Fluent], q: tuple[int, int]) -> None:
    f, g = pair
    assert_inference_sound(f, g, lambda: _witnesses(f, g, (q[0] * 0.05, q[1] * 0.05)))


def test_inference_on_polygons_finds_consequences() -> None:
    """The rules are not vacuous on polygons that are not boxes: they entail and contradict."""
    seen = {"entails": 0, "contradicts": 0}

    @settings(max_examples=400, deadline=None, database=None, derandomize=True)
    @given(fluent_pairs())
    def collect(pair: tuple[Fluent, Fluent]) -> None:
        f, g = pair
        areas = [getattr(x, "region", None) or getattr(x, "span", None) for x in (f, g)]
        if all(a is None or a.is_box for a in areas):
            return
        seen["entails"] += f != g and f.entails(g)
        seen["contradicts"] += f.contradicts(g)

    collect()
    assert seen["entails"] >= 30 and seen["contradicts"] >= 30, seen


# ------------------------------------------------------------------ fixed cases at each tolerance's edge

ELL = Area(shapely.Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]), "ell")
HOLED = Area(shapely.Polygon([(0, 0), (3, 0), (3, 3), (0, 3)], [[(1, 1), (2, 1), (2, 2), (1, 2)]]), "holed")
TWO = Area(shapely.MultiPolygon([shapely.box(0, 0, 1, 1), shapely.box(2, 0, 3, 1)]), "two")
TRIANGLE = Area(shapely.Polygon([(0, 0), (2, 0), (0, 2)]), "triangle")
D = 1e-5  # well above the 1e-6 grid of a state's poses, well below every tolerance
S = Box("s", 0.4, 0.4)


def _box_at(x: float, y: float) -> State:
    return _state(Thing("s", x, y, S.w, S.h))


# (area, centre of S with an edge or corner exactly at the area's boundary, which way is out (dx, dy))
EDGES = [
    (ELL, (0.8, 1.5), (1, 0)),      # the L's inner vertical edge x = 1, box in the upper arm
    (ELL, (1.5, 0.8), (0, 1)),      # its inner horizontal edge y = 1, box in the right arm
    (HOLED, (0.8, 1.5), (1, 0)),    # the hole's left edge x = 1
    (HOLED, (1.5, 2.2), (0, -1)),   # the hole's top edge y = 2
    (TWO, (0.8, 0.5), (1, 0)),      # the first part's right edge
    (TWO, (2.2, 0.5), (-1, 0)),     # the second part's left edge
]


@pytest.mark.parametrize("area,centre,out", EDGES, ids=lambda v: getattr(v, "name", None))
def test_in_switches_at_the_pose_tolerance(area: Area, centre: tuple, out: tuple) -> None:
    """A box sticking out of a region by TOL - D still counts as in; by TOL + D it does not."""
    for beyond, holds in ((TOL - D, True), (TOL + D, False), (0.0, True), (0.05, False)):
        s = _box_at(centre[0] + out[0] * beyond, centre[1] + out[1] * beyond)
        assert In(S, area).holds(s) == holds, (area, beyond)


@pytest.mark.parametrize("area,centre,out", EDGES, ids=lambda v: getattr(v, "name", None))
def test_overlap_switches_at_the_contact_tolerance(area: Area, centre: tuple, out: tuple) -> None:
    """A box outside an area, reaching into it by CLEAR - D, does not overlap it; by CLEAR + D it does."""
    # Put the box just outside: its edge at the boundary, on the far side.
    x, y = centre[0] + out[0] * S.w, centre[1] + out[1] * S.h
    for depth, over in ((CLEAR - D, False), (CLEAR + D, True), (0.0, False), (0.05, True)):
        s = _box_at(x - out[0] * depth, y - out[1] * depth)
        assert Overlaps(S, area, True).holds(s) == over, (area, depth)
        assert Overlaps(S, area, False).holds(s) == (not over)
        assert ClearX(area).holds(s) == (not over)


def test_a_triangle_switches_at_both_tolerances_along_its_slanted_edge() -> None:
    # x + y <= 2: a box's upper right corner may stick out by TOL along each axis (x + y = 2 + 2 TOL).
    for beyond, holds in ((2 * TOL - D, True), (2 * TOL + D, False)):
        c = 1.0 + beyond / 2 - S.w / 2
        assert In(S, TRIANGLE).holds(_box_at(c, c)) == holds, beyond
    # Outside the edge, the lower left corner reaches in by CLEAR along each axis at x + y = 2 - 2 CLEAR.
    for depth, over in ((2 * CLEAR - D, False), (2 * CLEAR + D, True)):
        c = 1.0 - depth / 2 + S.w / 2
        assert Overlaps(S, TRIANGLE, True).holds(_box_at(c, c)) == over, depth
        assert ClearX(TRIANGLE).holds(_box_at(c, c)) == (not over), depth


def test_a_box_in_the_hole_neither_is_in_nor_overlaps_the_holed_area() -> None:
    s = _box_at(1.5, 1.5)  # 0.3 from every side of the hole
    assert not In(S, HOLED).holds(s) and not Overlaps(S, HOLED, True).holds(s) and ClearX(HOLED).holds(s)
    full = _box_at(1.5 + 0.3 + CLEAR + D, 1.5)  # into the area beyond the hole's right edge by CLEAR + D
    assert Overlaps(S, HOLED, True).holds(full) and not In(S, HOLED).holds(full)
    assert In(S, HOLED).holds(_box_at(2.2 + TOL - D, 1.5)) and not In(S, HOLED).holds(_box_at(2.2 - TOL - D, 1.5))


def test_a_box_between_two_parts_is_in_neither() -> None:
    s = _box_at(1.5, 0.5)
    assert not In(S, TWO).holds(s) and ClearX(TWO).holds(s)
    big = Box("s", 1.2, 0.4)  # wider than the gap: reaches into both parts, lies in neither
    s = _state(Thing("s", 1.5, 0.5, 1.2, 0.4))
    assert Overlaps(big, TWO, True).holds(s) and not In(big, TWO).holds(s) and PLANE.placements(big, TWO) is None


G = 0.2 - TOL  # the half size of S less the pose tolerance: In holds where S shrunk by TOL is inside


@pytest.mark.parametrize("area,expected", [
    # the L eroded by S shrunk by TOL: two arms G..2 - G × G..1 - G and G..1 - G × G..2 - G
    (ELL, shapely.union(shapely.box(G, G, 2 - G, 1 - G), shapely.box(G, G, 1 - G, 2 - G))),
    # the holed square: a frame around the hole grown by G
    (HOLED, shapely.box(G, G, 3 - G, 3 - G).difference(shapely.box(1 - G, 1 - G, 2 + G, 2 + G))),
    (TWO, shapely.union(shapely.box(G, G, 1 - G, 1 - G), shapely.box(2 + G, G, 3 - G, 1 - G))),
    # the triangle: x, y >= G and x + y <= 2 - 2 G (more than the exact placements grown by TOL)
    (TRIANGLE, shapely.Polygon([(G, G), (2 - 3 * G, G), (G, 2 - 3 * G)])),
])
def test_placements_are_the_region_eroded_by_the_box_less_the_pose_tolerance(area: Area,
                                                                              expected: shapely.Polygon) -> None:
    p = PLANE.placements(S, area)
    assert p is not None and p.geom is not None
    assert shapely.symmetric_difference(p.geom, expected).area < 1e-7, shapely.symmetric_difference(p.geom, expected)
    assert p.rect == pytest.approx(expected.bounds, abs=1e-8)


def test_inference_on_an_ell_at_its_edges() -> None:
    # A box in the L keeps out of the square its arms leave free beyond the pose tolerance, but not
    # of one that reaches into where it may be.
    far = Area.rect(1.0 + TOL + 1e-6, 1.0 + TOL + 1e-6, 2.0, 2.0)
    near = Area.rect(1.0 - CLEAR, 1.0, 2.0, 2.0)
    assert In(S, ELL).entails(Overlaps(S, far, False))
    assert not In(S, ELL).entails(Overlaps(S, near, False)) and not In(S, ELL).contradicts(Overlaps(S, near, True))
    assert In(S, ELL).entails(In(S, Area(dilate_box(ELL.geom, TOL, TOL))))
    assert In(S, ELL).entails(Overlaps(S, ELL, True)) and In(S, ELL).contradicts(ClearX(ELL))
    # A span meeting some of its placements but not covering them: no promise either way.
    corner = Area.rect(0.0, 0.0, 1.0, 1.0)
    assert not In(S, ELL).entails(Overlaps(S, corner, True)) and not In(S, ELL).contradicts(ClearX(corner))
    assert In(S, ELL).holds(_box_at(1.8, 0.5)) and ClearX(corner).holds(_box_at(1.8, 0.5))
    # Two regions whose placements just meet (the upper arm's top TOL + TOL of the other's) agree.
    above = Area.rect(0.0, 1.6 + 2 * TOL, 1.0, 3.0)  # exact placements of S from y = 1.8 + 2 TOL
    s = _box_at(0.5, 1.8 + TOL)
    assert In(S, ELL).holds(s) and In(S, above).holds(s) and not In(S, ELL).contradicts(In(S, above))
    assert In(S, ELL).contradicts(In(S, Area.rect(0.0, 1.6 + 2 * TOL + 2e-6, 1.0, 3.0)))
    # The hole of HOLED and the part between TWO's parts contradict being in them.
    assert In(S, HOLED).contradicts(In(S, Area.rect(1.0, 1.0, 2.0, 2.0)))
    assert In(S, TWO).contradicts(ObjLoc(S, (1.5, 0.5)))


def test_placements_gap_is_at_most_the_pose_distance() -> None:
    # Two triangles facing each other across a diagonal: their bounding boxes touch at (1, 1), the
    # nearest points are (0.5, 0.5) and (1.5, 1.5), a euclidean sqrt 2 but a pose distance 1 apart.
    pa = Placements((0.0, 0.0, 1.0, 1.0), shapely.Polygon([(0, 0), (1, 0), (0, 1)]))
    pb = Placements((1.0, 1.0, 2.0, 2.0), shapely.Polygon([(2, 2), (1, 2), (2, 1)]))
    gap = PLANE.placements_gap(pa, pb) - 2 * (TOL + EPS)
    assert 0.5 < gap <= 1.0, gap
    assert PLANE.placements_gap(pa, pa) <= 2 * (TOL + EPS)


def test_an_exact_fit_erodes_to_nothing_not_to_a_sliver_of_residue() -> None:
    # The upper part is 0.4 wide: a 0.4 box fits it on one line only, which erosion drops; float
    # residue used to leave a polygon 2e-16 wide there, which no area can be made of.
    two = shapely.MultiPolygon([shapely.box(0.7, 0.3, 1.1, 0.75), shapely.box(0.0, 0.0, 0.7, 0.3)])
    assert erode_box(two, 0.2, 0.2).is_empty
    left = erode_box(two, 0.1, 0.1)
    assert left.area == pytest.approx(0.2 * 0.25 + 0.5 * 0.1) and Area(left).area == pytest.approx(left.area)


# ------------------------------------------------------------------ areas: what is accepted, what is kept

def test_a_bow_tie_is_refused_naming_the_area() -> None:
    with pytest.raises(InvalidProblem, match="'bow'"):
        Area(shapely.Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]), "bow")


@pytest.mark.parametrize("make", [
    lambda: shapely.Polygon([(0, 0), (float("nan"), 0), (1, 1)]),
    lambda: shapely.Polygon([(0, 0), (float("inf"), 0), (1, 1)]),
    lambda: shapely.Polygon([(0, 0), (3, 0), (3, 3), (0, 3)], [[(1, 1), (4, 1), (4, 2), (1, 2)]]),  # hole out
    lambda: shapely.MultiPolygon([shapely.box(0, 0, 2, 2), shapely.box(1, 1, 3, 3)]),  # parts overlapping
], ids=["nan", "inf", "hole_outside", "parts_overlap"])
def test_an_invalid_polygon_is_refused_naming_the_area(make: Any) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # shapely warns as it builds a ring with nan in it
        geom = make()
    with pytest.raises(InvalidProblem, match="'shelf'"):
        Area(geom, "shelf")


def test_a_sliver_thinner_than_the_grid_vanishes_and_nothing_else_does() -> None:
    part = shapely.box(2, 0, 3, 1e-10)  # as a difference leaves where a box fits exactly
    assert Area(shapely.MultiPolygon([shapely.box(0, 0, 1, 1), part])) == Area.rect(0, 0, 1, 1)
    with pytest.raises(InvalidProblem, match="'thin'"):
        Area(part, "thin")
    notch = shapely.box(0, 0, 1, 1).difference(shapely.box(0.5, 0.5, 1.5, 0.5 + 2e-9))  # 2 EPS wide: kept
    assert not Area(notch).is_box and Area(notch).area < 1.0


@pytest.mark.parametrize("geom", [
    ELL.geom, HOLED.geom, TWO.geom, TRIANGLE.geom,
    shapely.Polygon([(0, 0), (3, 0), (3, 3), (0, 3)], [[(1, 0), (2, 1), (1, 2)]]),  # a hole touching the outline
    shapely.MultiPolygon([shapely.box(0, 0, 1, 1), shapely.box(1, 1, 2, 2)]),  # two parts touching at a corner
    shapely.Polygon([(0, 0), (1 / 3, 0), (1 / 3, 1 / 7), (0, 1 / 7)]),  # vertices off every decimal grid
    shapely.affinity.rotate(shapely.box(0, 0, 1, 0.5), 30, origin="centroid"),
])
def test_an_area_is_its_polygon_within_eps(geom: shapely.Polygon) -> None:
    a = Area(geom, "x")
    assert a.geom.is_valid and a.geom.geom_type == geom.geom_type
    assert shapely.hausdorff_distance(a.geom, geom) <= EPS
    assert abs(a.area - geom.area) <= EPS * geom.length
    assert a.bounds == pytest.approx(geom.bounds, abs=EPS)
    # no precision grid is left on the geometry (later operations would snap to it)
    assert shapely.get_precision(a.geom) == 0.0 and not a.geom.buffer(EPS, join_style="mitre").is_empty


def test_one_area_computed_along_two_paths_is_one_area() -> None:
    assert Area.rect(0.1 + 0.2, 0.0, 1.0, 1.0) == Area.rect(0.3, 0.0, 1.0, 1.0)
    turned = shapely.affinity.rotate(shapely.affinity.rotate(ELL.geom, 30.0, origin=(0.3, 0.7)), -30.0,
                                     origin=(0.3, 0.7))
    assert shapely.get_coordinates(turned).tolist() != shapely.get_coordinates(ELL.geom).tolist()
    assert Area(turned, "ell") == ELL and hash(Area(turned, "ell")) == hash(ELL)
    assert Area.rect(0.0, 0.0, 1.0, 1.0) != Area.rect(0.0, 0.0, 1.0, 1.0 + 1e-6)


def test_only_a_box_is_a_box() -> None:
    assert Area.rect(0, 0, 1, 2).is_box
    assert Area(shapely.Polygon([(0, 0), (0.5, 0), (1, 0), (1, 1), (0, 1)])).is_box  # a vertex mid-edge
    assert not Area(shapely.Polygon([(1, 0), (2, 1), (1, 2), (0, 1)])).is_box  # every vertex on the bounds
    assert not ELL.is_box and not HOLED.is_box and not TWO.is_box
    assert not Area(shapely.box(0, 0, 1, 1).difference(shapely.box(0.4, 0.4, 0.4 + 1e-6, 0.4 + 1e-6))).is_box


def test_meets_respects_holes_and_parts() -> None:
    assert not HOLED.meets((1.0, 1.0, 2.0, 2.0)) and not HOLED.meets((1.2, 1.2, 1.8, 1.8))
    assert HOLED.meets((1.9, 1.2, 2.1, 1.8)) and not HOLED.meets((1.9, 1.2, 2.0, 1.8))
    assert not TWO.meets((1.0, 0.0, 2.0, 1.0)) and TWO.meets((0.9, 0.4, 2.1, 0.6))
    assert not ELL.meets((1.0, 1.0, 2.0, 2.0)) and ELL.meets((0.99, 0.99, 2.0, 2.0))
    assert not TRIANGLE.meets((1.0, 1.0, 2.0, 2.0)) and TRIANGLE.meets((0.99, 0.99, 2.0, 2.0))


# ------------------------------------------------------------------ floors that are not boxes

@pytest.mark.parametrize("floor,regions,robot,things", [
    (ELL, (Area.rect(0.1, 0.1, 0.9, 0.9, "table"), Area.rect(0.1, 1.2, 0.9, 1.9, "shelf"),
           Area(shapely.Polygon([(1.2, 0.1), (1.9, 0.1), (1.9, 0.9)]), "corner")), (1.5, 0.5), [(0.5, 0.5)]),
    (HOLED, (Area.rect(0.1, 0.1, 2.9, 0.9, "bench"), Area.rect(2.0, 2.0, 3.0, 3.0, "sink")), (0.5, 2.5),
     [(1.5, 0.5), (2.5, 2.5)]),
    (TWO, (Area.rect(0.0, 0.0, 1.0, 1.0, "left"), Area.rect(2.1, 0.1, 2.9, 0.9, "right")), (0.5, 0.5),
     [(2.5, 0.5)]),
])
def test_floors_that_are_not_boxes_pass_check_layout(floor: Area, regions: tuple, robot: tuple, things: list) -> None:
    plan = FloorPlan(floor, (), regions)
    objs = tuple(Thing(f"t{i}", x, y, 0.4, 0.4) for i, (x, y) in enumerate(things))
    s = State(plan, objs, robot)
    check_layout(s)
    for o in objs:
        assert any(In(o.obj, r).holds(s) for r in regions), o


@pytest.mark.parametrize("floor,region", [
    (ELL, Area.rect(0.5, 0.5, 1.5, 1.5, "across_the_corner")),
    (HOLED, Area.rect(0.5, 0.5, 1.5, 1.5, "over_the_hole")),
    (TWO, Area.rect(0.5, 0.2, 2.5, 0.8, "across_the_gap")),
])
def test_a_region_off_a_floor_that_is_not_a_box_is_refused(floor: Area, region: Area) -> None:
    s = State(FloorPlan(floor, (), (region,)), (), (0.5, 0.3))
    with pytest.raises(InvalidProblem, match=region.name):
        check_layout(s)


# ------------------------------------------------------------------ the carried box's sweep, clipped

@settings(max_examples=300, deadline=None)
@given(st.tuples(*[st.integers(0, 60)] * 4), st.tuples(*[st.integers(0, 60)] * 4), st.integers(4, 20),
       st.integers(4, 20), st.sampled_from(TOLERANCES))
def test_segment_clip_agrees_with_shapely(uv: tuple, rect: tuple, w: int, h: int, t: float) -> None:
    """The roadmap's segment clip and the plane's overlap of the swept area answer alike, at one tolerance."""
    u, v = (uv[0] * 0.05, uv[1] * 0.05), (uv[2] * 0.05, uv[3] * 0.05)
    x0, y0 = min(rect[0], rect[2]) * 0.05, min(rect[1], rect[3]) * 0.05
    r = (x0, y0, x0 + 0.1 + abs(rect[2] - rect[0]) * 0.05, y0 + 0.1 + abs(rect[3] - rect[1]) * 0.05)
    hw, hh = w * 0.025, h * 0.025
    vol = sweep(2 * hw, 2 * hh, (u, v))
    if min(r[2] - r[0], r[3] - r[1]) <= 2 * (t + BAND):
        return  # shrunk by t the box is empty: the plane says no overlap (the clip does not ask)
    hits = _sweep_hits_rect(hw, hh, u, v, r, t)
    # Where the two disagree they must agree a hair either side (a corner of the sweep exactly on r's).
    if hits != PLANE.overlaps(vol, r, t):
        assert _sweep_hits_rect(hw, hh, u, v, r, t + BAND) == PLANE.overlaps(vol, r, t + BAND)
        assert _sweep_hits_rect(hw, hh, u, v, r, t - BAND) == PLANE.overlaps(vol, r, t - BAND)


def test_segment_clip_agrees_with_shapely_on_a_grid() -> None:
    rect = (1.0, 1.0, 1.5, 1.4)
    for t in (0.0, TOL, CLEAR + EPS, 0.05):
        for (ux, uy), (vx, vy) in itertools.product(itertools.product((0.2, 1.2, 2.0), repeat=2), repeat=2):
            u, v = (ux, uy), (vx, vy)
            vol = sweep(0.4, 0.4, (u, v))
            assert _sweep_hits_rect(0.2, 0.2, u, v, rect, t) == PLANE.overlaps(vol, rect, t), (u, v, t)
