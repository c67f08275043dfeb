"""The 2-D kitchen in pymunk: plans executed in rigid-body physics, perception, disturbances, pictures."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from hpn import HPNConfig, hpn
from hpn.errors import InvalidTrace
from hpn.problems import kitchen_2d as problems_2d
from hpn.replay.kitchen_2d import draw_frame, save_movie
from hpn.world.commands import RunCook, RunWash
from hpn.world.kitchen_2d.physics import Disturbances, PhysicsWorld, Shove
from hpn.world.kitchen_2d.state import Carry, Frame
from hpn.world.trace import load_frames, save_frames


def make_carrier(*args: object, **kw: object) -> problems_2d.Problem:
    """These tests pin the carrier robot's physics (the arm robot's are in test_physics_arm.py)."""
    return problems_2d.make(*args, robot="carrier", **kw)  # type: ignore[arg-type]


def run(p: problems_2d.Problem, disturb: Disturbances | None = None):  # noqa: ANN201
    w = PhysicsWorld(p.state, disturb=disturb or Disturbances())
    r = hpn(w, p.goal, p.domain(), HPNConfig())
    return r, w


@pytest.mark.parametrize("name", ["swap", "wash_all", "pass"])
def test_plans_run_in_physics_and_reach_the_goal(name: str) -> None:
    p = make_carrier(name)
    r, w = run(p)
    assert r.solved, r.failure
    assert p.goal.holds(w.observe()) and not w.observe().faults
    assert all(e.outcome.ok for e in w.trace), [e.outcome for e in w.trace if not e.outcome.ok]
    assert w.sim_seconds > 0 and w.frames


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_default_disturbances_are_recovered_from_by_monitoring(seed: int) -> None:
    p = make_carrier("cook", objects=8, cook=4, seed=seed)
    r, w = run(p, Disturbances.default(seed))
    assert r.solved, r.failure
    assert p.goal.holds(w.observe())


def test_a_scheduled_shove_is_seen_and_replanned_for() -> None:
    p = make_carrier("wash_all")
    r, w = run(p, Disturbances(shoves=(Shove(2, "d0", 0.0, -0.8),)))
    assert r.solved and p.goal.holds(w.observe())
    assert any(e.disturbed for e in w.trace)


def test_same_seed_same_trace_and_frames() -> None:
    p = make_carrier("wash")
    _, w1 = run(p, Disturbances.default(4))
    _, w2 = run(make_carrier("wash"), Disturbances.default(4))
    assert [(e.command, e.outcome, e.disturbed) for e in w1.trace] == [(e.command, e.outcome, e.disturbed)
                                                                        for e in w2.trace]
    assert w1.frames == w2.frames


def test_carrying_into_a_box_is_a_collision_naming_it() -> None:
    s = make_carrier("swap").state
    a, b = s["a"], s["b"]
    w = PhysicsWorld(s)
    out = w.execute(Carry("b", (b.pose, (a.x - 0.6, a.y))))
    assert not out.ok and out.fault == "collision" and "a" in out.contacts


def test_wash_only_in_the_sink_cook_only_clean_on_the_stove() -> None:
    p = make_carrier("wash")
    w = PhysicsWorld(p.state)
    assert not w.execute(RunWash("a")).ok  # a is in the pantry
    assert w.observe()["e"].clean  # e is in the sink
    out = w.execute(RunCook("e"))
    assert not out.ok and "not in stove" in out.fault


def test_perception_reads_bodies_not_commands() -> None:
    p = make_carrier("swap")
    w = PhysicsWorld(p.state, disturb=Disturbances(place_noise=0.0008, seed=1))
    a = p.state["a"]
    w.execute(Carry("a", (a.pose, (a.x, a.y + 1.0))))
    seen = w.observe()["a"]
    assert 0 < abs(seen.y - (a.y + 1.0)) + abs(seen.x - a.x) < 0.01  # placed with noise, and read as such


def test_frames_draw_save_and_load_without_pymunk(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = make_carrier("swap")
    _, w = run(p)
    mid = next(f for f in w.frames if f.sweep)  # a carry is running: its swept volume is in the frame
    fig = draw_frame(mid, p.state)
    assert "step" in fig.axes[0].get_title(loc="left")
    path = tmp_path / "frames.json"
    save_frames(path, w.frames, {"problem": "swap"})
    r = subprocess.run([sys.executable, "-c", textwrap.dedent(f"""
        import sys
        sys.modules['pymunk'] = None
        from hpn.world.kitchen_2d.state import Frame
        from hpn.world.trace import load_frames
        frames, meta = load_frames({str(path)!r}, Frame)
        assert meta == {{'problem': 'swap'}} and len(frames) == {len(w.frames)}
    """)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    frames, _ = load_frames(path, Frame)
    assert frames == w.frames


@pytest.mark.parametrize("how", ["time backwards", "held not a body", "body changes size", "NaN"])
def test_a_physics_trace_spoilt_is_refused_naming_the_field(how: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The checks of hpn.world.trace, on a real 2-D run's trace (they apply to both kitchens)."""
    import json

    p = make_carrier("swap")
    _, w = run(p)
    path = tmp_path / "frames.json"
    save_frames(path, w.frames, {})
    doc = json.loads(path.read_text())
    last = len(doc["frames"]) - 1
    f = doc["frames"][last]
    if how == "time backwards":
        f["t"] = doc["frames"][0]["t"] - 0.5
        where = f"frames[{last}].t: time goes backwards"
    elif how == "held not a body":
        f["held"] = "robot"
        where = f"frames[{last}].held"
    elif how == "body changes size":
        f["bodies"][0]["h"] += 0.01
        where = f"frames[{last}].bodies[0].h: body {f['bodies'][0]['name']!r} changes size"
    else:
        f["robot"][1] = float("nan")
        where = f"frames[{last}].robot[1]: expected a finite number"
    path.write_text(json.dumps(doc))
    with pytest.raises(InvalidTrace, match=f"^{path}: " + where.replace("[", r"\[").replace("]", r"\]")):
        load_frames(path, Frame)


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_movies_are_written(suffix: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = make_carrier("swap")
    _, w = run(p)
    out = save_movie(tmp_path / f"swap{suffix}", w.frames, p.state, max_frames=8)
    data = out.read_bytes()
    assert len(data) > 1000
    assert data[:3] == b"GIF" if suffix == ".gif" else data[4:8] == b"ftyp"


def test_the_tree_beside_the_replay_jumps_to_each_calls_frames() -> None:
    from hpn.replay.kitchen_2d import frames_by_plan, html_replay_with_tree

    p = make_carrier("swap")
    r, w = run(p)
    ranges = frames_by_plan(w.frames, r.tree)
    root = r.tree.records[0].id
    assert set(ranges) == {rec.id for rec in r.tree.records if rec.id in ranges} and root in ranges
    lo, hi = ranges[root]
    for rec in r.tree.records:  # a call's frames lie within its parent's
        if rec.parent is not None and rec.id in ranges and rec.parent in ranges:
            assert ranges[rec.parent][0] <= ranges[rec.id][0] <= ranges[rec.id][1] <= ranges[rec.parent][1]
    assert all(w.frames[i].step >= 1 for i in range(lo, hi + 1))
    html = html_replay_with_tree(w.frames, p.state, r.tree, max_frames=5)
    assert html.count("<details") == len(r.tree.records) and "onclick" in html and "<script>" in html


@pytest.mark.parametrize("kitchen", ["kitchen_1d", "kitchen_2d"])
def test_random_shoves_in_a_kitchen_with_no_box_are_refused_up_front(kitchen: str) -> None:
    from dataclasses import replace

    from hpn import InvalidConfig, kitchens

    k = kitchens.get(kitchen)
    empty = replace(k.make_problem("wash" if kitchen == "kitchen_1d" else "swap").state, objects=())
    physics = k.module("physics")
    with pytest.raises(InvalidConfig, match="shove_rate > 0 needs a box to shove"):
        physics.PhysicsWorld(empty, disturb=physics.Disturbances(shove_rate=1.0))


# ------------------------------------------------------------------ the closet: contact, memory
def closet_swap():  # noqa: ANN201
    """A kitchen with a closet off it (one doorway, 0.6 m), a box in the closet's corner, flush against two
    walls, and a box in the kitchen: they trade places. Every carry ends or starts flush against a wall."""
    import shapely

    from hpn.fluents.base import Goal
    from hpn.fluents.placement import ObjLoc
    from hpn.geometry.plane import Area
    from hpn.world.kitchen_2d.state import FloorPlan, State, Thing

    floor = Area(shapely.union_all([shapely.box(0.0, 0.0, 5.0, 4.0), shapely.box(5.0, 1.7, 5.2, 2.3),
                                    shapely.box(5.2, 1.4, 6.0, 2.6)]), "floor")
    s = State(FloorPlan(floor), (Thing("a", 5.8, 1.6, 0.4, 0.4), Thing("b", 2.5, 2.0, 0.4, 0.4)), (1.0, 1.0))
    goal = Goal.of(ObjLoc(s["a"].obj, (2.5, 2.0)), ObjLoc(s["b"].obj, (5.8, 1.6)))
    return problems_2d.Problem("closet_swap", s, goal, "a and b trade places; a starts in the closet's corner")


def test_a_swap_through_a_closet_runs_as_in_the_kinematic_world() -> None:
    """Measured before: the physics world refused the first carry out of the corner (it counted the resting
    contacts with the walls as collisions, or the box overshot into the wall it was set down against)."""
    from hpn.world.kitchen_2d.kinematic import KinematicWorld

    p = closet_swap()
    kin = hpn(KinematicWorld(p.state), p.goal, p.domain())
    r, w = run(p)
    assert kin.solved and r.solved, r.failure
    # Out of the closet, b in, a to b's place: three carries, each a move, a pick and a place of the arm.
    assert r.primitive_steps == kin.primitive_steps == 9
    assert all(e.outcome.ok for e in w.trace), [e.outcome for e in w.trace if not e.outcome.ok]
    assert not w.observe().faults


# ------------------------------------------------------------------ faults about other objects
def clutter_swap():  # noqa: ANN201
    """swap, with two clutter boxes on the open floor that the goal never mentions."""
    from dataclasses import replace

    from hpn.world.kitchen_2d.state import Thing

    p = make_carrier("swap")
    s = replace(p.state, objects=(*p.state.objects, Thing("c1", 1.0, 0.6, 0.4, 0.4), Thing("c2", 1.6, 0.6, 0.4, 0.4)))
    return problems_2d.Problem("clutter_swap", s, p.goal)


class Scripted(PhysicsWorld):
    """After the first primitive, :meth:`script` breaks something (a scripted fault, not a seeded one)."""

    def execute(self, command):  # type: ignore[no-untyped-def]
        out = super().execute(command)
        if self._steps == 1:
            self.script()
        return out

    def script(self) -> None:
        raise NotImplementedError


@pytest.mark.parametrize(("still", "pressed"), [("c1", "c2"), ("a", "c1")], ids=["clutter", "clutter into a"])
def test_boxes_pressed_together_mid_run_are_planned_around(still: str, pressed: str) -> None:
    """Two clutter boxes, or a clutter box and one the goal needs: a few mm into each other they are still boxes."""
    p = clutter_swap()

    class Pressed(Scripted):
        def script(self) -> None:  # pressed 6 mm into the other: no longer a pose of the model
            other = self._bodies[still]
            self._bodies[pressed].position = (other.position.x - 0.4 + 0.006, other.position.y)

    w = Pressed(p.state)
    seen: list[tuple[str, ...]] = []
    observe = w.observe

    def watched():  # type: ignore[no-untyped-def]
        s = observe()
        seen.extend(f.objects for f in s.faults)
        return s

    w.observe = watched  # type: ignore[method-assign]
    r = hpn(w, p.goal, p.domain())
    assert tuple(sorted((still, pressed))) in seen  # perception did report it, naming both boxes
    assert r.solved, r.failure
    assert p.goal.holds(r.state) and r.primitive_steps <= 5
    if still == "c1":
        assert abs(r.state["c2"].x - (r.state["c1"].x - 0.4)) < 0.01  # re-observed where it really is


def test_the_goals_own_box_broken_ends_the_run_quoting_it() -> None:
    p = clutter_swap()

    class Turned(Scripted):
        def script(self) -> None:
            self._bodies["b"].angle = 0.3

    w = Turned(p.state)
    r = hpn(w, p.goal, p.domain())
    assert not r.solved and r.primitive_steps == 1
    assert r.failure.startswith("the world reports a fault, so the goal cannot hold: b turned by 0.30 rad")
    assert w.observe().faults[0].objects == ("b",)


# ------------------------------------------------------------------ disturbances happen
@pytest.mark.parametrize("seed", [0, 1])
def test_the_default_shoves_move_the_boxes_they_strike(seed: int) -> None:
    from hpn.world.kitchen_2d.state import Drive

    s = make_carrier("cook", objects=8, cook=4, seed=seed).state
    w = PhysicsWorld(s, disturb=Disturbances.default(seed))
    shoved = 0
    for _ in range(40):
        before = w.observe()
        w.execute(Drive(before.robot))  # the base stays where it is: only a shove moves a box
        after = w.observe()
        for name in w.trace[-1].disturbed:
            shoved += 1
            assert max(abs(after[name].x - before[name].x), abs(after[name].y - before[name].y)) > 0.01
        if not w.trace[-1].disturbed:
            assert all(abs(after[n].x - before[n].x) + abs(after[n].y - before[n].y) < 1e-6 for n in s.names)
    assert 2 <= shoved <= 15  # 15% of 40 primitives: about 6


@pytest.mark.parametrize("seed", [0, 1])
def test_the_default_kinematic_nudges_move_the_boxes_they_strike(seed: int) -> None:
    from hpn.world.kitchen_2d.kinematic import Faults, KinematicWorld
    from hpn.world.kitchen_2d.state import Drive

    s = make_carrier("cook", objects=8, cook=4, seed=seed).state
    w = KinematicWorld(s, Faults.default(seed))
    nudged = moved = 0
    for _ in range(40):
        before = w.observe()
        w.execute(Drive(before.robot))
        after = w.observe()
        changed = {n for n in s.names if after[n].pose != before[n].pose}
        assert changed <= set(w.trace[-1].disturbed)  # nothing moves unless nudged
        nudged += len(w.trace[-1].disturbed)
        moved += len(changed)
    assert nudged >= 2 and moved >= 1  # a nudge into a neighbour stops at contact: it may not move at all
