"""Whole-goal feasibility in the 1-D kitchen: can the goal's placements be realised in the current order?

Objects are carried along the counter and never over each other, so their
left-to-right order never changes. The test is the core's
:class:`~hpn.checks.NoPassing` (any line's); this module gives it the
kitchen's state: the counter is the extent, and the state's counter order
(kept sorted by the state) is the order.
"""

from __future__ import annotations

from hpn.checks import NoPassing
from hpn.numbers import CLEAR
from hpn.world.kitchen_1d.state import State

__all__ = ["OrderingChecker"]


class OrderingChecker(NoPassing):
    """:class:`~hpn.checks.NoPassing` on the kitchen's counter."""

    __slots__ = ()

    @classmethod
    def for_state(cls, state: State, overlap: float = CLEAR) -> OrderingChecker:
        """The checker for ``state``'s order of objects (shared by all states with that order)."""
        return cls.of(state.counter, tuple((o.name, o.width) for o in state.in_counter_order()), overlap)
