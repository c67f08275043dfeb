"""Replays of the 2-D kitchen from above: frames drawn with matplotlib, GIF, MP4 and inline HTML.

Frames (:class:`~hpn.world.kitchen_2d.state.Frame`) are plain data: they load and
draw without pymunk. Each picture shows the floor plan with its regions, the
boxes coloured dirty / clean / cooked (the held one outlined in red), the robot
base, the running carry's swept volume shaded and its route drawn, and a
caption (primitive, level, plan step, subgoal). Drawing uses plain ``Figure``
objects with their own Agg canvas: the backend is never switched.

MP4 is written with the ffmpeg binary that the ``video`` extra installs
(``pip install -e '.[video]'``: imageio-ffmpeg), or one on the PATH.
"""

from __future__ import annotations

import base64
import json
import math
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hpn.errors import InvalidTrace
from hpn.replay.draw_kitchen_2d import REGION_COLOURS, STATE_COLOURS
from hpn.world import trace
from hpn.world.kitchen_2d.state import ROBOT_RADIUS, Body, FloorPlan, Frame

__all__ = ["draw_frame", "render", "save_movie", "html_animation", "save_frames",
           "load_frames", "ffmpeg_exe", "frames_by_plan", "html_replay_with_tree"]

DPI = 80


def _figure(plan: FloorPlan) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    x0, y0, x1, y1 = plan.floor.bounds
    fig = Figure(figsize=(max(4.0, 0.9 * (x1 - x0)), max(3.2, 0.9 * (y1 - y0) + 0.5)), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def _poly(ax: Any, coords: Sequence[Sequence[float]], **kw: Any) -> None:
    from matplotlib.patches import Polygon

    ax.add_patch(Polygon(list(coords), closed=True, **kw))


def caption(frame: Frame, width: int = 88) -> str:
    """The frame's caption: the time, the primitive's number, and what runs (the plan step with its
    level, plan and subgoal, as the executive announces it), wrapped to at most three lines."""
    import textwrap

    label = frame.label or "start"
    lines = textwrap.wrap(f"t = {frame.t:5.1f} s   step {frame.step}   {label}", width)
    return "\n".join(lines[:3]) + (" ..." if len(lines) > 3 else "")


def draw_frame(frame: Frame, plan: FloorPlan, ax: Any = None) -> Any:
    """Draw one frame on ``ax`` (a new figure if None) and return the axes."""
    if ax is None:
        ax = _figure(plan).add_subplot(1, 1, 1)
    ax.clear()
    _draw_static(ax, plan)
    _draw_dynamic(ax, frame)
    return ax


def _draw_static(ax: Any, plan: FloorPlan) -> None:
    """The floor plan: drawn once per movie."""
    _poly(ax, plan.floor.geom.exterior.coords, facecolor="white", edgecolor="black", lw=2)
    for r in plan.regions:
        _poly(ax, r.geom.exterior.coords, facecolor=REGION_COLOURS.get(r.name, "#eeeeee"), edgecolor="#777777",
              lw=0.8)
        rx0, ry0, rx1, ry1 = r.bounds
        ax.text((rx0 + rx1) / 2, ry1 - 0.04, r.name, ha="center", va="top", fontsize=7, color="#555555")
    for o in plan.obstacles:
        _poly(ax, o.geom.exterior.coords, facecolor="#555555", edgecolor="black")
    x0, y0, x1, y1 = plan.floor.bounds
    ax.set_xlim(x0 - 0.1, x1 + 0.1)
    ax.set_ylim(y0 - 0.1, y1 + 0.1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _draw_dynamic(ax: Any, frame: Frame, *, caption_as_text: bool = False) -> list[Any]:
    """What moves: the sweep, the route, the boxes, the robot, the caption; returns the artists."""
    from matplotlib.patches import Circle, Polygon, Rectangle

    out: list[Any] = []
    if frame.sweep:
        out.append(ax.add_patch(Polygon(list(frame.sweep), closed=True, facecolor="#f1c40f", alpha=0.3,
                                        edgecolor="#b7950b", lw=0.8)))
    if frame.path:
        out += ax.plot([p[0] for p in frame.path], [p[1] for p in frame.path], "-", color="#b7950b", lw=1.2)
    for b in frame.bodies:
        kind = "cooked" if b.cooked else ("clean" if b.clean else "dirty")
        held = frame.held == b.name
        out.append(ax.add_patch(Rectangle((b.x - b.w / 2, b.y - b.h / 2), b.w, b.h, angle=math.degrees(b.angle),
                                          rotation_point="center", facecolor=STATE_COLOURS[kind],
                                          edgecolor="red" if held else "black", lw=2 if held else 0.8)))
        out.append(ax.text(b.x, b.y, b.name, ha="center", va="center", fontsize=7, color="white"))
    out.append(ax.add_patch(Circle(frame.robot, ROBOT_RADIUS, facecolor="#2c3e50",
                                   alpha=0.6 if frame.held else 0.9)))
    if caption_as_text:  # an artist of its own, so that it can be drawn over a cached background
        out.append(ax.text(0.0, 1.01, caption(frame), transform=ax.transAxes, ha="left", va="bottom", fontsize=8))
    else:
        ax.set_title(caption(frame), fontsize=8, loc="left")
    return out


def render(frame: Frame, plan: FloorPlan) -> np.ndarray:
    """The frame as an RGB array."""
    ax = draw_frame(frame, plan)
    return _pixels(ax.figure)


def _pixels(fig: Any) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def _pick(frames: Sequence[Frame], max_frames: int) -> list[Frame]:
    if len(frames) <= max_frames:
        return list(frames)
    idx = np.unique(np.linspace(0, len(frames) - 1, max_frames).round().astype(int))
    return [frames[i] for i in idx]


def _all_pixels(frames: Sequence[Frame], plan: FloorPlan) -> list[np.ndarray]:
    """Every frame's pixels: the floor plan rendered once, what moves drawn over a copy of it."""
    ax = _figure(plan).add_subplot(1, 1, 1)
    _draw_static(ax, plan)
    fig = ax.figure
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    out = []
    for f in frames:
        fig.canvas.restore_region(background)
        artists = _draw_dynamic(ax, f, caption_as_text=True)
        for a in artists:
            ax.draw_artist(a)
        out.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        for a in artists:
            a.remove()
    return out


def ffmpeg_exe() -> str | None:
    """The ffmpeg binary: imageio-ffmpeg's (the ``video`` extra) if installed, else one on the PATH."""
    try:
        import imageio_ffmpeg

        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except (ImportError, RuntimeError):
        return shutil.which("ffmpeg")


def save_movie(path: str | Path, frames: Sequence[Frame], plan: FloorPlan, *, fps: float = 10.0,
                  max_frames: int = 240) -> Path:
    """Write a GIF (Pillow) or an MP4 (ffmpeg), chosen by the suffix; long runs are evenly subsampled."""
    from PIL import Image

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"cannot write {path.name}: use a .gif or .mp4 file name")
    chosen = _pick(frames, max_frames)
    if not chosen:
        raise ValueError("no frames to write (was the world run with frame_rate=0?)")
    if suffix == ".mp4":
        exe = ffmpeg_exe()
        if exe is None:
            raise RuntimeError("writing MP4 needs ffmpeg: pip install -e '.[video]' (imageio-ffmpeg ships one), "
                               "or write a .gif")
        import imageio_ffmpeg

        pixels = _all_pixels(chosen, plan)
        h, w = pixels[0].shape[:2]
        writer = imageio_ffmpeg.write_frames(str(path), (w - w % 2, h - h % 2), fps=fps, macro_block_size=1)
        writer.send(None)
        for px in pixels:
            writer.send(np.ascontiguousarray(px[: h - h % 2, : w - w % 2]))
        writer.close()
        return path
    pixels = _all_pixels(chosen, plan)
    sample = np.vstack([pixels[0], pixels[len(pixels) // 2], pixels[-1]])
    palette = Image.fromarray(sample).quantize(colors=64, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(px).quantize(palette=palette, dither=Image.Dither.NONE) for px in pixels]
    durations = [round(1000.0 / fps)] * len(images)
    durations[-1] = 2000
    images[0].save(path, save_all=True, append_images=images[1:], duration=durations, loop=0, optimize=False)
    return path


def html_animation(frames: Sequence[Frame], plan: FloorPlan, *, fps: float = 10.0,
                      max_frames: int = 120) -> str:
    """An inline animation for notebooks (``IPython.display.HTML(...)``): an animated GIF as a data URI."""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        gif = save_movie(Path(d) / "replay.gif", frames, plan, fps=fps, max_frames=max_frames)
        data = base64.b64encode(gif.read_bytes()).decode("ascii")
    return f'<img src="data:image/gif;base64,{data}" alt="replay of the run"/>'


def save_frames(path: str | Path, frames: Sequence[Frame], meta: dict | None = None) -> None:
    """Write frames (and JSON metadata) as JSON, as :func:`hpn.world.trace.save_frames` does for the 1-D
    kitchen (the same writer: it refuses non-finite numbers with InvalidTrace)."""
    trace.save_frames(path, list(frames), meta)  # type: ignore[arg-type]


def load_frames(path: str | Path) -> tuple[list[Frame], dict]:
    """Read frames written by :func:`save_frames` (InvalidTrace naming the first bad field)."""
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise InvalidTrace(f"{path}: not a frames file: {e}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("frames"), list) or not isinstance(doc.get("meta", {}), dict):
        raise InvalidTrace(f"{path}: expected an object with 'frames' (a list) and 'meta' (an object)")
    out = []
    for i, f in enumerate(doc["frames"]):
        where = f"{path}: frames[{i}]"
        try:
            bodies = tuple(Body(**b) for b in f["bodies"])
            frame = Frame(float(f["t"]), int(f["step"]), str(f["label"]), bodies, tuple(f["robot"]),
                            f["held"], tuple(tuple(p) for p in f.get("path", ())),
                            tuple(tuple(p) for p in f.get("sweep", ())))
        except (KeyError, TypeError, ValueError) as e:
            raise InvalidTrace(f"{where}: {type(e).__name__}: {e}") from None
        nums = [frame.t, *frame.robot, *(v for b in bodies for v in (b.x, b.y, b.w, b.h, b.angle))]
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in nums):
            raise InvalidTrace(f"{where}: a number is not finite")
        out.append(frame)
    return out, doc.get("meta", {})



def frames_by_plan(frames: Sequence[Frame], tree: Any) -> dict[int, tuple[int, int]]:
    """For each PLAN call of ``tree``, the first and last index of the frames its primitives (and
    those of the calls under it) produced, read from the frames' captions ("[plan N, step ...").

    The executive announces each primitive with the PLAN call whose step it runs; a call's range
    spans its own primitives and its descendants'.
    """
    import re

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


def html_replay_with_tree(frames: Sequence[Frame], plan: FloorPlan, tree: Any, *, max_frames: int = 60) -> str:
    """The replay (a slider over frames) beside the collapsible plan tree; each PLAN call's link jumps
    the replay to the first frame its primitives produced. For notebooks: ``IPython.display.HTML``."""
    import uuid

    chosen_idx = (list(range(len(frames))) if len(frames) <= max_frames else
                  sorted({int(round(i)) for i in np.linspace(0, len(frames) - 1, max_frames)}))
    chosen = [frames[i] for i in chosen_idx]
    pixels = _all_pixels(chosen, plan)
    from PIL import Image

    uris = []
    for px in pixels:
        buf = __import__("io").BytesIO()
        Image.fromarray(px).save(buf, format="PNG", optimize=True)
        uris.append("data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii"))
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
    import bisect

    j = bisect.bisect_left(sorted_idx, i)
    if j >= len(sorted_idx):
        return len(sorted_idx) - 1
    if j > 0 and i - sorted_idx[j - 1] < sorted_idx[j] - i:
        return j - 1
    return j
