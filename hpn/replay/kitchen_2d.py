"""Replays of the 2-D kitchen from above: states and frames drawn with matplotlib, PNG, GIF, MP4, inline HTML.

Frames (:class:`~hpn.world.kitchen_2d.state.Frame`) are plain data: they load
(:func:`hpn.world.trace.load_frames` with that frame type) and draw without
pymunk. Each picture shows the floor plan with its regions, the boxes coloured
dirty / clean / cooked (the held or gripped one outlined in red), the robot,
the running primitive's swept volume lightly filled (blue for the robot alone,
yellow for the robot with a box), its route, a carried box's destination
dashed, and a caption a person reads: the time, the primitive in words ("pick
b from its left side", "carry b to the pantry", :func:`caption`), then the
operator, its level and the plan step when the frame's label carries them,
and the subgoal.

The robot is drawn as it is modelled: the carrier (a frame's ``base`` 0, a
state's ``arm`` None) as a dark disc; the arm robot as its square base, with
its gripper reaching out on the grasp side while it grips a box (``side``,
``gripped``; a state's ``grip``), folded in (not drawn) when the hand is empty.

Every function takes the frames and the 2-D
:class:`~hpn.world.kitchen_2d.state.State` the run started in (``p.state`` or
``world.initial``: its floor plan is drawn, the boxes come from the frames),
as :mod:`hpn.replay.kitchen_1d` does for the 1-D kitchen; movies and the
inline player are made by :mod:`hpn.replay.movie`. Frames are at least
:data:`MIN_WIDTH` pixels wide. Drawing uses plain ``Figure`` objects with their
own Agg canvas: the backend is never switched.

>>> from hpn.problems import kitchen_2d as problems_2d
>>> ax = draw_state(problems_2d.make("swap").state)
>>> ax.get_title()
''
>>> from hpn.world.kitchen_2d.state import Pick
>>> caption(Pick("a", "left"), problems_2d.make("swap").state)
'pick a from its left side'
"""

from __future__ import annotations

import bisect
import json
import math
import re
import textwrap
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle

from hpn.errors import InvalidInput
from hpn.geometry.plane import PLANE, Area, Pose
from hpn.plan_tree import PlanTree
from hpn.replay import movie
from hpn.world.commands import RunCook, RunWash
from hpn.world.kitchen_2d.arm import ARM, SIDES, Arm
from hpn.world.kitchen_2d.state import ROBOT_RADIUS, Carry, Drive, FloorPlan, Frame, Move, Pick, Place, State, Thing

__all__ = [
    "MIN_WIDTH",
    "REGION_COLOURS",
    "STATE_COLOURS",
    "caption",
    "command_of",
    "draw_frame",
    "draw_state",
    "frame_caption",
    "frames_by_plan",
    "html_animation",
    "html_replay_with_tree",
    "render",
    "save_movie",
    "save_png",
]

#: Fill colours of the regions by name (others: light grey).
REGION_COLOURS = {"pantry": "#d9c7a7", "sink": "#a9cce3", "stove": "#f5b7b1", "table": "#d5dbdb",
                  "counter": "#e8e1d3", "counter_right": "#e8e1d3"}
#: Box colours: dirty, clean, cooked.
STATE_COLOURS = {"dirty": "#8d6e63", "clean": "#5dade2", "cooked": "#e67e22"}
#: Resolution of frames (pictures of states use matplotlib's default).
DPI = 100
#: The width of every frame in pixels, at least (a frame's figure is as wide as the floor asks, never less).
MIN_WIDTH = 840
#: Inches a metre of floor in a frame, and the room above the floor for a three-line caption.
_FRAME_SCALE, _CAPTION_INCHES, _MAX_FLOOR_INCHES = 1.2, 0.6, 10.0
#: The robot's body, its gripper, and the swept volumes: of the robot alone, of the robot with a box.
_ROBOT, _GRIPPER = "#2c3e50", "#922b21"
_SWEEP_ALONE = ("#85c1e9", "#2e86c1")
_SWEEP_LOADED = ("#f1c40f", "#b7950b")
#: How far (m) a move's end may be from a grasping pose to be read as going to pick that box.
_GRASP_NEAR = 0.01
#: The grasp sides in words, as seen in the picture (y up).
_SIDE_WORDS = {"left": "its left side", "right": "its right side", "below": "its bottom side",
               "above": "its top side"}


