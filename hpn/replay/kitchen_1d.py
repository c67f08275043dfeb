"""Replays of the 1-D kitchen from the side: frames drawn with matplotlib, PNG, GIF, MP4, inline HTML.

Works on plain :class:`~hpn.world.trace.Frame` data (saved traces replay
without pymunk). Every function takes the frames and the 1-D
:class:`~hpn.world.kitchen_1d.state.State` the run started in (``p.state`` or
``world.initial``: its counter and regions are drawn, the boxes come from the
frames), as :mod:`hpn.replay.kitchen_2d` does for the 2-D kitchen; movies and
the inline player are made by :mod:`hpn.replay.movie`. Each picture shows the counter, the labelled regions, the
boxes coloured by state (dirty / clean / cooked) with their names, the
gripper and the box it holds, and a caption: simulated time, the running
primitive, its level and plan step, and the subgoal it serves.

Figures are :class:`matplotlib.figure.Figure` objects drawn on their own Agg
canvas: no pyplot, no window, and the user's backend is left alone (in a
notebook with the inline backend a returned figure shows as a picture).

>>> from hpn.problems import kitchen_1d as problems
>>> from hpn.world.kitchen_1d.physics import PhysicsWorld
>>> w = PhysicsWorld(problems.make("wash", seed=0).state)
>>> fig = draw_frame(w.frames[0], w.initial)
>>> fig.get_size_inches().tolist()
[12.0, 3.2]
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.text import Text

from hpn.replay import movie
from hpn.world.kitchen_1d.state import State
from hpn.world.trace import Frame

__all__ = [
    "REGION_COLOURS",
    "STATE_COLOURS",
    "Scene",
    "box_state",
    "caption",
    "draw_frame",
    "html_animation",
    "render",
    "save_movie",
    "save_png",
]

#: Fill colours of boxes by state, and of regions by name.
STATE_COLOURS = {"dirty": "#a0785a", "clean": "#7ec8e3", "cooked": "#f28e2b"}
REGION_COLOURS = {"warehouse": "#c9c9c9", "sink": "#9ecae1", "stove": "#fc9272"}
FIGSIZE = (12.0, 3.2)
DPI = 100


def box_state(clean: bool, cooked: bool) -> str:
    """The colour key of a box: cooked, else clean, else dirty."""
    return "cooked" if cooked else "clean" if clean else "dirty"


class Scene:
    """A figure whose artists are updated frame by frame (fast for animations)."""

    def __init__(self, state: State, frames: Sequence[Frame]) -> None:
        self.state = state
        self.fig = Figure(figsize=FIGSIZE, dpi=DPI)
        FigureCanvasAgg(self.fig)  # its own canvas: no pyplot, no global backend
        ax = self.ax = self.fig.add_axes((0.02, 0.17, 0.96, 0.55))
        c = state.counter
        height = max((b.height for f in frames[:1] for b in f.bodies), default=0.25)
        self.height = height
        ax.set_xlim(c.lo - 0.1, c.hi + 0.1)
        ax.set_ylim(-0.12, height * 1.9)
        ax.set_aspect("auto")
        ax.set_yticks([])
        ax.set_xlabel("x along the counter (m)")
        for side in ("top", "right", "left"):
            ax.spines[side].set_visible(False)
        for r in state.regions:
            ax.add_patch(Rectangle((r.lo, -0.1), r.length, 0.1, color=REGION_COLOURS.get(r.name, "#dddddd"), lw=0))
            ax.text((r.lo + r.hi) / 2, -0.05, r.name, ha="center", va="center", fontsize=9)
        ax.plot([c.lo, c.hi], [0, 0], color="black", lw=2)
        cab = height * 1.5
        ax.fill_between([c.lo, c.hi], cab, height * 1.9, color="#8c6d46", alpha=0.35, lw=0)
        ax.text(c.lo + 0.05, height * 1.7, "wall cabinets", fontsize=8, va="center", color="#5a4630")
        self.boxes: dict[str, Rectangle] = {}
        self.names: dict[str, Text] = {}
        for b in frames[0].bodies if frames else ():
            rect = Rectangle((b.x - b.width / 2, b.y - b.height / 2), b.width, b.height, ec="black", lw=1)
            ax.add_patch(rect)
            self.boxes[b.name] = rect
            self.names[b.name] = ax.text(b.x, b.y, b.name, ha="center", va="center", fontsize=9)
        (self.gripper,) = ax.plot([], [], color="#333333", lw=3, solid_capstyle="round")
        self.caption = self.fig.text(0.02, 0.97, "", va="top", ha="left", fontsize=10, family="monospace")
        keys = [Rectangle((0, 0), 1, 1, color=col) for col in STATE_COLOURS.values()]
        ax.legend(keys, list(STATE_COLOURS), loc="upper right", fontsize=8, ncol=3, frameon=False,
                  bbox_to_anchor=(1.0, 1.32))
        self._background: object = None

    def show(self, frame: Frame) -> list[Artist]:
        """Move the artists to ``frame``; returns them (for blitting animations)."""
        for b in frame.bodies:
            rect = self.boxes[b.name]
            rect.set_xy((b.x - b.width / 2, b.y - b.height / 2))
            rect.set_facecolor(STATE_COLOURS[box_state(b.clean, b.cooked)])
            held = frame.held == b.name
            rect.set_linewidth(2.5 if held else 1.0)
            rect.set_edgecolor("#d62728" if held else "black")
            self.names[b.name].set_position((b.x, b.y))
        gx, gy = frame.gripper
        top = self.height * 1.5
        self.gripper.set_data([gx, gx], [max(gy, 0.0) + self.height / 2 if frame.held else gy, top])
        self.caption.set_text(caption(frame))
        return [*self.boxes.values(), *self.names.values(), self.gripper, self.caption]

    def picture(self, frame: Frame) -> np.ndarray:
        """Return ``frame`` as RGB pixels, drawing the static background only once (blitting)."""
        canvas: FigureCanvasAgg = self.fig.canvas  # type: ignore[assignment]
        dynamic = [*self.boxes.values(), *self.names.values(), self.gripper]
        if self._background is None:
            for a in (*dynamic, self.caption):
                a.set_animated(True)  # left out of the background
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.fig.bbox)
        canvas.restore_region(self._background)
        self.show(frame)
        for a in dynamic:
            self.ax.draw_artist(a)
        self.fig.draw_artist(self.caption)
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        """Release the figure's artists (nothing is registered with pyplot)."""
        self.fig.clear()


