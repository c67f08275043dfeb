"""The one exception hierarchy of hpn.

::

    HPNError
    ├── InvalidDomain        a malformed fluent, operator, generator or domain (raised at construction)
    ├── InvalidProblem       a bad kitchen specification or a goal naming unknown objects/regions
    │   └── InconsistentGoal a goal that contradicts itself or cannot be realised in this world
    ├── PlanningFailure      PLAN found no plan within its budget (carries the unachieved fluents)
    └── ExecutionFault       a primitive could not be executed as commanded
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hpn.fluents.base import Fluent


class HPNError(Exception):
    """Base class of every error raised by hpn."""


class InvalidDomain(HPNError):
    """A fluent, operator, generator or domain is malformed; the message names the part."""


class InvalidProblem(HPNError):
    """A world specification or goal is malformed; the message names the object or region."""


class InconsistentGoal(InvalidProblem):
    """A goal can never hold: two of its fluents contradict, or the world forbids it."""

    def __init__(self, message: str, fluents: Sequence[Fluent] = ()) -> None:
        super().__init__(message)
        self.fluents = tuple(fluents)


class PlanningFailure(HPNError):
    """PLAN ended without a plan.

    Attributes
    ----------
    unachieved:
        The goal fluents that are false now and that no plan found could achieve
        (taken from the search node that came closest to the current state).
    reason:
        Why the search stopped: ``"node budget"``, ``"time budget"`` or ``"exhausted"``.
    expansions:
        Nodes expanded before stopping.
    dead_ends:
        The most frequent reasons candidate pre-images were rejected, with counts.
    """

    def __init__(
        self,
        message: str,
        *,
        unachieved: Sequence[Fluent] = (),
        reason: str = "exhausted",
        expansions: int = 0,
        dead_ends: Sequence[tuple[str, int]] = (),
    ) -> None:
        super().__init__(message)
        self.unachieved = tuple(unachieved)
        self.reason = reason
        self.expansions = expansions
        self.dead_ends = tuple(dead_ends)


class ExecutionFault(HPNError):
    """A primitive was refused by the world (raised only when a caller asks for strictness)."""
