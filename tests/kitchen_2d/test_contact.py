"""Both 2-D worlds apply one contact rule, and the pymunk world is built for floors and furniture of any shape.

The rule: a carried box collides when its swept volume overlaps a wall, fixed
furniture or another box by more than the contact tolerance CLEAR. A box
flush against a wall or a box (0 mm, or within CLEAR) may leave it, slide
along it, or come to rest against it. The physics world reads it off the
bodies (a box pushed more than CLEAR into a wall, another box pushed, the box
stopped), the kinematic world off the geometry; the same fixed cases below
run in both.
"""

from __future__ import annotations

import pytest
import shapely

from hpn.geometry.plane import Area
from hpn.numbers import CLEAR, TOL
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.physics import Disturbances, PhysicsWorld, Shove, _blocked, _blocked_pieces
from hpn.world.kitchen_2d.state import Carry, FloorPlan, Thing
from tests.kitchen_2d.carrier import State  # the carrier (these tests pin its behaviour)

WORLDS = [KinematicWorld, PhysicsWorld]
#: A room 4 × 3 m with an island against the top wall.
ROOM = FloorPlan(Area.rect(0.0, 0.0, 4.0, 3.0, "floor"), (Area.rect(1.5, 2.0, 2.5, 3.0, "island"),))


def box(name: str, x: float, y: float) -> Thing:
    return Thing(name, x, y, 0.4, 0.4)


def state(*things: Thing, plan: FloorPlan = ROOM, robot: tuple[float, float] = (3.5, 0.5)) -> State:
    return State(plan, things, robot)


def moved(before: State, after: State) -> dict[str, float]:
    return {n: max(abs(after[n].x - before[n].x), abs(after[n].y - before[n].y)) for n in before.names}


#: (case, boxes, carried box, path, refused?, named in the detail, boxes named as contacts)
CASES = [
    ("flush against the left wall, carried away", [box("a", 0.2, 1.5)], "a", [(0.2, 1.5), (1.0, 1.5)],
     False, "", ()),
    ("flush against the left wall, carried along it", [box("a", 0.2, 1.5)], "a", [(0.2, 1.5), (0.2, 0.5)],
     False, "", ()),
    ("half a millimetre into the wall, carried away", [box("a", 0.2 - TOL / 2, 1.5)], "a",
     [(0.2 - TOL / 2, 1.5), (1.2, 1.5)], False, "", ()),
    ("flush against the island, carried away", [box("a", 2.0, 1.8)], "a", [(2.0, 1.8), (2.0, 1.0)],
     False, "", ()),
    ("carried into the left wall", [box("a", 0.25, 1.5)], "a", [(0.25, 1.5), (0.1, 1.5)],
     True, "the wall", ()),
    ("carried into the island", [box("a", 2.0, 1.5)], "a", [(2.0, 1.5), (2.0, 1.9)], True, "island", ()),
    ("flush against another box, carried away", [box("a", 1.0, 1.5), box("b", 1.4, 1.5)], "a",
     [(1.0, 1.5), (0.5, 1.5)], False, "", ()),
    ("flush against another box, carried along it", [box("a", 1.0, 1.5), box("b", 1.4, 1.5)], "a",
     [(1.0, 1.5), (1.0, 0.5)], False, "", ()),
    ("carried into another box", [box("a", 1.0, 1.5), box("b", 1.45, 1.5)], "a", [(1.0, 1.5), (1.3, 1.5)],
     True, "b", ("b",)),
    ("a box beside the route, not touched", [box("a", 1.0, 1.5), box("b", 1.42, 0.8), box("c", 0.55, 2.4)],
     "a", [(1.0, 1.5), (1.0, 0.5)], False, "", ()),
]


@pytest.mark.parametrize("world", WORLDS, ids=lambda w: w.__name__)
@pytest.mark.parametrize(("case", "things", "obj", "path", "refused", "named", "contacts"), CASES,
                         ids=[c[0] for c in CASES])
def test_both_worlds_apply_one_contact_rule(world: type, case: str, things: list[Thing], obj: str,
                                            path: list[tuple[float, float]], refused: bool, named: str,
                                            contacts: tuple[str, ...]) -> None:
    s = state(*things)
    w = world(s)
    out = w.execute(Carry(obj, tuple(path)))
    after = w.observe()
    assert out.ok is not refused, (case, out)
    assert not after.faults, after.faults  # a refused carry leaves nothing pressed into anything
    shift = moved(s, after)
    if refused:
        assert out.fault == "collision" and named in out.detail and out.contacts == contacts, out
    else:
        assert max(abs(after[obj].x - path[-1][0]), abs(after[obj].y - path[-1][1])) <= 2 * TOL
    for other in s.names:
        if other != obj and other not in contacts:
            assert shift[other] <= TOL, (other, shift)  # untouched boxes stay where they were
            assert other not in out.detail


@pytest.mark.parametrize("world", WORLDS, ids=lambda w: w.__name__)
def test_a_box_set_down_flush_against_a_wall_is_not_a_collision(world: type) -> None:
    s = state(box("a", 1.0, 1.5))
    w = world(s)
    assert w.execute(Carry("a", ((1.0, 1.5), (0.2, 1.5)))).ok
    assert w.execute(Carry("a", ((round(w.observe()["a"].x, 6), 1.5), (0.2, 0.2)))).ok  # into the corner
    assert abs(w.observe()["a"].x - 0.2) <= TOL and abs(w.observe()["a"].y - 0.2) <= TOL
    assert not w.observe().faults


