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

Asked to, it records frames for a replay (:mod:`hpn.replay.generic` draws
them), and a disturbance hook changes its state from outside after each
primitive, drawing from the world's own seeded random stream:

>>> def draught(state, step, rng):
...     if step == 2:
...         state["temp"] -= 1.5         # return the disturbed state (None: nothing happened)
...         return state
>>> w = FunctionWorld({"temp": 0.0}, {"heat": heat}, record_frames=True, disturb=draught, seed=7)
>>> for _ in range(3):
...     _ = w.execute(("heat", 1.0))
>>> [(f.step, f.label, f.state["temp"], f.disturbed) for f in w.frames]  # doctest: +NORMALIZE_WHITESPACE
[(0, 'start', 0.0, False), (1, 'heat(1.0)', 1.0, False), (2, 'heat(1.0)', 0.5, True),
 (3, 'heat(1.0)', 1.5, False)]
"""

from __future__ import annotations

import copy
import random
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from hpn.errors import InvalidDomain, InvalidProblem
from hpn.world.commands import Outcome

__all__ = ["FunctionWorld", "StateFrame", "command_label"]

S = TypeVar("S")


@dataclass(frozen=True, slots=True)
class StateFrame(Generic[S]):
    """One recorded frame of a world whose state is of any type: the state after primitive ``step``.

    ``step`` is the number of primitives run (0: the start state), ``label``
    what ran (the command, then what the executive said it was for), and
    ``disturbed`` whether the world's disturbance hook changed the state
    after that primitive. ``state`` is the world's own copy: drawing it
    cannot change the run.
    """

    step: int
    label: str
    state: S
    disturbed: bool = False


def command_label(command: tuple[Any, ...]) -> str:
    """A command ``(name, *args)`` as a call: ``("move", "d0", "rack")`` reads ``move('d0', 'rack')``."""
    name, *args = command
    return f"{name}({', '.join(map(repr, args))})"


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

    ``record_frames=True`` records a :class:`StateFrame` in ``frames``: the
    start state (step 0), then the state after every primitive, refused or
    not, labelled with the command (``move('d0', 'rack')``), what the
    executive said it was for, and a refusal's reason.

    ``disturb(state, step, rng)``, if given, runs after every primitive (step
    1, 2, ... ) on a copy of the state; it returns the disturbed state (the
    copy changed in place, or a new state of the start state's type), or None
    when nothing happened. ``rng`` is the world's :class:`random.Random`,
    seeded with ``seed`` and drawn from by nothing else, so one seed gives one
    run. ``disturbances`` lists the steps after which the hook changed the state.

    ``observe()`` returns a copy, so nothing the planner does can change the
    world. ``trace`` records each command and its outcome. A command naming no
    primitive, or a function (or the hook) returning anything else, raises
    :class:`~hpn.errors.InvalidDomain` (the executive reports it as an
    :class:`~hpn.errors.ExecutionFault` with the partial result); a
    ``copy_state``, ``disturb``, ``seed`` or ``record_frames`` of the wrong
    kind raises :class:`~hpn.errors.InvalidProblem` naming it.
    """

    def __init__(self, state: S, primitives: Mapping[str, Callable[..., Any]],
                 copy_state: Callable[[S], S] = copy.deepcopy, *, record_frames: bool = False,
                 disturb: Callable[[S, int, random.Random], S | None] | None = None, seed: int = 0) -> None:
        if not isinstance(primitives, Mapping) or not primitives:
            raise InvalidDomain(f"FunctionWorld needs a non-empty mapping of primitive names to functions, "
                                f"got {primitives!r}")
        for name, fn in primitives.items():
            if not isinstance(name, str) or not callable(fn):
                raise InvalidDomain(f"FunctionWorld primitive {name!r} must map a name to a function, got {fn!r}")
        if not callable(copy_state):
            raise InvalidProblem(f"FunctionWorld copy_state must be a function state -> copy, got {copy_state!r}")
        if disturb is not None and not callable(disturb):
            raise InvalidProblem(f"FunctionWorld disturb must be None or a function (state, step, rng) -> "
                                 f"state or None, got {disturb!r}")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise InvalidProblem(f"FunctionWorld seed must be an integer, got {seed!r}")
        if not isinstance(record_frames, bool):
            raise InvalidProblem(f"FunctionWorld record_frames must be True or False, got {record_frames!r}")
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
        self.record_frames = record_frames
        self.frames: list[StateFrame[S]] = []
        self.disturb = disturb
        self.seed = seed
        self.disturbances: list[int] = []
        self._rng = random.Random(seed)
        self._label = ""
        if record_frames:
            self.frames.append(StateFrame(0, "start", self._copy(self._state)))

    def observe(self) -> S:
        """A copy of the current state."""
        return self._copy(self._state)

    def annotate(self, label: str) -> None:
        """Say what the next primitive is for (the executive calls this before each one); shown in frames."""
        self._label = label

    def execute(self, command: Any) -> Outcome:
        """Run ``command`` (``(name, *args)``), then the disturbance hook, and report what happened."""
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
        step = len(self.trace)
        disturbed = self._disturb(step)
        if self.record_frames:
            label = command_label(command) + ("" if outcome.ok else f"  refused: {outcome.fault}")
            label += f"\n{self._label}" if self._label else ""
            self.frames.append(StateFrame(step, label, self._copy(self._state), disturbed))
        self._label = ""
        return outcome

    def _disturb(self, step: int) -> bool:
        """Run the disturbance hook after primitive ``step``; whether it changed the state."""
        if self.disturb is None:
            return False
        result = self.disturb(self._copy(self._state), step, self._rng)
        if result is None:
            return False
        if not isinstance(result, type(self._state)):
            raise InvalidDomain(f"FunctionWorld disturb returned {result!r} after step {step}; expected None "
                                f"(nothing happened) or the disturbed state (a {type(self._state).__name__})")
        self._state = result
        self.disturbances.append(step)
        return True
