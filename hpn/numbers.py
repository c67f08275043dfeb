"""Canonical numbers and the tolerances every part of hpn shares.

Every continuous value that enters a fluent is snapped (rounded to 1e-6, with
-0.0 turned into 0.0) so that goals reached along different search paths
compare and hash equal; without it, 1e-16 residue silently defeats duplicate
detection in the planner. The tolerances here are the one place both the
fluents (what counts as touching, clear, in) and the worlds (what counts as a
collision) read them from, so the planner and the worlds agree.
"""

from __future__ import annotations

import math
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
    """True if ``x`` is a finite real number (not a bool, a string or None; not an int too large for a float)."""
    try:
        return x.__class__ is not bool and math.isfinite(x)
    except (TypeError, OverflowError):  # math.isfinite converts an int to a float first
        return False


def is_finite(x: float) -> bool:
    """Whether a number is finite as a float (an int too large for one, e.g. 401 digits, is not)."""
    try:
        return math.isfinite(x)
    except OverflowError:
        return False


def number_error(what: str, value: Any) -> str:
    """The message for a field that should be a finite number: ``"<what>: expected a finite number, got <value>"``."""
    return f"{what}: expected a finite number, got {value!r}"


#: Separation (m) under which two objects count as touching: overlaps smaller
#: than this are contact error, not overlap.
SEP = 2 * TOL
#: Contact tolerance (m) of "clear": an object may overlap a region that must be
#: clear by this much (physics settles objects within about a millimetre).
CLEAR = 2 * SEP