def _figure(plan: FloorPlan, scale: float, min_height: float) -> Figure:
    """A figure sized to the floor (``scale`` inches a metre, at least 4 × ``min_height`` inches), on its Agg canvas."""
    x0, y0, x1, y1 = plan.floor.bounds
    fig = Figure(figsize=(max(4.0, scale * (x1 - x0)), max(min_height, scale * (y1 - y0))))
    FigureCanvasAgg(fig)
    return fig


def _frame_axes(plan: FloorPlan) -> Axes:
    """The axes of a frame on a new figure at least :data:`MIN_WIDTH` pixels wide at :data:`DPI`, shaped
    like the floor (at most :data:`_MAX_FLOOR_INCHES` high), a strip above it for the caption; the plan drawn."""
    x0, y0, x1, y1 = plan.floor.bounds
    fw, fh = x1 - x0 + 0.2, y1 - y0 + 0.2  # the axes' limits (see _draw_plan)
    width = max(MIN_WIDTH / DPI, _FRAME_SCALE * fw)
    floor = min(_MAX_FLOOR_INCHES, width * fh / fw)
    fig = Figure(figsize=(width, floor + _CAPTION_INCHES + 0.1), dpi=DPI)
    FigureCanvasAgg(fig)
    height = floor + _CAPTION_INCHES + 0.1
    ax = fig.add_axes((0.01, 0.05 / height, 0.98, floor / height))
    _draw_plan(ax, plan)
    return ax


def _patches(area: Area, **kw: Any) -> list[Polygon]:
    geoms = getattr(area.geom, "geoms", [area.geom])  # a region may be several polygons
    return [Polygon(list(g.exterior.coords), closed=True, **kw) for g in geoms]


def _draw_plan(ax: Axes, plan: FloorPlan) -> None:
    """The floor, the named regions, walls and fixed furniture; the axes fitted to the floor."""
    for p in _patches(plan.floor, facecolor="white", edgecolor="black", lw=2):
        ax.add_patch(p)
    for r in plan.regions:
        for p in _patches(r, facecolor=REGION_COLOURS.get(r.name, "#eeeeee"), edgecolor="#777777", lw=0.8):
            ax.add_patch(p)
        rx0, _, rx1, ry1 = r.bounds
        ax.text((rx0 + rx1) / 2, ry1 - 0.04, r.name, ha="center", va="top", fontsize=7, color="#555555")
    for o in plan.obstacles:
        for p in _patches(o, facecolor="#555555", edgecolor="black"):
            ax.add_patch(p)
    x0, y0, x1, y1 = plan.floor.bounds
    ax.set_xlim(x0 - 0.1, x1 + 0.1)
    ax.set_ylim(y0 - 0.1, y1 + 0.1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _draw_box(ax: Axes, name: str, centre: tuple[float, float], size: tuple[float, float], angle: float,
              clean: bool, cooked: bool, held: bool) -> list[Artist]:
    """One box, filled by its state and named; the held (or gripped) one outlined in red."""
    (x, y), (w, h) = centre, size
    kind = "cooked" if cooked else ("clean" if clean else "dirty")
    return [ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, angle=math.degrees(angle),
                                   rotation_point="center", facecolor=STATE_COLOURS[kind],
                                   edgecolor="red" if held else "black", lw=2 if held else 0.8)),
            ax.text(x, y, name, ha="center", va="center", fontsize=7, color="white")]


def _arm_of(base: float, arm: Arm | None) -> Arm:
    """The arm robot of half-side ``base``: the state's ``arm`` when it is that one, else the default
    gripper on such a base (a frame records only the base's half-side)."""
    if arm is not None and abs(arm.base - base) <= 1e-9:
        return arm
    return Arm(base=base, reach=ARM.reach, finger=min(ARM.finger, 2 * base))


