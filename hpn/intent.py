"""The goal a whole HPN run is for, which generators may read (the run's *intent*).

A PLAN call's goal is the pre-image of the rest of its plan, so it says what
must hold *after* the step being refined, not where the run is going: the
refinement of ``Cook(b2)`` that must take ``b1`` off the stove is planned for
a goal that no longer mentions ``In(b1, pantry)``, because a later step of the
abstract plan achieves it. A generator choosing where ``b1`` waits may still
want to know that it is going to the pantry anyway (and put it there now, a
carry saved and the floor kept clear). :func:`hpn` makes its goal readable
here for the length of the run:

>>> from hpn.intent import run_goal
>>> run_goal() is None          # outside a run
True

A generator must only use it to *order* its candidates: plans stay correct
whatever it returns (the planner checks every candidate against the PLAN
call's own goal), and a direct :func:`~hpn.planner.plan` call has no run
goal.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any

__all__ = ["run_goal", "running"]

_RUN_GOAL: ContextVar[Any] = ContextVar("hpn_run_goal", default=None)


def run_goal() -> Any:
    """The goal (a :class:`~hpn.fluents.base.Goal`) of the HPN run in progress, or None outside one."""
    return _RUN_GOAL.get()


@contextmanager
def running(goal: Any) -> Iterator[None]:
    """Make ``goal`` the :func:`run_goal` inside the ``with`` block (nested runs restore the outer one)."""
    token = _RUN_GOAL.set(goal)
    try:
        yield
    finally:
        _RUN_GOAL.reset(token)
