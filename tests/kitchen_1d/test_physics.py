"""The pymunk kitchen: real primitives, perception from bodies, disturbances, recovery."""

from __future__ import annotations

import pytest
from cases import FEASIBLE

from hpn import hpn
from hpn.bench.episode import run_one
from hpn.errors import InvalidProblem
from hpn.geometry.line import Interval
from hpn.problems import kitchen_1d as problems
from hpn.world.commands import RunCook, RunWash, Transfer
from hpn.world.kitchen_1d.physics import Disturbances, PhysicsConfig, PhysicsWorld
from hpn.world.kitchen_1d.state import ObjectState, State
from hpn.world.trace import load_frames, save_frames


@pytest.mark.parametrize(("name", "kw"), FEASIBLE)
def test_feasible_problems_are_solved_in_physics(name: str, kw: dict) -> None:
    p = problems.make(name, **kw)
    world = PhysicsWorld(p.state)
    r = hpn(world, p.goal, p.domain())
    assert r.solved, r.failure
    final = world.observe()
    for f in p.goal:
        assert f.holds(final), f"{f} false in the final observed state"
    assert r.primitive_steps == len(world.trace)


@pytest.mark.slow
def test_cook_20_10_in_physics() -> None:
    p = problems.make("cook", objects=20, cook=10, seed=0)
    world = PhysicsWorld(p.state, PhysicsConfig(frame_rate=0))
    r = hpn(world, p.goal, p.domain())
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())
    assert r.primitive_steps <= 150


def test_same_seed_same_final_state_and_trace_bit_for_bit() -> None:
    p = problems.make("cook", objects=4, cook=2, seed=1)
    runs = []
    for _ in range(2):
        w = PhysicsWorld(p.state, disturb=Disturbances.default(5))
        hpn(w, p.goal, p.domain())
        runs.append(w)
    a, b = runs
    assert a.observe() == b.observe()
    assert [e.state for e in a.trace] == [e.state for e in b.trace]
    assert [e.command for e in a.trace] == [e.command for e in b.trace]
    assert a.frames == b.frames


def test_perception_reads_bodies_not_commands() -> None:
    p = problems.make("wash", seed=0)
    w = PhysicsWorld(p.state, disturb=Disturbances(place_noise=0.01, seed=2))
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
    w = PhysicsWorld(s)
    out = w.execute(Transfer(a.name, a.x, b.hi + 0.5))  # straight through b
    assert not out.ok and out.fault == "collision"
    assert b.name in out.contacts and b.name in out.detail
    assert w.observe()[b.name].x > b.x + 0.1  # b really got pushed


def test_wash_only_in_the_sink_cook_only_clean_on_the_stove() -> None:
    # A free counter: every transfer below has a clear path (and must succeed).
    s = _state((ObjectState("a", 3.0, 0.4), ObjectState("b", 0.2, 0.4, clean=True),
                ObjectState("c", 4.05, 0.4)))
    sink, stove = s.region("sink"), s.region("stove")
    w = PhysicsWorld(s)

    def at(name: str, lo: float) -> None:
        out = w.execute(Transfer(name, w.observe()[name].x, lo))
        assert out.ok, out
        o = w.observe()[name]
        assert abs(o.x - lo) < 1e-3

    out = w.execute(RunWash("a"))  # a lies between the sink and the stove
    assert not out.ok and out.fault == "not in sink" and not w.observe()["a"].clean
    at("a", stove.lo + 0.05)
    assert stove.contains(w.observe()["a"].x, w.observe()["a"].hi)
    out = w.execute(RunCook("a"))  # on the stove, but dirty
    assert not out.ok and out.fault == "not clean"
    assert not w.observe()["a"].cooked and not w.observe()["c"].cooked
    at("a", sink.lo + 0.3)
    out = w.execute(RunWash("a"))
    assert out.ok and w.observe()["a"].clean and not w.observe()["b"].cooked
    at("a", stove.lo + 0.05)
    out = w.execute(RunCook("a"))
    final = w.observe()
    assert out.ok and final["a"].cooked
    assert not final["c"].cooked  # dirty, though on the stove
    assert not final["b"].cooked  # clean, but not on the stove


def test_a_grasp_that_slips_is_a_fault_and_moves_nothing() -> None:
    p = problems.make("wash", seed=0)
    w = PhysicsWorld(p.state, disturb=Disturbances(slip_rate=1.0))
    t0 = w.observe()["t0"]
    out = w.execute(Transfer("t0", t0.x, t0.x + 0.2))
    assert not out.ok and out.fault == "grasp slipped"
    assert w.observe()["t0"].x == pytest.approx(t0.x, abs=1e-4)


def test_transfer_of_an_object_not_where_expected_is_refused() -> None:
    p = problems.make("wash", seed=0)
    w = PhysicsWorld(p.state)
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
        PhysicsWorld(state, masses=masses)


def test_non_positive_sizes_are_refused() -> None:
    with pytest.raises(InvalidProblem, match="object 'a' has non-positive width"):
        PhysicsWorld(_state((ObjectState("a", 0.1, 0.0),)))
    with pytest.raises(InvalidProblem, match="height must be positive"):
        PhysicsConfig(height=0.0)


def test_frames_round_trip_without_the_simulator(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = problems.make("wash", seed=0)
    w = PhysicsWorld(p.state)
    r = hpn(w, p.goal, p.domain())
    assert r.solved and len(w.frames) > 10
    assert any(f.held for f in w.frames) and any("PickPlace" in f.label for f in w.frames)
    path = tmp_path / "trace.json"
    save_frames(path, w.frames, {"problem": p.name})
    frames, meta = load_frames(path)
    assert frames == w.frames and meta == {"problem": "wash"}


SEEDS = range(50)  # the README's table: 50 seeds of cook(6, 3) with Disturbances.default(seed)


@pytest.mark.slow
def test_recovery_from_disturbances_beats_open_loop() -> None:
    """The README's physics table, measured: HPN 50/50 under real shoves and slips; open loop far worse.

    About 50 s: every seed is run with monitoring (HPN), open loop (the
    primitives of an undisturbed kinematic run, replayed unobserved) and open
    loop retrying slipped grasps. Disturbances are counted from the world's
    trace, so a run without shoves or slips cannot pass for a recovery.
    """
    def runs(open_loop: bool, retry: bool) -> list:  # type: ignore[type-arg]
        return [run_one("cook", 6, 3, s, "hierarchical", 30.0, 1000, "physics", True, open_loop, retry) for s in SEEDS]

    closed, blind, retry = runs(False, False), runs(True, False), runs(True, True)
    n = len(SEEDS)
    # The disturbances really happened, in every kind of run (same seeds, same profile).
    for rows in (closed, blind, retry):
        assert sum(r.shoves for r in rows) >= 2 * n, [r.shoves for r in rows]
        assert sum(r.slips for r in rows) >= n // 3, [r.slips for r in rows]
        assert sum(1 for r in rows if r.shoves) >= 0.8 * n
    # HPN recovered from them: every run solved, most of them after being shoved or after a slip.
    assert sum(r.solved for r in closed) == n, [(r.seed, r.note) for r in closed if not r.solved]
    assert sum(1 for r in closed if r.solved and r.shoves and r.slips) >= n // 4
    assert sum(r.replans > 0 for r in closed) >= n // 4  # monitoring did something
    # Without monitoring the same disturbances defeat most runs; retrying grasps helps only so far.
    n_blind, n_retry = sum(r.solved for r in blind), sum(r.solved for r in retry)
    assert n_blind <= 0.6 * n, n_blind
    assert n_blind <= n_retry <= n - 5, (n_blind, n_retry)

