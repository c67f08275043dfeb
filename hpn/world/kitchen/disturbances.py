"""The disturbance vocabulary of both kitchens: nudges, shoves, their configs, the seeded pick.

A :class:`Scheduled` disturbance acts on one box after a given primitive. A
*nudge* displaces a box (the kinematic worlds slide it by a distance, stopping
at contact); a *shove* gives it a velocity (the physics worlds let it slide
until friction stops it). Each world takes a config, a :class:`DisturbanceConfig`:
a schedule (``nudges`` or ``shoves``), random disturbances drawn from a seeded
stream (``nudge_rate`` and ``nudge_scale``, or ``shove_rate`` and
``shove_speed``), and ``seed``; ``default(seed)`` is the profile the benchmark
and the CLI use.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Self

from hpn.checks import check_int, check_real
from hpn.errors import InvalidConfig

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True, slots=True)
class Scheduled:
    """Disturb box ``obj`` after primitive number ``after_step`` (1-based); a subclass says by how much.

    Raises :class:`~hpn.errors.InvalidConfig`, named after the subclass, for a
    step below 1 or an empty name; a subclass's ``__post_init__`` calls this one
    and then checks its own amounts.
    """

    after_step: int
    obj: str

    def __post_init__(self) -> None:
        kind = type(self).__name__
        check_int(f"{kind}.after_step", self.after_step, 1)
        if not isinstance(self.obj, str) or not self.obj:
            raise InvalidConfig(f"{kind}.obj must be a non-empty object name, got {self.obj!r}")


class DisturbanceConfig:
    """Validate a kitchen world's disturbance config and give its ``default(seed)`` profile.

    A subclass is a frozen, slotted dataclass with a schedule field, number
    fields and ``seed``; it names the schedule field (``SCHEDULE``) and the type
    of its items (``ITEM``), bounds every number field (``RANGES``: name, lowest,
    highest) and gives the default profile (``DEFAULT``: name and value of every
    field it sets; the seed is the caller's). Construction raises :class:`~hpn.errors.InvalidConfig` naming the
    field for a schedule that is not a tuple (or list) of ``ITEM``, a number out
    of its range, or a seed that is not an int >= 0; the schedule is stored as a
    tuple.
    """

    __slots__ = ()

    SCHEDULE: ClassVar[str]
    ITEM: ClassVar[type[Scheduled]]
    RANGES: ClassVar[tuple[tuple[str, float, float], ...]]
    DEFAULT: ClassVar[tuple[tuple[str, float], ...]]
    seed: int

    def __post_init__(self) -> None:
        owner = type(self).__name__
        where, kind = f"{owner}.{self.SCHEDULE}", self.ITEM.__name__
        items = getattr(self, self.SCHEDULE)
        if not isinstance(items, (tuple, list)):
            raise InvalidConfig(f"{where} must be a tuple of {kind}, got {items!r}")
        for i, item in enumerate(items):
            if not isinstance(item, self.ITEM):
                raise InvalidConfig(f"{where}[{i}] must be a {kind}, got {item!r}")
        object.__setattr__(self, self.SCHEDULE, tuple(items))
        for name, lo, hi in self.RANGES:
            check_real(f"{owner}.{name}", getattr(self, name), lo=lo, hi=hi)
        check_int(f"{owner}.seed", self.seed, 0)

    @classmethod
    def default(cls, seed: int = 0) -> Self:
        """Return the profile the benchmark and the CLI use (``DEFAULT``), drawing from ``seed``."""
        make: Any = cls  # the subclass's dataclass __init__ takes the fields as keywords
        return make(**dict(cls.DEFAULT), seed=seed)

    @property
    def schedule(self) -> tuple[Scheduled, ...]:
        """The scheduled disturbances, in the order given."""
        items: tuple[Scheduled, ...] = getattr(self, self.SCHEDULE)
        return items

    def check_objects(self, names: Collection[str]) -> None:
        """Raise :class:`~hpn.errors.InvalidConfig` if the schedule disturbs a box not among ``names``."""
        for i, item in enumerate(self.schedule):
            if item.obj not in names:
                raise InvalidConfig(f"{type(self).__name__}.{self.SCHEDULE}[{i}] {self.SCHEDULE} {item.obj!r}, "
                                    f"which is not in the kitchen (objects: {', '.join(names) or 'none'})")


def pick(rng: np.random.Generator, rate: float, names: Sequence[str]) -> str | None:
    """Draw whether a random nudge strikes now (probability ``rate``) and, if so, which of ``names``.

    The kinematic worlds' draw: one uniform number, then, when it strikes, one
    integer (the world draws the displacement next). Nothing is drawn when
    ``rate`` is 0 or there is no box, so the stream stays as it was.
    """
    if rate <= 0 or not names or rng.random() >= rate:
        return None
    return names[int(rng.integers(len(names)))]
