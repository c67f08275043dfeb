"""The World protocol the HPN executive talks to.

Part of the core: it imports no kitchen module.
"""

from __future__ import annotations

from typing import Any, Protocol, TypeVar

from hpn.world.commands import Outcome

S = TypeVar("S", covariant=True)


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
    now (a copy, or a new object, if the world goes on changing it);
    ``execute(command)`` runs the primitive to completion and returns an
    :class:`Outcome` (``ok=False`` with a ``fault`` when it refused or failed;
    HPN retries once, then excludes the instance). Raising, or returning
    anything else, stops the run with an :class:`~hpn.errors.ExecutionFault`.
    """

    def observe(self) -> S:
        """Return the current state, read from the world."""
        ...

    def execute(self, command: Any) -> Outcome:
        """Run one primitive command to completion and report what happened."""
        ...