def _draw_robot(ax: Axes, robot: Pose, arm: Arm | None, grip: tuple[Thing, str] | None,
                loaded: bool) -> list[Artist]:
    """The robot at ``robot``: the carrier's disc (``arm`` None; fainter while ``loaded``), or the arm
    robot's square base with, while it grips ``grip = (box, side)``, the gripper on that side."""
    if arm is None:
        return [ax.add_patch(Circle(robot, ROBOT_RADIUS, facecolor=_ROBOT, alpha=0.6 if loaded else 0.9))]
    rects = arm.parts(robot, grip[0].w, grip[0].h, grip[1]) if grip is not None else arm.parts(robot)
    out: list[Artist] = []
    for (x0, y0, x1, y1), colour in zip(rects[:2], (_ROBOT, _GRIPPER)):
        out.append(ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=colour, edgecolor="black",
                                          lw=0.8, alpha=0.9)))
    return out


def _draw_route(ax: Axes, path: Sequence[Pose], loaded: bool) -> list[Artist]:
    """The route as a line, its end marked."""
    if not path:
        return []
    colour = (_SWEEP_LOADED if loaded else _SWEEP_ALONE)[1]
    return [*ax.plot([q[0] for q in path], [q[1] for q in path], "-", color=colour, lw=1.2),
            *ax.plot([path[-1][0]], [path[-1][1]], "x", color=colour, ms=6, mew=1.5)]


def draw_state(state: State, ax: Axes | None = None, *, sweeps: Sequence[Area] = (),
               path: Sequence[tuple[float, float]] = (), title: str = "") -> Axes:
    """Draw ``state`` on ``ax`` (a new Agg figure if None) and return the axes.

    Regions are filled and named, walls and fixed furniture dark grey, boxes
    coloured dirty / clean / cooked and named, the held or gripped one outlined
    in red; the robot is the carrier's dark disc, or (``state.arm`` set) the
    arm robot's square base with its gripper on the grasp side while it grips
    (``state.grip``). ``sweeps`` are shaded (yellow when the robot grips or
    holds a box, else blue) and ``path`` drawn as a line.
    """
    if ax is None:
        ax = _figure(state.plan, 1.1, 3.0).add_subplot(1, 1, 1)
    _draw_plan(ax, state.plan)
    grip = (state[state.grip[0]], state.grip[1]) if state.grip is not None else None
    loaded = grip is not None or state.held is not None
    face, edge = _SWEEP_LOADED if loaded else _SWEEP_ALONE
    for s in sweeps:
        for p in _patches(s, facecolor=face, alpha=0.3, edgecolor=edge, lw=0.8):
            ax.add_patch(p)
    _draw_route(ax, path, loaded)
    for t in state.objects:
        _draw_box(ax, t.name, t.pose, (t.w, t.h), 0.0, t.clean, t.cooked,
                  t.name in (state.held, grip[0].name if grip else None))
    _draw_robot(ax, state.robot, state.arm, grip, state.held is not None)
    if title:
        ax.set_title(title, fontsize=9)
    return ax


# ------------------------------------------------------------------------------------------ captions
def _region_at(state: State, p: Pose) -> str:
    """The name of the smallest region of ``state`` that ``p`` lies in, "" if none."""
    inside = [r for r in state.plan.regions if r.covers((p[0], p[1], p[0], p[1]))]
    return min(inside, key=lambda r: (r.area, r.name)).name if inside else ""


def _where(state: State, p: Pose) -> str:
    region = _region_at(state, p)
    return f"the {region}" if region else "the floor"


def _grasped_at(state: State, robot: Pose) -> tuple[str, str] | None:
    """The box and side whose grasping pose (for ``state``'s arm, else the default one) ``robot`` is."""
    arm = state.arm or ARM
    for t in state.objects:
        for side in SIDES:
            if PLANE.pose_gap(arm.grasp_pose(t.pose, t.w, t.h, side), robot) <= _GRASP_NEAR:
                return (t.name, side)
    return None


def _box(state: State, name: str, field: str) -> Thing:
    if not isinstance(name, str) or name not in state:
        raise InvalidInput(f"caption: {field} names no box of the state: {name!r} (boxes: {', '.join(state.names)})")
    return state[name]


