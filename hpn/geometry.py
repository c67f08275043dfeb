"""Canonical numbers and intervals on the counter.

Every continuous value that enters a fluent is snapped (rounded to 1e-6, with
-0.0 turned into 0.0) so that goals reached along different search paths
compare and hash equal; without it, 1e-16 residue silently defeats duplicate
detection in the planner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

#: Decimal places kept by :func:`snap`.
SNAP_DIGITS = 6
#: Tolerance used when a fluent is evaluated on an observed state (the physics
#: world settles objects to within about a millimetre of where they were put).
TOL = 1e-3
#: Slack used by symbolic inference (entails / contradicts) to absorb float noise.
EPS = 1e-9


def snap(x: float) -> float:
    """Return ``x`` rounded to the canonical grid (and ``-0.0`` as ``0.0``)."""
    if not math.isfinite(x):
        raise ValueError(f"non-finite coordinate {x!r}")
    return round(float(x), SNAP_DIGITS) + 0.0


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

    def __post_init__(self) -> None:
        lo, hi = snap(self.lo), snap(self.hi)
        if hi < lo:
            raise ValueError(f"interval {self.name or ''}[{lo}, {hi}] has hi < lo")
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
