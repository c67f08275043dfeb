"""Frames and state plots of the arm robot: its base, its gripper on the grasp side, the sweeps, captions in words.

Frames are built here by hand or from kinematic traces (the kinematic world records none): one frame per
primitive, at its start, with the route and swept volume the physics world would record for it.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
import shapely
from matplotlib.colors import to_rgba
from matplotlib.patches import Circle, Polygon, Rectangle
from PIL import Image

from hpn import kitchens
from hpn.errors import InvalidInput
from hpn.executive import hpn
from hpn.geometry.plane import Area
from hpn.problems import kitchen_2d as problems_2d
from hpn.replay import kitchen_2d as replay
from hpn.replay.kitchen_2d import MIN_WIDTH, caption, command_of, draw_frame, draw_state, frame_caption, save_png
from hpn.world.commands import RunCook, RunWash
from hpn.world.kitchen_2d.state import (
    ROBOT_RADIUS,
    Body,
    Carry,
    Drive,
    FloorPlan,
    Frame,
    Move,
    Pick,
    Place,
    State,
    Thing,
)

RED = to_rgba("red")


def _swap() -> State:
    return problems_2d.make("swap").state  # the arm robot; boxes a, b on the table; the sink at x 2.95-3.6, y 3.8-4.45


def _bodies(state: State) -> tuple[Body, ...]:
    return tuple(Body(t.name, t.x, t.y, t.w, t.h, 0.0, t.clean, t.cooked) for t in state.objects)


def _frame(state: State, command: Any = None, *, label: str = "", t: float = 1.0, step: int = 1) -> Frame:
    """The frame at the start of ``command`` in ``state`` (a Place's box gripped from the state's grip side)."""
    arm = state.arm
    path: tuple = ()
    sweep: tuple = ()
    side = state.grip[1] if state.grip else ""
    gripped = state.grip[0] if state.grip else ""
    if isinstance(command, (Move, Place)) and arm is not None:
        path = command.path
        box = state[command.obj] if isinstance(command, Place) else None
        area = arm.swept(path, box.w, box.h, side) if box else arm.swept(path)
        sweep = tuple(area.geom.convex_hull.exterior.coords)
    if isinstance(command, Pick):
        gripped, side = command.obj, command.side
    held = command.obj if isinstance(command, Carry) else None
    if held:
        path = command.path
    return Frame(t, step, label or repr(command), _bodies(state), state.robot, held, path, sweep,
                 arm.base if arm else 0.0, side, gripped)


def _gripping(state: State, name: str, side: str) -> State:
    """``state`` with its robot at the grasping pose of ``name`` from ``side``, gripping it."""
    t = state[name]
    return replace(state, robot=state.arm.grasp_pose(t.pose, t.w, t.h, side), grip=(name, side))


def _rects(fig: Any) -> list[Rectangle]:
    return [p for p in fig.axes[0].patches if isinstance(p, Rectangle)]


def _robot_parts(fig: Any, state: State) -> list[tuple[float, float, float, float]]:
    """The drawn rectangles that are not boxes nor the floor plan: the robot's base and gripper, as bounds."""
    box_sizes = {(round(t.w, 6), round(t.h, 6)) for t in state.objects}
    out = []
    for r in _rects(fig):
        w, h = r.get_width(), r.get_height()
        if (round(w, 6), round(h, 6)) not in box_sizes:
            x, y = r.get_xy()
            out.append((x, y, x + w, y + h))
    return out


# ------------------------------------------------------------------------------------------ captions
def test_a_move_is_captioned_by_where_it_ends() -> None:
    s = _swap()
    a = s["a"]
    at_grasp = s.arm.grasp_pose(a.pose, a.w, a.h, "below")
    assert caption(Move((s.robot, at_grasp)), s) == "move to pick a"
    assert caption(Move((s.robot, (3.275, 4.1))), s) == "move to the sink"
    assert caption(Move((s.robot, (2.0, 2.0))), s) == "move to the floor"


@pytest.mark.parametrize("side, words", [("left", "its left side"), ("right", "its right side"),
                                         ("below", "its bottom side"), ("above", "its top side")])
def test_a_pick_names_the_box_and_its_side(side: str, words: str) -> None:
    assert caption(Pick("b", side), _swap()) == f"pick b from {words}"


