"""Feasible kitchen problems off the beaten path: each is solved and executed in both worlds,
or refused at once with a reason; random solvable layouts (a witness plan first, then the goal)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hpn import ClearX, Goal, In, InconsistentGoal, Interval, ObjLoc, Overlaps, hpn
from hpn.fluents.kitchen import Clean, Cooked
from hpn.operators.kitchen_1d import domain as kitchen_1d_domain
from hpn.problems import kitchen_1d as problems
from hpn.world.commands import RunCook, RunWash, Transfer
from hpn.world.kitchen_1d.kinematic import KinematicWorld, check_layout
from hpn.world.kitchen_1d.state import ObjectState, State


def _worlds(state: State):  # type: ignore[no-untyped-def]
    from hpn.world.kitchen_1d.physics import PhysicsConfig, PhysicsWorld

    return [KinematicWorld(state), PhysicsWorld(state, PhysicsConfig(frame_rate=0))]


def _solve_in_both(state: State, goal: Goal) -> list[int]:
    """Solve in the kinematic and the physics world; return the primitive counts."""
    steps = []
    domain = kitchen_1d_domain(state)
    for world in _worlds(state):
        r = hpn(world, goal, domain)
        assert r.solved, f"{type(world).__name__}: {r.failure}"
        final = world.observe()
        assert goal.holds(final) and not final.faults
        assert all(e.outcome.ok for e in world.trace), [e.outcome for e in world.trace if not e.outcome.ok]
        check_layout(State(final.counter, final.regions, final.objects))  # a valid start state again
        steps.append(r.primitive_steps)
    return steps


def test_clearing_a_region_the_plan_itself_fills() -> None:
    p = problems.make("wash", seed=0)
    a, sink = p.obj("t0"), p.region("sink")
    assert _solve_in_both(p.state, Goal.of(Clean(a), ClearX(sink, frozenset()))) == [6, 6]
    assert _solve_in_both(p.state, Goal.of(Clean(a), ClearX(sink, frozenset()), In(a, p.region("warehouse")))) == [6, 6]


def test_clearing_a_region_that_is_empty_now() -> None:
    p = problems.make("wash", objects=1, seed=0)
    a, stove = p.obj("t0"), p.region("stove")
    assert _solve_in_both(p.state, Goal.of(Cooked(a), ClearX(stove, frozenset()))) == [5, 5]


def test_positive_overlaps_has_an_achiever() -> None:
    p = problems.make("wash", seed=0)
    assert _solve_in_both(p.state, Goal.of(Overlaps(p.obj("t0"), p.region("stove"), True))) == [4, 4]


def test_zero_slack_packing_plans_no_overlap() -> None:
    p = problems.make("pack", objects=3, seed=0)
    s = p.state
    wh = Interval(0.0, sum(o.width for o in s.objects), "warehouse")
    tight = State(s.counter, tuple(wh if r.name == "warehouse" else r for r in s.regions), s.objects)
    world = KinematicWorld(tight)
    goal = Goal(frozenset(In(o.obj, wh) for o in tight.objects))
    assert hpn(world, goal, kitchen_1d_domain(tight)).solved
    order = world.observe().in_counter_order()
    assert max(a.hi - b.x for a, b in zip(order, order[1:])) <= 1e-9  # abutting, never overlapping
    _solve_in_both(tight, goal)


def test_an_exact_place_beside_washing_and_cooking() -> None:
    """``ObjLoc`` with ``Clean`` / ``Cooked``: wash or cook first, then the exact place (planned
    hierarchically: the abstract move needs no start, so it may follow the abstract Wash / Cook)."""
    p = problems.make("wash", seed=0)
    a = p.obj("t0")
    here = p.state["t0"].x
    assert _solve_in_both(p.state, Goal.of(Clean(a), ObjLoc(a, here))) == [6, 6]  # washed, and back
    assert _solve_in_both(p.state, Goal.of(Cooked(a), ObjLoc(a, here + 0.3))) == [8, 8]
    q = problems.make("cook", objects=4, cook=2, seed=0)
    t0, t1 = q.obj("t0"), q.obj("t1")
    goal = Goal.of(Cooked(t0), ObjLoc(t0, q.state["t0"].x), Cooked(t1), In(t1, q.region("warehouse")))
    r = hpn(KinematicWorld(q.state), goal, q.domain())
    assert r.solved and r.tree.records[0].kind == "plan" and not any(x.kind == "fallback" for x in r.tree.records)
    _solve_in_both(q.state, goal)


def _stove_at_the_end() -> State:
    wh, sink, stove = Interval(0.0, 2.0, "warehouse"), Interval(3.0, 4.0, "sink"), Interval(4.3, 5.3, "stove")
    return State(Interval(0.0, 5.3), (wh, sink, stove), (ObjectState("t0", 0.1, 0.5), ObjectState("t1", 0.8, 0.5)))


def test_two_items_cooked_on_a_stove_at_the_counter_end() -> None:
    s = _stove_at_the_end()
    # The first one cooked waits at the stove's far end while the second cooks beside it.
    assert _solve_in_both(s, Goal.of(Cooked(s["t0"].obj), Cooked(s["t1"].obj))) == [9, 9]


def test_work_that_can_never_be_done_is_refused_before_any_primitive() -> None:
    s = _stove_at_the_end()
    wide = State(s.counter, s.regions, (ObjectState("t0", 0.1, 0.5), ObjectState("t1", 0.8, 0.6)))
    world = KinematicWorld(wide)
    with pytest.raises(InconsistentGoal, match="Cooked\\(t0\\) can never hold: t0 must be in the stove") as e:
        hpn(world, Goal.of(Cooked(wide["t0"].obj), Cooked(wide["t1"].obj)), kitchen_1d_domain(wide))
    assert "no room is left for t1" in str(e.value) and "need 0.1 more" in str(e.value)  # exact: abutting
    assert world.trace == []


def _short_counter(frac: float) -> tuple[State, Goal]:
    """cook(6, 3) with the free counter right of the stove cut to ``frac`` times the clutter's width."""
    p = problems.make("cook", objects=6, cook=3, seed=0)
    s = p.state
    clutter = sum(o.width for o in s.objects if o.name.startswith("c"))
    return State(Interval(s.counter.lo, s.region("stove").hi + frac * clutter), s.regions, s.objects), p.goal


