"""The arm robot recovering from the default disturbances in the 2-D pymunk world.

Two causes of unsolved runs, each fixed in the general mechanism:

* failure memory learned from failures a shove caused: a Move whose robot
  was shoved off its goal right after it "ran, but RobotAt is false", and
  twice made the Move excluded (cook(8, 4), seed 30: unsolved before);
* settling stopped as soon as the boxes were at rest, though a shove had
  driven one several millimetres (up to 60 mm) into another and the solver
  was still pushing them apart: they were observed "pressed into each other".
"""

from __future__ import annotations

import pytest

from hpn import HPNConfig, hpn
from hpn.geometry.plane import Area
from hpn.problems import kitchen_2d as problems_2d
from hpn.world.kitchen_2d import physics
from hpn.world.kitchen_2d.arm import ARM
from hpn.world.kitchen_2d.physics import Disturbances, PhysicsWorld, Shove
from hpn.world.kitchen_2d.state import FloorPlan, Move, State, Thing


def test_moves_undone_by_robot_shoves_are_not_excluded_and_cook_8_4_seed_30_is_solved() -> None:
    p = problems_2d.make("cook", objects=8, cook=4, seed=30)
    w = PhysicsWorld(p.state, disturb=Disturbances.default(30))
    r = hpn(w, p.goal, p.domain(), HPNConfig())
    assert r.solved, r.failure
    assert p.goal.holds(w.observe())
    shoved = [f for f in r.failures if "not counted: disturbed" in f.learned]
    # Moves whose robot a shove moved off the goal: redone, none held against the Move.
    assert len(shoved) >= 3 and all(f.instance.startswith("Move(") for f in shoved)
    assert all("robot" in f.learned for f in shoved)
    assert not any(f.instance.startswith("Move(") and "excluded" in f.learned for f in r.failures)


ROOM = FloorPlan(Area.rect(0.0, 0.0, 5.0, 4.0, "floor"), ())


def shoved_into_a(speed: float, gap: float) -> PhysicsWorld:
    """Box b shoved (after one short Move) into box a, which stands against the left wall."""
    s = State(ROOM, (Thing("a", 0.2, 2.0, 0.4, 0.44), Thing("b", 0.79 + gap, 2.3, 0.38, 0.35)), (3.0, 1.0),
              arm=ARM)
    w = PhysicsWorld(s, disturb=Disturbances(shoves=(Shove(1, "b", -speed, -1.0),)))
    assert w.execute(Move(((3.0, 1.0), (3.0, 1.1)))).ok
    assert w.trace[-1].disturbed == ("b",)
    return w


@pytest.mark.parametrize(("speed", "gap"), [(5.0, 0.05), (3.0, 0.002), (3.0, 0.2), (2.0, 0.05)])
def test_a_box_shoved_into_another_is_observed_once_physics_has_pushed_them_apart(speed: float, gap: float) -> None:
    w = shoved_into_a(speed, gap)
    assert physics._overlap(list(w._bodies.values())) <= physics._OVERLAP
    assert not w.observe().faults


def test_settling_at_rest_alone_left_the_boxes_pressed_into_each_other(monkeypatch: pytest.MonkeyPatch) -> None:
    """What the old rule (at rest is settled) observed for the same shove: 17 mm deep, a fault."""
    monkeypatch.setattr(physics, "_OVERLAP", float("inf"))
    w = shoved_into_a(3.0, 0.05)
    assert physics._overlap(list(w._bodies.values())) > 0.01
    assert any("pressed into each other" in f for f in w.observe().faults)
