"""The pymunk kitchen: real primitives, perception from bodies, disturbances, recovery."""

from __future__ import annotations

import pytest

from cases import FEASIBLE
from hpn import hpn, problems
from hpn.bench import run_one
from hpn.errors import InvalidProblem
from hpn.geometry import Interval
from hpn.state import ObjectState, State
from hpn.world.commands import RunCook, RunWash, Transfer
from hpn.world.physics import Disturbances, PhysicsConfig, PhysicsKitchen
from hpn.world.trace import load_frames, save_frames



@pytest.mark.parametrize(("name", "kw"), FEASIBLE)
def test_feasible_problems_are_solved_in_physics(name: str, kw: dict) -> None:
    p = problems.make(name, **kw)
    world = PhysicsKitchen(p.state)
    r = hpn(world, p.goal, p.domain())
    assert r.solved, r.failure
    final = world.observe()
    for f in p.goal:
        assert f.holds(final), f"{f} false in the final observed state"
    assert r.primitive_steps == len(world.trace)


@pytest.mark.slow
def test_cook_20_10_in_physics() -> None:
    p = problems.make("cook", objects=20, cook=10, seed=0)
    world = PhysicsKitchen(p.state, PhysicsConfig(frame_rate=0))
    r = hpn(world, p.goal, p.domain())
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())
    assert r.primitive_steps <= 150


def test_same_seed_same_final_state_and_trace_bit_for_bit() -> None:
    p = problems.make("cook", objects=4, cook=2, seed=1)
    runs = []
    for _ in range(2):
        w = PhysicsKitchen(p.state, disturb=Disturbances.default(5))
        hpn(w, p.goal, p.domain())
        runs.append(w)
    a, b = runs
    assert a.observe() == b.observe()
    assert [e.state for e in a.trace] == [e.state for e in b.trace]
    assert [e.command for e in a.trace] == [e.command for e in b.trace]
    assert a.frames == b.frames


def test_perception_reads_bodies_not_commands() -> None:
    p = problems.make("wash", seed=0)
    w = PhysicsKitchen(p.state, disturb=Disturbances(place_noise=0.01, seed=2))
    t0 = w.observe()["t0"]
    out = w.execute(Transfer("t0", t0.x, t0.x + 0.3))
    assert out.ok
    x = w.observe()["t0"].x
    assert x == pytest.approx(w._bodies["t0"].position.x - t0.width / 2)
    assert abs(x - (t0.x + 0.3)) > 1e-3  # the noisy placement is what is observed


def test_the_swept_volume_is_physical() -> None:
    """Carrying a box through an occupied path shoves the other box and reports the contact."""
    p = problems.make("wash", objects=3, seed=0)
    s = p.state
    order = s.in_counter_order()
    a, b = order[0], order[1]
    w = PhysicsKitchen(s)
    out = w.execute(Transfer(a.name, a.x, b.hi + 0.5))  # straight through b
    assert not out.ok and out.fault == "collision"
    assert b.name in out.contacts and b.name in out.detail
    assert w.observe()[b.name].x > b.x + 0.1  # b really got pushed


def test_wash_only_in_the_sink_cook_only_clean_on_the_stove() -> None:
    p = problems.make("wash", objects=2, seed=0)
    s = p.state
    w = PhysicsKitchen(s)
    t0 = s["t0"]
    out = w.execute(RunWash("t0"))
    assert not out.ok and out.fault == "not in sink" and not w.observe()["t0"].clean
    stove = s.region("stove")
    out = w.execute(Transfer("t0", t0.x, stove.lo + 0.01))
    if out.ok:  # path may be blocked by clutter in this layout
        out = w.execute(RunCook("t0"))
        assert not out.ok and out.fault == "not clean" and not w.observe()["t0"].cooked


def test_a_grasp_that_slips_is_a_fault_and_moves_nothing() -> None:
    p = problems.make("wash", seed=0)
    w = PhysicsKitchen(p.state, disturb=Disturbances(slip_rate=1.0))
    t0 = w.observe()["t0"]
    out = w.execute(Transfer("t0", t0.x, t0.x + 0.2))
    assert not out.ok and out.fault == "grasp slipped"
    assert w.observe()["t0"].x == pytest.approx(t0.x, abs=1e-4)


def test_transfer_of_an_object_not_where_expected_is_refused() -> None:
    p = problems.make("wash", seed=0)
    w = PhysicsKitchen(p.state)
    t0 = w.observe()["t0"]
    out = w.execute(Transfer("t0", t0.x + 0.5, t0.x + 0.8))
    assert not out.ok and out.fault == "not where expected"


def _state(objects: tuple[ObjectState, ...], regions: tuple[Interval, ...] = ()) -> State:
    return State(Interval(0.0, 5.0), regions or (Interval(0.0, 1.5, "warehouse"), Interval(2.0, 3.0, "sink"),
                                                 Interval(3.5, 4.5, "stove")), objects)


@pytest.mark.parametrize(
    ("state", "masses", "message"),
    [
        (_state((ObjectState("a", 0.1, 0.5), ObjectState("b", 0.4, 0.5))), None, "'a' and 'b' overlap"),
        (_state((ObjectState("a", 4.8, 0.5),)), None, "object 'a' .* is off the counter"),
        (_state((ObjectState("a", 0.1, 0.5),), (Interval(4.0, 6.0, "sink"),)), None, "region 'sink' .* outside"),
        (_state((ObjectState("a", 0.1, 0.5),)), {"a": 0.0}, "object 'a' has non-positive mass"),
        (_state((ObjectState("a", 0.1, 0.5),)), {"ghost": 1.0}, "unknown object 'ghost'"),
    ],
)
def test_bad_world_specifications_fail_at_construction(state: State, masses: dict | None, message: str) -> None:
    with pytest.raises(InvalidProblem, match=message):
        PhysicsKitchen(state, masses=masses)


def test_non_positive_sizes_are_refused() -> None:
    with pytest.raises(InvalidProblem, match="object 'a' has non-positive width"):
        PhysicsKitchen(_state((ObjectState("a", 0.1, 0.0),)))
    with pytest.raises(InvalidProblem, match="height must be positive"):
        PhysicsConfig(height=0.0)


def test_frames_round_trip_without_the_simulator(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = problems.make("wash", seed=0)
    w = PhysicsKitchen(p.state)
    r = hpn(w, p.goal, p.domain())
    assert r.solved and len(w.frames) > 10
    assert any(f.held for f in w.frames) and any("PickPlace" in f.label for f in w.frames)
    path = tmp_path / "trace.json"
    save_frames(path, w.frames, {"problem": p.name})
    frames, meta = load_frames(path)
    assert frames == w.frames and meta == {"problem": "wash"}


@pytest.mark.slow
def test_recovery_from_disturbances_beats_open_loop() -> None:
    seeds = range(12)
    closed = [run_one("cook", 6, 3, s, "hierarchical", 30.0, 1000, "physics", True, False) for s in seeds]
    blind = [run_one("cook", 6, 3, s, "hierarchical", 30.0, 1000, "physics", True, True) for s in seeds]
    n_closed, n_blind = sum(r.solved for r in closed), sum(r.solved for r in blind)
    assert n_closed >= 11, [r.note for r in closed if not r.solved]
    assert n_blind <= n_closed - 4
    assert any(r.replans > 0 for r in closed)  # monitoring did something
