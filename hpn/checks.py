"""Argument checks shared by every configuration dataclass: one rule, one message shape.

Each raises :class:`~hpn.errors.InvalidConfig` (a ``ValueError``) naming the
argument, so malformed input is refused at construction, before any work.
"""

from __future__ import annotations

import math
from typing import Any

from hpn.errors import InvalidConfig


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
