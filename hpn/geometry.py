"""Canonical numbers and intervals on the counter.

Every continuous value that enters a fluent is snapped (rounded to 1e-6, with
-0.0 turned into 0.0) so that goals reached along different search paths
compare and hash equal; without it, 1e-16 residue silently defeats duplicate
detection in the planner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from hpn.errors import InvalidProblem

#: Decimal places kept by :func:`snap`.
SNAP_DIGITS = 6
#: Tolerance used when a fluent is evaluated on an observed state (the physics
#: world settles objects to within about a millimetre of where they were put).
TOL = 1e-3
#: Slack used by symbolic inference (entails / contradicts) to absorb float noise.
EPS = 1e-9


def snap(x: float) -> float:
    """Return ``x`` rounded to the canonical grid (and ``-0.0`` as ``0.0``).

    Anything but a finite real number (a bool, a string, None, nan, inf) raises
    :class:`~hpn.errors.InvalidProblem`.

    >>> snap(0.1 + 0.2)
    0.3
    >>> snap(float("nan"))
    Traceback (most recent call last):
    ...
    hpn.errors.InvalidProblem: expected a finite number, got nan
    """
    try:  # free unless it raises: snap is called everywhere
        if math.isfinite(x) and x.__class__ is not bool:
            return round(float(x), SNAP_DIGITS) + 0.0
    except TypeError:
        pass
    raise InvalidProblem(f"expected a finite number, got {x!r}")


def is_real(x: Any) -> bool:
    """True if ``x`` is a finite real number (not a bool, a string or None)."""
    try:
        return x.__class__ is not bool and math.isfinite(x)
    except TypeError:
        return False


def number_error(what: str, value: Any) -> str:
    """The message for a field that should be a finite number: ``"<what>: expected a finite number, got <value>"``."""
    return f"{what}: expected a finite number, got {value!r}"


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