def test_a_place_names_the_region_the_box_ends_in_not_the_robot() -> None:
    s = _gripping(_swap(), "a", "below")
    # Gripped from below, the box rides 0.38 m above the robot: the robot ends on the floor, the box in the sink.
    assert caption(Place("a", (s.robot, (3.275, 3.6))), s) == "carry a to the sink"
    assert caption(Place("a", (s.robot, (3.275, 3.0))), s) == "carry a to the floor"
    # With no grip recorded, the box keeps its offset from the robot.
    loose = replace(s, grip=None)
    assert caption(Place("a", (s.robot, (3.275, 3.6))), loose) == "carry a to the sink"


def test_a_region_inside_another_is_the_one_named() -> None:
    counter = Area(shapely.box(0.1, 0.1, 1.9, 0.9), "counter")
    sink = Area(shapely.box(1.0, 0.2, 1.6, 0.8), "sink")  # the sink is set in the counter
    s = State(FloorPlan(Area(shapely.box(0, 0, 2, 1.5), "floor"), regions=(counter, sink)),
              (Thing("a", 0.5, 0.5, 0.3, 0.3),), robot=(1.5, 1.2), arm=_swap().arm)
    assert caption(Move((s.robot, (1.3, 0.5))), s) == "move to the sink"
    assert caption(Move((s.robot, (0.5, 0.2))), s) == "move to the counter"


def test_the_carriers_commands_and_the_processes_are_captioned() -> None:
    s = problems_2d.make("swap", robot="carrier").state
    assert caption(Carry("a", (s["a"].pose, (3.275, 4.1))), s) == "carry a to the sink"
    assert caption(Carry("a", (s["a"].pose, (2.0, 2.0))), s) == "carry a to the floor"
    assert caption(Drive(s["b"].pose), s) == "drive under b"
    assert caption(Drive((1.0, 1.0)), s) == "drive to the pantry"
    assert caption(RunWash("a"), s) == "wash a"
    assert caption(RunCook("b"), s) == "cook b"


def test_bad_captions_are_refused_naming_the_field() -> None:
    s = _swap()
    with pytest.raises(InvalidInput, match="Pick.obj names no box"):
        caption(Pick("zz", "left"), s)
    with pytest.raises(InvalidInput, match="Pick.side must be one of"):
        caption(Pick("a", "behind"), s)
    with pytest.raises(InvalidInput, match="Move.path must be a non-empty"):
        caption(Move(()), s)
    with pytest.raises(InvalidInput, match="command must be a Move"):
        caption("wash a", s)
    with pytest.raises(InvalidInput, match="state must be a 2-D kitchen State"):
        caption(RunWash("a"), None)  # type: ignore[arg-type]


ANNOUNCED = ("Pick(l=(5.7125, 0.625), obj='a', side='left')@1  [plan 4, step 2/3, depth 2]\n"
             "subgoal: Holding(a, left)")


def test_a_frame_caption_says_the_primitive_in_words_then_the_operator_level_and_plan_step() -> None:
    s = _swap()
    text = frame_caption(_frame(s, Pick("a", "left"), label=ANNOUNCED, t=2.5, step=7), s)
    first, second, third = text.split("\n")
    assert first == "t =   2.5 s   step 7: pick a from its left side"
    assert second == "Pick at level 1   plan 4, step 2 of 3   depth 2"
    assert third == "subgoal: Holding(a, left)"


def test_a_label_already_in_words_is_kept_and_the_announcement_after_it_read() -> None:
    s = _swap()
    f = _frame(s, label="pick a from its left side\n" + ANNOUNCED)
    first, second, _ = frame_caption(f, s).split("\n")
    assert first.endswith("step 1: pick a from its left side") and second.startswith("Pick at level 1")
    assert frame_caption(_frame(s, label="goal reached: every goal fluent holds"), s).endswith(
        "goal reached: every goal fluent holds")
    # without the run's start state (no floor plan to read), the announced operator's name
    assert frame_caption(_frame(s, label=ANNOUNCED)).split("\n")[0].endswith("step 1: Pick")


