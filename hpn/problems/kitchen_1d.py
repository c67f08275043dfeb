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
from typing import Any, ClassVar

import numpy as np

from hpn import problems
from hpn.domain import Domain
from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen import Clean, Cooked, In, ObjLoc
from hpn.geometry.line import Interval
from hpn.numbers import CLEAR, snap
from hpn.operators.kitchen_1d import domain as kitchen_domain
from hpn.problems import check_count, check_seed
from hpn.world.kitchen_1d.kinematic import check_layout
from hpn.world.kitchen_1d.state import ObjectState, State


@dataclass(frozen=True)
class Problem(problems.Problem):
    """A 1-D kitchen problem: a name, the initial :class:`~hpn.world.kitchen_1d.state.State` and the goal."""

    state: State
    kitchen: ClassVar[str] = "kitchen_1d"

    def domain(self) -> Domain:
        """Return the 1-D kitchen domain for this problem's layout."""
        return kitchen_domain(self.state)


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
    objects, seed = check_count("cook", "objects", objects), check_seed("cook", seed)
    cook = check_count("cook", "cook", cook)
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
    objects, seed = check_count("wash", "objects", objects), check_seed("wash", seed)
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
    objects, seed = check_count("wash_all", "objects", objects), check_seed("wash_all", seed)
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
    objects, seed = check_count("pack", "objects", objects), check_seed("pack", seed)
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
    check_count("swap", "objects", objects, 2, 2)
    seed = check_seed("swap", seed)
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


#: Every 1-D problem takes a size (``objects``); ``cook`` also ``cook``.
SIZED: tuple[str, ...] = tuple(PROBLEMS)


def lower_bound(p: Problem) -> int:
    """A simple lower bound on the primitive steps of a ``cook`` problem (0 for other problems).

    Each object to cook that is neither cooked nor clean needs at least five
    primitives (to the sink, wash, to the stove, cook, back to storage), and
    each clutter object lying between the storage and the stove's far end
    (on the path, in the sink, on the stove) at least one move. This is the
    bound the scale targets are stated against. It ignores that objects never
    pass each other; :func:`no_passing_bound` does not.
    """
    if p.name != "cook":
        return 0
    s = p.state
    targets = {f.obj.name for f in p.goal if isinstance(f, Cooked)}
    stove, lo = s.region("stove"), min(s[n].x for n in targets)
    bound = sum(5 if not s[n].clean else 3 for n in targets if not s[n].cooked)
    return bound + sum(1 for o in s.objects if o.name not in targets and lo < o.hi and o.x < stove.hi)


def no_passing_bound(p: Problem) -> int:
    """:func:`lower_bound` plus the moves that the no-passing rule forces (0 for other problems).

    In the ``cook`` layout the storage and the sink lie left of the stove.
    Let ``u`` be the leftmost target still to cook. While ``u`` is cooked,
    every other target still to cook lies right of it, so on the stove beside
    ``u`` or beyond the stove's right end. A target beyond the stove got there
    by a move that is none of its five counted primitives (those end in the
    sink, on the stove and in storage), so each target but ``u`` and the few
    that fit on the stove beside it makes at least one move more. The bound
    lets the stove hold as many of the narrowest targets as fit with ``u``,
    even overlapping by the contact tolerance, so it stays a lower bound.
    """
    bound = lower_bound(p)
    if not bound:
        return 0
    s = p.state
    stove, sink, store = s.region("stove"), s.region("sink"), s.region("warehouse")
    todo = sorted((s[f.obj.name] for f in p.goal if isinstance(f, Cooked) and not s[f.obj.name].cooked),
                  key=lambda o: o.x)
    if len(todo) < 2 or max(sink.hi, store.hi) > stove.lo:
        return bound  # the argument needs storage and sink left of the stove
    # Only a target that starts left of the stove needs a move to get beyond it.
    movers = [o for o in todo[1:] if o.hi <= stove.lo]
    room = stove.length - todo[0].width
    beside = 0
    for w in sorted(o.width for o in movers):
        room -= w - CLEAR
        if room < 0:
            break
        beside += 1
    return bound + len(movers) - beside


def describe(state: State) -> list[str]:
    """One line per object of ``state``, left to right: its interval, the region it is in, clean / cooked."""
    width = max(4, *(len(o.name) for o in state.objects)) if state.objects else 4
    places = max(9, *(len(r.name) for r in state.regions)) if state.regions else 9
    lines = []
    for o in state.in_counter_order():
        where = next((rg.name for rg in state.regions if rg.contains(o.x, o.hi)), "counter")
        flags = ", ".join(x for x, on in (("clean", o.clean), ("cooked", o.cooked)) if on)
        lines.append(f"{o.name:>{width}} [{o.x:7.3f}, {o.hi:7.3f}]  {where:<{places}} {flags}".rstrip())
    return lines


# Re-exported so that a problem's goal can be written with one import.
__all__ = ["Problem", "PROBLEMS", "SIZED", "make", "names", "lower_bound", "no_passing_bound", "describe", "cook", "wash",
           "wash_all", "pack", "swap", "In", "Clean", "Cooked", "ObjLoc", "Interval"]
