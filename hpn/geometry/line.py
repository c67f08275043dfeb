"""Intervals on a line: the 1-D :class:`~hpn.fluents.placement.Space` (a counter seen from the side).

An :class:`Interval` is a closed span ``[lo, hi]``; :data:`LINE` is the space
the shared placement fluents use for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from hpn.errors import InvalidProblem
from hpn.numbers import EPS, is_real, number_error, snap


@dataclass(frozen=True, slots=True)
class Interval:
    """A closed interval ``[lo, hi]`` along the counter, optionally named.

    Named intervals are regions (``warehouse``, ``sink``, ...); unnamed ones are
    swept volumes. The name takes part in equality.

    >>> Interval(1.0, 2.5, "sink")
    sink
    >>> Interval(0.1 + 0.2, 1.0).lo
    0.3
    """

    lo: float
    hi: float
    name: str = ""
    _hash: int = field(init=False, repr=False, compare=False, default=0)
    #: The geometry this interval lives in (:data:`LINE`): what the shared placement fluents ask.
    space: ClassVar[Any]

    def __post_init__(self) -> None:
        try:
            lo, hi = snap(self.lo), snap(self.hi)
        except InvalidProblem:
            bad = "lo" if not is_real(self.lo) else "hi"
            raise InvalidProblem(number_error(f"interval {self.name!r} {bad}", getattr(self, bad))) from None
        if self.name.__class__ is not str and not isinstance(self.name, str):
            raise InvalidProblem(f"interval [{lo:g}, {hi:g}]: name must be a string, got {self.name!r}")
        if hi < lo:
            raise InvalidProblem(f"interval {self.name or ''}[{lo}, {hi}] has hi < lo")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "_hash", hash((lo, hi, self.name)))

    def __hash__(self) -> int:  # cached: intervals are hashed inside every fluent, at every search node
        return self._hash

    @property
    def length(self) -> float:
        """The interval's length."""
        return self.hi - self.lo

    def overlap(self, lo: float, hi: float) -> float:
        """Return the length of the intersection with ``[lo, hi]`` (0 if disjoint)."""
        return max(0.0, min(self.hi, hi) - max(self.lo, lo))

    def contains(self, lo: float, hi: float, tol: float = EPS) -> bool:
        """Return True if ``[lo, hi]`` lies inside this interval (within ``tol``)."""
        return lo >= self.lo - tol and hi <= self.hi + tol

    def subtract(self, other: Interval) -> list[tuple[float, float]]:
        """Return the pieces of this interval not covered by ``other``."""
        pieces = []
        if other.lo > self.lo:
            pieces.append((self.lo, min(self.hi, other.lo)))
        if other.hi < self.hi:
            pieces.append((max(self.lo, other.hi), self.hi))
        return [(a, b) for a, b in pieces if b > a]

    def __repr__(self) -> str:
        return self.name if self.name else f"[{self.lo:g}, {self.hi:g}]"


def swept_volume(start: float, target: float, width: float) -> Interval:
    """Return the counter interval swept by an object of ``width`` carried from ``start`` to ``target``."""
    return Interval(min(start, target), max(start, target) + width)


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


class Line:
    """The 1-D counter as a :class:`~hpn.fluents.placement.Space`.

    A pose is an object's left edge; a footprint is ``(lo, hi)``; regions and
    swept volumes are :class:`Interval`; the placements of an object in a region
    are the range ``(lo, hi)`` of left edges that put it inside. Every answer
    is exact.
    """

    __slots__ = ()
    name = "line"
    reachieve_poses = True  # a box washed or cooked may come back to its exact place

    def pose(self, state: Any, name: str) -> float:
        return state[name].x

    def snap_pose(self, pose: Any) -> float:
        return snap(pose)

    def footprint(self, obj: Any, pose: float) -> tuple[float, float]:
        return (pose, pose + obj.width)

    def observed(self, state: Any, name: str) -> tuple[float, float]:
        o = state[name]
        return (o.x, o.x + o.width)

    def pose_gap(self, p: float, q: float) -> float:
        return abs(p - q)

    def overlaps(self, span: Interval, fp: tuple[float, float], more_than: float) -> bool:
        return span.overlap(fp[0], fp[1]) > more_than

    def footprints_overlap(self, a: tuple[float, float], b: tuple[float, float], more_than: float) -> bool:
        return min(a[1], b[1]) - max(a[0], b[0]) > more_than

    def inside(self, region: Interval, fp: tuple[float, float], tol: float) -> bool:
        return region.contains(fp[0], fp[1], tol)

    def placements(self, obj: Any, region: Interval) -> tuple[float, float] | None:
        hi = region.hi - obj.width
        return (region.lo, hi) if hi >= region.lo - EPS else None

    def always_overlaps(self, obj: Any, rng: tuple[float, float], span: Interval, more_than: float) -> bool:
        return overlap_range(rng[0], rng[1], obj.width, span)[0] > more_than

    def never_overlaps(self, obj: Any, rng: tuple[float, float], span: Interval, more_than: float) -> bool:
        return overlap_range(rng[0], rng[1], obj.width, span)[1] <= more_than

    def can_avoid(self, obj: Any, rng: tuple[float, float], fp: tuple[float, float], more_than: float) -> bool:
        return rng[0] + obj.width <= fp[0] + more_than or rng[1] >= fp[1] - more_than

    def can_coexist(self, a: Any, ra: tuple[float, float], b: Any, rb: tuple[float, float], more_than: float) -> bool:
        return ra[0] + a.width <= rb[1] + more_than or rb[0] + b.width <= ra[1] + more_than

    def placements_gap(self, ra: tuple[float, float], rb: tuple[float, float]) -> float:
        return max(ra[0], rb[0]) - min(ra[1], rb[1])

    def within(self, inner: Interval, outer: Interval) -> bool:
        return outer.contains(inner.lo, inner.hi)

    def offenders(self, state: Any, span: Interval, more_than: float) -> list[str]:
        return state.layout().overlapping(span.lo, span.hi, more_than)


#: The 1-D space (shared by every :class:`Interval` and :class:`~hpn.world.kitchen_1d.state.Obj`).
LINE = Line()
Interval.space = LINE  # type: ignore[attr-defined]
