"""World commands (what primitives ask a world to do) and their outcomes: plain data."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Transfer:
    """Pick ``obj`` up, carry it along the counter so its left edge is at ``target``, put it down."""

    obj: str
    start: float
    target: float


@dataclass(frozen=True, slots=True)
class RunWash:
    """Run the sink: objects in it get clean (the planner names the object it means to wash)."""

    obj: str


@dataclass(frozen=True, slots=True)
class RunCook:
    """Heat the stove: clean objects on it get cooked."""

    obj: str


Command = Transfer | RunWash | RunCook


@dataclass(frozen=True, slots=True)
class Outcome:
    """What happened when a command ran.

    ``ok`` is False when the world refused or the command did not do what it
    said (``fault`` says what: ``"collision"``, ``"not in sink"``, ...);
    ``contacts`` names objects the carried one hit.
    """

    ok: bool
    fault: str = ""
    detail: str = ""
    contacts: tuple[str, ...] = ()
