"""Named, parametric, seeded kitchen problems.

=========  =============================================================
name       what it asks
=========  =============================================================
wash       ``a`` must end clean in storage; objects block its way
wash_all   every object in storage must be washed and put back
pack       several objects into a region that just fits them (order matters)
swap       two neighbours exchange places: impossible without passing
cook       ``cook(n, k)``: n objects, k to cook and return to storage, with
           clutter on the stove, in the sink and in the swept paths
=========  =============================================================

The counter is long enough for the problem to be feasible: storage holds the
targets, and about the total object width of free counter lies on each side
of the sink-stove stretch.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hpn.domain import Domain
from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen import Clean, Cooked, In, ObjLoc
from hpn.geometry.line import Interval
from hpn.numbers import snap
from hpn.operators.kitchen_1d import domain as kitchen_domain
from hpn.world.kitchen_1d.kinematic import check_layout
from hpn.world.kitchen_1d.state import ObjectState, State


@dataclass(frozen=True)
class Problem:
    """A kitchen problem: a name, the initial state and the goal."""

    name: str
    state: State
    goal: Goal
    description: str = ""
    params: tuple[tuple[str, int], ...] = ()

    def domain(self) -> Domain:
        """Return the kitchen domain for this problem's layout."""
        return kitchen_domain(self.state)

    def obj(self, name: str):  # noqa: ANN201 - Obj
        """Return the :class:`~hpn.world.kitchen_1d.state.Obj` called ``name`` (InvalidProblem if unknown)."""
        if name not in self.state:
            raise InvalidProblem(f"problem {self.name!r} has no object {name!r} (has {', '.join(self.state.names)})")
        return self.state[name].obj

    def region(self, name: str) -> Interval:
        """Return the region called ``name`` (InvalidProblem if unknown)."""
        if name not in self.state.region_names:
            raise InvalidProblem(f"problem {self.name!r} has no region {name!r} (has {', '.join(self.state.region_names)})")
        return self.state.region(name)


#: The most objects a named problem may have (the layout grows linearly with it; far beyond what HPN solves).
MAX_OBJECTS = 10_000


def _count(problem: str, param: str, value: Any, lo: int = 1, hi: int = MAX_OBJECTS) -> int:
    """Refuse a count that is not an int (bools and floats included) in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidProblem(f"problem {problem!r}: {param} must be an int, got {value!r}")
    if not lo <= value <= hi:
        want = f"be {lo}" if lo == hi else f"be in [{lo}, {hi}]"
        raise InvalidProblem(f"problem {problem!r}: {param} must {want}, got {value!r}")
    return int(value)


def _seed(problem: str, value: Any) -> int:
    """Refuse a seed that is not a non-negative int."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidProblem(f"problem {problem!r}: seed must be an int, got {value!r}")
    if value < 0:
        raise InvalidProblem(f"problem {problem!r}: seed must be >= 0, got {value!r}")
    return int(value)


def _widths(rng: np.random.Generator, n: int) -> list[float]:
    return [snap(float(w)) for w in rng.uniform(0.4, 0.8, size=n).round(2)]


def _layout(
    targets: Sequence[float], clutter: Sequence[float], rng: np.random.Generator, *, sink_clutter: bool = True,
    stove_clutter: bool = True,
) -> tuple[Interval, list[Interval], list[ObjectState], list[str], list[str]]:
    """Build counter, regions and objects: targets in storage, clutter in the way.

    Returns (counter, regions, objects, target names, clutter names).
    """
    total = sum(targets) + sum(clutter)
    wmax = max([*targets, *clutter])
    storage_len = sum(targets) * 1.25 + wmax
    free = total + wmax
    slot = wmax * 1.5
    wh = Interval(0.0, storage_len, "warehouse")
    sink = Interval(wh.hi + free, wh.hi + free + slot, "sink")
    stove = Interval(sink.hi + 0.3, sink.hi + 0.3 + slot, "stove")
    counter = Interval(0.0, stove.hi + free)
    objects: list[ObjectState] = []
    tnames = [f"t{i}" for i in range(len(targets))]
    cnames = [f"c{i}" for i in range(len(clutter))]
    x = wh.lo + 0.05
    gap = (wh.length - sum(targets)) / (len(targets) + 1) if targets else 0.0
    for name, w in zip(tnames, targets):
        x += min(gap, 0.1)
        objects.append(ObjectState(name, x, w))
        x += w
    # Clutter: first on the stove, then in the sink, then spread along the path.
    places: list[tuple[float, float]] = []
    rest = list(zip(cnames, clutter))
    if rest and stove_clutter:
        name, w = rest.pop(0)
        objects.append(ObjectState(name, stove.lo + (stove.length - w) / 2, w))
    if rest and sink_clutter:
        name, w = rest.pop(0)
        objects.append(ObjectState(name, sink.lo + (sink.length - w) / 2, w))
    if rest:
        path = Interval(wh.hi, sink.lo)
        spare = path.length - sum(w for _, w in rest)
        step = spare / (len(rest) + 1)
        x = path.lo
        jitter = rng.uniform(-0.3, 0.3, size=len(rest)) * step
        for (name, w), j in zip(rest, jitter):
            x += step
            objects.append(ObjectState(name, x + j * 0.5 if x + j * 0.5 >= path.lo else x, w))
            x += w
            places.append((x - w, x))
    return counter, [wh, sink, stove], objects, tnames, cnames


def _state(counter: Interval, regions: list[Interval], objects: list[ObjectState]) -> State:
    s = State(counter, tuple(regions), tuple(objects))
    check_layout(s)
    return s


