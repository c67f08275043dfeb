"""A world for your own domain: any state, and primitives given as plain functions.

HPN never looks inside a state: it hands the observed state to the domain's
fluents (``holds``), generators, preconditions and checker, and the world's
``execute`` receives what an operator's ``primitive`` returned. So a domain
can be tried before it has a simulator: give :class:`FunctionWorld` a start
state (a dict, a dataclass, anything :func:`copy.deepcopy` copies) and one
function per primitive.

>>> from hpn import FunctionWorld
>>> def heat(state, by):
...     state["temp"] += by          # change the state in place (or return a new one)
>>> w = FunctionWorld({"temp": 0.0}, {"heat": heat})
>>> w.execute(("heat", 2.0)).ok, w.observe()
(True, {'temp': 2.0})
>>> w.execute(("stir",))
Traceback (most recent call last):
...
hpn.errors.InvalidDomain: FunctionWorld has no primitive named 'stir' (it has: heat)
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from typing import Any, Generic, TypeVar

from hpn.errors import InvalidDomain, InvalidProblem
from hpn.world.commands import Outcome

S = TypeVar("S")


class FunctionWorld(Generic[S]):
    """Applies primitives, given as functions, to a state of any type.

    A command is a tuple ``(name, *args)``; ``primitives[name](state, *args)``
    runs it on a copy of the current state and returns one of:

    - ``None``: it worked (the copy, changed in place, becomes the state);
    - a new state (an instance of the start state's type): it worked;
    - a string: the world refused, for that reason (the state is unchanged);
    - an :class:`~hpn.world.commands.Outcome`: as given (kept only if ``ok``).

    ``copy_state`` copies a state (default :func:`copy.deepcopy`): give your
    own when deep copies are slow, or impossible (a state holding a generator,
    a lock, an open file); a start state it cannot copy raises
    :class:`~hpn.errors.InvalidProblem` at construction, naming the state's type.

    ``observe()`` returns a copy, so nothing the planner does can change the
    world. ``trace`` records each command and its outcome. A command naming no
    primitive, or a function returning anything else, raises
    :class:`~hpn.errors.InvalidDomain` (the executive reports it as an
    :class:`~hpn.errors.ExecutionFault` with the partial result).
    """

    def __init__(self, state: S, primitives: Mapping[str, Callable[..., Any]],
                 copy_state: Callable[[S], S] = copy.deepcopy) -> None:
        if not isinstance(primitives, Mapping) or not primitives:
            raise InvalidDomain(f"FunctionWorld needs a non-empty mapping of primitive names to functions, "
                                f"got {primitives!r}")
        for name, fn in primitives.items():
            if not isinstance(name, str) or not callable(fn):
                raise InvalidDomain(f"FunctionWorld primitive {name!r} must map a name to a function, got {fn!r}")
        if not callable(copy_state):
            raise InvalidProblem(f"FunctionWorld copy_state must be a function state -> copy, got {copy_state!r}")
        # Refused here, not at the first observe() deep inside a run: the world copies its state on
        # every observe() and execute(), so a state that cannot be copied makes no world.
        try:
            self._state = copy_state(state)
        except Exception as e:
            how = "copy.deepcopy" if copy_state is copy.deepcopy else f"copy_state ({copy_state!r})"
            raise InvalidProblem(f"FunctionWorld cannot copy its start state (a {type(state).__name__}) with "
                                 f"{how}: {type(e).__name__}: {e}; pass copy_state=, a function returning "
                                 "an independent copy of the state") from e
        self._copy = copy_state
        self.primitives = dict(primitives)
        self.trace: list[tuple[Any, Outcome]] = []

    def observe(self) -> S:
        """A copy of the current state."""
        return self._copy(self._state)

    def execute(self, command: Any) -> Outcome:
        """Run ``command`` (``(name, *args)``) and report what happened."""
        if isinstance(command, str):
            command = (command,)
        if not isinstance(command, tuple) or not command or not isinstance(command[0], str):
            raise InvalidDomain(f"FunctionWorld commands are tuples (name, *args); an operator's primitive "
                                f"returned {command!r}")
        name, *args = command
        fn = self.primitives.get(name)
        if fn is None:
            raise InvalidDomain(f"FunctionWorld has no primitive named {name!r} "
                                f"(it has: {', '.join(sorted(self.primitives))})")
        work = self._copy(self._state)
        result = fn(work, *args)
        if result is None:
            outcome, new = Outcome(True), work
        elif isinstance(result, Outcome):
            outcome, new = result, work
        elif isinstance(result, str):
            outcome, new = Outcome(False, fault=result), self._state
        elif isinstance(result, type(self._state)):
            outcome, new = Outcome(True), result
        else:
            raise InvalidDomain(f"primitive {name!r} returned {result!r}; expected None, a new state, "
                                "a refusal reason (str) or an Outcome")
        if outcome.ok:
            self._state = new
        self.trace.append((command, outcome))
        return outcome
