"""A planning domain: operators plus the domain's whole-goal consistency test."""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from hpn.checks import check_real
from hpn.errors import HPNError, InvalidConfig, InvalidDomain
from hpn.fluents.base import Fluent
from hpn.fluents.placement import check_space
from hpn.operators.base import Operator

#: Given the current state, build a test that returns None for a feasible set of
#: fluents, or a sentence saying why it can never hold.
CheckerFactory = Callable[[Any], Callable[[Iterable[Fluent]], "str | None"]]
#: Raise InvalidProblem if a goal names things the state does not have: ``(goal, state)``, or
#: ``(goal, state, deadline=...)`` for one that watches the PLAN call's deadline.
GoalValidator = Callable[..., None]
#: Raise InvalidProblem if a state is one the domain's worlds refuse: ``(state)`` or ``(state, deadline=...)``.
StateValidator = Callable[..., None]

#: The hooks that may take the deadline of the PLAN call (or HPN run) that validates.
VALIDATORS = ("validate_state", "validate_goal")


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
        Optional check that a goal only names known things (run on every
        PLAN call's goal): ``validate_goal(goal, state)`` raises
        :class:`~hpn.errors.InvalidProblem`, or
        :class:`~hpn.errors.InconsistentGoal` for one that can never hold.
    validate_state:
        Optional check that a state is one the domain's worlds accept
        (objects on the floor, not overlapping, positive sizes):
        ``validate_state(state)`` raises :class:`~hpn.errors.InvalidProblem`
        naming the object or region. :func:`~hpn.planner.plan` runs it before
        searching; :func:`~hpn.hpn` once per run, on the first observation
        (later observations come from the world, which may report what its
        own start check would refuse, such as boxes touching within the
        contact tolerance).

        Either validator may declare a parameter named ``deadline``: it is
        then passed the deadline of the PLAN call (or of the run) as a
        :func:`time.perf_counter` value (``math.inf`` for none). One that
        does long work checks it between steps and raises
        :class:`TimeoutError` saying what it was doing once the clock passes
        it; the caller reports a time-budget failure (``PlanningFailure``
        with ``reason="time budget"``; an unsolved run) instead.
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
    spaces:
        The geometries (:class:`~hpn.fluents.placement.Space`) the domain's
        placement fluents live in, e.g. ``(SHELF,)`` for a domain whose spans
        and objects are built with ``space=SHELF``. Each is checked here, at
        build: a space missing a required member
        (:data:`~hpn.fluents.placement.SPACE_MEMBERS`), or with one of the
        wrong kind, is an :class:`~hpn.errors.InvalidDomain` naming the space
        and the member. Declaring them is optional (nothing else reads this
        field), but without it a broken space shows only when a fluent first
        asks it.
    reachieve_penalty:
        Optional: the extra cost, in this domain, of planning to achieve a
        fluent that holds now (``PlannerConfig.reachieve_penalty``, when
        set, overrides it; with neither it is 1). Set it to what restoring
        a fluent costs at least, in primitives: a re-achievement is only
        worth planning when a step before it will make the fluent false and
        another make it true again, and A* with a cheaper penalty explores
        every deferral of a true fluent before finishing the plan that
        keeps it (the 2-D kitchen's arm robot: a move, a pick and a place).
    """

    name: str
    operators: tuple[Operator, ...]
    checker: CheckerFactory | None = None
    validate_goal: GoalValidator | None = None
    explain: Callable[[Any, Any, Any], Any] | None = None
    goal_order: Callable[[Any], Callable[[Fluent], Any]] | None = None
    validate_state: StateValidator | None = None
    spaces: tuple[Any, ...] = ()
    reachieve_penalty: float | None = None
    #: The validators that take the deadline (read from their signatures once).
    _takes_deadline: frozenset[str] = field(init=False, repr=False, default=frozenset())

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
        for hook in ("checker", "validate_goal", "explain", "goal_order", "validate_state"):
            fn = getattr(self, hook)
            if fn is not None and not callable(fn):
                raise InvalidDomain(f"domain {self.name!r}: {hook} must be callable")
        if self.reachieve_penalty is not None:
            try:
                check_real("reachieve_penalty", self.reachieve_penalty)
            except InvalidConfig as e:
                raise InvalidDomain(f"domain {self.name!r}: {e} (or None)") from None
        if isinstance(self.spaces, (str, bytes)) or not isinstance(self.spaces, Iterable):
            raise InvalidDomain(f"domain {self.name!r}: spaces must be a sequence of spaces, got {self.spaces!r}")
        object.__setattr__(self, "spaces", tuple(self.spaces))
        for space in self.spaces:
            why = check_space(space)
            if why is not None:
                raise InvalidDomain(f"domain {self.name!r}: {why}")
        # Read once: whether each validator takes the deadline (inspecting a signature is not free).
        object.__setattr__(self, "_takes_deadline",
                           frozenset(h for h in VALIDATORS if _takes_deadline(getattr(self, h))))

    def call(self, hook: str, *args: Any) -> Any:
        """Call the hook named ``hook`` with ``args``; a raise (not an HPNError) becomes InvalidDomain naming it."""
        return self._guarded(hook, getattr(self, hook), args, HPNError)

    def _guarded(self, hook: str, fn: Callable[..., Any], args: tuple[Any, ...],
                 passing: type[BaseException] | tuple[type[BaseException], ...]) -> Any:
        try:
            return fn(*args)
        except passing:
            raise
        except Exception as e:
            raise InvalidDomain(f"domain {self.name!r}: {hook} raised {type(e).__name__}: {e}") from e

    def validate(self, hook: str, *args: Any, deadline: float = math.inf) -> None:
        """Run the validator ``hook`` (``"validate_state"`` or ``"validate_goal"``) on ``args`` if the
        domain has one, passing ``deadline`` to one that takes it.

        A :class:`TimeoutError` it raises (the deadline passed) propagates for
        the caller to report as its time budget running out; any other raise
        that is not an :class:`~hpn.errors.HPNError` is an InvalidDomain naming the hook.
        """
        if hook not in VALIDATORS:
            raise KeyError(f"{hook!r} is not a validator; validators: {', '.join(VALIDATORS)}")
        fn = getattr(self, hook)
        if fn is None:
            return
        if hook in self._takes_deadline:
            fn = functools.partial(fn, deadline=deadline)
        self._guarded(hook, fn, args, (HPNError, TimeoutError))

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


def _takes_deadline(fn: Callable[..., Any] | None) -> bool:
    """Whether ``fn`` has a parameter named ``deadline`` that can be passed by keyword."""
    if fn is None:
        return False
    try:
        p = inspect.signature(fn).parameters.get("deadline")
    except (TypeError, ValueError):  # a callable without a signature (some builtins)
        return False
    return p is not None and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