def _path_end(path: Any, what: str) -> Pose:
    if not isinstance(path, (tuple, list)) or not path:
        raise InvalidInput(f"caption: {what}.path must be a non-empty sequence of poses, got {path!r}")
    return path[-1]


def _place_end(cmd: Place, state: State) -> Pose:
    """Where the box of a Place ends: by the state's grip (its side) if it grips that box, else its
    offset from the robot now (the box rides rigidly with the robot)."""
    box, end = _box(state, cmd.obj, "Place.obj"), _path_end(cmd.path, "Place")
    if state.grip is not None and state.grip[0] == cmd.obj:
        return (state.arm or ARM).box_pose(end, box.w, box.h, state.grip[1])
    return (end[0] + box.x - state.robot[0], end[1] + box.y - state.robot[1])


def caption(command: Any, state: State) -> str:
    """The primitive ``command`` in words, read in ``state`` (the state it starts from, or a frame's).

    ``Move``: "move to pick b" when it ends at a grasping pose of box b, else
    "move to the sink" (the region its end lies in) or "move to the floor";
    ``Pick``: "pick b from its left side" (right, bottom, top); ``Place``:
    "carry b to the pantry" (the region the box's centre ends in, else "the
    floor"); the carrier's ``Carry`` the same, and ``Drive``: "drive under b"
    or "drive to the sink"; ``RunWash``: "wash b"; ``RunCook``: "cook b". Any
    other command, or a box the state lacks, is an :class:`~hpn.errors.InvalidInput`.

    >>> from hpn.problems import kitchen_2d as problems_2d
    >>> s = problems_2d.make("swap").state
    >>> caption(Place("a", (s.robot, (0.5, 0.5))), s)
    'carry a to the floor'
    """
    if not isinstance(state, State):
        raise InvalidInput(f"caption: state must be a 2-D kitchen State, got {type(state).__name__}")
    if isinstance(command, Move):
        end = _path_end(command.path, "Move")
        grasp = _grasped_at(state, end)
        return f"move to pick {grasp[0]}" if grasp else f"move to {_where(state, end)}"
    if isinstance(command, Pick):
        _box(state, command.obj, "Pick.obj")
        if command.side not in _SIDE_WORDS:
            raise InvalidInput(f"caption: Pick.side must be one of {', '.join(SIDES)}, got {command.side!r}")
        return f"pick {command.obj} from {_SIDE_WORDS[command.side]}"
    if isinstance(command, Place):
        return f"carry {command.obj} to {_where(state, _place_end(command, state))}"
    if isinstance(command, Carry):
        _box(state, command.obj, "Carry.obj")
        return f"carry {command.obj} to {_where(state, _path_end(command.path, 'Carry'))}"
    if isinstance(command, Drive):
        under = [t.name for t in state.objects if PLANE.pose_gap(t.pose, command.target) <= _GRASP_NEAR]
        return f"drive under {under[0]}" if under else f"drive to {_where(state, command.target)}"
    if isinstance(command, (RunWash, RunCook)):
        _box(state, command.obj, f"{type(command).__name__}.obj")
        return f"{'wash' if isinstance(command, RunWash) else 'cook'} {command.obj}"
    raise InvalidInput(f"caption: command must be a Move, Pick, Place, Carry, Drive, RunWash or RunCook, "
                       f"got {command!r}")


#: The executive's label: ``Op(bindings)@level  [plan N, step j/M, depth d]`` then ``subgoal: ...``.
_ANNOUNCED = re.compile(r"(?P<op>\w+)\(.*\)@(?P<level>\d+)\s+\[plan (?P<plan>\d+), step (?P<step>\d+)/(?P<of>\d+)"
                        r"(?:, depth (?P<depth>\d+))?\]")
#: A repr of an operator or a command at the start of a label: ``Name(...)``.
_REPR = re.compile(r"^\s*(?P<name>\w+)\((?P<args>.*)\)(?:@\d+)?(?:\s|$)")
_PAIR = re.compile(r"\(\s*(-?[\d.]+(?:e-?\d+)?),\s*(-?[\d.]+(?:e-?\d+)?)\s*\)")