def test_the_command_is_read_from_the_frame_or_its_label() -> None:
    s = _swap()
    move = Move((s.robot, (2.0, 2.0)))
    assert command_of(_frame(s, move, label="Move(...)@1")) == move
    g = _gripping(s, "a", "left")
    place = Place("a", (g.robot, (2.0, 2.0)))
    assert command_of(_frame(g, place)) == place
    held_only = replace(_frame(g, place), gripped="", held="a")  # a world that says held while carrying
    assert command_of(held_only) == place
    assert len(_robot_parts(draw_frame(held_only, g), g)) == 2  # base and gripper
    assert command_of(_frame(s, label="Wash(obj=a)@0  [plan 1, step 1/1, depth 0]")) == RunWash("a")
    assert command_of(_frame(s, label="RunCook(obj='b')")) == RunCook("b")
    assert command_of(_frame(s, label="Move(path=((3.5, 0.9), (2.0, 2.5)))")) == Move(((3.5, 0.9), (2.0, 2.5)))
    assert command_of(_frame(s, label="something else")) is None


# ------------------------------------------------------------------------------------------ pictures
def test_a_frame_png_is_at_least_800_pixels_wide(tmp_path: Path) -> None:
    s = _swap()
    with Image.open(save_png(tmp_path / "f.png", _frame(s, Pick("a", "left")), s)) as im:
        assert im.size[0] >= 800
    # A small kitchen's frame too (its floor alone would make a narrow figure).
    small = State(FloorPlan(Area(shapely.box(0, 0, 2, 1.5), "floor"),
                            regions=(Area(shapely.box(0.1, 0.1, 0.9, 0.9), "sink"),)),
                  (Thing("a", 0.5, 0.5, 0.3, 0.3),), robot=(1.5, 1.0), arm=s.arm)
    with Image.open(save_png(tmp_path / "small.png", _frame(small, RunWash("a")), small)) as im:
        assert im.size[0] >= MIN_WIDTH >= 800
    assert replay.render(_frame(small, RunWash("a")), small).shape[1] >= 800


def test_a_gripping_frame_draws_the_base_and_the_gripper_on_the_grasp_side() -> None:
    s = _gripping(_swap(), "a", "left")  # the robot stands to a's left and grips its left face
    arm, a = s.arm, s["a"]
    fig = draw_frame(_frame(s, Place("a", (s.robot, (4.0, 2.0)))), s)
    parts = sorted(_robot_parts(fig, s))
    base, gripper = arm.parts(s.robot, a.w, a.h, "left")[:2]
    assert len(parts) == 2 and all(p == pytest.approx(q) for p, q in zip(parts, sorted([base, gripper])))
    # the gripper sits between the base and the box's left face
    gx0, _, gx1, _ = gripper
    assert s.robot[0] + arm.base == pytest.approx(gx0) and gx1 == pytest.approx(a.x - a.w / 2)
    boxes = {r.get_width(): r for r in _rects(fig) if r.get_edgecolor() == RED}
    assert list(boxes) == [pytest.approx(a.w)]  # only the gripped box is outlined in red
    sweep = next(p for p in fig.axes[0].patches if isinstance(p, Polygon) and p.get_alpha() == 0.3)
    assert sweep.get_facecolor()[:3] == pytest.approx(to_rgba(replay._SWEEP_LOADED[0])[:3])
    # the box's destination, dashed: the robot's last pose plus the grasp's offset
    dashed = [r for r in _rects(fig) if r.get_linestyle() == "--"]
    assert len(dashed) == 1 and dashed[0].get_xy() == pytest.approx((4.0 + arm.offset(a.w, a.h, "left")[0] - a.w / 2,
                                                                     2.0 - a.h / 2))


def test_an_empty_handed_frame_draws_the_base_alone_and_the_move_sweep_in_the_robot_alone_colour() -> None:
    s = _swap()
    fig = draw_frame(_frame(s, Move((s.robot, (2.0, 2.0)))), s)
    assert _robot_parts(fig, s) == [pytest.approx(s.arm.parts(s.robot)[0])]  # the gripper folded in
    assert not [r for r in _rects(fig) if r.get_edgecolor() == RED or r.get_linestyle() == "--"]
    assert not [p for p in fig.axes[0].patches if isinstance(p, Circle)]
    sweep = next(p for p in fig.axes[0].patches if isinstance(p, Polygon) and p.get_alpha() == 0.3)
    assert sweep.get_facecolor()[:3] == pytest.approx(to_rgba(replay._SWEEP_ALONE[0])[:3])
    route = [ln for ln in fig.axes[0].lines if len(ln.get_xdata()) == 2]
    assert route and list(route[0].get_xdata()) == [s.robot[0], 2.0]


