"""The observed state of a 1D kitchen: plain, immutable data.

A :class:`State` is what ``World.observe()`` returns and what every kitchen
fluent is evaluated on. It is read from the world (the simulator's bodies, or
the kinematic twin's table), never from commanded targets.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, TypeVar

T = TypeVar("T")

from hpn.errors import InvalidProblem
from hpn.geometry.line import Interval, Obj  # Obj: the object of fluents, on the kitchen's line
from hpn.numbers import EPS, is_real, number_error, snap


def _check_name(kind: str, name: Any) -> None:
    if not isinstance(name, str) or not name:
        raise InvalidProblem(f"{kind} name must be a non-empty string, got {name!r}")


@dataclass(frozen=True, slots=True)
class ObjectState:
    """One object's observed state: left edge ``x``, width, and attributes."""

    name: str
    x: float
    width: float
    clean: bool = False
    cooked: bool = False

    def __post_init__(self) -> None:
        # Width 0 or below is refused by check_layout (with the layout's other checks), not here.
        if self.name.__class__ is not str or not self.name:
            _check_name("object", self.name)
        try:
            object.__setattr__(self, "x", snap(self.x))
            object.__setattr__(self, "width", snap(self.width))
        except InvalidProblem:
            bad = "x" if not is_real(self.x) else "width"
            raise InvalidProblem(number_error(f"object {self.name!r} {bad}", getattr(self, bad))) from None
        if self.clean.__class__ is not bool or self.cooked.__class__ is not bool:
            bad = "clean" if self.clean.__class__ is not bool else "cooked"
            raise InvalidProblem(f"object {self.name!r}: {bad} must be True or False, got {getattr(self, bad)!r}")

    @property
    def hi(self) -> float:
        """Right edge."""
        return self.x + self.width

    @property
    def obj(self) -> Obj:
        """The :class:`Obj` value naming this object in fluents."""
        return Obj(self.name, self.width)


@dataclass(frozen=True, slots=True)
class State:
    """A snapshot of the kitchen: counter, named regions, objects, held object.

    Objects are kept sorted by name so that equal states are equal tuples.
    """

    counter: Interval
    regions: tuple[Interval, ...]
    objects: tuple[ObjectState, ...]
    held: str | None = None
    #: What the world reports broken (an object off the counter, tipped over, or pressed into
    #: another): while any is present no goal can be trusted, and HPN stops, quoting them.
    faults: tuple[str, ...] = ()
    _index: dict[str, ObjectState] = field(init=False, repr=False, compare=False, hash=False)
    _regions: dict[str, Interval] = field(init=False, repr=False, compare=False, hash=False)
    _order: tuple[ObjectState, ...] = field(init=False, repr=False, compare=False, hash=False)
    #: Derived data that generators compute once per state (see :meth:`memo`).
    _memo: dict[str, object] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        if not isinstance(self.counter, Interval):
            raise InvalidProblem(f"state counter must be an Interval, got {self.counter!r}")
        for what, items, kind in (("regions", self.regions, Interval), ("objects", self.objects, ObjectState)):
            if not isinstance(items, (tuple, list)):
                raise InvalidProblem(f"state {what} must be a tuple of {kind.__name__}, got {items!r}")
            for i, item in enumerate(items):
                if not isinstance(item, kind):
                    raise InvalidProblem(f"state {what}[{i}] must be an {kind.__name__}, got {item!r}")
        objs = tuple(sorted(self.objects, key=lambda o: o.name))
        object.__setattr__(self, "objects", objs)
        object.__setattr__(self, "regions", tuple(sorted(self.regions, key=lambda r: r.name)))
        object.__setattr__(self, "_index", {o.name: o for o in objs})
        object.__setattr__(self, "_regions", {r.name: r for r in self.regions})
        object.__setattr__(self, "_order", tuple(sorted(objs, key=lambda o: (o.x, o.name))))
        object.__setattr__(self, "_memo", {})
        if len(self._index) != len(objs):
            dup = next(a.name for a, b in zip(objs, objs[1:]) if a.name == b.name)
            raise InvalidProblem(f"duplicate object name {dup!r} in state")
        if len(self._regions) != len(self.regions):
            dup = next(a.name for a, b in zip(self.regions, self.regions[1:]) if a.name == b.name)
            raise InvalidProblem(f"duplicate region name {dup!r} in state")
        if self.held is not None and (not isinstance(self.held, str) or self.held not in self._index):
            raise InvalidProblem(f"state held must be None or the name of one of its objects, got {self.held!r}")
        if self.faults and (not isinstance(self.faults, tuple) or not all(isinstance(f, str) for f in self.faults)):
            raise InvalidProblem(f"state faults must be a tuple of messages (str), got {self.faults!r}")

    def __getitem__(self, name: str) -> ObjectState:
        return self._index[name]

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def region(self, name: str) -> Interval:
        """Return the named region (KeyError if unknown: callers check :attr:`region_names`)."""
        return self._regions[name]

    @property
    def names(self) -> tuple[str, ...]:
        """Object names, sorted."""
        return tuple(self._index)

    @property
    def region_names(self) -> tuple[str, ...]:
        """Region names, sorted."""
        return tuple(self._regions)

    def memo(self, key: str, make: Callable[[State], T]) -> T:
        """Return ``make(self)``, computed once per state (states are immutable)."""
        v = self._memo.get(key)
        if v is None:
            v = self._memo[key] = make(self)
        return v  # type: ignore[return-value]

    def layout(self) -> Layout:
        """The objects in counter order with prefix sums, for fast geometric queries (built once)."""
        return self.memo("layout", Layout.of)

    def in_counter_order(self) -> tuple[ObjectState, ...]:
        """Objects sorted by left edge: the order that can never change (no passing)."""
        return self._order

    def with_object(self, obj: ObjectState) -> State:
        """Return a copy with one object's state replaced."""
        return replace(self, objects=tuple(obj if o.name == obj.name else o for o in self.objects))


