"""A planning domain: operators plus the domain's whole-goal consistency test."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from hpn.errors import HPNError, InvalidDomain
from hpn.fluents.base import Fluent, Goal
from hpn.operators.base import Operator

#: Given the current state, build a test that returns None for a feasible set of
#: fluents, or a sentence saying why it can never hold.
CheckerFactory = Callable[[Any], Callable[[Iterable[Fluent]], "str | None"]]
#: Raise InvalidProblem if a goal names things the state does not have.
GoalValidator = Callable[[Goal, Any], None]


@dataclass(frozen=True, eq=False)
class Domain:
    """Operators and the hooks the planner consults.

    Parameters
    ----------
    name:
        For messages.
    operators:
        Operator schemas; names must be unique.
    checker:
        Optional whole-goal feasibility test, built once per PLAN call from
        the current state (pairwise ``contradicts`` is always applied too).
    validate_goal:
        Optional check that a goal only names known things.
    goal_order:
        Optional search control, built once per PLAN call from the current
        state: ``goal_order(state)`` returns a key function on fluents; the
        planner tries to achieve a node's fluents in that order (ties by the
        canonical order). Among plans of equal cost the fluent tried first is
        achieved *last*, so this sets the order of the abstract plan's steps
        (the kitchen orders by position along the counter, so that work is
        done nearest the sink and stove first and nothing must pass). Without
        it fluents are tried in canonical order.
    explain:
        Optional interpretation of a refused primitive:
        ``explain(instance, outcome, state)`` returns None (nothing to
        learn), a Fluent, or a collection of Fluents that the ground
        instance needs and that the state lacked (say ``Unlocked(door)``
        when the world reported "jammed"). They become extra preconditions
        of that instance for the rest of the run, so the planner achieves
        them before trying it again; with nothing new to learn a failing
        instance is retried, then excluded (:mod:`hpn.memory`).
    """

    name: str
    operators: tuple[Operator, ...]
    checker: CheckerFactory | None = None
    validate_goal: GoalValidator | None = None
    explain: Callable[[Any, Any, Any], Any] | None = None
    goal_order: Callable[[Any], Callable[[Fluent], Any]] | None = None

    def __post_init__(self) -> None:
        if isinstance(self.operators, Operator) or not isinstance(self.operators, Iterable):
            raise InvalidDomain(f"domain {self.name!r}: operators must be a sequence of Operators, got {self.operators!r}")
        object.__setattr__(self, "operators", tuple(self.operators))
        if not isinstance(self.name, str) or not self.name:
            raise InvalidDomain(f"domain name must be a non-empty string, got {self.name!r}")
        if not self.operators:
            raise InvalidDomain(f"domain {self.name!r} has no operators")
        names: set[str] = set()
        for op in self.operators:
            if not isinstance(op, Operator):
                raise InvalidDomain(f"domain {self.name!r}: {op!r} is not an Operator")
            if op.name in names:
                raise InvalidDomain(f"domain {self.name!r}: two operators are named {op.name!r}")
            names.add(op.name)
        for hook in ("checker", "validate_goal", "explain", "goal_order"):
            fn = getattr(self, hook)
            if fn is not None and not callable(fn):
                raise InvalidDomain(f"domain {self.name!r}: {hook} must be callable")

    def call(self, hook: str, *args: Any) -> Any:
        """Call the hook named ``hook`` with ``args``; a raise (not an HPNError) becomes InvalidDomain naming it."""
        try:
            return getattr(self, hook)(*args)
        except HPNError:
            raise
        except Exception as e:
            raise InvalidDomain(f"domain {self.name!r}: {hook} raised {type(e).__name__}: {e}") from e

    def feasibility_test(self, state: Any) -> Callable[[Iterable[Fluent]], str | None] | None:
        """The checker built for ``state`` (None without one), wrapped so that a raise or a result other
        than None or a string is an InvalidDomain naming the checker."""
        if self.checker is None:
            return None
        test = self.call("checker", state)
        if not callable(test):
            raise InvalidDomain(f"domain {self.name!r}: checker(state) returned {test!r}; expected a function "
                                "of the fluents returning None (feasible) or a str saying why not")

        def check(fluents: Iterable[Fluent]) -> str | None:
            try:
                reason = test(fluents)
            except HPNError:
                raise
            except Exception as e:
                raise InvalidDomain(f"domain {self.name!r}: the checker raised {type(e).__name__}: {e}") from e
            if reason is not None and not isinstance(reason, str):
                raise InvalidDomain(f"domain {self.name!r}: the checker returned {reason!r}; expected None "
                                    "(feasible) or a str saying why the fluents cannot hold")
            return reason

        return check

    def achievers(self, f: Fluent) -> tuple[Operator, ...]:
        """Return the operators whose target kind matches ``f``."""
        return tuple(op for op in self.operators if op.achieves(f))

    def operator(self, name: str) -> Operator:
        """Return the operator called ``name``."""
        for op in self.operators:
            if op.name == name:
                return op
        raise KeyError(f"domain {self.name!r} has no operator {name!r}")
