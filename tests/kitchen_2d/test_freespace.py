"""The 2-D free space: exact configuration spaces, visibility-graph routes, placement sets.

What :mod:`hpn.world.kitchen_2d.roadmap` promises, tested at its edges: every
passage wider than the box plus the contact tolerance is routed whatever its
offset; every route it returns is one the kinematic world carries out (sound);
a clear route hits no box; a box touching walls and boxes gets out; places
pack a region along its edges, deepest first.
"""

from __future__ import annotations

import math

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from hpn import HPNConfig, hpn
from hpn.fluents.placement import In, ObjLoc
from hpn.geometry.plane import Area
from hpn.numbers import CLEAR, TOL
from hpn.operators.kitchen_2d import domain
from hpn.world.kitchen_2d.kinematic import KinematicWorld, collisions
from hpn.world.kitchen_2d.roadmap import MARGIN, roadmap
from hpn.world.kitchen_2d.state import Carry, FloorPlan, Thing
from tests.kitchen_2d.carrier import State  # the carrier (these tests pin its behaviour)


def _doorway(bw: float, width: float, centre: float) -> State:
    """A 6 × 4 m room split by a wall at x = 3 with a doorway of ``width`` centred at y = ``centre``."""
    lo, hi = centre - width / 2, centre + width / 2
    walls = []
    if lo > 0:
        walls.append(Area.rect(3.0, 0.0, 3.1, lo, "wall_lo"))
    if hi < 4.0:
        walls.append(Area.rect(3.0, hi, 3.1, 4.0, "wall_hi"))
    plan = FloorPlan(Area.rect(0, 0, 6, 4, "floor"), tuple(walls), (Area.rect(4.0, 1.0, 5.6, 3.0, "shelf"),))
    return State(plan, (Thing("a", 1.5, 2.0, bw, bw),), robot=(1.0, 1.0))


def _carry_ok(state: State, name: str, route: tuple) -> bool:
    w = KinematicWorld(state)
    return w.execute(Carry(name, route)).ok


@pytest.mark.parametrize("bw", [0.3, 0.4, 0.8])
def test_a_doorway_just_wider_than_the_box_is_routed_at_every_offset(bw):
    # 1.02 × the box: 6 mm of slack for a 0.3 m box; the lattice this replaced missed offsets
    # between its points. 100 offsets along the wall, each routed and carried out.
    width = 1.02 * bw
    offsets = [width / 2 + 0.01 + i * (4.0 - width - 0.02) / 99 for i in range(100)]
    for c in offsets:
        s = _doorway(bw, width, c)
        rm = roadmap(s.plan, bw, bw)
        routes = rm.routes(s, "a", s["a"].pose, (4.8, 2.0))
        assert routes, f"doorway at {c:.3f}: no route"
        assert _carry_ok(s, "a", routes[0]), f"doorway at {c:.3f}: the route is refused"


def test_a_doorway_the_world_would_refuse_is_not_routed():
    # Narrower than the box less the contact tolerance on both sides: every carry through it would
    # be a collision. (Between that and the box plus 2 * MARGIN a route may or may not be found.)
    bw = 0.4
    for width in (bw - 0.05, bw - 2 * CLEAR - 0.001):
        s = _doorway(bw, width, 2.0)
        assert roadmap(s.plan, bw, bw).routes(s, "a", s["a"].pose, (4.8, 2.0)) == []
    s = _doorway(bw, bw + 2 * MARGIN + 0.001, 2.0)
    assert roadmap(s.plan, bw, bw).routes(s, "a", s["a"].pose, (4.8, 2.0))


def test_routes_keep_room_from_walls_when_there_is_room():
    # A 1 m doorway, a 0.4 m box going round its jamb: the bend keeps 3 cm (ROOM) from the wall.
    s = _doorway(0.4, 1.0, 2.0)
    (route,) = roadmap(s.plan, 0.4, 0.4).routes(s, "a", s["a"].pose, (4.8, 0.5))
    assert len(route) >= 3, route
    walls = shapely.union_all([o.geom for o in s.plan.obstacles])
    for p in route[1:-1]:
        box = shapely.box(p[0] - 0.2, p[1] - 0.2, p[0] + 0.2, p[1] + 0.2)
        assert box.distance(walls) >= 0.03 - 1e-6, (p, box.distance(walls))


