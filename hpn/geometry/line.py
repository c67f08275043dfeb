"""Intervals on a line: the 1-D :class:`~hpn.fluents.placement.Space` (a counter, a shelf).

A :class:`Line` is a space: it answers the placement fluents' geometric
questions and reads positions from a state. An :class:`Interval` is a closed
span ``[lo, hi]`` of one line, an :class:`Obj` an object of some width on it;
both take their line as ``space=`` (default :data:`LINE`, the kitchen's). A
domain of its own makes its line, say ``SHELF = Line("shelf")``, and builds
every span and object with ``space=SHELF``; nothing else is needed, no
subclass. What a line reads from a state is listed on :class:`Line`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hpn.errors import InvalidProblem
from hpn.numbers import CLEAR, EPS, TOL, is_real, number_error, snap


@dataclass(frozen=True, slots=True)
class Line:
    """A line as a :class:`~hpn.fluents.placement.Space`: a pose is an object's left edge.

    A footprint is ``(lo, hi)``; regions and swept volumes are
    :class:`Interval` of this line; the placements of an object in a region are
    the range ``(lo, hi)`` of left edges that put it inside. Every answer is
    exact.

    A line reads a state of any type: ``state[name]``, the record of object
    ``name``, with ``x`` (its left edge) and ``width``; ``state.objects``,
    every object's record (each with ``name``, ``x``, ``width``), for
    :meth:`offenders` (what overlaps a span) and the no-passing check's order;
    ``state.held`` if the state has it (the name of the object in hand, or
    None; a state without it holds nothing); and ``state.layout()`` if the
    state has it, an index whose ``overlapping(lo, hi, more_than)`` names the
    objects overlapping ``[lo, hi]`` by more than ``more_than`` faster than a
    scan of ``state.objects`` (the kitchen's ``State`` keeps one).

    Lines are values: equal when their fields are, so a copied or unpickled
    interval still belongs to its line.

    Parameters
    ----------
    name:
        The line's name in messages (the no-passing check says "along the
        shelf").
    tol:
        Pose tolerance of the fluents on this line: how far an observed object
        may lie from its pose and still count as there (default
        :data:`hpn.numbers.TOL`, 1 mm in metres).
    clear:
        Contact tolerance: how far two footprints may interpenetrate and still
        count as not overlapping (default :data:`hpn.numbers.CLEAR`, 4 mm).
        Choose both in the units of your positions.
    reachieve_poses:
        Whether an ``ObjLoc`` that holds may be achieved again (moved away and
        back): :attr:`hpn.fluents.placement.ObjLoc.reachievable`.

    Examples
    --------
    >>> SHELF = Line("shelf", tol=0.1, clear=0.4)   # centimetres
    >>> Interval(10, 30, "desk", space=SHELF).space.name
    'shelf'
    """

    name: str = "line"
    tol: float = TOL
    clear: float = CLEAR
    reachieve_poses: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidProblem(f"Line name must be a non-empty string, got {self.name!r}")
        for what in ("tol", "clear"):
            v = getattr(self, what)
            if not is_real(v) or v < 0:
                raise InvalidProblem(f"Line {self.name!r} {what}: expected a finite number >= 0, got {v!r}")
        if not isinstance(self.reachieve_poses, bool):
            raise InvalidProblem(f"Line {self.name!r} reachieve_poses must be True or False, "
                                 f"got {self.reachieve_poses!r}")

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
        layout = getattr(state, "layout", None)
        if layout is not None:
            return layout().overlapping(span.lo, span.hi, more_than)
        return [o.name for o in state.objects if span.overlap(o.x, o.x + o.width) > more_than]

    def in_order(self, state: Any) -> list[Any]:
        """The records of ``state.objects`` left to right (by ``x``, then name): the order no move
        changes when objects cannot pass each other."""
        return sorted(state.objects, key=lambda o: (o.x, o.name))


#: The kitchen's line (the counter): the default space of every :class:`Interval` and :class:`Obj`.
LINE = Line()


@dataclass(frozen=True, slots=True)
class Interval:
    """A closed interval ``[lo, hi]`` of a line, optionally named.

    Named intervals are regions (``warehouse``, ``sink``, ...); unnamed ones are
    swept volumes. The name and the line (``space``, keyword only, default
    :data:`LINE`) take part in equality.

    >>> Interval(1.0, 2.5, "sink")
    sink
    >>> Interval(0.1 + 0.2, 1.0).lo
    0.3
    """

    lo: float
    hi: float
    name: str = ""
    #: The line this interval lives in: what the shared placement fluents ask.
    space: Line = field(default=LINE, kw_only=True)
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


@dataclass(frozen=True, slots=True)
class Obj:
    """An object as fluents name it: its name and its width along a line (``space``, default :data:`LINE`).

    >>> Obj("t0", 0.2)
    t0
    """

    name: str
    width: float
    space: Line = field(default=LINE, kw_only=True)
    _hash: int = field(init=False, repr=False, compare=False, default=0)

    def __post_init__(self) -> None:
        if self.name.__class__ is not str or not self.name:
            raise InvalidProblem(f"object name must be a non-empty string, got {self.name!r}")
        try:
            w = snap(self.width)
        except InvalidProblem:
            raise InvalidProblem(number_error(f"object {self.name!r} width", self.width)) from None
        if w <= 0:
            raise InvalidProblem(f"object {self.name!r}: width must be positive, got {self.width}")
        object.__setattr__(self, "width", w)
        object.__setattr__(self, "_hash", hash((self.name, w)))

    def __hash__(self) -> int:  # cached: objects are hashed inside every fluent, at every search node
        return self._hash

    def __repr__(self) -> str:
        return self.name


def swept_volume(start: float, target: float, width: float, space: Line = LINE) -> Interval:
    """Return the interval of ``space`` swept by an object of ``width`` carried from ``start`` to ``target``."""
    return Interval(min(start, target), max(start, target) + width, space=space)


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