def _field(args: str, name: str) -> str | None:
    m = re.search(rf"\b{name}='?([^',)\s]+)'?", args)
    return m.group(1) if m else None


def _poses(args: str, name: str) -> tuple[Pose, ...]:
    """The poses of the argument ``name=((x, y), ...)`` (or ``name=(x, y)``) of a repr."""
    m = re.search(rf"\b{name}=\(", args)
    if not m:
        return ()
    depth, i = 0, m.end() - 1
    for j in range(i, len(args)):
        depth += {"(": 1, ")": -1}.get(args[j], 0)
        if depth == 0:
            return tuple((float(a), float(b)) for a, b in _PAIR.findall(args[i:j + 1]))
    return ()


def _gripped(frame: Frame) -> str:
    """The box the arm robot of ``frame`` grips ("" for none, and for the carrier): ``gripped``, else the held one."""
    return (frame.gripped or frame.held or "") if frame.base > 0 else ""


def command_of(frame: Frame) -> Any:
    """The primitive ``frame`` shows, or None when it cannot be told.

    A running route is a ``Place`` of the gripped box or a ``Move`` (arm robot),
    a ``Carry`` of the held box (carrier); otherwise the label's operator or
    command (``Pick(... obj=b, side=left ...)``, ``Wash``, ``Cook``, ``Drive``,
    a ``Move`` or ``Place`` / ``PickPlace`` with its path) names it.
    """
    arm = frame.base > 0
    if frame.path:
        if arm:
            box = _gripped(frame)
            return Place(box, frame.path) if box else Move(frame.path)
        if frame.held:
            return Carry(frame.held, frame.path)
    m = _REPR.match(frame.label.split("\n", 1)[0])
    if not m:
        return None
    name, args = m.group("name"), m.group("args")
    obj = _field(args, "obj") or frame.gripped or frame.held or ""
    path = _poses(args, "path")
    if name == "Pick" and obj:
        side = _field(args, "side") or frame.side
        return Pick(obj, side) if side in SIDES else None
    if name in ("Wash", "RunWash", "Cook", "RunCook") and obj:
        return RunWash(obj) if name in ("Wash", "RunWash") else RunCook(obj)
    if name == "Drive":
        target = _poses(args, "target") or _poses(args, "pose")
        return Drive(target[0]) if len(target) == 1 else None
    if name == "Move" and path:
        return Move(path)
    if name in ("Place", "PickPlace", "Carry") and path and obj:
        return Place(obj, path) if arm else Carry(obj, path)
    return None


def _frame_state(frame: Frame, start: State) -> State:
    """The state a frame shows: ``start``'s floor plan with the frame's boxes, robot and grip."""
    things = tuple(Thing(b.name, b.x, b.y, b.w, b.h, bool(b.clean), bool(b.cooked)) for b in frame.bodies)
    arm = _arm_of(frame.base, start.arm) if frame.base > 0 else None
    box = _gripped(frame)
    grip = (box, frame.side) if arm and box in {t.name for t in things} and frame.side in SIDES else None
    return State(start.plan, things, frame.robot, arm=arm, grip=grip)


def frame_caption(frame: Frame, state: State | None = None, width: int = 100) -> str:
    """The caption drawn on a frame, at most three lines of at most ``width`` characters.

    First the time, the primitive's number and the primitive in words: the
    label's first line if the world wrote it in words already, else
    :func:`caption` of :func:`command_of` the frame in the frame's state
    (``state``, the run's start, gives the floor plan; without it, or when the
    primitive cannot be told, the announced operator's name, else the label as
    it is). Then, when the label is the executive's announcement, the operator,
    its level and the plan step; then the subgoal.
    """
    lines = (frame.label or "start").split("\n")
    said = lines[0].strip()
    command = command_of(frame) if state is not None and _REPR.match(said) else None
    if command is not None and state is not None:
        try:
            said = caption(command, _frame_state(frame, state))
        except InvalidInput:
            command = None  # a box the frame lacks: the label as it is
    announced = _ANNOUNCED.search(frame.label)
    if announced is not None and command is None and _REPR.match(said):
        said = announced.group("op")
    out = [_clip(f"t = {frame.t:5.1f} s   step {frame.step}: {said}", width)]
    if announced is not None:
        g = announced.groupdict()
        out.append(f"{g['op']} at level {g['level']}   plan {g['plan']}, step {g['step']} of {g['of']}"
                   + (f"   depth {g['depth']}" if g["depth"] else ""))
    rest = [ln.strip() for ln in lines[1:] if ln.strip() and not _ANNOUNCED.search(ln)]
    out += [_clip(ln, width) for ln in rest]
    return "\n".join(out[:3])