def test_places_keep_a_gap_between_boxes_when_the_region_has_room_for_one():
    # 2% slack over three 0.4 m boxes: 24 mm, no room for 2 cm gaps, room for 2 mm ones (SEP).
    from hpn.numbers import SEP

    bw, k = 0.4, 3
    region = Area.rect(6 - k * bw * 1.02, 4 - bw * 1.02, 6, 4, "store")
    plan = FloorPlan(Area.rect(0, 0, 6, 4, "floor"), (), (region,))
    s = State(plan, tuple(Thing(f"b{i}", 0.6 + 0.6 * i, 1.0, bw, bw) for i in range(k)), robot=(0.3, 0.3))
    w = KinematicWorld(s)
    r = hpn(w, [In(o.obj, region) for o in s.objects], domain(s))
    assert r.solved and r.primitive_steps == k
    end = w.observe()
    gaps = [shapely.box(*a.rect).distance(shapely.box(*b.rect)) for i, a in enumerate(end.objects)
            for b in end.objects[i + 1:]]
    assert min(gaps) >= SEP - 1e-6, gaps


def _random_plan(draw_walls: list[tuple[float, float, float, float]]) -> FloorPlan:
    return FloorPlan(Area.rect(0, 0, 5, 4, "floor"),
                     tuple(Area.rect(*r, f"w{i}") for i, r in enumerate(draw_walls)), ())


_wall = st.tuples(st.floats(0.3, 4.2), st.floats(0.3, 3.2), st.floats(0.1, 1.5), st.floats(0.1, 1.5)).map(
    lambda t: (round(t[0], 3), round(t[1], 3), round(min(t[0] + t[2], 4.9), 3), round(min(t[1] + t[3], 3.9), 3)))


@settings(max_examples=40, deadline=None)
@given(walls=st.lists(_wall, min_size=1, max_size=5), boxes=st.lists(
    st.tuples(st.floats(0.3, 4.7), st.floats(0.3, 3.7)), min_size=2, max_size=5),
    goal=st.tuples(st.floats(0.3, 4.7), st.floats(0.3, 3.7)))
def test_every_route_is_carried_out_and_a_clear_one_hits_nothing(walls, boxes, goal):
    plan = _random_plan(walls)
    free = plan.free()
    things = []
    for i, (x, y) in enumerate(boxes):
        t = Thing(f"b{i}", round(x, 3), round(y, 3), 0.4, 0.4)
        if not free.covers(shapely.box(*t.rect)) or any(
                shapely.box(*t.rect).intersects(shapely.box(*o.rect)) for o in things):
            continue
        things.append(t)
    if not things:
        return
    s = State(plan, tuple(things), robot=things[0].pose)
    o = things[0]
    rm = roadmap(plan, o.w, o.h)
    g = (round(goal[0], 3), round(goal[1], 3))
    if not rm.reachable(g):
        return
    for k, route in enumerate(rm.routes(s, o.name, o.pose, g)):
        assert route[0] == o.pose and route[-1] == g
        # Sound against walls: the kinematic world's own wall rule accepts the sweep.
        alone = State(plan, (o,), robot=o.pose)
        assert _carry_ok(alone, o.name, route), route
        if k == 0 and not collisions(s, o.name, route):
            assert _carry_ok(s, o.name, route)


def test_a_box_flush_against_walls_and_a_box_gets_out_in_one_carry():
    plan = FloorPlan(Area.rect(0, 0, 4, 3, "floor"), (), (Area.rect(2.5, 1, 3.5, 2, "table"),))
    s = State(plan, (Thing("a", 0.2, 0.2, 0.4, 0.4), Thing("b", 0.6, 0.2, 0.4, 0.4)), robot=(2, 2))
    (route,) = roadmap(plan, 0.4, 0.4).routes(s, "a", (0.2, 0.2), (3.0, 1.5))
    assert not collisions(s, "a", route)
    assert _carry_ok(s, "a", route)
    w = KinematicWorld(s)
    r = hpn(w, [In(s["a"].obj, plan.regions[0])], domain(s))
    assert r.solved and r.primitive_steps == 1