def caption(frame: Frame) -> str:
    """The caption text of a frame: time, primitive number and what is running."""
    lines = (frame.label or "idle").split("\n")
    head = f"t = {frame.t:6.1f} s   primitive {frame.step}: {lines[0]}"
    rest = [ln if len(ln) <= 140 else ln[:137] + "..." for ln in lines[1:]]
    return "\n".join([head if len(head) <= 140 else head[:137] + "...", *rest])


def draw_frame(frame: Frame, state: State) -> Figure:
    """Return a figure showing one frame (a plain Figure with an Agg canvas: nothing to close)."""
    scene = Scene(state, [frame])
    scene.show(frame)
    return scene.fig


def render(frame: Frame, state: State) -> np.ndarray:
    """Return one frame as an RGB image array (height × width × 3)."""
    return movie.pixels(draw_frame(frame, state))


def save_png(path: str | Path, frame: Frame, state: State) -> Path:
    """Write one frame as a PNG; return the path."""
    fig = draw_frame(frame, state)
    fig.savefig(path, dpi=DPI)
    return Path(path)


def save_movie(path: str | Path, frames: Sequence[Frame], state: State, *, fps: float = 15.0,
               max_frames: int = 240) -> Path:
    """Write a GIF or an MP4 of the whole episode, chosen by the suffix; return the path.

    Long episodes are evenly subsampled to ``max_frames`` (first and last
    kept). Errors and encoders are those of :func:`hpn.replay.movie.save_movie`.
    """
    scene = Scene(state, frames)
    try:
        return movie.save_movie(path, frames, scene.picture, fps=fps, max_frames=max_frames,
                                colours=tuple(STATE_COLOURS.values()))
    finally:
        scene.close()


def html_animation(frames: Sequence[Frame], state: State, *, fps: float = 15.0, max_frames: int = 150) -> str:
    """Return an inline HTML/JavaScript player of the episode (for notebooks: ``IPython.display.HTML(...)``)."""
    scene = Scene(state, frames)
    try:
        return movie.html_animation(frames, scene.picture, fps=fps, max_frames=max_frames)
    finally:
        scene.close()