def test_scarce_parking_is_solved_down_to_the_limit() -> None:
    state, goal = _short_counter(1.3)  # less free counter than clutter plus targets: parking packs tight
    assert _solve_in_both(state, goal) == [20, 20]


def test_scarce_parking_past_the_limit_says_how_much_is_missing() -> None:
    state, goal = _short_counter(1.2)
    # Exact: packed abutting (it read 0.023 while neighbours could overlap by the contact tolerance).
    with pytest.raises(InconsistentGoal, match="no room is left for c0 .* need 0.043 more"):
        hpn(KinematicWorld(state), goal, kitchen_1d_domain(state))


def test_near_the_limit_each_width_is_refused_at_once_or_solved() -> None:
    """Free counter swept in millimetre steps across the limit: never act and then give up.

    cook(4, 1): t0 must be washed, then cooked, so the three clutter objects end packed right of
    it on the stove. Below the limit the goal is refused before any primitive, naming the
    shortfall; from the limit up (zero slack) it is solved and executed. (Once both a band that
    packed neighbours overlapping by the contact tolerance, and one where the parking gaps used
    up the last few millimetres, acted, then failed exhausted.)
    """
    p = problems.make("cook", objects=4, cook=1, seed=0)
    s = p.state
    packed = s.region("stove").lo + sum(o.width for o in s.objects)  # t0 at the stove's left end
    for mm in range(-6, 8):
        tight = State(Interval(s.counter.lo, round(packed + mm / 1000, 6)), s.regions, s.objects)
        world = KinematicWorld(tight)
        if mm < 0:
            with pytest.raises(InconsistentGoal, match=f"no room is left for c0 .* need {-mm / 1000:.3g} more"):
                hpn(world, p.goal, kitchen_1d_domain(tight))
            assert world.trace == [], mm
        else:
            r = hpn(world, p.goal, kitchen_1d_domain(tight))
            assert r.solved, f"{mm} mm of slack: {r.failure} after {r.primitive_steps} primitives"
            assert p.goal.holds(world.observe()) and all(e.outcome.ok for e in world.trace)


