"""Replays of the 2-D kitchen from above: states and frames drawn with matplotlib, PNG, GIF, MP4, inline HTML.

Frames (:class:`~hpn.world.kitchen_2d.state.Frame`) are plain data: they load
(:func:`hpn.world.trace.load_frames` with that frame type) and draw without
pymunk. Each picture shows the floor plan with its regions, the boxes coloured
dirty / clean / cooked (the held one outlined in red), the robot base, the
running carry's swept volume shaded and its route drawn, and a caption
(primitive, level, plan step, subgoal). Every function takes the frames and
the 2-D :class:`~hpn.world.kitchen_2d.state.State` the run started in
(``p.state`` or ``world.initial``: its floor plan is drawn, the boxes come from
the frames), as :mod:`hpn.replay.kitchen_1d` does for the 1-D kitchen; movies
and the inline player are made by :mod:`hpn.replay.movie`. Drawing uses plain
``Figure`` objects with their own Agg canvas: the backend is never switched.

>>> from hpn.problems import kitchen_2d as problems_2d
>>> ax = draw_state(problems_2d.make("swap").state)
>>> ax.get_title()
''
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

from hpn.geometry.plane import Area
from hpn.plan_tree import PlanTree
from hpn.replay import movie
from hpn.world.kitchen_2d.state import ROBOT_RADIUS, FloorPlan, Frame, State

__all__ = [
    "REGION_COLOURS",
    "STATE_COLOURS",
    "caption",
    "draw_frame",
    "draw_state",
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
DPI = 80


def _figure(plan: FloorPlan, scale: float, min_height: float, extra_height: float = 0.0,
            dpi: float | None = None) -> Figure:
    """A figure sized to the floor (``scale`` inches a metre, ``extra_height`` for a caption), on its own Agg canvas."""
    x0, y0, x1, y1 = plan.floor.bounds
    fig = Figure(figsize=(max(4.0, scale * (x1 - x0)), max(min_height, scale * (y1 - y0) + extra_height)), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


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
    """One box, filled by its state and named; the held one outlined in red."""
    (x, y), (w, h) = centre, size
    kind = "cooked" if cooked else ("clean" if clean else "dirty")
    return [ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, angle=math.degrees(angle),
                                   rotation_point="center", facecolor=STATE_COLOURS[kind],
                                   edgecolor="red" if held else "black", lw=2 if held else 0.8)),
            ax.text(x, y, name, ha="center", va="center", fontsize=7, color="white")]


def draw_state(state: State, ax: Axes | None = None, *, sweeps: Sequence[Area] = (),
               path: Sequence[tuple[float, float]] = (), title: str = "") -> Axes:
    """Draw ``state`` on ``ax`` (a new Agg figure if None) and return the axes.

    Regions are filled and named, walls and fixed furniture dark grey, boxes
    coloured dirty / clean / cooked and named, the held one outlined in red,
    the robot a dark disc; ``sweeps`` are shaded and ``path`` drawn as a line.
    """
    if ax is None:
        ax = _figure(state.plan, 1.1, 3.0).add_subplot(1, 1, 1)
    _draw_plan(ax, state.plan)
    for s in sweeps:
        for p in _patches(s, facecolor="#f1c40f", alpha=0.3, edgecolor="#b7950b", lw=0.8):
            ax.add_patch(p)
    if path:
        ax.plot([q[0] for q in path], [q[1] for q in path], "-", color="#b7950b", lw=1.2)
    for t in state.objects:
        _draw_box(ax, t.name, t.pose, (t.w, t.h), 0.0, t.clean, t.cooked, state.held == t.name)
    ax.add_patch(Circle(state.robot, ROBOT_RADIUS, facecolor="#2c3e50", alpha=0.8))
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def caption(frame: Frame, width: int = 88) -> str:
    """The frame's caption: the time, the primitive's number, and what runs (the plan step with its
    level, plan and subgoal, as the executive announces it), wrapped to at most three lines."""
    label = frame.label or "start"
    lines = textwrap.wrap(f"t = {frame.t:5.1f} s   step {frame.step}   {label}", width)
    return "\n".join(lines[:3]) + (" ..." if len(lines) > 3 else "")


def _draw_dynamic(ax: Axes, frame: Frame, *, caption_as_text: bool = False) -> list[Artist]:
    """What moves: the sweep, the route, the boxes, the robot, the caption; returns the artists."""
    out: list[Artist] = []
    if frame.sweep:
        out.append(ax.add_patch(Polygon(list(frame.sweep), closed=True, facecolor="#f1c40f", alpha=0.3,
                                        edgecolor="#b7950b", lw=0.8)))
    if frame.path:
        out += ax.plot([p[0] for p in frame.path], [p[1] for p in frame.path], "-", color="#b7950b", lw=1.2)
    for b in frame.bodies:
        out += _draw_box(ax, b.name, (b.x, b.y), (b.w, b.h), b.angle, b.clean, b.cooked, frame.held == b.name)
    out.append(ax.add_patch(Circle(frame.robot, ROBOT_RADIUS, facecolor="#2c3e50",
                                   alpha=0.6 if frame.held else 0.9)))
    if caption_as_text:  # an artist of its own, so that it can be drawn over a cached background
        out.append(ax.text(0.0, 1.01, caption(frame), transform=ax.transAxes, ha="left", va="bottom", fontsize=8))
    else:
        ax.set_title(caption(frame), fontsize=8, loc="left")
    return out


def draw_frame(frame: Frame, state: State) -> Figure:
    """Return a figure showing one frame (a plain Figure with an Agg canvas: nothing to close)."""
    fig = _figure(state.plan, 0.9, 3.2, 0.5, DPI)
    ax = fig.add_subplot(1, 1, 1)
    _draw_plan(ax, state.plan)
    _draw_dynamic(ax, frame)
    return fig


def render(frame: Frame, state: State) -> np.ndarray:
    """Return one frame as an RGB image array (height × width × 3)."""
    return movie.pixels(draw_frame(frame, state))


def save_png(path: str | Path, frame: Frame, state: State) -> Path:
    """Write one frame as a PNG; return the path."""
    draw_frame(frame, state).savefig(path, dpi=DPI)
    return Path(path)


class _Scene:
    """The floor plan rendered once; each frame's moving parts drawn over a copy of it (blitting)."""

    def __init__(self, state: State) -> None:
        self.fig = _figure(state.plan, 0.9, 3.2, 0.5, DPI)
        self.ax = self.fig.add_subplot(1, 1, 1)
        _draw_plan(self.ax, state.plan)
        self.canvas: FigureCanvasAgg = self.fig.canvas  # type: ignore[assignment]
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)

    def picture(self, frame: Frame) -> np.ndarray:
        """Return ``frame`` as RGB pixels."""
        self.canvas.restore_region(self.background)
        artists = _draw_dynamic(self.ax, frame, caption_as_text=True)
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
