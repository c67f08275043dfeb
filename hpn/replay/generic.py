"""Replays of any domain: your function draws a state on a matplotlib Axes, this module makes the frames.

A :class:`Drawing` says how to draw your domain's states: ``draw(state, ax)``
puts one state's artists on ``ax`` (patches, lines, texts: ``ax.add_patch``,
``ax.plot``, ``ax.text``, or artists it returns, which are added for it), and
``legend`` maps your own labels to colours (or to handle artists). An
optional ``background(ax)`` draws what never changes (shelves, walls, region
names, axis labels) once for the whole movie. The frames are what a world
recorded: the :class:`~hpn.world.generic.StateFrame` list of a
:class:`~hpn.FunctionWorld` made with ``record_frames=True`` (captioned with
the step, the command and what it was for), or a plain list of states
(captioned by their index). :func:`hpn.replay.movie.save_png`,
:func:`~hpn.replay.movie.save_movie` (GIF with Pillow, MP4 with ffmpeg) and
:func:`~hpn.replay.movie.html_animation` (the inline notebook player) take a
Drawing where they take a render function.

Every frame of one movie has the same view: ``xlim`` / ``ylim`` if given,
else fitted (with matplotlib's margins) to everything the background and the
frames shown draw; so ``draw`` should not set the limits itself. A frame's artists are drawn
above the background's (whatever their zorder; among themselves, in their
zorder). Figures are
:class:`matplotlib.figure.Figure` objects on their own Agg canvas: no pyplot,
no window, the backend is never switched.

>>> from matplotlib.patches import Rectangle
>>> def draw(state, ax):
...     return [Rectangle((x - 0.5, 0.0), 1.0, 1.0, color="tab:blue") for x in state["boxes"]]
>>> drawing = Drawing(draw, legend={"box": "tab:blue"})
>>> render({"boxes": [1.0, 4.0]}, drawing).shape
(400, 800, 3)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import Collection
from matplotlib.colors import is_color_like
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from hpn.errors import InvalidConfig
from hpn.world.generic import StateFrame

__all__ = ["Drawing", "Scene", "as_frames", "caption", "draw_frame", "pixels", "render"]

#: The margins around the axes in inches (left, bottom, right, top): ticks and an axis label below,
#: three caption lines and the legend's row above.
MARGINS = (0.6, 0.5, 0.15, 0.85)
#: Added to the zorder of a frame's artists: they are drawn above the background (in a movie the
#: background is one picture, drawn first), in their own order among themselves.
FRAME_ZORDER = 10
#: The caption's font size (points; monospace, about 0.6 of that wide a character).
CAPTION_POINTS = 9


def _pair(value: Any, *, positive: bool) -> bool:
    """Whether ``value`` is two finite numbers, increasing (limits) or both positive (a size)."""
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        return False
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in value):
        return False
    return value[0] > 0 and value[1] > 0 if positive else value[0] < value[1]


@dataclass(frozen=True)
class Drawing:
    """How to draw your domain's states, for pictures, movies and the inline player.

    Parameters
    ----------
    draw:
        ``draw(state, ax)`` draws one state on the Axes ``ax``: it adds its
        artists (``ax.add_patch``, ``ax.plot``, ``ax.text``) and may return
        artists (one, or an iterable) not yet on ``ax``, which are added. It
        should not set the view (see ``xlim``).
    legend:
        Your domain's legend: label -> a colour (``"#8d6e63"``,
        ``"tab:blue"``: shown as a filled square) or a matplotlib artist used
        as the handle (a ``Line2D``, a ``Patch``). Empty: no legend.
    background:
        ``background(ax)`` draws what is the same in every frame (furniture,
        region names, axis labels, a title), once. None: nothing.
    xlim:
        The x range shown; None fits it to what the background and the frames draw.
    ylim:
        The y range shown; None fits it likewise.
    aspect:
        ``"auto"`` (the default), the axes fill their box; ``"equal"``, a metre
        is as long across as up (for a floor plan); or a positive number (y to x).
    figsize:
        The figure's size in inches (width, height).
    dpi:
        Pixels an inch: a movie's frames are ``figsize`` times ``dpi`` pixels.
    caption:
        ``caption(frame)`` returns a frame's caption text (a
        :class:`~hpn.world.generic.StateFrame`); None uses :func:`caption`.
    """

    draw: Callable[[Any, Axes], Artist | Iterable[Artist] | None]
    legend: Mapping[str, Any] = field(default_factory=dict)
    background: Callable[[Axes], Any] | None = None
    xlim: tuple[float, float] | None = None
    ylim: tuple[float, float] | None = None
    aspect: Literal["auto", "equal"] | float = "auto"
    figsize: tuple[float, float] = (8.0, 4.0)
    dpi: int = 100
    caption: Callable[[StateFrame[Any]], str] | None = None

    def __post_init__(self) -> None:
        if not callable(self.draw):
            raise InvalidConfig(f"Drawing draw must be a function (state, ax) -> artists, got {self.draw!r}")
        if not isinstance(self.legend, Mapping):
            raise InvalidConfig(f"Drawing legend must be a mapping label -> colour or artist, got {self.legend!r}")
        for label, handle in self.legend.items():
            if not isinstance(label, str):
                raise InvalidConfig(f"Drawing legend labels must be strings, got {label!r}")
            if not isinstance(handle, Artist) and not (isinstance(handle, str) and is_color_like(handle)):
                raise InvalidConfig(f"Drawing legend[{label!r}] must be a colour name or '#rrggbb', or a "
                                    f"matplotlib artist, got {handle!r}")
        for name in ("background", "caption"):
            value = getattr(self, name)
            if value is not None and not callable(value):
                raise InvalidConfig(f"Drawing {name} must be None or a function, got {value!r}")
        for name in ("xlim", "ylim"):
            value = getattr(self, name)
            if value is not None and not _pair(value, positive=False):
                raise InvalidConfig(f"Drawing {name} must be None or (low, high), finite with low < high, "
                                    f"got {value!r}")
        if not (self.aspect in ("auto", "equal") or (
                isinstance(self.aspect, (int, float)) and not isinstance(self.aspect, bool)
                and math.isfinite(self.aspect) and self.aspect > 0)):
            raise InvalidConfig(f"Drawing aspect must be 'auto', 'equal' or a positive number, got {self.aspect!r}")
        if not _pair(self.figsize, positive=True):
            raise InvalidConfig(f"Drawing figsize must be (width, height) in inches, both positive, "
                                f"got {self.figsize!r}")
        if isinstance(self.dpi, bool) or not isinstance(self.dpi, int) or self.dpi <= 0:
            raise InvalidConfig(f"Drawing dpi must be a positive integer, got {self.dpi!r}")


def as_frames(frames: Sequence[Any]) -> list[StateFrame[Any]]:
    """The frames as :class:`~hpn.world.generic.StateFrame` objects: a plain state ``s`` at index ``i``
    becomes ``StateFrame(i, "", s)``; recorded frames are kept as they are."""
    return [_frame(f, i) for i, f in enumerate(frames)]


def _frame(frame: Any, index: int = 0) -> StateFrame[Any]:
    return frame if isinstance(frame, StateFrame) else StateFrame(index, "", frame)


def caption(frame: StateFrame[Any], width: int = 100) -> str:
    """A frame's caption: ``step N: <label>`` (further label lines below), lines cut at ``width`` characters."""
    lines = frame.label.split("\n") if frame.label else [""]
    head = f"step {frame.step}: {lines[0]}".rstrip(": ") + ("   (then disturbed)" if frame.disturbed else "")
    return "\n".join(ln if len(ln) <= width else ln[:width - 3] + "..." for ln in [head, *lines[1:]])


