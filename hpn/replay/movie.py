"""Pictures and movies of rendered frames for every domain: PNG, GIF (Pillow), MP4 (ffmpeg), an inline HTML player.

A kitchen's replay module draws its frames; your domain's are drawn by a
:class:`~hpn.replay.generic.Drawing` (your ``draw(state, ax)`` and legend).
This module turns them into pictures and movies. It takes the frames and
how to render them: a Drawing, a function rendering one frame as an RGB
array (``height × width × 3``, ``uint8``; all of one size), or None when
the frames are such arrays. Long runs are evenly subsampled to
``max_frames`` (the first and the last kept) before anything is rendered,
so only the frames shown are drawn.

MP4 is encoded by the ffmpeg binary that imageio-ffmpeg ships (the ``video``
extra: ``pip install 'hpn-kitchen[video]'``), else by an ``ffmpeg`` on the
PATH. Bad arguments raise :class:`~hpn.errors.InvalidConfig` (file suffix,
fps, ``max_frames``, a Drawing's fields) or :class:`~hpn.errors.InvalidInput` (no frames, a
malformed picture) before any frame is drawn; a missing or failing encoder
raises :class:`~hpn.errors.ReplayError`.

>>> import numpy as np
>>> pick(10, 4)
[0, 3, 6, 9]
>>> html = html_animation([np.zeros((4, 6, 3), np.uint8)] * 3, fps=5)
>>> "<script" in html
True
"""

from __future__ import annotations

import base64
import io
import math
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, Generic, TypeVar

import numpy as np
from matplotlib.animation import FuncAnimation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from PIL import Image

from hpn.errors import InvalidConfig, InvalidInput, ReplayError
from hpn.replay.generic import Drawing, Scene, as_frames, pixels

__all__ = ["Render", "ffmpeg_exe", "html_animation", "pick", "pixels", "png_data_uri", "save_movie", "save_png"]

F = TypeVar("F")

#: How long a GIF lingers on its last frame (ms): the final state is what a viewer looks for.
LAST_FRAME_MS = 2000
#: Colours in a GIF's palette (one palette for the whole movie, so colours do not flicker).
GIF_COLOURS = 64

#: How frames become pictures: a Drawing, a function frame -> RGB array, or None (the frames are arrays).
Render = Drawing | Callable[[Any], np.ndarray] | None


def pick(count: int, max_frames: int) -> list[int]:
    """Return the indices of at most ``max_frames`` of ``count`` frames, evenly spread, first and last kept."""
    if count <= max_frames:
        return list(range(count))
    return [int(i) for i in np.unique(np.linspace(0, count - 1, max_frames).round().astype(int))]


def ffmpeg_exe() -> str | None:
    """Return the ffmpeg binary: imageio-ffmpeg's (the ``video`` extra) if installed, else one on the PATH."""
    try:
        import imageio_ffmpeg

        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except (ImportError, RuntimeError):  # not installed, or it found no binary
        return shutil.which("ffmpeg")


class _Pictures(Generic[F]):
    """The chosen frames' pictures, rendered on demand and checked to be RGB arrays of one size."""

    def __init__(self, frames: Sequence[F], render: Render, max_frames: int) -> None:
        if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 2:
            raise InvalidConfig(f"max_frames must be an integer of at least 2 (the first and last frames), "
                                f"got {max_frames!r}")
        if not (render is None or callable(render) or isinstance(render, Drawing)):
            raise InvalidConfig(f"render must be a hpn.replay.generic.Drawing, a function frame -> RGB array, "
                                f"or None, got {render!r}")
        # A Drawing's plain states are numbered before subsampling: their captions say which they were.
        every: Sequence[Any] = as_frames(frames) if isinstance(render, Drawing) else frames
        self.frames = [every[i] for i in pick(len(every), max_frames)]
        if not self.frames:
            raise InvalidInput("no frames to write (was the world run with frame_rate=0, or without "
                               "record_frames=True?)")
        # A Drawing's scene fixes its view to the frames shown, and draws its background once.
        self.scene = Scene(render, self.frames) if isinstance(render, Drawing) else None
        self.render: Callable[[Any], np.ndarray] | None = (
            self.scene.picture if self.scene is not None else render)  # type: ignore[assignment]
        self.shape: tuple[int, ...] | None = None

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, i: int) -> np.ndarray:
        frame = self.frames[i]
        px = np.asarray(frame if self.render is None else self.render(frame))
        if px.dtype != np.uint8 or px.ndim != 3 or px.shape[2] != 3:
            raise InvalidInput(f"frame {i}: expected an RGB picture (height × width × 3, uint8), "
                               f"got {px.dtype} of shape {px.shape}")
        if self.shape is None:
            self.shape = px.shape
        elif px.shape != self.shape:
            raise InvalidInput(f"frame {i}: a picture of {px.shape[1]} × {px.shape[0]} pixels among ones of "
                               f"{self.shape[1]} × {self.shape[0]}")
        return px

    def __iter__(self) -> Iterator[np.ndarray]:
        return (self[i] for i in range(len(self)))

    def close(self) -> None:
        """Release a Drawing's figure."""
        if self.scene is not None:
            self.scene.close()


