"""A dish rack: rinse each dish in the sink, dry it on the rack, store it in the cupboard.

A user's domain written with the public API only, run in a
:class:`~hpn.FunctionWorld` (a dict state, primitives as functions). Its one
trap: rinsing makes a dish wet. That side effect is written the natural way,
as a regression rule for ``Dry`` through ``Rinse`` (or, with
``side_effects=True``, as a side effect ``Wet`` that contradicts ``Dry``);
the planner's heuristic charges it, so planning grows linearly in the
number of dishes (see ``bench.py``).

The world can be disturbed from outside: with ``borrow_rate`` > 0, after a
step someone may take a stored dish from the cupboard, use it and leave it
on the counter (HPN notices and washes it again). With ``frames=True`` it
records a frame per step, which :func:`drawing` draws (the places side by
side, the dishes stacked in them, coloured by what has been done to them):

    python examples/dish_rack/dish_rack.py 5
    python examples/dish_rack/dish_rack.py 4 --borrow 0.1 --seed 2 --gif dishes.gif
"""

from __future__ import annotations

import argparse
import random

from matplotlib.axes import Axes
from matplotlib.patches import Ellipse, Rectangle

from hpn import REJECT, Domain, Fluent, FunctionWorld, Goal, Operator, Pre, fluent_class, hpn
from hpn.replay import movie
from hpn.replay.generic import Drawing

PLACES = ("counter", "sink", "rack", "cupboard")
#: The dishes' colours: what has been done to them (the replay's legend).
LOOKS = {"not rinsed": "#a1887f", "rinsed, wet": "#4fa3e0", "rinsed and dry": "#f4f1de"}
#: The places' colours (the replay's background).
PLACE_COLOURS = {"counter": "#e8e1d3", "sink": "#cfe3f0", "rack": "#dfe8d0", "cupboard": "#e6d5bd"}


@fluent_class
class At(Fluent):
    """``dish`` is at ``place``."""

    dish: str
    place: str

    def holds(self, state: dict) -> bool:
        return state[self.dish]["at"] == self.place

    def _contradicts(self, other: Fluent) -> bool:  # one place at a time
        return isinstance(other, At) and other.dish == self.dish and other.place != self.place

    @property
    def subject(self) -> str:
        return self.dish


@fluent_class
class Rinsed(Fluent):
    dish: str

    def holds(self, state: dict) -> bool:
        return state[self.dish]["rinsed"]


@fluent_class
class Dry(Fluent):
    dish: str

    def holds(self, state: dict) -> bool:
        return not state[self.dish]["wet"]


@fluent_class
class Wet(Fluent):
    dish: str

    def holds(self, state: dict) -> bool:
        return state[self.dish]["wet"]

    def _contradicts(self, other: Fluent) -> bool:
        return isinstance(other, Dry) and other.dish == self.dish


def wets(b, f: Dry):  # regression rule: Dry(d) cannot survive rinsing d
    return REJECT if f.dish == b.dish else f


def domain(side_effects: bool = False) -> Domain:
    """The dish rack; ``side_effects=True`` writes "rinsing wets" as a side effect instead of a rule."""
    move = Operator("Move", At, primitive=lambda b: ("move", b.dish, b.place))
    wet = dict(side_effects=lambda b: [Wet(b.dish)]) if side_effects else dict(regressors={Dry: wets})
    rinse = Operator("Rinse", Rinsed, pre=(Pre(1, lambda b: At(b.dish, "sink"), "in the sink"),),
                     primitive=lambda b: ("rinse", b.dish), **wet)
    dry = Operator("DryOff", Dry, pre=(Pre(0, lambda b: Rinsed(b.dish), "rinsed"),
                                       Pre(1, lambda b: At(b.dish, "rack"), "on the rack")),
                   primitive=lambda b: ("dry", b.dish))
    return Domain("dish rack", (move, rinse, dry))


def move(state: dict, dish: str, place: str) -> None:
    state[dish]["at"] = place


def rinse(state: dict, dish: str) -> str | None:
    if state[dish]["at"] != "sink":
        return "not in the sink"
    state[dish].update(rinsed=True, wet=True)
    return None


def dry(state: dict, dish: str) -> str | None:
    if state[dish]["at"] != "rack":
        return "not on the rack"
    state[dish]["wet"] = False
    return None


