"""Fuzzing user code: callbacks and worlds that raise or return the wrong thing, in the middle of a run.

A small user domain (a heater and a lamp, in a :class:`~hpn.FunctionWorld`)
has every kind of callback the planner and the executive call: a fluent's
``holds``, ``_entails``, ``_contradicts`` and ``violations``; an operator's
generator, precondition, side effects, regression rule, ``applies``,
``disturbs`` and primitive; the world's ``observe`` and ``execute``. Each
example draws one of them to misbehave from its *k*-th call on (raise one of
several exception types, or return something of the wrong kind) and runs HPN.
The outcome must be one of

* an :class:`~hpn.errors.InvalidDomain` or :class:`~hpn.errors.ExecutionFault`
  whose message names the part (never a raw exception); a goal fluent's
  ``holds`` that raises on the *start* state is an
  :class:`~hpn.errors.InvalidProblem` naming the fluent, as in ``plan()``;
* a solved run whose goal holds in the world's true state (never a false
  success), which happens only when the run was over before the *k*-th call.

Counts per part (examples, misbehaving, refused naming it, solved before it
misbehaved) are printed at the end of the module:
``pytest tests/core/test_fuzz_user_code.py -s``. Derandomized: the same counts every run.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hpn import (
    Choose,
    Domain,
    ExecutionFault,
    Fluent,
    FunctionWorld,
    Goal,
    HPNConfig,
    InvalidDomain,
    InvalidProblem,
    Operator,
    Outcome,
    Pre,
    fluent_class,
    hpn,
)


# ----------------------------------------------------------------------------- the saboteur
@dataclass
class Sabotage:
    """Makes ``part`` misbehave (``how``: raise ``error``, or return ``wrong``) from its call number ``after``."""

    part: str
    how: str
    after: int
    error: type[Exception] = RuntimeError
    calls: int = 0
    fired: bool = False

    def __call__(self, part: str) -> bool:
        """Count a call of ``part``; raise if it is to raise now; True if it is to return the wrong thing."""
        if part != self.part:
            return False
        self.calls += 1
        if self.calls <= self.after:
            return False
        self.fired = True
        if self.how == "raise":
            raise self.error(f"sabotaged {part}")
        return True


#: Set by each example before the domain runs (the fluents are module-level classes).
SAB = Sabotage("", "raise", 0)


@dataclass(frozen=True)
class Unhashable(Fluent):
    """A plain frozen dataclass with a list field: it cannot be hashed (what a careless precondition makes)."""

    xs: list[int] = field(default_factory=list)

    def holds(self, state: Any) -> bool:
        return True


@fluent_class
class Warm(Fluent):
    """temp >= t."""

    t: float

    def holds(self, state: Any) -> bool:
        if SAB("holds"):
            return state["no such key"]  # the wrong thing a holds() does: read what the state lacks
        return bool(state["temp"] >= self.t)

    def violations(self, state: Any) -> int:
        if SAB("violations"):
            return "3"  # type: ignore[return-value]
        return 0 if self.holds(state) else 1

    def _entails(self, other: Fluent) -> bool:
        SAB("_entails")
        return isinstance(other, Warm) and other.t <= self.t

    def _contradicts(self, other: Fluent) -> bool:
        SAB("_contradicts")
        return False


@fluent_class
class Lit(Fluent):
    """The lamp is on."""

    def holds(self, state: Any) -> bool:
        return bool(state["lit"])


def _by(b: Any, state: Any, goal: Goal) -> Iterator[Any]:
    if SAB("generator"):
        yield [b.t]  # unhashable candidate
        return
    yield b.t


def _lamp(b: Any) -> Any:
    if SAB("precondition"):
        return Unhashable([1])
    return Lit()


def _side_effects(b: Any) -> Any:
    if SAB("side_effects"):
        return 3
    return ()


def _regress_lit(b: Any, f: Fluent) -> Any:
    if SAB("regressor"):
        return "Lit()"
    return f


def _applies(f: Fluent) -> bool:
    SAB("applies")
    return True


def _disturbs(b: Any, f: Fluent) -> bool:
    SAB("disturbs")
    return False


def _heat(b: Any) -> Any:
    if SAB("primitive"):
        return ["heat", b.t]  # a list: FunctionWorld commands are tuples
    return ("heat", b.t)


DOMAIN = Domain("heater", (
    Operator(name="Heat", target=Warm, choose=(Choose("by", _by),), pre=(Pre(1, _lamp, "lamp"),),
             side_effects=_side_effects, regressors={Lit: _regress_lit}, applies=_applies, disturbs=_disturbs,
             primitive=_heat),
    Operator(name="Light", target=Lit, primitive=lambda b: ("light",)),
), goal_order=lambda state: lambda f: 0 if isinstance(f, Warm) else 1)  # Heat last: regressed through Lit


def _set(state: dict[str, Any], t: float) -> None:
    state["temp"] = t


def _light(state: dict[str, Any]) -> None:
    state["lit"] = True


class Flaky(FunctionWorld[dict[str, Any]]):
    """The heater's world, whose ``observe`` and ``execute`` may be sabotaged."""

    def observe(self) -> dict[str, Any]:
        if SAB("observe"):
            if SAB.calls == 1:  # the first observation: a state of another shape (Lit reads s["lit"])
                return [("temp", 0.0)]  # type: ignore[return-value]
            return {"temp": 0.0}  # later: it has lost the lamp, which the goal's fluents read before
        return super().observe()

    def execute(self, command: Any) -> Outcome:
        out = super().execute(command)
        if SAB("execute"):
            return None  # type: ignore[return-value]
        return out

    def truth(self) -> dict[str, Any]:
        """The state as it is, unsabotaged."""
        return self._state


