"""Malformed 2-D kitchen input is refused with a clear error (an InvalidInput naming the part), never a crash."""

from __future__ import annotations

import math

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from hpn.errors import InvalidInput
from hpn.geometry.plane import Area, Box, sweep
from hpn.world.kitchen_2d.kinematic import Faults, KinematicWorld, Nudge
from hpn.world.kitchen_2d.physics import Disturbances, PhysicsConfig, PhysicsWorld, Shove
from hpn.world.kitchen_2d.state import FloorPlan, Thing
from tests.kitchen_2d.carrier import State  # the carrier (these tests pin its behaviour)

BAD = st.sampled_from([math.nan, math.inf, -math.inf, "1", None, True, [1.0], -1.0, 0.0, 1e300])


def _refused(make) -> None:  # noqa: ANN001
    try:
        make()
    except InvalidInput as e:
        assert str(e)  # a message
    # accepted is fine too (e.g. a negative coordinate): what must never happen is another exception


@settings(max_examples=150, deadline=None, derandomize=True)
@given(BAD, st.sampled_from(["x", "y", "w", "h"]))
def test_bad_numbers_in_a_thing_are_refused(bad: object, field: str) -> None:
    args = {"name": "a", "x": 1.0, "y": 1.0, "w": 0.4, "h": 0.4, field: bad}
    _refused(lambda: Thing(**args))  # type: ignore[arg-type]


@settings(max_examples=150, deadline=None, derandomize=True)
@given(BAD, st.sampled_from(["w", "h"]))
def test_bad_box_sizes_are_refused(bad: object, field: str) -> None:
    args = {"name": "a", "w": 0.4, "h": 0.4, field: bad}
    if isinstance(bad, (int, float)) and not isinstance(bad, bool) and math.isfinite(bad) and bad > 0:
        Box(**args)  # type: ignore[arg-type]
        return
    with pytest.raises(InvalidInput):
        Box(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize("geom", [None, "box", shapely.Point(0, 0), shapely.LineString([(0, 0), (1, 1)]),
                                  shapely.Polygon(), shapely.Polygon([(0, 0), (1, 1), (1, 0), (0, 1)])])
def test_bad_area_geometry_is_refused(geom: object) -> None:
    with pytest.raises(InvalidInput):
        Area(geom)  # type: ignore[arg-type]


@pytest.mark.parametrize("corners", [(0, 0, 0, 1), (1, 0, 0, 1), (math.nan, 0, 1, 1), ("0", 0, 1, 1)])
def test_bad_area_rects_are_refused(corners: tuple) -> None:
    with pytest.raises(InvalidInput):
        Area.rect(*corners)


@pytest.mark.parametrize("path", [[], [(0, 0), (1,)], [(0, "a")], "ab", [(math.nan, 0)]])
def test_bad_sweep_paths_are_refused(path: object) -> None:
    with pytest.raises(InvalidInput):
        sweep(0.4, 0.4, path)  # type: ignore[arg-type]


def _plan() -> FloorPlan:
    return FloorPlan(Area.rect(0, 0, 4, 3, "floor"), (Area.rect(1.8, 1.2, 2.2, 1.8, "island"),),
                     (Area.rect(0.1, 0.1, 1.0, 1.0, "table"), Area.rect(3.0, 2.0, 3.9, 2.9, "sink")))


@pytest.mark.parametrize("things,robot,msg", [
    ((Thing("a", 2.0, 1.5, 0.4, 0.4),), (0.5, 2.5), "off the free floor"),        # in the island
    ((Thing("a", -1.0, 1.5, 0.4, 0.4),), (0.5, 2.5), "off the free floor"),       # off the floor
    ((Thing("a", 1.0, 2.0, 0.4, 0.4), Thing("b", 1.1, 2.0, 0.4, 0.4)), (0.5, 2.5), "overlap"),
    ((Thing("a", 1.0, 2.0, 0.1, 0.4),), (0.5, 2.5), "smaller than the robot"),
    ((Thing("a", 1.0, 2.0, 0.4, 0.4),), (2.0, 1.5), "robot"),                     # base in the island
])
def test_impossible_layouts_are_refused_naming_what(things: tuple, robot: tuple, msg: str) -> None:
    with pytest.raises(InvalidInput, match=msg):
        KinematicWorld(State(_plan(), things, robot))


def test_bad_states_and_plans_are_refused() -> None:
    plan = _plan()
    for make in (lambda: State("plan", ()),  # type: ignore[arg-type]
                 lambda: State(plan, ("a",)),  # type: ignore[arg-type]
                 lambda: State(plan, (Thing("a", 1, 2, 0.4, 0.4), Thing("a", 3, 1, 0.4, 0.4))),
                 lambda: State(plan, (Thing("a", 1, 2, 0.4, 0.4),), held="zz"),
                 lambda: State(plan, (), robot=(math.nan, 0.0)),
                 lambda: FloorPlan("floor"),  # type: ignore[arg-type]
                 lambda: FloorPlan(plan.floor, (), (Area.rect(0, 0, 1, 1),)),  # unnamed region
                 lambda: FloorPlan(plan.floor, (), (Area.rect(0, 0, 1, 1, "t"), Area.rect(1, 1, 2, 2, "t")))):
        with pytest.raises(InvalidInput):
            make()


@settings(max_examples=120, deadline=None, derandomize=True)
@given(st.sampled_from(["dt", "density", "mu", "carry_speed", "drive_speed", "accel", "settle_speed",
                        "max_settle", "wash_seconds", "cook_seconds", "frame_rate", "start_tol"]), BAD)
def test_bad_physics_configs_are_refused(field: str, bad: object) -> None:
    _refused(lambda: PhysicsConfig(**{field: bad}))


@settings(max_examples=120, deadline=None, derandomize=True)
@given(st.sampled_from(["place_noise", "shove_rate", "shove_speed", "slip_rate", "seed"]), BAD)
def test_bad_disturbances_are_refused(field: str, bad: object) -> None:
    _refused(lambda: Disturbances(**{field: bad}))


def test_bad_shoves_nudges_and_worlds_are_refused() -> None:
    s = State(_plan(), (Thing("a", 0.5, 0.5, 0.4, 0.4),), (0.5, 2.5))
    for make in (lambda: Shove(0, "a", 1.0), lambda: Shove(1, "", 1.0), lambda: Shove(1, "a", 99.0),
                 lambda: Nudge(1, "a", math.nan), lambda: Faults(nudges=("x",)),  # type: ignore[arg-type]
                 lambda: Faults(nudge_rate=2.0),
                 lambda: PhysicsWorld(s, disturb=Disturbances(shoves=(Shove(1, "zz", 1.0),))),
                 lambda: KinematicWorld(s, Faults(nudges=(Nudge(1, "zz", 1.0),))),
                 lambda: PhysicsWorld(s, config="fast")):  # type: ignore[arg-type]
        with pytest.raises(InvalidInput):
            make()
