"""The World protocol the HPN executive talks to.

Part of the core: it imports no kitchen module.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol, TypeVar

from hpn.world.commands import Outcome

S = TypeVar("S", covariant=True)


class ReportsFaults(Protocol):
    """An observed state that can say what the world saw but cannot map onto its model.

    ``faults`` holds one message per fault (both kitchens' states: a
    ``tuple[str, ...]``, empty while all is well). See :class:`World` for what
    the executive does with it.
    """

    @property
    def faults(self) -> Sequence[str]:
        """The world's fault messages; empty when there is none."""
        ...


class World(Protocol[S]):
    """Anything HPN can act in: observe a state, execute a command.

    The state may be of any type: HPN hands it, unopened, to the domain's
    fluents, generators, preconditions and checker, so the world and the
    domain only have to agree with each other. The kitchens observe a
    :class:`~hpn.world.kitchen_1d.state.State`; :class:`~hpn.world.generic.FunctionWorld` takes
    a dict or a dataclass. Commands are whatever the domain's operators'
    ``primitive`` functions return (the kitchens' :class:`Transfer`,
    :class:`RunWash`, :class:`RunCook`).

    Contract the executive relies on: ``observe()`` returns the state as it is
    now (a copy, or a new object, if the world goes on changing it), of one
    type for the whole run; ``execute(command)`` runs the primitive to
    completion and returns an :class:`Outcome` (``ok=False`` with a ``fault``
    when it refused or failed; HPN retries once, then excludes the instance).
    Each of these stops the run with an :class:`~hpn.errors.ExecutionFault`
    naming the world and what it returned (its ``result`` is the partial run):
    ``execute`` raising or returning anything else; ``observe`` raising,
    returning None, or, after a primitive, a state of another type than its
    first; a state the domain cannot read (after a primitive: a goal fluent,
    which read the first state, raising ``AttributeError``, ``KeyError`` or
    ``TypeError`` on it; at the start: ``validate_goal`` or a goal fluent
    raising ``AttributeError`` or ``TypeError``).

    The executive cannot interrupt a primitive: it reads the clock between
    primitives, so ``HPNConfig.max_seconds`` is overrun by as long as the
    primitive running when it expires takes. A world must bound its own
    primitives (the kitchens' physics worlds do, through the ranges of their
    configs); an ``execute()`` that sleeps or blocks past the budget delays
    the end of the run by that long.

    Optional: ``faults`` on an observed state (:class:`ReportsFaults`). A
    state may carry a sequence of messages ``faults`` saying what the world
    perceived but cannot map onto the domain's model (the kitchens: a box off
    the counter or the floor, tipped or turned, pressed into its neighbour).
    Such a state is one no fluent can be trusted in, so it is not a failed
    command to replan around: the executive reads ``getattr(state, "faults",
    ())`` on the start state and after every primitive, and if it is non-empty
    it stops the run, unsolved, with ``HPNResult.failure`` quoting every
    message. A state without the attribute (a dict, your own dataclass) never
    reports a fault. A command that failed says so in its :class:`Outcome`,
    not in ``faults``.
    """

    def observe(self) -> S:
        """Return the current state, read from the world."""
        ...

    def execute(self, command: Any) -> Outcome:
        """Run one primitive command to completion and report what happened."""
        ...