def _put_away(state: State, region: Area) -> tuple[bool, int]:
    w = KinematicWorld(state)
    goal = [In(o.obj, region) for o in state.objects]
    r = hpn(w, goal, domain(state), HPNConfig(max_seconds=60))
    return r.solved and all(f.holds(w.observe()) for f in goal), r.primitive_steps


@pytest.mark.parametrize("k", [2, 3, 5])
@pytest.mark.parametrize("slack", [0.02, 0.05, 0.1])
def test_storage_with_little_slack_is_packed_in_one_carry_per_box(k, slack):
    bw = 0.4
    region = Area.rect(6 - k * bw * (1 + slack), 4 - bw * (1 + slack), 6, 4, "store")
    plan = FloorPlan(Area.rect(0, 0, 6, 4, "floor"), (), (region,))
    s = State(plan, tuple(Thing(f"b{i}", 0.6 + 0.6 * i, 1.0, bw, bw) for i in range(k)), robot=(0.3, 0.3))
    assert _put_away(s, region) == (True, k)


@pytest.mark.parametrize("k", [2, 3])
def test_an_alcove_is_filled_from_its_far_end(k):
    # A dead-end corridor 10% wider than its boxes: the first box must go to the far end, or the
    # next cannot pass it.
    bw, slack = 0.4, 0.1
    wdt, length = bw * (1 + slack), k * bw * (1 + slack)
    y0 = 2.0 - wdt / 2
    walls = (Area.rect(6 - length, y0 - 0.1, 6, y0, "w_lo"), Area.rect(6 - length, y0 + wdt, 6, y0 + wdt + 0.1, "w_hi"))
    region = Area.rect(6 - length, y0, 6, y0 + wdt, "alcove")
    plan = FloorPlan(Area.rect(0, 0, 6, 4, "floor"), walls, (region,))
    s = State(plan, tuple(Thing(f"b{i}", 0.6 + 0.6 * i, 1.0, bw, bw) for i in range(k)), robot=(0.3, 0.3))
    assert _put_away(s, region) == (True, k)


def test_an_l_shaped_region_takes_boxes_in_both_arms():
    ell = Area(shapely.Polygon([(3, 0.5), (5.5, 0.5), (5.5, 1.5), (4, 1.5), (4, 3.5), (3, 3.5)]), "ell")
    plan = FloorPlan(Area.rect(0, 0, 6, 4, "floor"), (), (ell,))
    s = State(plan, tuple(Thing(f"b{i}", 0.5 + 0.9 * i, 2.0, 0.8, 0.8) for i in range(3)), robot=(0.3, 0.3))
    ok, steps = _put_away(s, ell)
    assert ok and steps == 3
    assert {o.name for o in s.objects} == {"b0", "b1", "b2"}


def test_placement_space_is_the_region_eroded_on_the_free_floor():
    region = Area(shapely.Polygon([(0, 0), (3, 0), (0, 3)]), "corner")  # a triangle: slanted edge
    plan = FloorPlan(Area.rect(0, 0, 4, 4, "floor"), (Area.rect(0, 0, 0.5, 0.5, "post"),), (region,))
    p = roadmap(plan, 0.5, 0.5).placement_space(region)
    for x in [0.1 * i for i in range(41)]:
        for y in [0.1 * j for j in range(41)]:
            box = shapely.box(x - 0.25, y - 0.25, x + 0.25, y + 0.25)
            exact = region.geom.covers(box) and plan.free().covers(box)
            if exact:
                assert p.distance(shapely.Point(x, y)) < 1e-5, (x, y)
            elif p.covers(shapely.Point(x, y)):
                # Only within the snapping inset of the boundary.
                assert region.geom.boundary.distance(box) < 1e-5 or box.distance(
                    shapely.box(0, 0, 0.5, 0.5)) < 1e-5, (x, y)
    assert math.isclose(CLEAR, 0.004)