def test_refused_carries_into_a_wall_leave_the_box_where_it_was() -> None:
    """Each refusal used to leave the box a few mm elsewhere (pressed in, or nudged off the wall)."""
    s = state(box("a", 0.2, 1.5))
    w = PhysicsWorld(s)
    seen = []
    for _ in range(6):
        here = w.observe()["a"]
        assert not w.execute(Carry("a", ((here.x, here.y), (0.1, 1.5)))).ok
        seen.append(w.observe()["a"].pose)
    assert moved(s, w.observe())["a"] <= CLEAR / 2 and not w.observe().faults
    # The base backs off to where the box was clear, so the refusals settle on one pose.
    assert max(abs(p[0] - q[0]) + abs(p[1] - q[1]) for p, q in zip(seen[3:], seen[4:])) <= TOL / 10


# ------------------------------------------------------------------ shapes of any polygon
#: An L-shaped island: a notch at its top right (x 2.6..3.5, y 1.6..3.0), inside its convex hull.
L_ISLAND = Area(shapely.Polygon([(2.0, 1.0), (3.5, 1.0), (3.5, 1.6), (2.6, 1.6), (2.6, 3.0), (2.0, 3.0)]),
                "island")


def test_a_box_in_the_notch_of_an_l_shaped_island_stays_where_it_is() -> None:
    plan = FloorPlan(Area.rect(0.0, 0.0, 5.0, 4.0, "floor"), (L_ISLAND,))
    s = state(box("a", 2.8, 1.8), box("b", 3.0, 2.3), plan=plan, robot=(1.0, 0.5))  # a flush in the corner
    assert not L_ISLAND.geom.convex_hull.disjoint(shapely.box(*s["a"].rect).buffer(-0.01))
    w = PhysicsWorld(s)
    assert max(moved(s, w.observe()).values()) <= TOL
    assert not w.observe().faults
    # The notch is walled by the island's real outline: carrying b into the arm is refused, out of it not.
    assert not w.execute(Carry("b", ((3.0, 2.3), (2.7, 2.3)))).ok
    assert w.execute(Carry("b", ((round(w.observe()["b"].x, 6), 2.3), (4.0, 3.0)))).ok


def test_static_pieces_are_convex_and_cover_exactly_what_is_not_free_floor() -> None:
    hole = shapely.box(2.0, 1.5, 3.0, 2.5)
    floor = Area(shapely.union(shapely.box(0.0, 0.0, 5.0, 4.0).difference(hole), shapely.box(6.0, 0.0, 8.0, 2.0)),
                 "floor")
    plan = FloorPlan(floor, (Area(L_ISLAND.geom.difference(hole).buffer(0), "island"),))
    pieces = [shapely.Polygon(p) for p in _blocked_pieces(plan)]
    assert all(abs(p.convex_hull.area - p.area) < 1e-9 for p in pieces)
    covered = shapely.union_all(pieces)
    assert abs(covered.symmetric_difference(_blocked(plan)).area) < 1e-9
    assert sum(p.area for p in pieces) == pytest.approx(_blocked(plan).area)  # no piece overlaps another
    assert len(pieces) < len(shapely.get_parts(shapely.constrained_delaunay_triangles(_blocked(plan))))


def test_holes_and_every_part_of_the_floor_are_walled() -> None:
    hole = shapely.box(2.0, 1.5, 3.0, 2.5)
    floor = Area(shapely.union(shapely.box(0.0, 0.0, 5.0, 4.0).difference(hole), shapely.box(6.0, 0.0, 8.0, 2.0)),
                 "floor")
    plan = FloorPlan(floor)
    s = state(box("a", 1.8, 2.0), box("b", 7.0, 1.0), box("c", 3.2, 2.0), plan=plan, robot=(1.0, 0.5))
    for world in WORLDS:  # a beside the hole, c flush against its far side: neither moves when built
        w = world(s)
        assert max(moved(s, w.observe()).values()) <= TOL and not w.observe().faults
        out = w.execute(Carry("a", ((1.8, 2.0), (2.2, 2.0))))  # into the hole
        assert not out.ok and "the wall" in out.detail, (world.__name__, out)
        assert w.execute(Carry("c", ((3.2, 2.0), (3.2, 0.5)))).ok  # away from it, along its side
    # A shove towards the far edge of the second part: the box stops at its wall, it does not leave the floor.
    w = PhysicsWorld(s, disturb=Disturbances(shoves=(Shove(1, "b", 3.0, 0.0),)))
    w.execute(Carry("a", ((1.8, 2.0), (1.0, 2.0))))
    b = w.observe()["b"]
    assert b.x > 7.0 + 0.2 and b.x + 0.2 <= 8.0 + CLEAR
    assert not any("b" in f for f in w.observe().faults if "off the floor" in f)


@pytest.mark.parametrize("world", WORLDS, ids=lambda w: w.__name__)
@pytest.mark.parametrize("overlap", [0.003, 0.008])
def test_a_box_the_sweep_grazes_within_clear_is_no_collision(world: type, overlap: float) -> None:
    """b reaches ``overlap`` into a's sweep along its whole side: within CLEAR it is pushed aside (by no more
    than CLEAR and the settling noise), beyond it the carry is refused naming b."""
    s = state(box("a", 1.0, 1.5), box("b", 1.4 - overlap, 0.9))
    w = world(s)
    out = w.execute(Carry("a", ((1.0, 1.5), (1.0, 0.5))))
    if overlap < CLEAR:
        assert out.ok, out
        assert moved(s, w.observe())["b"] <= CLEAR + TOL
    else:
        assert not out.ok and out.contacts == ("b",), out
