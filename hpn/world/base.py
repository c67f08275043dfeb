"""The World protocol the HPN executive talks to, and layout validation."""

from __future__ import annotations

from typing import Any, Protocol, TypeVar

from hpn.errors import InvalidProblem
from hpn.geometry import EPS, TOL
from hpn.state import State
from hpn.world.commands import Outcome

#: Every coordinate of a layout lies within ±MAX_COORD (m): beyond, a float's resolution
#: approaches the 1e-9 slack of symbolic inference.
MAX_COORD = 1e6


S = TypeVar("S", covariant=True)


class World(Protocol[S]):
    """Anything HPN can act in: observe a state, execute a command.

    The state may be of any type: HPN hands it, unopened, to the domain's
    fluents, generators, preconditions and checker, so the world and the
    domain only have to agree with each other. The kitchens observe a
    :class:`~hpn.state.State`; :class:`~hpn.world.generic.FunctionWorld` takes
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


def check_layout(state: State) -> None:
    """Raise :class:`InvalidProblem` naming the object or region if the layout is impossible."""
    if not isinstance(state, State):
        raise InvalidProblem(f"a world needs a State as its layout, got {type(state).__name__}")
    c = state.counter
    if c.length <= 0:
        raise InvalidProblem(f"counter [{c.lo:g}, {c.hi:g}] has no length")
    if max(-c.lo, c.hi) > MAX_COORD:
        raise InvalidProblem(f"counter [{c.lo:g}, {c.hi:g}] reaches beyond ±{MAX_COORD:g} m, where coordinates "
                             "lose the precision the planner compares them with")
    for r in state.regions:
        if not r.name:
            raise InvalidProblem(f"region {r!r} has no name")
        if r.length <= 0:
            raise InvalidProblem(f"region {r.name!r} has non-positive size {r.length:g}")
        if not c.contains(r.lo, r.hi):
            raise InvalidProblem(f"region {r.name!r} [{r.lo:g}, {r.hi:g}] lies outside the counter [{c.lo:g}, {c.hi:g}]")
    for o in state.objects:
        if o.width <= 0:
            raise InvalidProblem(f"object {o.name!r} has non-positive width {o.width:g}")
        if not c.contains(o.x, o.hi):
            raise InvalidProblem(f"object {o.name!r} [{o.x:g}, {o.hi:g}] is off the counter [{c.lo:g}, {c.hi:g}]")
    order = state.in_counter_order()
    for a, b in zip(order, order[1:]):
        # Touching boxes, as a physical world perceives them, may overlap by its tolerance
        # (TOL): any state a world can end in must be a valid start. More is an overlap.
        if a.hi > b.x + TOL + EPS:
            raise InvalidProblem(
                f"objects {a.name!r} and {b.name!r} overlap at the start by {1000 * (a.hi - b.x):.2f} mm "
                f"(touching objects may overlap by at most the perception tolerance, {1000 * TOL:g} mm)")