def test_carrier_frames_still_show_the_disc_under_the_held_box() -> None:
    s = problems_2d.make("swap", robot="carrier").state
    a = s["a"]
    f = _frame(s, Carry("a", (a.pose, (2.0, 2.0))), label="Carry(obj='a', path=((5.7125, 0.625), (2.0, 2.0)))")
    f = replace(f, robot=a.pose)
    fig = draw_frame(f, s)
    discs = [p for p in fig.axes[0].patches if isinstance(p, Circle)]
    assert len(discs) == 1 and discs[0].get_radius() == ROBOT_RADIUS and discs[0].center == a.pose
    assert _robot_parts(fig, s) == []  # no square base, no gripper
    assert [r.get_width() for r in _rects(fig) if r.get_edgecolor() == RED] == [pytest.approx(a.w)]
    assert fig.axes[0].get_title(loc="left").split("\n")[0].endswith("step 1: carry a to the floor")


def test_a_state_plot_shows_the_arm_robot_and_its_grip() -> None:
    s = _swap()
    assert _robot_parts(draw_state(s).figure, s) == [pytest.approx(s.arm.parts(s.robot)[0])]
    g = _gripping(s, "b", "above")
    a, b = g.arm, g["b"]
    parts = sorted(_robot_parts(draw_state(g).figure, g))
    expected = sorted(a.parts(g.robot, b.w, b.h, "above")[:2])
    assert len(parts) == 2 and all(p == pytest.approx(q) for p, q in zip(parts, expected))
    carrier = problems_2d.make("swap", robot="carrier").state
    ax = draw_state(carrier)
    assert [p.get_radius() for p in ax.patches if isinstance(p, Circle)] == [ROBOT_RADIUS]


# ------------------------------------------------------------------------------------------ a real run
def _trace_frames(problem: str) -> tuple[State, list[Frame], list[Any]]:
    """Solve ``problem`` (arm robot) in the kinematic world; a frame at the start of each primitive,
    labelled with what the executive announced for it."""
    k = kitchens.get("kitchen_2d")
    p = k.make_problem(problem)
    w = k.make_world(p.state)
    labels: list[str] = []
    w.annotate = labels.append  # the executive announces each primitive to a world that takes it
    assert hpn(w, p.goal, p.domain()).solved
    assert len(labels) == len(w.trace)
    frames, before = [], p.state
    for e, label in zip(w.trace, labels):
        frames.append(_frame(before, e.command, label=label, t=float(e.step), step=e.step))
        before = e.state
    return p.state, frames, w.trace


@pytest.fixture(scope="module")
def wash_all() -> tuple[State, list[Frame], list[Any]]:
    return _trace_frames("wash_all")


def test_every_frame_of_a_run_is_captioned_in_words_naming_where_each_box_went(wash_all: Any, tmp_path: Path) -> None:
    start, frames, trace = wash_all
    verbs = {Move: "move to", Pick: "pick", Place: "carry", RunWash: "wash"}
    for i, (f, e) in enumerate(zip(frames, trace)):
        first, second, third = frame_caption(f, start).split("\n")
        said = first.split(": ", 1)[1]
        assert "(" not in said and said.startswith(verbs[type(e.command)]), said
        assert " at level " in second and ", step " in second and third.startswith("subgoal: ")
        if isinstance(e.command, Place):  # the region named is the one the box lies in after the place
            box = e.state[e.command.obj]
            inside = [r.name for r in e.state.regions if r.covers((box.x, box.y, box.x, box.y))]
            assert said == f"carry {box.name} to " + (f"the {inside[0]}" if inside else "the floor")
        following = trace[i + 1].command if i + 1 < len(trace) else None
        if isinstance(e.command, Move) and isinstance(following, Pick):  # a move to a grasping pose
            assert said == f"move to pick {following.obj}"
    path = replay.save_movie(tmp_path / "run.gif", frames, start, max_frames=4)
    with Image.open(path) as im:
        assert im.n_frames == 4 and im.size[0] >= 800


def test_the_executives_announcements_alone_name_each_primitive(wash_all: Any) -> None:
    _, frames, trace = wash_all
    for f, e in zip(frames, trace):  # the frame's route, sweep and grip left out: the label must tell
        bare = replace(f, path=(), sweep=(), side="", gripped="")
        assert command_of(bare) == e.command, f.label
