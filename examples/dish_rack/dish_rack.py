"""A dish rack: rinse each dish in the sink, dry it on the rack, store it in the cupboard.

A user's domain written with the public API only, run in a
:class:`~hpn.FunctionWorld` (a dict state, primitives as functions). Its one
trap: rinsing makes a dish wet. That side effect is written the natural way,
as a regression rule for ``Dry`` through ``Rinse`` (or, with
``side_effects=True``, as a side effect ``Wet`` that contradicts ``Dry``);
the planner's heuristic charges it, so planning grows linearly in the
number of dishes (see ``bench.py``).

    python examples/dish_rack/dish_rack.py 5
"""

from __future__ import annotations

import sys

from hpn import REJECT, Domain, Fluent, FunctionWorld, Goal, Operator, Pre, fluent_class, hpn

PLACES = ("counter", "sink", "rack", "cupboard")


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


def world(n: int) -> FunctionWorld:
    """n dry, unrinsed dishes on the counter."""
    state = {f"d{i}": {"at": "counter", "rinsed": False, "wet": False} for i in range(n)}
    return FunctionWorld(state, {"move": move, "rinse": rinse, "dry": dry})


def goal(n: int) -> Goal:
    """Every dish rinsed, dry and in the cupboard."""
    return Goal(frozenset(f for i in range(n) for f in (Rinsed(f"d{i}"), Dry(f"d{i}"), At(f"d{i}", "cupboard"))))


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    w = world(n)
    result = hpn(w, goal(n), domain())
    print(result.tree.outline())
    print(f"{'solved' if result.solved else 'NOT solved'}: {result.primitive_steps} primitive steps "
          f"(the minimum is {5 * n}), {result.expansions} expansions")