def _check_fps(fps: float) -> None:
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise InvalidConfig(f"fps must be a positive number, got {fps!r}")


def save_png(path: str | Path, frame: Any, render: Render = None) -> Path:
    """Write one frame as a PNG; return the path.

    ``render`` is as for :func:`save_movie`: with a Drawing, ``frame`` is a
    recorded :class:`~hpn.world.generic.StateFrame` or a state.
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise InvalidConfig(f"cannot write {path.name}: use a .png file name")
    pictures = _Pictures([frame], render, 2)
    try:
        Image.fromarray(pictures[0]).save(path, format="PNG")
    finally:
        pictures.close()
    return path


def save_movie(path: str | Path, frames: Sequence[F], render: Render = None, *,
               fps: float = 15.0, max_frames: int = 240, colours: Sequence[str] = ()) -> Path:
    """Write a GIF (Pillow) or an MP4 (ffmpeg) of the frames, chosen by the file's suffix; return the path.

    ``render`` draws the frames: a :class:`~hpn.replay.generic.Drawing` (the
    frames are a world's recorded :class:`~hpn.world.generic.StateFrame`
    list, or states), a function drawing one frame as an RGB array, or None
    (the frames are such arrays). Long runs are evenly subsampled to
    ``max_frames``. A GIF has one palette, taken from the first, middle and
    last pictures, the ``colours`` given (``"#rrggbb"``: colours that may
    appear only mid-run) and a Drawing's legend colours, no dithering, and
    lingers on its last frame. An MP4 is H.264 (yuv420p, so an odd width or
    height loses its last pixel row or column).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise InvalidConfig(f"cannot write {path.name}: use a .gif or .mp4 file name")
    _check_fps(fps)
    pictures = _Pictures(frames, render, max_frames)
    try:
        if suffix == ".mp4":
            exe = ffmpeg_exe()
            if exe is None:
                raise ReplayError("writing MP4 needs ffmpeg: pip install 'hpn-kitchen[video]' (imageio-ffmpeg "
                                  "ships one), or put an ffmpeg on the PATH, or write a .gif (Pillow is enough)")
            _encode_mp4(exe, path, pictures, fps)
        else:
            if isinstance(render, Drawing):  # a colour mid-run only, or in a small area, keeps its palette entry
                colours = (*colours, *(to_hex(c) for c in render.legend.values() if isinstance(c, str)))
            _save_gif(path, pictures, fps, colours)
    finally:
        pictures.close()
    return path


def _save_gif(path: Path, pictures: _Pictures, fps: float, colours: Sequence[str]) -> None:
    # The palette is fixed before the frames are rendered in turn, so each is kept
    # paletted (one byte a pixel) rather than as RGB.
    palette = _palette(pictures, colours)
    images = [Image.fromarray(px).quantize(palette=palette, dither=Image.Dither.NONE) for px in pictures]
    durations = [round(1000.0 / fps)] * len(images)
    durations[-1] = LAST_FRAME_MS
    images[0].save(path, save_all=True, append_images=images[1:], duration=durations, loop=0, optimize=False)