def _handle(value: Any) -> Artist:
    return value if isinstance(value, Artist) else Rectangle((0, 0), 1, 1, facecolor=value, edgecolor="black",
                                                              lw=0.5)


def _attach(ax: Axes, artist: Any, fitting: bool) -> None:
    """Put an artist that ``draw`` returned on ``ax`` unless it is on a figure already; only while the view
    is being ``fitting`` to the frames do patches, lines and collections update the data limits (a
    curved patch's limits cost more than drawing it)."""
    if not isinstance(artist, Artist):
        raise InvalidConfig(f"Drawing draw returned {artist!r}; expected None, an artist or artists")
    if artist.figure is not None:
        return
    if not fitting:
        ax.add_artist(artist)
    elif isinstance(artist, Patch):
        ax.add_patch(artist)
    elif isinstance(artist, Line2D):
        ax.add_line(artist)
    elif isinstance(artist, Collection):
        ax.add_collection(artist)
    else:
        ax.add_artist(artist)


class Scene:
    """One figure for a run's frames: the background and legend drawn once, each frame's artists on top.

    The view is fixed when the scene is made (from the drawing's limits, or
    fitted to the background and every frame given), so all pictures of one
    movie match.
    """

    def __init__(self, drawing: Drawing, frames: Sequence[Any]) -> None:
        if not isinstance(drawing, Drawing):
            raise InvalidConfig(f"expected a hpn.replay.generic.Drawing, got {drawing!r}")
        self.drawing = drawing
        self.fig = Figure(figsize=drawing.figsize, dpi=drawing.dpi)
        FigureCanvasAgg(self.fig)  # its own canvas: no pyplot, no global backend
        (w, h), (left, bottom, right, top) = drawing.figsize, MARGINS
        ax = self.ax = self.fig.add_axes((left / w, bottom / h, max(0.1, 1 - (left + right) / w),
                                          max(0.1, 1 - (bottom + top) / h)))
        ax.set_aspect(drawing.aspect)
        if drawing.background is not None:
            drawing.background(ax)
        if drawing.legend:
            ax.legend([_handle(v) for v in drawing.legend.values()], list(drawing.legend), loc="lower right",
                      bbox_to_anchor=(1.0, 1.0), ncol=min(len(drawing.legend), 4), fontsize=8, frameon=False)
        self._fitting = drawing.xlim is None or drawing.ylim is None
        if self._fitting:
            for frame in as_frames(frames):  # the data limits grow to hold every frame's artists
                for artist in self._draw(frame):
                    artist.remove()
            ax.autoscale_view()
            self._fitting = False
        ax.set_xlim(drawing.xlim or ax.get_xlim())
        ax.set_ylim(drawing.ylim or ax.get_ylim())
        self.width = max(20, int(drawing.figsize[0] * 72 / (0.6 * CAPTION_POINTS)) - 2)
        self.caption = self.fig.text(0.01, 0.98, "", va="top", ha="left", fontsize=CAPTION_POINTS,
                                     family="monospace")
        self._shown: list[Artist] = []
        self._background: Any = None

    def _draw(self, frame: StateFrame[Any]) -> list[Artist]:
        """Call the drawing's ``draw`` on the frame's state; return the artists it added to the axes."""
        before = {id(a) for a in self.ax.get_children()}
        try:
            returned = self.drawing.draw(frame.state, self.ax)
        except Exception as e:
            e.add_note(f"(while drawing the state of frame {frame.step})")
            raise
        if returned is not None:
            for artist in [returned] if isinstance(returned, Artist) else list(returned):
                _attach(self.ax, artist, self._fitting)
        new = [a for a in self.ax.get_children() if id(a) not in before]
        for artist in new:
            artist.set_zorder(artist.get_zorder() + FRAME_ZORDER)
        return new

    def _text(self, frame: StateFrame[Any]) -> str:
        if self.drawing.caption is None:
            return caption(frame, self.width)
        return str(self.drawing.caption(frame))

    def show(self, frame: Any) -> list[Artist]:
        """Draw ``frame`` (a StateFrame, or a state) in place of the one shown before; return its artists
        and the caption."""
        for artist in self._shown:
            artist.remove()
        self._shown = self._draw(_frame(frame))
        self.caption.set_text(self._text(_frame(frame)))
        return [*self._shown, self.caption]

    def picture(self, frame: Any) -> np.ndarray:
        """Return ``frame`` (a StateFrame, or a state) as RGB pixels, the background rendered only once
        (blitting)."""
        canvas: FigureCanvasAgg = self.fig.canvas  # type: ignore[assignment]
        if self._background is None:
            for artist in self._shown:
                artist.remove()
            self._shown = []
            self.caption.set_text("")
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.fig.bbox)
        canvas.restore_region(self._background)
        artists = self.show(frame)
        for artist in sorted(artists[:-1], key=lambda a: a.get_zorder()):
            self.ax.draw_artist(artist)
        self.fig.draw_artist(self.caption)
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()  # what is drawn: no canvas.draw()

    def close(self) -> None:
        """Release the figure's artists (nothing is registered with pyplot)."""
        self.fig.clear()


def draw_frame(frame: Any, drawing: Drawing) -> Figure:
    """Return a figure showing one frame (a recorded StateFrame, or a state): a plain Figure, nothing to close."""
    scene = Scene(drawing, [frame])
    scene.show(frame)
    return scene.fig


def render(frame: Any, drawing: Drawing) -> np.ndarray:
    """Return one frame (a recorded StateFrame, or a state) as an RGB image array (height × width × 3)."""
    return pixels(draw_frame(frame, drawing))


def pixels(fig: Figure) -> np.ndarray:
    """A matplotlib figure with an Agg canvas, drawn, as an RGB image array (height × width × 3)."""
    canvas = fig.canvas
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()  # type: ignore[attr-defined]