@settings(max_examples=12, deadline=None)
@given(widths=st.lists(st.integers(300, 600), min_size=2, max_size=4),
       slack=st.sampled_from([0.02, 0.05, 0.1]), against_wall=st.booleans())
def test_a_packing_along_an_edge_is_found(widths, slack, against_wall):
    """A witness packs boxes of random widths side by side along a strip region with 2-10% slack (the
    family of packings the place generator expresses: along the region's edges); HPN, asked to put
    every box in the region from a row outside it, finds a packing, one carry per box."""
    ws = [w / 1000 for w in widths]
    depth = 0.4
    length = sum(ws) * (1 + slack)
    y1 = 4.0 if against_wall else 3.6
    region = Area.rect(6 - length, y1 - depth * (1 + slack), 6, y1, "strip")
    plan = FloorPlan(Area.rect(0, 0, 6, 4, "floor"), (), (region,))
    # The witness: the boxes side by side from the strip's left end, each at its own slot.
    x, slots = 6 - length, []
    for w in ws:
        slots.append((round(x + w / 2, 6), round(y1 - depth * (1 + slack) / 2, 6)))
        x += w * (1 + slack)
    things = tuple(Thing(f"b{i}", 0.5 + 0.7 * i, 1.0, w, depth) for i, w in enumerate(ws))
    s = State(plan, things, robot=(0.3, 0.3))
    witness = KinematicWorld(s)
    for t, slot in zip(things, slots):
        assert witness.execute(Carry(t.name, (t.pose, (t.x, 2.0), (slot[0], 2.0), slot))).ok
    goal = [In(t.obj, region) for t in things]
    assert all(f.holds(witness.observe()) for f in goal)
    assert _put_away(s, region) == (True, len(ws))


def test_a_box_that_fits_exactly_between_a_wall_and_a_neighbour_is_placed_there():
    """Two boxes fill a table in a corner of the floor (26 mm to spare); b0 must take b1's place while
    b1 stays on the table: b1 steps out, b0 moves over, b1 goes back touching the wall and b0. Its
    place set has (almost) zero width: the touching gap must keep it (a fuzzed user layout)."""
    plan = FloorPlan(Area.rect(0, 0, 5.266, 3.343, "floor"), (), (Area.rect(0, 0, 0.89, 0.472, "table"),))
    s = State(plan, (Thing("b0", 0.216, 0.22, 0.432, 0.44), Thing("b1", 0.648, 0.22, 0.432, 0.44)),
              robot=(4.206, 2.199))
    goal = [In(s["b1"].obj, s.region("table")), ObjLoc(s["b0"].obj, (0.648, 0.22))]
    w = KinematicWorld(s)
    r = hpn(w, goal, domain(s))
    assert r.solved and all(f.holds(w.observe()) for f in goal)
    assert r.primitive_steps == 3


def test_a_box_pressed_into_a_wall_is_routed_out_without_pressing_in_deeper():
    """A shove may leave a box pressed into a wall deeper than the contact tolerance (physics reports it
    as a usable fault); its routes leave the wall, never deeper, up to 2 cm; beyond that none."""
    plan = FloorPlan(Area.rect(0, 0, 4, 3, "floor"), (), ())
    rm = roadmap(plan, 0.4, 0.4)
    for depth in (0.006, 0.015):
        s = State(plan, (Thing("a", 2.0, 0.2 - depth, 0.4, 0.4),), robot=(1.0, 1.0))
        (route,) = rm.routes(s, "a", s["a"].pose, (3.0, 2.0))
        for p, q in zip(route, route[1:]):
            for t in (0.0, 0.25, 0.5, 0.75, 1.0):
                y = p[1] + t * (q[1] - p[1])
                assert y >= 0.2 - depth - TOL, (depth, route)  # never deeper than it was (within TOL)
    s = State(plan, (Thing("a", 2.0, 0.17, 0.4, 0.4),), robot=(1.0, 1.0))  # 3 cm in
    assert rm.routes(s, "a", s["a"].pose, (3.0, 2.0)) == []