def _palette(pictures: _Pictures, colours: Sequence[str]) -> Image.Image:
    """A palette of GIF_COLOURS entries: ``colours`` exactly (half of them at most), the rest median-cut
    from the first, middle and last pictures; so a colour covering a few pixels (a legend's swatch, one
    small box) keeps its own entry."""
    exact = [[int(c[k:k + 2], 16) for k in (1, 3, 5)] for c in list(dict.fromkeys(colours))[:GIF_COLOURS // 2]]
    sample = np.vstack([pictures[0], pictures[len(pictures) // 2], pictures[-1]])
    cut = Image.fromarray(sample).quantize(colors=GIF_COLOURS - len(exact), method=Image.Quantize.MEDIANCUT)
    entries = (cut.getpalette() or [])[:3 * (GIF_COLOURS - len(exact))] + [v for rgb in exact for v in rgb]
    palette = Image.new("P", (1, 1))
    palette.putpalette(entries + entries[:3] * (256 - len(entries) // 3))  # the unused entries: its first colour
    return palette


def _encode_mp4(exe: str, path: Path, pictures: _Pictures, fps: float) -> None:
    """Pipe the pictures to ffmpeg as raw RGB; ReplayError quoting ffmpeg if it fails."""
    first = pictures[0]
    h, w = first.shape[0] // 2 * 2, first.shape[1] // 2 * 2  # yuv420p needs even sides
    command = [exe, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
               "-r", f"{fps:g}", "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", str(path)]
    # ffmpeg's messages go to a file, not a pipe: a full pipe nobody reads would stall it.
    with tempfile.TemporaryFile() as errors:
        try:
            proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=errors)
        except OSError as e:
            raise ReplayError(f"cannot run ffmpeg ({exe}): {e}") from None
        assert proc.stdin is not None
        try:
            try:
                for px in pictures:
                    proc.stdin.write(np.ascontiguousarray(px[:h, :w]).tobytes())
            finally:
                proc.stdin.close()  # the end of the input: ffmpeg finishes the file
        except BrokenPipeError:  # ffmpeg stopped reading: its exit status and message say why
            pass
        except BaseException:  # e.g. a picture refused, or ^C: leave no ffmpeg behind
            proc.kill()
            proc.wait()
            raise
        status = proc.wait()
        if status != 0:
            errors.seek(0)
            message = errors.read().decode("utf-8", "replace").strip().splitlines()
            raise ReplayError(f"ffmpeg could not write {path.name} (exit status {status}): "
                              f"{message[-1] if message else 'no message'}")


def html_animation(frames: Sequence[F], render: Render = None, *,
                   fps: float = 15.0, max_frames: int = 150) -> str:
    """Return an inline HTML/JavaScript player of the frames (for notebooks: ``IPython.display.HTML``).

    The player (matplotlib's) has play, pause, step and a frame slider, and
    plays once; frames are embedded as PNG. ``render`` and ``max_frames`` are
    as for :func:`save_movie`.
    """
    _check_fps(fps)
    pictures = _Pictures(frames, render, max_frames)
    try:
        return _player(pictures, fps)
    finally:
        pictures.close()


def _player(pictures: _Pictures, fps: float) -> str:
    """The HTML of matplotlib's player showing the pictures at ``fps``."""
    first = pictures[0]
    # A figure exactly the pictures' size, one axes filling it: each picture is shown pixel for pixel.
    dpi = 100
    fig = Figure(figsize=(first.shape[1] / dpi, first.shape[0] / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    image = ax.imshow(first, interpolation="none")

    def show(i: int) -> list[Any]:
        image.set_data(pictures[i])
        return [image]

    anim = FuncAnimation(fig, show, frames=len(pictures), interval=1000.0 / fps, blit=False,
                         cache_frame_data=False)
    try:
        return str(anim.to_jshtml(default_mode="once"))  # its frame rate: the animation's interval
    finally:
        fig.clear()


def png_data_uri(px: np.ndarray) -> str:
    """Return an RGB picture as a ``data:image/png;base64,...`` URI (for pictures inlined in HTML)."""
    buf = io.BytesIO()
    Image.fromarray(px).save(buf, format="PNG", optimize=True)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")
