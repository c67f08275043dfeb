"""The one exception hierarchy of hpn.

::

    HPNError
    ├── InvalidInput (also a ValueError)   malformed input, refused before any work is done
    │   ├── InvalidDomain        a malformed fluent, operator, generator or domain, or a callback
    │   │                        that returned the wrong thing (the message names the operator and part)
    │   ├── InvalidProblem       a bad world specification or a goal naming unknown objects/regions
    │   │   └── InconsistentGoal a goal that contradicts itself or cannot be realised in this world
    │   ├── InvalidConfig        a configuration value out of range (planner, HPN, physics, faults, CLI,
    │   │                        a movie's file name, fps or frame count)
    │   └── InvalidTrace         a frames file that is not what :func:`~hpn.world.trace.save_frames` writes
    ├── PlanningFailure      PLAN found no plan within its budget (carries the unachieved fluents)
    ├── ExecutionFault       the world broke its protocol: execute or observe raised, or returned what the domain cannot read
    └── ReplayError (also a RuntimeError)   a movie could not be encoded: no ffmpeg, or ffmpeg failed

The rule: malformed input raises an :class:`InvalidInput` subclass naming the
argument, before any work is done. ``except ValueError`` catches them all;
``except RuntimeError`` catches a :class:`ReplayError`, as it would the
encoder's own failures.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hpn.fluents.base import Fluent


class HPNError(Exception):
    """Base class of every error raised by hpn.

    ``result`` is the partial :class:`~hpn.executive.HPNResult` (plan tree,
    primitives run, last observed state) when the error ended an HPN run,
    else None.
    """

    result: Any = None


class InvalidInput(HPNError, ValueError):
    """Malformed input (a domain, problem, configuration or file); the message names the argument."""


class InvalidDomain(InvalidInput):
    """A fluent, operator, generator or domain is malformed; the message names the part."""


class InvalidProblem(InvalidInput):
    """A world specification or goal is malformed; the message names the object or region."""


class InvalidConfig(InvalidInput):
    """A configuration value (planner, HPN, physics, disturbances, CLI flag, movie) is out of range."""


class InvalidTrace(InvalidInput):
    """A frames file is malformed (wrong types, non-finite numbers, missing fields)."""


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
    """The world broke its protocol.

    Raised by :func:`~hpn.hpn` when a primitive's command cannot be built,
    when ``World.execute`` raises (the original exception is the
    ``__cause__``) or returns something other than an ``Outcome``, and when
    ``World.observe`` raises, returns None, or returns a state the domain
    cannot read (of another type than its first observation, or one the goal's
    fluents fail on).
    A refusal (``Outcome(ok=False)``) is not a fault: HPN learns from it.
    ``result`` carries the partial run.
    """


class ReplayError(HPNError, RuntimeError):
    """A movie could not be written: no encoder is installed, or the encoder failed (its message quoted).

    Malformed movie arguments (a file suffix other than .gif / .mp4, a
    non-positive fps) are :class:`InvalidConfig` instead, refused before any
    frame is drawn.
    """