def borrower(rate: float):
    """A disturbance: after a step, with probability ``rate``, a dish in the cupboard is used and left,
    unrinsed, on the counter."""

    def borrow(state: dict, step: int, rng: random.Random) -> dict | None:
        stored = sorted(d for d, s in state.items() if s["at"] == "cupboard")
        if not stored or rng.random() >= rate:
            return None
        state[rng.choice(stored)].update(at="counter", rinsed=False, wet=False)
        return state

    return borrow


def world(n: int, *, frames: bool = False, borrow_rate: float = 0.0, seed: int = 0) -> FunctionWorld:
    """n dry, unrinsed dishes on the counter; ``frames`` records a frame per step for the replay."""
    state = {f"d{i}": {"at": "counter", "rinsed": False, "wet": False} for i in range(n)}
    return FunctionWorld(state, {"move": move, "rinse": rinse, "dry": dry}, record_frames=frames,
                         disturb=borrower(borrow_rate) if borrow_rate > 0 else None, seed=seed)


def look(dish: dict) -> str:
    """A dish's legend entry."""
    return "not rinsed" if not dish["rinsed"] else "rinsed, wet" if dish["wet"] else "rinsed and dry"


def draw(state: dict, ax: Axes) -> list:
    """The dishes as plates stacked in their places (in name order), coloured by :func:`look`."""
    artists: list = []
    for x, place in enumerate(PLACES):
        here = sorted((d for d in state if state[d]["at"] == place), key=lambda d: int(d[1:]))
        for k, d in enumerate(here):
            y = 0.35 + 0.3 * k
            artists.append(Ellipse((x, y), 0.7, 0.22, facecolor=LOOKS[look(state[d])], edgecolor="#333333"))
            artists.append(ax.text(x, y, d, ha="center", va="center", fontsize=8))
    return artists


def drawing(n: int) -> Drawing:
    """How to draw the dish rack with ``n`` dishes: the places as columns, the dishes stacked in them."""

    def background(ax: Axes) -> None:
        for x, place in enumerate(PLACES):
            ax.add_patch(Rectangle((x - 0.45, 0.05), 0.9, 0.3 * n + 0.2, facecolor=PLACE_COLOURS[place], lw=0))
            ax.text(x, 0.12, place, ha="center", va="center", fontsize=9, color="#555555")
        ax.set_xticks([])
        ax.set_yticks([])

    return Drawing(draw, legend=LOOKS, background=background, xlim=(-0.55, len(PLACES) - 0.45),
                   ylim=(0.0, 0.3 * n + 0.4), figsize=(7.0, 1.6 + 0.35 * n))


def goal(n: int) -> Goal:
    """Every dish rinsed, dry and in the cupboard."""
    return Goal(frozenset(f for i in range(n) for f in (Rinsed(f"d{i}"), Dry(f"d{i}"), At(f"d{i}", "cupboard"))))


def main(argv: list[str] | None = None) -> bool:
    """Solve the dish rack for n dishes; print the plan tree, and write the replay if asked."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("n", type=int, nargs="?", default=3, help="dishes (default 3)")
    parser.add_argument("--borrow", type=float, default=0.0, help="chance a stored dish is borrowed after a step")
    parser.add_argument("--seed", type=int, default=0, help="seed of the borrowing")
    parser.add_argument("--gif", help="write the replay to this .gif (or .mp4, or a .png of the last frame)")
    args = parser.parse_args(argv)
    w = world(args.n, frames=args.gif is not None, borrow_rate=args.borrow, seed=args.seed)
    result = hpn(w, goal(args.n), domain())
    print(result.tree.outline())
    print(f"{'solved' if result.solved else 'NOT solved'}: {result.primitive_steps} primitive steps "
          f"(the minimum is {5 * args.n}), {result.expansions} expansions; borrowed after steps "
          f"{w.disturbances or 'none'}")
    if args.gif:
        if args.gif.endswith(".png"):
            movie.save_png(args.gif, w.frames[-1], drawing(args.n))
        else:
            movie.save_movie(args.gif, w.frames, drawing(args.n), fps=4)
        print(f"wrote {args.gif} ({len(w.frames)} frames)")
    return result.solved


if __name__ == "__main__":
    main()
