"""Checks: the arguments of every configuration dataclass, and goals on a line where objects never pass.

``check_int`` and ``check_real`` are shared by every configuration dataclass:
one rule, one message shape. Each raises :class:`~hpn.errors.InvalidConfig`
(a ``ValueError``) naming the argument, so malformed input is refused at
construction, before any work.

:class:`NoPassing` is the whole-goal feasibility test (``Domain.checker``) of
any 1-D domain whose objects are carried along a
:class:`~hpn.geometry.line.Line` and never over each other: the 1-D kitchen's
counter, a user's shelf.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections import OrderedDict
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Self

from hpn.errors import InvalidConfig, InvalidProblem
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.placement import PLACEMENTS, ClearX, In, ObjLoc, Overlaps
from hpn.geometry.line import Interval
from hpn.numbers import CLEAR, EPS, SEP, TOL

__all__ = ["NoPassing", "check_int", "check_real"]


def check_int(name: str, value: Any, lo: int | None = None) -> None:
    """Refuse anything but an int (not a bool) of at least ``lo``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise InvalidConfig(f"{name} must be an int, got {value!r}")
    if lo is not None and value < lo:
        raise InvalidConfig(f"{name} must be >= {lo}, got {value!r}")


def check_real(name: str, value: Any, *, positive: bool = False, lo: float = 0.0,
               hi: float | None = None) -> None:
    """Refuse anything but a finite real number in ``[lo, hi]`` (``> 0`` if ``positive``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidConfig(f"{name} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise InvalidConfig(f"{name} must be > 0, got {value!r}")
    if value < lo:
        raise InvalidConfig(f"{name} must be >= {lo:g}, got {value!r}")
    if hi is not None and value > hi:
        raise InvalidConfig(f"{name} must be <= {hi:g}, got {value!r}")


Pieces = tuple[tuple[float, float], ...]

#: Checkers by (class, extent, overlap, objects in order with their widths), least recently used first.
_SHARED: OrderedDict[tuple, NoPassing] = OrderedDict()
#: Two orders' worth: each order has the search's checker, the exact one of goal validation and
#: the 1-D kitchen's parking generator's (which asks whether the counter has room for its gaps).
_MAX_SHARED = 6


def _intersect(a: Pieces, lo: float, hi: float) -> Pieces:
    return tuple((max(x, lo), min(y, hi)) for x, y in a if min(y, hi) >= max(x, lo) - EPS)


def _remove(a: Pieces, lo: float, hi: float) -> Pieces:
    """Remove the open interval (lo, hi) from the pieces (``a`` itself when nothing is removed)."""
    if all(y <= lo + EPS or x >= hi - EPS for x, y in a):
        return a
    out: list[tuple[float, float]] = []
    for x, y in a:
        if y <= lo + EPS or x >= hi - EPS:
            out.append((x, y))
            continue
        if x <= lo:
            out.append((x, lo))
        if y >= hi:
            out.append((hi, y))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class NoPassing:
    """Feasibility of goals on a line whose objects never pass each other (any :class:`~hpn.geometry.line.Line`).

    Objects carried along a line and never over each other keep their
    left-to-right order. A goal is then infeasible when its placement
    constraints (``ObjLoc``, ``In``, ``Overlaps``, ``ClearX`` of
    :mod:`hpn.fluents.placement`) cannot be met by the objects *in their
    current order*, even when every pair of its fluents is compatible
    (failures combine three or more fluents: ``In(a, shelf)``, ``In(b,
    shelf)``, ``ObjLoc(c, ...)``). The check packs the objects from the left,
    in order, each at the leftmost position its constraints allow; leftmost
    placement is optimal because the only coupling between objects is
    ``x[i+1] >= x[i] + w[i]``. It returns None (feasible) or a sentence saying
    why not, so it serves as a domain's whole-goal test::

        Domain(..., checker=lambda state: NoPassing.on(state, Interval(0, 300, space=SHELF)))

    The verdict depends on the extent (where objects may lie, an
    :class:`~hpn.geometry.line.Interval` whose ``space`` is the line), the
    objects' widths and their order only, never on where exactly they lie,
    and that order never changes. So one checker, with its memo of verdicts
    per set of placement fluents, serves every state with the same order
    (:meth:`of` and :meth:`on` share them): the subgoals a PLAN call hands
    down were mostly judged already as search nodes of the call above, from
    an earlier observation. Tolerances are the line's (``space.tol``,
    ``space.clear``).
    """

    #: Where objects may lie (its ``space`` is the line the fluents live in).
    extent: Interval
    #: The objects left to right: ``(name, width)`` pairs.
    order: tuple[tuple[str, float], ...]
    #: How far neighbours may overlap in the packing (None: the line's ``clear``). ``clear`` (as
    #: much as two ObjLoc fluents may without contradicting) keeps the search's pruning a
    #: relaxation of observed positions, which carry placement and contact error; 0 is what
    #: generators that place objects abutting at best can realise, for an up-front check of work
    #: that must be done; a negative overlap is a gap every neighbour keeps.
    overlap: float | None = None
    _cache: dict[frozenset[Fluent], str | None] = field(init=False, repr=False, default_factory=dict)
    # The line's tolerances.
    _clear: float = field(init=False, repr=False, default=0.0)
    _sep: float = field(init=False, repr=False, default=0.0)
    _overlap: float = field(init=False, repr=False, default=0.0)  # ``overlap``, resolved
    # The order as arrays: names, widths, where each name is, and prefix sums of (width - overlap).
    _names: tuple[str, ...] = field(init=False, repr=False)
    _widths: tuple[float, ...] = field(init=False, repr=False)
    _where: dict[str, int] = field(init=False, repr=False)
    _prefix: tuple[float, ...] = field(init=False, repr=False)
    #: For the domain's goal validation: fluents already found valid, per tuple of regions.
    validated: dict[tuple, set[Fluent]] = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.extent, Interval):
            raise InvalidProblem(f"NoPassing: extent must be an Interval of the line, got {self.extent!r}")
        space = self.extent.space
        clear, tol = getattr(space, "clear", CLEAR), getattr(space, "tol", TOL)
        overlap = clear if self.overlap is None else self.overlap
        order = tuple(self.order)
        prefix = [0.0]
        for _, w in order:
            prefix.append(prefix[-1] + w - overlap)
        object.__setattr__(self, "order", order)
        object.__setattr__(self, "overlap", overlap)
        object.__setattr__(self, "_overlap", overlap)
        object.__setattr__(self, "_clear", clear)
        object.__setattr__(self, "_sep", 2 * tol)
        object.__setattr__(self, "_names", tuple(n for n, _ in order))
        object.__setattr__(self, "_widths", tuple(w for _, w in order))
        object.__setattr__(self, "_where", {n: i for i, (n, _) in enumerate(order)})
        object.__setattr__(self, "_prefix", tuple(prefix))

    #: Memoised verdicts kept per checker before the memo starts again (bounds memory on long runs).
    MAX_CACHED = 200_000

    @classmethod
    def of(cls, extent: Interval, order: Iterable[tuple[str, float]], overlap: float | None = None) -> Self:
        """The checker for ``order`` (``(name, width)`` pairs, left to right) on ``extent``, shared
        with every earlier call for the same extent, order and overlap (a few are kept)."""
        order = tuple(order)
        key = (cls, extent, overlap, order)
        checker = _SHARED.get(key)
        if checker is None:
            checker = _SHARED[key] = cls(extent, order, overlap)
            if len(_SHARED) > _MAX_SHARED:
                _SHARED.popitem(last=False)
        else:
            _SHARED.move_to_end(key)
        return checker  # type: ignore[return-value]

    @classmethod
    def on(cls, state: Any, extent: Interval, overlap: float | None = None) -> Self:
        """The checker for ``state``'s objects on ``extent``: their order read as the line reads it
        (``state.objects``, records with ``name``, ``x`` and ``width``, sorted by ``x`` then name)."""
        return cls.of(extent, ((o.name, o.width) for o in extent.space.in_order(state)), overlap)

    def __call__(self, fluents: Iterable[Fluent]) -> str | None:
        """Return None if feasible, else a sentence explaining why not."""
        if isinstance(fluents, Goal):  # the goal's index has its fluents by type already
            by_type = fluents.index.by_type
            geo = frozenset(f for cls, fs in by_type.items() if issubclass(cls, PLACEMENTS) for f in fs)
        else:
            geo = frozenset(f for f in fluents if isinstance(f, PLACEMENTS))
        if not geo:
            return None
        try:
            return self._cache[geo]
        except KeyError:
            pass
        reason = self._check(geo)
        if len(self._cache) >= self.MAX_CACHED:
            self._cache.clear()
        self._cache[geo] = reason
        return reason

    def _check(self, geo: frozenset[Fluent]) -> str | None:
        """The verdict: a fast sweep decides; only an infeasible goal pays for the explanation."""
        per_obj: dict[str, list[Fluent]] = {}
        clears: list[ClearX] = []
        for f in geo:
            if isinstance(f, ClearX):
                clears.append(f)
            else:
                per_obj.setdefault(f.obj.name, []).append(f)  # type: ignore[attr-defined]
        if self._feasible(per_obj, clears):
            return None
        return self._explain(per_obj, clears)

    def _feasible(
        self, per_obj: dict[str, list[Fluent]], clears: list[ClearX], trace: list[float] | None = None,
    ) -> bool:
        """Pack the objects leftmost, as :meth:`_explain` does, without building any message.

        ``trace``, if given, receives each object's position (for tests).
        Most objects have no fluent of their own and lie far from every
        ``ClearX`` span: such an object sits at its leftmost position, right
        after its left neighbour. A stretch of them is crossed at once with
        prefix sums of the widths (a bisection finds the first one near each
        span); only the others take the exact step of :meth:`_explain`.
        """
        c_lo, c_hi = self.extent.lo, self.extent.hi
        names, widths, prefix, where, overlap = self._names, self._widths, self._prefix, self._where, self._overlap
        clear = self._clear
        # Each span removes (span.lo - w + clear, span.hi - clear) from an object of width w.
        spans = [(c.span.lo + clear, c.span.hi - clear, c.excluded) for c in clears]
        events = sorted(where[n] for n in per_obj if n in where)
        events.append(len(names))
        prev_end, first, i = c_lo, True, 0
        for e in events:
            while i <= e and i < len(names):
                lo = prev_end if first else prev_end - overlap
                x_i = lo if lo > c_lo else c_lo
                # The stretch [i, m) of objects without fluents that no span comes near, at
                # x_k = x_i + prefix[k] - prefix[i] (each right after its neighbour).
                m = e
                for s_lo, s_hi, _ in spans:
                    # First k >= i whose right end x_k + w_k passes s_lo - 2 EPS (it may be near).
                    k = bisect_right(prefix, s_lo - 2 * EPS - x_i + prefix[i] - overlap, i + 1, m + 1) - 1
                    if k < m and x_i + prefix[k] - prefix[i] < s_hi + 2 * EPS:
                        m = k
                if m > i:
                    last = m - 1
                    x = x_i + prefix[last] - prefix[i]
                    if x > c_hi - widths[last] + EPS:
                        return False
                    if trace is not None:
                        trace.extend(x_i + prefix[k] - prefix[i] for k in range(i, m))
                    prev_end, first, i = x + widths[last], False, m
                    continue
                if i == len(names):
                    break
                # Object i: fluents of its own, or near a span. With no fluents but In and
                # ¬Overlaps, its leftmost position x0 is direct (as _place would find it: the
                # regions' intersection, right of its neighbour) unless a removed interval, of a
                # span or of its own ¬Overlaps, comes near x0.
                name, w = names[i], widths[i]
                mine = per_obj.get(name) if i == e else None
                x0: float | None = None
                own: list[tuple[float, float]] = []
                if mine is None:
                    x0 = x_i
                    if x0 > c_hi - w + EPS:
                        return False
                else:
                    a, b = c_lo, c_hi - w
                    for f in mine:
                        t = type(f)
                        if t is In:
                            r = f.region  # type: ignore[attr-defined]
                            a, b = max(a, r.lo), min(b, r.hi - w)
                        elif t is Overlaps and not f.value:  # type: ignore[attr-defined]
                            own.append((f.span.lo + clear, f.span.hi - clear))  # type: ignore[attr-defined]
                        else:
                            break
                    else:
                        if b < a - EPS or b < lo - EPS:
                            return False
                        x0 = a if a > lo else lo
                if (x0 is not None
                        and all(name in ex or s_lo - w >= x0 + 2 * EPS or s_hi <= x0 - 2 * EPS
                                for s_lo, s_hi, ex in spans)
                        and all(s_lo - w >= x0 + 2 * EPS or s_hi <= x0 - 2 * EPS for s_lo, s_hi in own)):
                    x: float | None = x0
                else:
                    x = _place(name, w, mine or (), clears, self.extent, lo, clear, self._sep)[0]
                    if x is None:
                        return False
                if trace is not None:
                    trace.append(x)
                prev_end, first, i = x + w, False, i + 1
        return True

    def _explain(self, per_obj: dict[str, list[Fluent]], clears: list[ClearX]) -> str | None:
        """Pack the objects leftmost, one exact step each; return why the first that cannot be placed fails."""
        extent = self.extent
        line = extent.space.name
        prev_end = extent.lo
        left: list[str] = []
        for i, (name, w) in enumerate(self.order):
            mine = per_obj.get(name, ())
            lo = prev_end - self._overlap if left else prev_end  # see the field ``overlap``
            x, allowed, relevant = _place(name, w, mine, clears, extent, lo, self._clear, self._sep)
            if not allowed:
                names = " ∧ ".join(map(repr, sorted(relevant, key=Fluent.sort_key)))
                return f"no place on the {line} for {name} (width {w:g}) satisfies {names}"
            if x is None:
                if relevant:
                    what = f"{name} cannot satisfy " + " ∧ ".join(map(repr, sorted(relevant, key=Fluent.sort_key)))
                else:
                    # Everything from this object rightwards must fit between the left objects and the end.
                    short = lo + sum(self._widths[i:]) - extent.hi
                    what = (f"no room is left for {name} (width {w:g}) on the {line}"
                            + (f" (the objects from {name} rightwards need {short:.3g} more)"
                               if short > 0 else ""))
                because = sorted((f for n in left for f in per_obj.get(n, ())), key=Fluent.sort_key)
                return (
                    f"{what}: objects never pass each other along the {line}, and "
                    f"{', '.join(left)} (left of {name}) already {'reach' if len(left) > 1 else 'reaches'} x={prev_end:g}"
                    + (f" to satisfy {' ∧ '.join(map(repr, because))}" if because else "")
                )
            prev_end = x + w
            left.append(name)
        return None


def _place(
    name: str, w: float, mine: Iterable[Fluent], clears: Iterable[ClearX], extent: Interval, lo: float,
    clear: float = CLEAR, sep: float = SEP,
) -> tuple[float | None, Pieces, list[Fluent]]:
    """One object's step of the sweep: its leftmost allowed position at or right of ``lo``.

    ``clear`` and ``sep`` are the line's contact tolerance and twice its pose tolerance.
    Returns (position or None, the allowed pieces, the fluents that shaped them).
    """
    allowed: Pieces = ((extent.lo, extent.hi - w),)
    for f in mine:  # the intersection does not depend on order
        if isinstance(f, ObjLoc):
            allowed = _intersect(allowed, f.loc - sep / 2, f.loc + sep / 2)  # as ObjLoc.contradicts
        elif isinstance(f, In):
            allowed = _intersect(allowed, f.region.lo, f.region.hi - w)
        elif isinstance(f, Overlaps):
            s = f.span
            if f.value:
                allowed = _intersect(allowed, s.lo - w + clear, s.hi - clear)
            else:
                allowed = _remove(allowed, s.lo - w + clear, s.hi - clear)
    relevant = list(mine)
    for c in clears:
        if name not in c.excluded:
            before = allowed
            allowed = _remove(allowed, c.span.lo - w + clear, c.span.hi - clear)
            if allowed is not before:
                relevant.append(c)
    x = next((max(a, lo) for a, b in allowed if b >= lo - EPS), None)
    return x, allowed, relevant
