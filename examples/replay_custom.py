"""Boxes on a shelf: a small geometric domain of your own, nudged from outside, replayed as a movie.

Three boxes of different widths stand on a 4 m shelf (a line); each must be
slid to its place on the right. The world (a :class:`~hpn.FunctionWorld`,
the state a dict name -> centre x) refuses a slide that would set a box off
the shelf or onto another one. A seeded disturbance hook nudges a box now
and then (a few centimetres, never into another box): a box nudged off its
place is slid back, as HPN notices (with the default seed, c is nudged as
soon as it is placed). A slide undone by a nudge is not held against it:
the world moved the box, not the slide, so HPN slides it back however often
that happens (``--seed 7``: c is nudged off its place twice, and the run
takes 5 slides). The world records a frame per step, and
:func:`drawing` draws them (boxes as rectangles, green once at their place,
the places dashed) for :mod:`hpn.replay.movie`:

    python examples/replay_custom.py --gif boxes.gif
    python examples/replay_custom.py --seed 7 --gif boxes.mp4
"""

from __future__ import annotations

import argparse
import random
from collections.abc import Callable

from matplotlib.axes import Axes
from matplotlib.patches import Rectangle

from hpn import Domain, Fluent, FunctionWorld, Goal, HPNResult, Operator, fluent_class, hpn
from hpn.replay import movie
from hpn.replay.generic import Drawing

SHELF = (0.0, 4.0)
#: Width and height of each box (m).
SIZES = {"a": (0.3, 0.25), "b": (0.5, 0.4), "c": (0.4, 0.3)}
START = {"a": 0.3, "b": 1.0, "c": 1.7}
PLACES = {"a": 2.4, "b": 3.1, "c": 3.7}
#: How far (m) a box may be from its place and still be there.
TOL = 0.01
COLOURS = {"at its place": "#7fbf7f", "elsewhere": "#b0b0b0"}


@fluent_class
class At(Fluent):
    """The centre of ``box`` is within :data:`TOL` of ``x``."""

    box: str
    x: float

    def holds(self, state: dict) -> bool:
        return abs(state[self.box] - self.x) <= TOL

    def _contradicts(self, other: Fluent) -> bool:  # one place at a time
        return isinstance(other, At) and other.box == self.box and abs(other.x - self.x) > 2 * TOL


def domain() -> Domain:
    return Domain("boxes on a shelf", (Operator("Slide", At, primitive=lambda b: ("slide", b.box, b.x)),))


def goal() -> Goal:
    return Goal(frozenset(At(box, x) for box, x in PLACES.items()))


def footprint(box: str, x: float) -> tuple[float, float]:
    half = SIZES[box][0] / 2
    return x - half, x + half


def blocker(state: dict, box: str, x: float) -> str | None:
    """Why ``box`` cannot stand at ``x``: off the shelf, or on another box (None: it can)."""
    lo, hi = footprint(box, x)
    if lo < SHELF[0] or hi > SHELF[1]:
        return "off the shelf"
    for other, ox in sorted(state.items()):
        olo, ohi = footprint(other, ox)
        if other != box and lo < ohi and olo < hi:
            return f"onto {other}"
    return None


def slide(state: dict, box: str, x: float) -> str | None:
    """The primitive: lift ``box`` and set it down at ``x``, unless something is in the way."""
    why = blocker(state, box, x)
    if why is not None:
        return f"would set {box} {why}"
    state[box] = x
    return None


def nudger(rate: float, scale: float = 0.05) -> Callable[[dict, int, random.Random], dict | None]:
    """A disturbance: after a step, with probability ``rate``, a box is pushed by up to ``scale`` m."""

    def nudge(state: dict, step: int, rng: random.Random) -> dict | None:
        if rng.random() >= rate:
            return None
        box = rng.choice(sorted(state))
        x = state[box] + rng.uniform(-scale, scale)
        if blocker(state, box, x) is not None:
            return None  # it would hit something: the push does not move it
        state[box] = x
        return state

    return nudge


def world(*, frames: bool = True, nudge_rate: float = 0.3, seed: int = 3) -> FunctionWorld:
    return FunctionWorld(dict(START), {"slide": slide}, record_frames=frames,
                         disturb=nudger(nudge_rate) if nudge_rate > 0 else None, seed=seed)


def draw(state: dict, ax: Axes) -> list:
    """Each box a rectangle standing on the shelf, green when at its place, named."""
    out: list = []
    for box, x in sorted(state.items()):
        (w, h), home = SIZES[box], At(box, PLACES[box]).holds(state)
        out.append(Rectangle((x - w / 2, 0.0), w, h, facecolor=COLOURS["at its place" if home else "elsewhere"],
                             edgecolor="black"))
        out.append(ax.text(x, h / 2, box, ha="center", va="center", fontsize=9))
    return out


def background(ax: Axes) -> None:
    """The shelf, and each box's place dashed."""
    ax.plot(SHELF, (0.0, 0.0), color="#5a4630", lw=3)
    for box, x in PLACES.items():
        w, h = SIZES[box]
        ax.add_patch(Rectangle((x - w / 2, 0.0), w, h, fill=False, ls="--", edgecolor="#2e7d32"))
    ax.set_yticks([])
    ax.set_xlabel("x along the shelf (m)")


def drawing() -> Drawing:
    place = Rectangle((0, 0), 1, 1, fill=False, ls="--", edgecolor="#2e7d32")  # a handle of its own
    return Drawing(draw, legend={**COLOURS, "its place": place}, background=background,
                   xlim=(SHELF[0] - 0.1, SHELF[1] + 0.1), ylim=(-0.05, 0.6), aspect="equal", figsize=(8.0, 2.4))


def main(argv: list[str] | None = None) -> HPNResult:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nudge", type=float, default=0.3, help="chance of a nudge after a step (default 0.3)")
    parser.add_argument("--seed", type=int, default=3, help="seed of the nudges (default 3)")
    parser.add_argument("--gif", help="write the replay: a .gif, an .mp4, or a .png of the last frame")
    args = parser.parse_args(argv)
    w = world(nudge_rate=args.nudge, seed=args.seed)
    result = hpn(w, goal(), domain())
    print(result.tree.outline())
    print(f"{'solved' if result.solved else 'NOT solved'} in {result.primitive_steps} slides; "
          f"nudged after steps {w.disturbances or 'none'}")
    if args.gif:
        if args.gif.endswith(".png"):
            movie.save_png(args.gif, w.frames[-1], drawing())
        else:
            movie.save_movie(args.gif, w.frames, drawing(), fps=2)
        print(f"wrote {args.gif} ({len(w.frames)} frames)")
    return result


if __name__ == "__main__":
    main()