# --- random solvable layouts: a witness plan is executed first, the goal is what it achieved ---
REGIONS = (Interval(0.0, 2.0, "warehouse"), Interval(3.5, 4.5, "sink"), Interval(4.8, 5.8, "stove"))
COUNTER = Interval(0.0, 8.0)


def _room(s: State, name: str) -> tuple[float, float]:
    """Left edges ``name`` can be carried to without passing (or hitting) a neighbour."""
    order = s.in_counter_order()
    i = next(k for k, o in enumerate(order) if o.name == name)
    lo = order[i - 1].hi if i > 0 else COUNTER.lo
    hi = (order[i + 1].x if i + 1 < len(order) else COUNTER.hi) - order[i].width
    return lo, hi


@st.composite
def witnessed(draw: st.DrawFn) -> tuple[State, Goal]:
    """A random layout, then random purposeful work (carry to a region, wash, cook) that succeeds."""
    n = draw(st.integers(1, 4))
    objs, x = [], 0.0
    for i in range(n):
        w = draw(st.integers(30, 60)) / 100
        x += draw(st.integers(5, 120)) / 100
        if x + w > COUNTER.hi:
            break
        objs.append(ObjectState(f"o{i}", round(x, 2), w))
        x += w
    start = State(COUNTER, REGIONS, tuple(objs))
    world = KinematicWorld(start)
    for _ in range(draw(st.integers(1, 8))):
        s = world.observe()
        o = draw(st.sampled_from(s.objects))
        region = draw(st.sampled_from(REGIONS + (COUNTER,)))
        lo, hi = _room(s, o.name)
        lo, hi = max(lo, region.lo), min(hi, region.hi - o.width)
        if hi < lo:
            continue
        target = round(lo + draw(st.floats(0, 1)) * (hi - lo), 3)
        target = min(max(target, lo), hi)
        assert world.execute(Transfer(o.name, o.x, target)).ok
        if region.name == "sink":
            world.execute(RunWash(o.name))
        elif region.name == "stove":
            world.execute(RunCook(o.name))
    end = world.observe()
    wanted: list = []
    for o in end.objects:
        if o.cooked and not start[o.name].cooked:
            wanted.append(Cooked(o.obj))
        elif o.clean and not start[o.name].clean:
            wanted.append(Clean(o.obj))
        region = next((r for r in REGIONS if r.contains(o.x, o.hi)), None)
        if draw(st.integers(0, 4)) == 0:
            wanted.append(ObjLoc(o.obj, o.x))  # exactly where the witness left it
        elif region is not None and draw(st.booleans()):
            wanted.append(In(o.obj, region))
        elif region is None and draw(st.booleans()):
            wanted += [f for f in (Overlaps(o.obj, r, False) for r in REGIONS) if f.holds(end)]
    if not wanted:
        o = end.objects[0]
        away = Overlaps(o.obj, REGIONS[1], False)
        wanted.append(away if away.holds(end) else ObjLoc(o.obj, o.x))
    goal = Goal(frozenset(wanted))
    assert goal.holds(end), f"the witness does not reach {goal.false_in(end)}"  # feasible by construction
    return start, goal


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(witnessed())
def test_random_solvable_layouts_are_solved(case: tuple[State, Goal]) -> None:
    start, goal = case
    world = KinematicWorld(start)
    r = hpn(world, goal, kitchen_1d_domain(start))
    assert r.solved, f"{goal} from {start.objects}: {r.failure}"
    assert goal.holds(world.observe())
    assert all(e.outcome.ok for e in world.trace)
