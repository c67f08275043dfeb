"""Whole-goal feasibility: can the goal's placements be realised in the current order?

Objects are carried along the counter and never over each other, so their
left-to-right order never changes. A goal is therefore infeasible when its
placement constraints cannot be met by the objects *in their current order*,
even when every pair of its fluents is compatible (failures combine three or
more fluents: ``In(a, shelf)``, ``In(b, shelf)``, ``ObjLoc(c, ...)``).

The check packs the objects from the left, in order, each at the leftmost
position its constraints allow; leftmost placement is optimal because the
only coupling between objects is ``x[i+1] >= x[i] + w[i]``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from hpn.fluents.base import Fluent
from hpn.fluents.kitchen import CLEAR, SEP, ClearX, In, ObjLoc, Overlaps
from hpn.geometry import EPS
from hpn.state import State

Pieces = tuple[tuple[float, float], ...]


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
class OrderingChecker:
    """Feasibility of goals against the object order of one observed state.

    Built once per PLAN call; results are memoised per set of geometric
    fluents, since most search nodes share them with their parent.
    """

    state: State
    _cache: dict[frozenset[Fluent], str | None]

    @classmethod
    def for_state(cls, state: State) -> OrderingChecker:
        return cls(state, {})

    def __call__(self, fluents: Iterable[Fluent]) -> str | None:
        """Return None if feasible, else a sentence explaining why not."""
        geo = frozenset(f for f in fluents if isinstance(f, (ObjLoc, In, Overlaps, ClearX)))
        if not geo:
            return None
        try:
            return self._cache[geo]
        except KeyError:
            pass
        reason = self._check(geo)
        self._cache[geo] = reason
        return reason

    def _check(self, geo: frozenset[Fluent]) -> str | None:
        state = self.state
        counter = state.counter
        per_obj: dict[str, list[Fluent]] = {}
        clears = [f for f in geo if isinstance(f, ClearX)]
        for f in geo:
            if not isinstance(f, ClearX):
                per_obj.setdefault(f.obj.name, []).append(f)  # type: ignore[attr-defined]
        prev_end = counter.lo
        left: list[str] = []
        order = state.in_counter_order()
        for i, o in enumerate(order):
            w = o.width
            allowed: Pieces = ((counter.lo, counter.hi - w),)
            mine = per_obj.get(o.name, ())  # the intersection does not depend on order
            for f in mine:
                if isinstance(f, ObjLoc):
                    allowed = _intersect(allowed, f.loc - SEP / 2, f.loc + SEP / 2)  # as ObjLoc.contradicts
                elif isinstance(f, In):
                    allowed = _intersect(allowed, f.region.lo, f.region.hi - w)
                elif isinstance(f, Overlaps):
                    s = f.span
                    if f.value:
                        allowed = _intersect(allowed, s.lo - w + CLEAR, s.hi - CLEAR)
                    else:
                        allowed = _remove(allowed, s.lo - w + CLEAR, s.hi - CLEAR)
            relevant = list(mine)
            for c in clears:
                if o.name not in c.excluded:
                    before = allowed
                    allowed = _remove(allowed, c.span.lo - w + CLEAR, c.span.hi - CLEAR)
                    if allowed is not before:
                        relevant.append(c)
            if not allowed:
                names = " ∧ ".join(map(repr, sorted(relevant, key=Fluent.sort_key)))
                return f"no place on the counter for {o.name} (width {w:g}) satisfies {names}"
            # Neighbours may overlap as much as two ObjLoc fluents may without
            # contradicting (CLEAR): observed positions carry placement and contact error.
            lo = prev_end - CLEAR if left else prev_end
            x = next((max(a, lo) for a, b in allowed if b >= lo - EPS), None)
            if x is None:
                if relevant:
                    what = f"{o.name} cannot satisfy " + " ∧ ".join(map(repr, sorted(relevant, key=Fluent.sort_key)))
                else:
                    # Everything from o rightwards must fit between the left objects and the end.
                    short = lo + sum(p.width for p in order[i:]) - counter.hi
                    what = (f"no room is left for {o.name} (width {w:g}) on the counter"
                            + (f" (the objects from {o.name} rightwards need {short:.3g} m more)"
                               if short > 0 else ""))
                because = sorted((f for n in left for f in per_obj.get(n, ())), key=Fluent.sort_key)
                return (
                    f"{what}: objects never pass each other along the counter, and "
                    f"{', '.join(left)} (left of {o.name}) already reach x={prev_end:g}"
                    + (f" to satisfy {' ∧ '.join(map(repr, because))}" if because else "")
                )
            prev_end = x + w
            left.append(o.name)
        return None
