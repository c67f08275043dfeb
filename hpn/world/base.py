"""The World protocol the HPN executive talks to, and layout validation."""

from __future__ import annotations

from typing import Protocol

from hpn.errors import InvalidProblem
from hpn.geometry import EPS
from hpn.state import State
from hpn.world.commands import Command, Outcome


class World(Protocol):
    """Anything HPN can act in: observe a :class:`State`, execute a command."""

    def observe(self) -> State:
        """Return the current state, read from the world."""
        ...

    def execute(self, command: Command) -> Outcome:
        """Run one primitive command to completion and report what happened."""
        ...


def check_layout(state: State) -> None:
    """Raise :class:`InvalidProblem` naming the object or region if the layout is impossible."""
    c = state.counter
    if c.length <= 0:
        raise InvalidProblem(f"counter [{c.lo:g}, {c.hi:g}] has no length")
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
        if a.hi > b.x + EPS:
            raise InvalidProblem(f"objects {a.name!r} and {b.name!r} overlap at the start")