@dataclass(frozen=True, slots=True)
class Layout:
    """The objects of one state in counter order, with prefix sums: built once per state."""

    order: tuple[ObjectState, ...]
    xs: tuple[float, ...]
    his: tuple[float, ...]
    rank: dict[str, int]
    prefix: tuple[float, ...]  # prefix[i]: total width of order[:i]
    max_width: float

    @staticmethod
    def of(state: State) -> Layout:
        order = state.in_counter_order()
        prefix = [0.0]
        for o in order:
            prefix.append(prefix[-1] + o.width)
        return Layout(order, tuple(o.x for o in order), tuple(o.hi for o in order),
                       {o.name: i for i, o in enumerate(order)}, tuple(prefix),
                       max((o.width for o in order), default=0.0))

    def width_between(self, i: int, j: int) -> float:
        """Total width of order[i:j]."""
        return self.prefix[j] - self.prefix[i]

    def grazes(self, lo: float, hi: float, but: str, tol: float) -> bool:
        """Return True if an object other than ``but`` overlaps ``[lo, hi]`` by (EPS, tol + EPS]."""
        j = bisect.bisect_left(self.xs, hi - EPS) - 1
        while j >= 0 and self.xs[j] + self.max_width > lo + EPS:
            o = self.order[j]
            ov = min(hi, o.hi) - max(lo, o.x)
            if EPS < ov <= tol + EPS and o.name != but:
                return True
            j -= 1
        return False

    def overlapping(self, lo: float, hi: float, more_than: float) -> list[str]:
        """Names of the objects overlapping ``[lo, hi]`` by more than ``more_than``, in counter order."""
        out = []
        j = bisect.bisect_left(self.xs, hi - more_than) - 1
        while j >= 0 and self.xs[j] + self.max_width > lo + more_than:
            o = self.order[j]
            if min(hi, o.hi) - max(lo, o.x) > more_than:
                out.append(o.name)
            j -= 1
        out.reverse()
        return out

    def hits(self, lo: float, hi: float, but: str) -> bool:
        """Return True if an object other than ``but`` overlaps ``[lo, hi]`` by more than EPS."""
        j = bisect.bisect_left(self.xs, hi - EPS) - 1  # objects starting before hi - EPS
        while j >= 0 and self.xs[j] + self.max_width > lo + EPS:
            o = self.order[j]
            if o.hi > lo + EPS and o.name != but:
                return True
            j -= 1
        return False