def _clip(line: str, width: int) -> str:
    return line if len(line) <= width else textwrap.shorten(line, width, placeholder=" ...")


# ------------------------------------------------------------------------------------------ frames
def _draw_dynamic(ax: Axes, frame: Frame, state: State, *, caption_as_text: bool = False) -> list[Artist]:
    """What moves: the sweep, the route, the boxes, the robot, the caption; returns the artists."""
    out: list[Artist] = []
    grip = _gripped(frame) if frame.side in SIDES else ""
    loaded = bool(grip or frame.held)
    face, edge = _SWEEP_LOADED if loaded else _SWEEP_ALONE
    if frame.sweep:
        out.append(ax.add_patch(Polygon(list(frame.sweep), closed=True, facecolor=face, alpha=0.3,
                                        edgecolor=edge, lw=0.8)))
    out += _draw_route(ax, frame.path, loaded)
    gripped: tuple[Thing, str] | None = None
    for b in frame.bodies:
        out += _draw_box(ax, b.name, (b.x, b.y), (b.w, b.h), b.angle, b.clean, b.cooked, b.name in (frame.held, grip))
        if b.name == grip:
            gripped = (Thing(b.name, b.x, b.y, b.w, b.h), frame.side)
    arm = _arm_of(frame.base, state.arm) if frame.base > 0 else None
    if arm is not None and gripped is not None and frame.path:  # where the carried box will be set down
        box = gripped[0]
        x, y = arm.box_pose(frame.path[-1], box.w, box.h, gripped[1])
        out.append(ax.add_patch(Rectangle((x - box.w / 2, y - box.h / 2), box.w, box.h, fill=False,
                                          edgecolor=_SWEEP_LOADED[1], lw=1.2, ls="--")))
    out += _draw_robot(ax, frame.robot, arm, gripped, bool(frame.held))
    text = frame_caption(frame, state)
    if caption_as_text:  # an artist of its own, so that it can be drawn over a cached background
        out.append(ax.text(0.0, 1.01, text, transform=ax.transAxes, ha="left", va="bottom", fontsize=9))
    else:
        ax.set_title(text, fontsize=9, loc="left")
    return out


def draw_frame(frame: Frame, state: State) -> Figure:
    """Return a figure showing one frame (a plain Figure with an Agg canvas: nothing to close)."""
    ax = _frame_axes(state.plan)
    _draw_dynamic(ax, frame, state)
    return ax.figure  # type: ignore[return-value]


def render(frame: Frame, state: State) -> np.ndarray:
    """Return one frame as an RGB image array (height × width × 3)."""
    return movie.pixels(draw_frame(frame, state))


def save_png(path: str | Path, frame: Frame, state: State) -> Path:
    """Write one frame as a PNG (at least :data:`MIN_WIDTH` pixels wide); return the path."""
    draw_frame(frame, state).savefig(path, dpi=DPI)
    return Path(path)


class _Scene:
    """The floor plan rendered once; each frame's moving parts drawn over a copy of it (blitting)."""

    def __init__(self, state: State) -> None:
        self.state = state
        self.ax = _frame_axes(state.plan)
        self.fig: Figure = self.ax.figure  # type: ignore[assignment]
        self.canvas: FigureCanvasAgg = self.fig.canvas  # type: ignore[assignment]
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)

    def picture(self, frame: Frame) -> np.ndarray:
        """Return ``frame`` as RGB pixels."""
        self.canvas.restore_region(self.background)
        artists = _draw_dynamic(self.ax, frame, self.state, caption_as_text=True)
        for a in artists:
            self.ax.draw_artist(a)
        px = np.asarray(self.canvas.buffer_rgba())[..., :3].copy()
        for a in artists:
            a.remove()
        return px