def cook(objects: int = 6, cook: int = 3, seed: int = 0) -> Problem:
    """``cook(n, k)``: k objects in storage to cook and return; n - k clutter in the way."""
    objects, seed = _count("cook", "objects", objects), _seed("cook", seed)
    cook = _count("cook", "cook", cook)
    if not 1 <= cook <= objects:
        raise InvalidProblem(f"cook(n={objects}, k={cook}) needs 1 <= k <= n")
    rng = np.random.default_rng(seed)
    w = _widths(rng, objects)
    counter, regions, objs, tn, _ = _layout(w[:cook], w[cook:], rng)
    s = _state(counter, regions, objs)
    wh = s.region("warehouse")
    fl: list[Fluent] = []
    for n in tn:
        fl += [Cooked(s[n].obj), In(s[n].obj, wh)]
    return Problem("cook", s, Goal(frozenset(fl)), f"cook {cook} of {objects} objects, clutter in the way",
                   (("objects", objects), ("cook", cook), ("seed", seed)))


def wash(objects: int = 4, seed: int = 0) -> Problem:
    """``a`` (t0) must end clean in storage; the others block the way and the sink."""
    objects, seed = _count("wash", "objects", objects), _seed("wash", seed)
    rng = np.random.default_rng(seed)
    w = _widths(rng, objects)
    counter, regions, objs, tn, _ = _layout(w[:1], w[1:], rng, stove_clutter=False)
    s = _state(counter, regions, objs)
    o = s[tn[0]].obj
    return Problem("wash", s, Goal.of(Clean(o), In(o, s.region("warehouse"))),
                   "wash t0 and put it back; clutter blocks the path and the sink",
                   (("objects", objects), ("seed", seed)))


def wash_all(objects: int = 3, seed: int = 0) -> Problem:
    """Every object starts in storage and must be washed and put back."""
    objects, seed = _count("wash_all", "objects", objects), _seed("wash_all", seed)
    rng = np.random.default_rng(seed)
    w = _widths(rng, objects)
    counter, regions, objs, tn, _ = _layout(w, [], rng)
    s = _state(counter, regions, objs)
    wh = s.region("warehouse")
    fl: list[Fluent] = []
    for n in tn:
        fl += [Clean(s[n].obj), In(s[n].obj, wh)]
    return Problem("wash_all", s, Goal(frozenset(fl)), "wash every object and put it back",
                   (("objects", objects), ("seed", seed)))


def pack(objects: int = 3, seed: int = 0) -> Problem:
    """Pack objects into storage that just fits them: a wrong placement walls the rest out."""
    objects, seed = _count("pack", "objects", objects), _seed("pack", seed)
    rng = np.random.default_rng(seed)
    w = _widths(rng, objects)
    total = sum(w)
    wh = Interval(0.0, total + 0.05, "warehouse")
    sink = Interval(wh.hi + total + 1.0, wh.hi + total + 1.0 + max(w) * 1.5, "sink")
    stove = Interval(sink.hi + 0.3, sink.hi + 0.3 + max(w) * 1.5, "stove")
    counter = Interval(0.0, stove.hi + 1.0)
    objs = []
    x = wh.hi + 0.5
    for i, wi in enumerate(w):
        objs.append(ObjectState(f"t{i}", x, wi))
        x += wi + 0.2
    s = _state(counter, [wh, sink, stove], objs)
    return Problem("pack", s, Goal(frozenset(In(s[f"t{i}"].obj, wh) for i in range(objects))),
                   "pack every object into storage, which has 0.05 to spare",
                   (("objects", objects), ("seed", seed)))


def swap(objects: int = 2, seed: int = 0) -> Problem:
    """Two neighbours of equal width exchange places: impossible, since objects never pass."""
    _count("swap", "objects", objects, 2, 2)
    seed = _seed("swap", seed)
    wh = Interval(0.0, 1.0, "warehouse")
    sink = Interval(4.0, 5.0, "sink")
    stove = Interval(5.3, 6.3, "stove")
    s = _state(Interval(0.0, 7.0), [wh, sink, stove],
               [ObjectState("a", 1.5, 0.5), ObjectState("b", 2.5, 0.5)])
    a, b = s["a"].obj, s["b"].obj
    return Problem("swap", s, Goal.of(ObjLoc(a, 2.5), ObjLoc(b, 1.5)),
                   "a and b exchange places (infeasible: no passing)", (("seed", seed),))


PROBLEMS: dict[str, Callable[..., Problem]] = {
    "wash": wash,
    "wash_all": wash_all,
    "pack": pack,
    "swap": swap,
    "cook": cook,
}


def names() -> list[str]:
    """Return the names of the built-in problems."""
    return sorted(PROBLEMS)


def make(name: str, *, objects: int | None = None, cook: int | None = None, seed: int = 0) -> Problem:
    """Build a named problem.

    >>> make("cook", objects=4, cook=2).name
    'cook'
    """
    if not isinstance(name, str) or name not in PROBLEMS:
        raise InvalidProblem(f"unknown problem {name!r}; choose from {', '.join(names())}")
    kwargs: dict[str, Any] = {"seed": seed}
    if objects is not None:
        kwargs["objects"] = objects
    if cook is not None:
        if name != "cook":
            raise InvalidProblem(f"problem {name!r} takes no 'cook' parameter")
        kwargs["cook"] = cook
    return PROBLEMS[name](**kwargs)


# Re-exported so that a problem's goal can be written with one import.
__all__ = ["Problem", "PROBLEMS", "make", "names", "cook", "wash", "wash_all", "pack", "swap",
           "In", "Clean", "Cooked", "ObjLoc", "Interval", "kitchen_domain"]
