"""The 1D kitchen's fluents: where objects are, what is clear, what is clean or cooked.

Arguments carry their geometry (an :class:`~hpn.state.Obj` knows its width, an
:class:`~hpn.geometry.Interval` its bounds), so ``entails`` and ``contradicts``
need no state. ``holds`` compares with the tolerance :data:`~hpn.geometry.TOL`;
the inference rules are written so that they stay sound under it: if ``f``
entails ``g`` then ``g`` holds wherever ``f`` does, and if they contradict no
state (whose objects never overlap) satisfies both.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import ClassVar

from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, fluent_class
from hpn.geometry import EPS, TOL, Interval, snap
from hpn.state import Obj, State

__all__ = ["ObjLoc", "In", "Overlaps", "ClearX", "Clean", "Cooked", "overlap_range"]

#: Symbolic separation at which two placements can no longer be confused by ``holds``.
SEP = 2 * TOL
#: Overlap that placements tolerate: ``ClearX`` and ``¬Overlaps`` ignore it, and two objects
#: overlapping by less do not contradict. Boxes resting side by side in a physical world
#: touch, and after a shove their observed intervals overlap by contact error (seen: ~3 mm).
CLEAR = 2 * SEP


def overlap_range(x_lo: float, x_hi: float, width: float, span: Interval) -> tuple[float, float]:
    """Return (min, max) overlap with ``span`` of ``[x, x + width]`` over ``x`` in ``[x_lo, x_hi]``.

    The overlap is a trapezoid in ``x`` (rises, plateaus, falls), so its minimum
    is at an end of the range and its maximum at an end or a plateau corner.
    """

    def ov(x: float) -> float:
        return span.overlap(x, x + width)

    ends = (ov(x_lo), ov(x_hi))
    corners = [min(max(c, x_lo), x_hi) for c in (span.lo, span.hi - width)]
    return min(ends), max(*ends, *(ov(c) for c in corners))


def _placements(obj: Obj, region: Interval) -> tuple[float, float] | None:
    """Return the range of left edges that put ``obj`` inside ``region`` (None if it cannot fit)."""
    hi = region.hi - obj.width
    return (region.lo, hi) if hi >= region.lo - EPS else None


def _check(obj: object, span: object, who: str) -> None:
    if not isinstance(obj, Obj):
        raise InvalidProblem(f"{who}: expected an Obj (e.g. problem.obj('t0')), got {obj!r}")
    if span is not None and not isinstance(span, Interval):
        raise InvalidProblem(f"{who}: expected an Interval (e.g. problem.region('sink')), got {span!r}")


@fluent_class
class ObjLoc(Fluent):
    """The left edge of ``obj`` is at ``loc``."""

    obj: Obj
    loc: float
    reachievable: ClassVar[bool] = False
    rivals: ClassVar[tuple[type, ...]] = ()  # set below the placement classes: ObjLoc, In, Overlaps, ClearX

    def __post_init__(self) -> None:
        _check(self.obj, None, "ObjLoc")
        object.__setattr__(self, "loc", snap(self.loc))

    @property
    def lo(self) -> float:
        return self.loc

    @property
    def hi(self) -> float:
        return self.loc + self.obj.width

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: State) -> bool:
        o = state[self.obj.name]
        return state.held != o.name and abs(o.x - self.loc) <= TOL + EPS

    def _entails(self, other: Fluent) -> bool:
        if getattr(other, "obj", None) != self.obj:
            return False
        if isinstance(other, In):
            return other.region.contains(self.lo, self.hi)
        if isinstance(other, Overlaps):
            # Where ObjLoc holds the object may lie TOL + EPS off, so the overlap may be that much
            # smaller; Overlaps holds beyond CLEAR + EPS.
            ov = other.span.overlap(self.lo, self.hi)
            return ov > CLEAR + TOL + 2 * EPS if other.value else ov <= EPS
        return False

    def _contradicts(self, other: Fluent) -> bool:
        if isinstance(other, ObjLoc):
            if other.obj == self.obj:
                return abs(other.loc - self.loc) > SEP + 2 * EPS  # each holds within TOL + EPS
            return max(0.0, min(self.hi, other.hi) - max(self.lo, other.lo)) > CLEAR
        if isinstance(other, In):
            if other.obj == self.obj:
                return not other.region.contains(self.lo, self.hi, tol=SEP + 2 * EPS)
            rng = _placements(other.obj, other.region)
            if rng is None:
                return False  # In(other) contradicts itself; not this pair's business
            return not _fits_beside(other.obj.width, rng, self.lo, self.hi)
        if isinstance(other, Overlaps) and other.obj == self.obj:
            ov = other.span.overlap(self.lo, self.hi)
            return ov <= EPS if other.value else ov > CLEAR + TOL + EPS
        if isinstance(other, ClearX) and self.obj.name not in other.excluded:
            return other.span.overlap(self.lo, self.hi) > CLEAR + TOL + EPS
        return False

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"ObjLoc({self.obj}, {self.loc:g})"


def _fits_beside(width: float, rng: tuple[float, float], lo: float, hi: float) -> bool:
    """Return True if an object of ``width`` with left edge in ``rng`` can avoid ``[lo, hi]``."""
    left_ok = rng[0] + width <= lo + CLEAR
    right_ok = rng[1] >= hi - CLEAR
    return left_ok or right_ok


@fluent_class
class In(Fluent):
    """``obj`` lies entirely inside ``region``."""

    obj: Obj
    region: Interval
    rivals: ClassVar[tuple[type, ...]] = ()  # set below: In, Overlaps, ClearX

    def __post_init__(self) -> None:
        _check(self.obj, self.region, "In")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: State) -> bool:
        o = state[self.obj.name]
        return state.held != o.name and self.region.contains(o.x, o.hi, tol=TOL + EPS)

    def _range(self) -> tuple[float, float] | None:
        return _placements(self.obj, self.region)

    def _entails(self, other: Fluent) -> bool:
        if getattr(other, "obj", None) != self.obj:
            return False
        rng = self._range()
        if rng is None:
            return False
        if isinstance(other, In):
            return other.region.contains(self.region.lo, self.region.hi)
        if isinstance(other, Overlaps):
            lo, hi = overlap_range(rng[0], rng[1], self.obj.width, other.span)
            return lo > CLEAR + TOL + 2 * EPS if other.value else hi <= EPS  # as ObjLoc: holds within TOL + EPS
        return False

    def _contradicts(self, other: Fluent) -> bool:
        rng = self._range()
        if rng is None:
            return False  # self-contradictory on its own; the ordering check reports it
        if isinstance(other, In):
            other_rng = other._range()
            if other_rng is None:
                return False
            if other.obj == self.obj:
                return (min(rng[1], other_rng[1]) - max(rng[0], other_rng[0])) < -SEP - 2 * EPS
            # some placement of each, one left of the other
            wa, wb = self.obj.width, other.obj.width
            a_left = rng[0] + wa <= other_rng[1] + CLEAR
            b_left = other_rng[0] + wb <= rng[1] + CLEAR
            return not (a_left or b_left)
        if isinstance(other, Overlaps) and other.obj == self.obj:
            lo, hi = overlap_range(rng[0], rng[1], self.obj.width, other.span)
            return hi <= EPS if other.value else lo > CLEAR + TOL + EPS
        if isinstance(other, ClearX) and self.obj.name not in other.excluded:
            lo, _ = overlap_range(rng[0], rng[1], self.obj.width, other.span)
            return lo > CLEAR + TOL + EPS
        return False

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"In({self.obj}, {self.region!r})"


@fluent_class
class Overlaps(Fluent):
    """``obj`` overlaps ``span`` (``value=True``) or keeps out of it (``value=False``)."""

    obj: Obj
    span: Interval
    value: bool = True
    rivals: ClassVar[tuple[type, ...]] = ()  # set below: Overlaps, ClearX

    def __post_init__(self) -> None:
        _check(self.obj, self.span, "Overlaps")
        if not isinstance(self.value, bool):
            raise InvalidProblem(f"Overlaps: value must be True or False, got {self.value!r}")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: State) -> bool:
        o = state[self.obj.name]
        ov = self.span.overlap(o.x, o.hi)
        return ov > CLEAR + EPS if self.value else ov <= CLEAR + EPS  # never both

    def _entails(self, other: Fluent) -> bool:
        if not isinstance(other, Overlaps) or other.obj != self.obj or other.value != self.value:
            return False
        if self.value:
            return other.span.contains(self.span.lo, self.span.hi)
        return self.span.contains(other.span.lo, other.span.hi)

    def _contradicts(self, other: Fluent) -> bool:
        if not self.value:
            return False
        if isinstance(other, Overlaps) and other.obj == self.obj and not other.value:
            return other.span.contains(self.span.lo, self.span.hi)
        if isinstance(other, ClearX) and self.obj.name not in other.excluded:
            return other.span.contains(self.span.lo, self.span.hi)
        return False

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"{'' if self.value else '¬'}Overlaps({self.obj}, {self.span!r})"


@fluent_class
class ClearX(Fluent):
    """No object outside ``excluded`` overlaps ``span``."""

    span: Interval
    excluded: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        if not isinstance(self.span, Interval):
            raise InvalidProblem(f"ClearX: expected an Interval, got {self.span!r}")
        if not isinstance(self.excluded, frozenset):
            if isinstance(self.excluded, (str, bytes)) or not isinstance(self.excluded, Iterable):
                raise InvalidProblem(f"ClearX: excluded must be a set of object names, got {self.excluded!r}")
            object.__setattr__(self, "excluded", frozenset(self.excluded))
        if not all(isinstance(n, str) for n in self.excluded):
            raise InvalidProblem(f"ClearX: excluded must hold object names (str), got {sorted(map(repr, self.excluded))}")

    def offenders(self, state: State) -> list[str]:
        """Return the objects (not excluded) that overlap the span now."""
        ex = self.excluded
        return sorted(n for n in state.layout().overlapping(self.span.lo, self.span.hi, CLEAR + EPS) if n not in ex)

    def holds(self, state: State) -> bool:
        return not self.offenders(state)

    def violations(self, state: State) -> int:
        # One ClearX can hide several offenders, each needing its own move.
        return len(self.offenders(state))

    def _entails(self, other: Fluent) -> bool:
        if isinstance(other, ClearX):
            return self.excluded <= other.excluded and self.span.contains(other.span.lo, other.span.hi)
        if isinstance(other, Overlaps) and not other.value:
            return other.obj.name not in self.excluded and self.span.contains(
                other.span.lo, other.span.hi
            )
        return False

    def objects(self) -> frozenset[str]:
        return self.excluded

    def __repr__(self) -> str:
        return f"ClearX({self.span!r}, {{{', '.join(sorted(self.excluded))}}})"


#: The placement fluents: where objects are. Moving things may disturb them; Clean and Cooked never.
PLACEMENTS: tuple[type[Fluent], ...] = (ObjLoc, In, Overlaps, ClearX)

# What each placement fluent's _contradicts can be True for (Fluent.rivals): placements only,
# never Clean or Cooked, so the planner skips those pairs.
ObjLoc.rivals = PLACEMENTS
In.rivals = (In, Overlaps, ClearX)
Overlaps.rivals = (Overlaps, ClearX)


@fluent_class
class Clean(Fluent):
    """``obj`` has been washed."""

    obj: Obj
    reachievable: ClassVar[bool] = False

    def __post_init__(self) -> None:
        _check(self.obj, None, "Clean")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: State) -> bool:
        return state[self.obj.name].clean

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"Clean({self.obj})"


@fluent_class
class Cooked(Fluent):
    """``obj`` has been cooked."""

    obj: Obj
    reachievable: ClassVar[bool] = False

    def __post_init__(self) -> None:
        _check(self.obj, None, "Cooked")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: State) -> bool:
        return state[self.obj.name].cooked

    def violations(self, state: State) -> int:
        # Only clean objects cook: a dirty one needs washing first.
        o = state[self.obj.name]
        return 0 if o.cooked else (1 if o.clean else 2)

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"Cooked({self.obj})"