def save_movie(path: str | Path, frames: Sequence[Frame], state: State, *, fps: float = 10.0,
               max_frames: int = 240) -> Path:
    """Write a GIF or an MP4 of the whole run, chosen by the suffix; return the path.

    Long runs are evenly subsampled to ``max_frames`` (first and last kept).
    Errors and encoders are those of :func:`hpn.replay.movie.save_movie`.
    """
    return movie.save_movie(path, frames, _Scene(state).picture, fps=fps, max_frames=max_frames,
                            colours=tuple(STATE_COLOURS.values()))


def html_animation(frames: Sequence[Frame], state: State, *, fps: float = 10.0, max_frames: int = 120) -> str:
    """Return an inline HTML/JavaScript player of the run (for notebooks: ``IPython.display.HTML(...)``)."""
    return movie.html_animation(frames, _Scene(state).picture, fps=fps, max_frames=max_frames)


def frames_by_plan(frames: Sequence[Frame], tree: PlanTree) -> dict[int, tuple[int, int]]:
    """For each PLAN call of ``tree``, the first and last index of the frames its primitives (and
    those of the calls under it) produced, read from the frames' captions ("[plan N, step ...").

    The executive announces each primitive with the PLAN call whose step it runs; a call's range
    spans its own primitives and its descendants'.
    """
    own: dict[int, list[int]] = {}
    for i, f in enumerate(frames):
        m = re.search(r"\[plan (\d+), step", f.label)
        if m:
            own.setdefault(int(m.group(1)), []).append(i)
    children: dict[int, list[int]] = {}
    for r in tree.records:
        if r.parent is not None:
            children.setdefault(r.parent, []).append(r.id)
    out: dict[int, tuple[int, int]] = {}

    def span(rid: int) -> list[int]:
        idx = list(own.get(rid, []))
        for c in children.get(rid, []):
            idx += span(c)
        if idx:
            out[rid] = (min(idx), max(idx))
        return idx

    for r in tree.records:
        if r.parent is None:
            span(r.id)
    return out


def html_replay_with_tree(frames: Sequence[Frame], state: State, tree: PlanTree, *, max_frames: int = 60) -> str:
    """The replay (a slider over frames) beside the collapsible plan tree; each PLAN call's link jumps
    the replay to the first frame its primitives produced. For notebooks: ``IPython.display.HTML``."""
    chosen_idx = movie.pick(len(frames), max_frames)
    scene = _Scene(state)
    uris = [movie.png_data_uri(scene.picture(frames[i])) for i in chosen_idx]
    # map each full-trace frame index to the nearest shown frame
    ranges = {rid: (_nearest(chosen_idx, a), _nearest(chosen_idx, b)) for rid, (a, b) in frames_by_plan(frames, tree).items()}
    key = "hpn" + uuid.uuid4().hex[:8]
    tree_html = tree.to_html(frame_ranges=ranges, jump=f"{key}_show")
    return (f'<div style="display:flex;gap:1em;align-items:flex-start">'
            f'<div><img id="{key}_img" src="{uris[0]}" style="max-width:640px"/><br/>'
            f'<input id="{key}_slider" type="range" min="0" max="{len(uris) - 1}" value="0" style="width:100%" '
            f'oninput="{key}_show(+this.value)"/></div>'
            f'<div style="max-height:600px;overflow:auto">{tree_html}</div></div>'
            f"<script>var {key}_frames = {json.dumps(uris)};"
            f"function {key}_show(i) {{ document.getElementById('{key}_img').src = {key}_frames[i]; "
            f"document.getElementById('{key}_slider').value = i; }}</script>")


def _nearest(sorted_idx: list[int], i: int) -> int:
    j = bisect.bisect_left(sorted_idx, i)
    if j >= len(sorted_idx):
        return len(sorted_idx) - 1
    if j > 0 and i - sorted_idx[j - 1] < sorted_idx[j] - i:
        return j - 1
    return j