#: What a message naming each part contains (one of).
NAMES = {
    "holds": ("Warm.holds", "goal fluent Warm", "Warm.violations", "Warm(t="),  # violations() reads holds()
    "violations": ("Warm.violations",),
    "_entails": ("_entails",),
    "_contradicts": ("_contradicts",),
    "generator": ("generator of 'by'",),
    "precondition": ("precondition lamp",),
    "side_effects": ("side_effects",),
    "regressor": ("regressor for Lit",),
    "applies": ("applies",),
    "disturbs": ("disturbs",),
    "primitive": ("primitive", "commands are tuples"),
    "observe": ("observe()",),
    "execute": ("execute(",),
}
#: Parts whose wrong return value is not a fault (None of these is drawn to return the wrong thing).
RAISE_ONLY = {"_entails", "_contradicts", "applies", "disturbs"}
#: Parts of the world: their misbehaviour is an ExecutionFault, as is an unreadable state.
WORLD = {"observe", "execute", "primitive"}


# ----------------------------------------------------------------------------- bookkeeping
@dataclass
class Tally:
    runs: int = 0
    fired: int = 0
    named: int = 0
    solved_before: int = 0


COUNTS: dict[str, Tally] = {}


@pytest.fixture(scope="module", autouse=True)
def _report() -> Iterator[None]:
    yield
    print()
    for name, c in sorted(COUNTS.items()):
        print(f"fuzz user code {name:<13} {c.runs:>3} runs: {c.fired:>3} misbehaved, {c.named:>3} refused "
              f"naming the part, {c.solved_before:>3} solved before it misbehaved")
    fired, named = sum(c.fired for c in COUNTS.values()), sum(c.named for c in COUNTS.values())
    print(f"fuzz user code total         {named}/{fired} misbehaviours refused naming the part")


FUZZ = settings(max_examples=400, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

ERRORS = (RuntimeError, ValueError, KeyError, AttributeError, TypeError, ZeroDivisionError)


@FUZZ
@given(part=st.sampled_from(sorted(NAMES)), raise_=st.booleans(), after=st.one_of(st.integers(0, 2), st.integers(3, 8)),
       error=st.sampled_from(ERRORS), goal_t=st.sampled_from([1.0, 2.5]))
def test_misbehaving_user_code_is_refused_naming_the_part(part: str, raise_: bool, after: int,
                                                          error: type[Exception], goal_t: float) -> None:
    global SAB
    how = "raise" if raise_ or part in RAISE_ONLY else "wrong"
    SAB = sab = Sabotage(part, how, after, error)
    tally = COUNTS.setdefault(part, Tally())
    tally.runs += 1
    world = Flaky({"temp": 0.0, "lit": False}, {"heat": _set, "light": _light})
    goal = Goal.of(Warm(goal_t), Lit())
    try:
        r = hpn(world, goal, DOMAIN, HPNConfig(max_seconds=10.0))
    except (InvalidDomain, ExecutionFault, InvalidProblem) as e:
        # A goal fluent that cannot be evaluated on the start state is an InvalidProblem, as in plan().
        assert not isinstance(e, InvalidProblem) or (part == "holds" and "cannot be evaluated" in str(e)), e
        assert sab.fired, f"refused though {part} never misbehaved: {type(e).__name__}: {e}"
        message = str(e)
        assert any(n in message for n in NAMES[part]), f"{type(e).__name__} {message!r} names none of {NAMES[part]}"
        if isinstance(e, ExecutionFault):
            assert e.result is not None and not e.result.solved
            assert part in WORLD or part == "holds", f"the world blamed for {part}: {message}"
        tally.fired += 1
        tally.named += 1
        return
    except Exception as e:  # the point: nothing else may escape
        raise AssertionError(f"raw {type(e).__name__} from a misbehaving {part}: {e}") from e
    SAB = Sabotage("", "raise", 0)  # disarmed: the check below reads the fluents too
    tally.fired += sab.fired
    assert r.solved and not sab.fired, f"{part} misbehaved, and the run ended {r.solved=}: {r.failure}"
    assert goal.holds(world.truth()), "a false success: the goal does not hold in the world"
    tally.solved_before += 1


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(st.one_of(st.integers(), st.none(), st.floats(allow_nan=False), st.tuples(st.text(max_size=3)),
                 st.sampled_from(["", "two words", "1st", "b.t"])))
def test_a_choose_name_that_is_no_identifier_is_refused_at_construction(name: Any) -> None:
    tally = COUNTS.setdefault("choose name", Tally())
    tally.runs += 1
    tally.fired += 1
    with pytest.raises(InvalidDomain, match="Choose: the variable's name"):
        Choose(name, _by)
    tally.named += 1
