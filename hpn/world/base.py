"""The World protocol the HPN executive talks to.

Part of the core: it imports no kitchen module.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import Any, Protocol, Self, TypeVar

from hpn.errors import InvalidInput
from hpn.world.commands import Outcome

S = TypeVar("S", covariant=True)


class Fault(str):
    """A fault message that names the objects it concerns.

    A ``str`` (so a state typed ``tuple[str, ...]`` holds it, and it reads as
    its message) with two more attributes: ``objects``, the names of the
    world objects the fault is about (a box turned, two boxes pressed into
    each other), and ``usable``: whether those objects are still what the
    model says they are, only out of its tolerances (two boxes pressed a few
    millimetres into each other are still two boxes, at the poses the state
    reports), so that HPN may plan with them even when the goal needs them.
    A fault with no objects, like a plain string, concerns everything.

    >>> f = Fault("c1 and c3 are pressed into each other", ("c3", "c1"), usable=True)
    >>> f, f.objects, f.usable
    ('c1 and c3 are pressed into each other', ('c1', 'c3'), True)
    >>> concerns("the sink overflowed") is None
    True
    """

    objects: tuple[str, ...]
    usable: bool

    def __new__(cls, text: str, objects: Collection[str] = (), usable: bool = False) -> Self:
        if not isinstance(text, str) or not text:
            raise InvalidInput(f"Fault text must be a non-empty message, got {text!r}")
        if isinstance(objects, str) or not isinstance(objects, Collection) or \
                not all(isinstance(n, str) and n for n in objects):
            raise InvalidInput(f"Fault objects must be a collection of object names, got {objects!r}")
        if not isinstance(usable, bool):
            raise InvalidInput(f"Fault usable must be True or False, got {usable!r}")
        self = super().__new__(cls, text)
        self.objects = tuple(sorted(set(objects)))
        self.usable = usable and bool(self.objects)
        return self

    @property
    def text(self) -> str:
        """The message, as a plain string."""
        return str.__str__(self)

    def __getnewargs__(self) -> tuple[str, tuple[str, ...], bool]:  # type: ignore[override]
        return (self.text, self.objects, self.usable)


def blocks_goal(fault: object, needed: Collection[str]) -> bool:
    """Whether ``fault`` stops a run whose goal mentions the objects ``needed``.

    A :class:`Fault` naming objects stops it only if one of them is needed and
    the fault does not leave them ``usable``; any other fault (a plain
    message, a Fault with no objects) stops every run.
    """
    names = concerns(fault)
    if names is None:
        return True
    return not getattr(fault, "usable", False) and not names.isdisjoint(needed)


def concerns(fault: object) -> frozenset[str] | None:
    """The names of the objects a fault concerns; None when it concerns everything.

    A :class:`Fault` naming objects concerns those; anything else (a plain
    message, a Fault with no objects) concerns everything.
    """
    objects = getattr(fault, "objects", ())
    if isinstance(fault, Fault) and objects:
        return frozenset(objects)
    return None


class ReportsFaults(Protocol):
    """An observed state that can say what the world saw but cannot map onto its model.

    ``faults`` holds one message per fault (both kitchens' states: a
    ``tuple[str, ...]``, empty while all is well), each a plain string or a
    :class:`Fault` naming the objects it concerns. See :class:`World` for
    what the executive does with it.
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
    The executive reads ``getattr(state, "faults", ())`` on the start state
    and after every primitive. A message that is a :class:`Fault` naming
    objects concerns only those: while none of them is an object the goal
    mentions, or the fault leaves them ``usable``, the run goes on, and the
    objects are planned around, or moved, like any other (the state reports
    their real poses). Any other message (a plain string, a Fault with no
    objects) concerns everything, as does a Fault about an object the goal
    mentions that is not usable: the run stops, unsolved, with
    ``HPNResult.failure`` quoting every message (:func:`blocks_goal`). A run that fails for another
    reason while faults are reported quotes them too. A state without the
    attribute (a dict, your own dataclass) never reports a fault. A command
    that failed says so in its :class:`Outcome`, not in ``faults``.
    """

    def observe(self) -> S:
        """Return the current state, read from the world."""
        ...

    def execute(self, command: Any) -> Outcome:
        """Run one primitive command to completion and report what happened."""
        ...

