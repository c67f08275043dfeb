"""The heuristic of PLAN: an estimate of the cost of achieving a goal from the current state.

PLAN (:mod:`hpn.planner`) is A* backwards from the goal over goals: a search
node is a goal, its g the cost of the steps regressed so far, and it is
expanded in order of f = g + h. The h comes from a :class:`Heuristic`, made
once per PLAN call from :class:`HeuristicInputs` (the state, its
:class:`Evaluations`, the domain, the levels, the re-achievement penalty and
the failure memory). It answers two calls:

* ``h(node)``: the full evaluation of a node (the root);
* ``h_child(child, parent)``: the same value for a successor, which may be
  derived from its parent's bookkeeping (a pre-image differs from its goal by
  a few fluents).

Both also set ``node.false``, the goal's fluents false now: the planner's goal
test (h is 0 and no fluent is false) and its expansion order read it. The
base class does that and asks a subclass only for :meth:`Heuristic.estimate`.

The built-in :class:`GoalRegressionHeuristic` (the default) is the number of
fluents false now (``Fluent.violations``: a ``ClearX`` counts each offending
object), plus the re-achievement cost of true fluents that every achiever of
a false one makes false: by ``Operator.disturbs`` (abstract instances), by a
regression rule that rejects the fluent, or by a side effect that contradicts
it (rinsing a dish wets it: a dry dish still to rinse costs its re-drying now,
not when A* finds out). :class:`CountFalse` is the paper's original, the
number of false fluents, for comparison. :class:`RelaxedAdd` is an h_add
estimate on the relaxed problem: each false fluent costs its cheapest chain
of achievers, with the false preconditions they need added (no deletes, no
generators). :data:`HEURISTICS` knows the three by name (``"regression"``,
``"count_false"``, ``"h_add"``): ``PlannerConfig(heuristic="h_add")``.

What a heuristic receives and may return: :meth:`Heuristic.estimate` gets a
node whose ``goal``, ``g``, ``parent``, ``op`` and ``false`` are set and
returns a real number (not a bool, not NaN), 0 when nothing is false.
Admissibility is not required (A* then returns a plan, not necessarily the
cheapest); an incremental :meth:`Heuristic.h_child` must equal :meth:`Heuristic.h`.

A heuristic of one's own subclasses :class:`Heuristic`; the class is its own
factory (``PlannerConfig.heuristic``):

>>> from hpn import plan, PlannerConfig
>>> from hpn.problems import kitchen_1d as problems
>>> class Blind(Heuristic):
...     '''h = 0: A* becomes uniform-cost search.'''
...     def estimate(self, node: SearchNode) -> float:
...         return 0.0
>>> p = problems.make("cook", objects=6, cook=3, seed=0)
>>> blind = plan(p.state, p.goal, p.domain(), config=PlannerConfig(heuristic=Blind))
>>> informed = plan(p.state, p.goal, p.domain())
>>> len(blind) == len(informed), blind.expansions > informed.expansions
(True, True)
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from hpn.domain import Domain
from hpn.errors import HPNError, InvalidConfig, InvalidDomain
from hpn.fluents.base import Fluent, Goal, as_truth, fluent_fields
from hpn.hierarchy import Levels
from hpn.memory import Memory
from hpn.operators.base import REJECT, Bindings, Operator, OperatorInstance


@dataclass(slots=True)
class Evaluations:
    """Values of fluents on one state, shared by the PLAN calls (and the monitor) that see it.

    The executive makes one per observation and passes it to every PLAN call
    until the next primitive runs: the subgoals it hands down share most of
    their fluents. Whoever mutates ``state`` must start a new one.
    """

    state: Any
    holds: dict[Fluent, bool] = field(default_factory=dict)
    violations: dict[Fluent, int] = field(default_factory=dict)

    def is_true(self, f: Fluent) -> bool:
        """Return ``f.holds(state)``, computed once."""
        v = self.holds.get(f)
        if v is None:
            # Checked once per fluent and state (the value is cached): a string "no" would read as true.
            v = self.holds[f] = as_truth(f, self._evaluate(f, "holds"))
        return v

    def violations_of(self, f: Fluent) -> int:
        """Return ``f.violations(state)``, computed once."""
        v = self.violations.get(f)
        if v is None:
            v = self._evaluate(f, "violations")
            # Checked once per fluent and state (the value is cached): a string or None would fail
            # later inside the heuristic's sums, naming nothing.
            if not (type(v) is int and v >= 0) and not _is_count(v):
                raise InvalidDomain(f"{type(f).__name__}.violations returned {v!r} on {f}; "
                                    "expected a number >= 0 (an int: how many steps at least)")
            self.violations[f] = v
        return v

    def _evaluate(self, f: Fluent, method: str) -> Any:
        """``f.holds(state)`` or ``f.violations(state)``; a raise names the fluent (a user's fluent may)."""
        try:
            return getattr(f, method)(self.state)
        except HPNError:
            raise
        except Exception as e:
            raise InvalidDomain(f"{type(f).__name__}.{method} raised {type(e).__name__} on {f}: {e}") from e


def _is_count(v: Any) -> bool:
    """A value ``Fluent.violations`` may return: a finite real number >= 0."""
    return isinstance(v, numbers.Real) and math.isfinite(v) and float(v) >= 0


@dataclass(slots=True)
class SearchNode:
    """A node of PLAN's search: a goal, its cost so far, and what the heuristic noted about it.

    The planner owns ``goal`` to ``again``; the heuristic sets ``false`` (and
    the built-in one ``base`` and ``dooming``) when it scores the node.
    """

    goal: Goal
    g: float
    h: float
    parent: SearchNode | None
    op: OperatorInstance | None
    new: tuple[Fluent, ...] = ()  # fluents not yet checked for consistency
    pending: list[Fluent] | None = None  # fluents whose successors are not yet generated (reversed)
    again: bool = False  # the true (re-achievable) fluents have been added to ``pending``
    false: frozenset[Fluent] = frozenset()  # the goal's fluents false in the state (set with h)
    base: float = 0.0  # sum of the violations of the goal's fluents (h without re-achievement charges)
    dooming: bool = False  # some false fluent's achievers all disturb: h needs the full computation


@dataclass(frozen=True, slots=True)
class HeuristicInputs:
    """What a heuristic may look at, given once per PLAN call.

    Parameters
    ----------
    state:
        The current state (read it through ``evaluations``, which caches).
    evaluations:
        Fluent values on ``state``, shared with the planner and other PLAN calls.
    domain:
        The operators (``domain.achievers(f)``).
    levels:
        The abstraction level of each fluent's achievers.
    reachieve_penalty:
        ``PlannerConfig.reachieve_penalty``: the extra cost of achieving a fluent that holds.
    memory:
        What failed execution taught (excluded instances, learned preconditions), or None.
    """

    state: Any
    evaluations: Evaluations
    domain: Domain
    levels: Levels
    reachieve_penalty: float
    memory: Memory | None = None


class Heuristic:
    """Estimate, for PLAN's A*, the cost of achieving a node's goal from the current state.

    The planner makes one per PLAN call (``PlannerConfig.heuristic(inputs)``:
    a subclass is its own factory), calls :meth:`h` on the root and
    :meth:`h_child` on every successor it creates, and pushes the node with
    f = g + h (ties on f go to the lower h). A subclass defines
    :meth:`estimate`; it may override :meth:`h_child` to derive a successor's
    value from its parent's, and must then return what :meth:`h` would. It
    may keep caches in its attributes: they live for one PLAN call, on one
    state. A* returns the cheapest plan only if h never overestimates; the
    planner checks neither that nor the incremental form.

    Parameters
    ----------
    inputs:
        What the heuristic may look at: the state and its fluent values, the
        domain, the levels, the re-achievement penalty, the failure memory.
    """

    __slots__ = ("inputs", "is_true", "violations")

    def __init__(self, inputs: HeuristicInputs) -> None:
        self.inputs = inputs
        # Bound once: they run for every fluent of every node.
        self.is_true: Callable[[Fluent], bool] = inputs.evaluations.is_true
        self.violations: Callable[[Fluent], int] = inputs.evaluations.violations_of

    def estimate(self, node: SearchNode) -> float:
        """Return h of ``node``, whose ``false`` is set: a number >= 0, 0 when nothing is false."""
        raise NotImplementedError(f"{type(self).__name__} must define estimate(node)")

    def h(self, node: SearchNode) -> float:
        """Set ``node.false`` from the state and return h of ``node``."""
        node.false = frozenset(f for f in node.goal.fluents if not self.is_true(f))
        return self.estimate(node)

    def h_child(self, child: SearchNode, parent: SearchNode) -> float:
        """Set ``child.false`` from its parent's and return h of ``child`` (equal to ``h(child)``)."""
        self.changes(child, parent)
        return self.estimate(child)

    def changes(self, child: SearchNode, parent: SearchNode) -> tuple[frozenset[Fluent], frozenset[Fluent], list[Fluent]]:
        """Set ``child.false``, visiting only the fluents that differ from ``parent``'s goal.

        Returns the fluents added and gone, and the added ones that are false.
        """
        before, after = parent.goal.fluents, child.goal.fluents
        added, gone = after - before, before - after
        new_false = [f for f in added if not self.is_true(f)]
        false = parent.false - gone
        child.false = false.union(new_false) if new_false else false
        return added, gone, new_false


#: What ``PlannerConfig.heuristic`` holds: makes the heuristic of one PLAN call (a subclass is one).
HeuristicFactory = Callable[[HeuristicInputs], Heuristic]


class CountFalse(Heuristic):
    """h = the number of the goal's fluents false now (the heuristic of Kaelbling & Lozano-Pérez 2011)."""

    __slots__ = ()

    def estimate(self, node: SearchNode) -> float:
        return len(node.false)


class GoalRegressionHeuristic(Heuristic):
    """h = the violations of the false fluents, plus the re-achievement of the true ones they doom (the default).

    A false fluent *dooms* a true one when every achiever of the false one
    (at its level) makes the true one false; the true one is then charged
    ``reachieve_penalty`` plus its cheapest achiever's cost now, not when A*
    finds out (otherwise it enumerates every subset of re-achievements before
    going on). Successors are scored incrementally unless a false fluent may
    doom.
    """

    __slots__ = ("_achievers", "_bindings", "_doomed", "_dooms", "_reach")

    def __init__(self, inputs: HeuristicInputs) -> None:
        super().__init__(inputs)
        # Per-call caches, keyed by fluent: nodes share most of their fluents.
        self._achievers: dict[Fluent, tuple[Operator, ...]] = {}
        self._bindings: dict[Fluent, Bindings] = {}
        self._dooms: dict[Fluent, bool] = {}
        self._doomed: dict[tuple[Fluent, Fluent], bool] = {}
        self._reach: dict[Fluent, frozenset[Any] | None] = {}

    def estimate(self, node: SearchNode) -> float:
        return self.score(node)

    def h_child(self, child: SearchNode, parent: SearchNode) -> float:
        added, gone, new_false = self.changes(child, parent)
        if parent.dooming or any(self.may_doom(f) for f in new_false):
            return self.score(child, (parent, gone, added))
        violations = self.violations
        child.base = (parent.base - sum(violations(f) for f in gone.intersection(parent.false))
                      + sum(violations(f) for f in new_false))
        return child.base

    def score(self, node: SearchNode,
              change: tuple[SearchNode, frozenset[Fluent], frozenset[Fluent]] | None = None) -> float:
        """Set ``node.base`` and ``node.dooming``; return h (false fluents, plus what they doom).

        ``change``: (parent, fluents gone, fluents added), if ``node`` is a
        successor of an expanded node: only fluents near what changed are
        candidates then.
        """
        false = node.false
        total: float = 0
        dooming: list[Fluent] = []
        for f in false:
            total += self.violations(f)
            if self.may_doom(f):
                dooming.append(f)
        node.base, node.dooming = total, bool(dooming)
        penalty = self.inputs.reachieve_penalty
        if penalty and dooming:
            for f in self._doom_candidates(node, dooming, change):
                if f.reachievable and any(self.doomed(x, f) for x in dooming):
                    total += penalty + self.cheapest(f)
        return total

    def _doom_candidates(self, node: SearchNode, dooming: list[Fluent],
                         change: tuple[SearchNode, frozenset[Fluent], frozenset[Fluent]] | None) -> Iterable[Fluent]:
        """The true fluents of ``node``'s goal that achieving the ``dooming`` ones might make false."""
        goal, false = node.goal.fluents, node.false
        bound = self.reach(dooming)
        if bound is None:
            return goal - false
        if change is None:
            return [f for f in goal - false if f.subject is None or f.subject in bound]
        # Only fluents about the subjects the achievers touch (or about none) can be doomed.
        parent, gone, added = change
        near = set(parent.goal.index.subjects(bound))
        near.difference_update(gone)
        near.update(f for f in added if f.subject is None or f.subject in bound)
        return near.difference(false)

    def reach(self, xs: list[Fluent]) -> frozenset[Any] | None:
        """The subjects of the fluents that achieving the ``xs`` may make false (None: any subject).

        Fluents with no subject are always candidates. An achiever bounds the
        set when the only fluents it can make false are those its regression
        rules reject and it declares ``touches``; a fluent is doomed only if
        every achiever makes it false, so the bounds of an ``x``'s achievers
        intersect, and the ``xs`` unite.
        """
        out: set[Any] = set()
        for x in xs:
            if x not in self._reach:
                self._reach[x] = self._reach_one(x)
            b = self._reach[x]
            if b is None:
                return None
            out |= b
        return frozenset(out)

    def _reach_one(self, x: Fluent) -> frozenset[Any] | None:
        """The subjects every bounded achiever of ``x`` may make false (None: unbounded)."""
        levels = self.inputs.levels
        bound: frozenset[Any] | None = None
        for op in self.achievers(x):
            if (op.disturbs is not None and levels.level(x, op) < op.max_level) or op.side_effects is not None:
                continue
            t = op.touched(self.bindings_of(x), partial=True) if op.regressors else frozenset()
            if t is not None:
                bound = t if bound is None else bound & t
        return bound

    def bindings_of(self, x: Fluent) -> Bindings:
        """The bindings an achiever of ``x`` gets from its target alone."""
        b = self._bindings.get(x)
        if b is None:
            b = self._bindings[x] = Bindings.of(**fluent_fields(x))
        return b

    def achievers(self, f: Fluent) -> tuple[Operator, ...]:
        """The domain's operators that achieve ``f``."""
        ops = self._achievers.get(f)
        if ops is None:
            ops = self._achievers[f] = self.inputs.domain.achievers(f)
        return ops

    def may_doom(self, x: Fluent) -> bool:
        """Return True if every achiever of ``x`` may make other fluents false: it declares
        ``disturbs`` (and is abstract at its level), has regression rules, or has side effects."""
        v = self._dooms.get(x)
        if v is None:
            levels = self.inputs.levels
            ops = self.achievers(x)
            v = self._dooms[x] = bool(ops) and all(
                (op.disturbs is not None and levels.level(x, op) < op.max_level)
                or bool(op.regressors) or op.side_effects is not None for op in ops)
        return v

    def cheapest(self, f: Fluent) -> float:
        """The cost of ``f``'s cheapest achiever (0 if none)."""
        return min((op.cost for op in self.achievers(f)), default=0.0)

    def doomed(self, x: Fluent, f: Fluent) -> bool:
        """Return True if every achiever of ``x`` (at its level) makes ``f`` false."""
        key = (x, f)
        v = self._doomed.get(key)
        if v is None:
            levels, b = self.inputs.levels, self.bindings_of(x)
            v = self._doomed[key] = all(_makes_false(op, levels.level(x, op), b, f) for op in self.achievers(x))
        return v


class RelaxedAdd(Heuristic):
    """h = the h_add estimate of the false fluents on the relaxed problem (no deletes, no generators).

    Each fluent ``f`` gets a value ``v(f)``, computed on the current state
    once per PLAN call (it does not depend on the node):

    * ``v(f) = 0`` if ``f`` holds now;
    * otherwise ``v(f) = max(violations(f), a(f))``, where ``a(f)`` is the
      cheapest achiever's chain: the minimum, over the operators achieving
      ``f`` (``domain.achievers(f)``), of ``op.cost`` plus the sum of ``v(p)``
      over the preconditions ``p`` of ``op`` at ``f``'s level for ``op``
      (``levels.level(f, op)``) that can be made from ``f``'s fields alone.

    The relaxation: a precondition that reads a choose variable is left out
    (no generator is called), and so are what a step makes false (no deletes:
    ``disturbs``, regression rules and side effects are ignored), the failure
    memory and the learned preconditions. An achiever whose precondition
    chain comes back to a fluent being valued is not counted (a cycle), nor
    anything deeper than :attr:`max_depth` preconditions (the fluent there is
    valued ``violations(p)``). With no achiever counted, ``a(f)`` is infinite
    and ``v(f) = violations(f)``. The floor ``violations(f)`` keeps the
    estimate of a fluent whose achiever is a cost-0 definitional step with
    postponed preconditions (the kitchens' In, Clear, Park) what the default
    counts.

    ``h(node)`` is the sum of ``v(f)`` over the node's false fluents. It is
    not admissible: two false fluents that share a precondition pay for it
    twice (a step that achieves several is counted once per fluent). The cost:
    each distinct fluent is valued once per PLAN call (its achievers asked
    once, their preconditions made from its fields and valued in turn), and
    a successor is scored from its parent's h with the fluents its pre-image
    added and removed (:meth:`h_child`), so a node costs what its changed
    fluents cost. The one exception: a value a cycle or the depth bound cut
    depends on the path that reached it and is recomputed for each fluent of
    a goal that reaches it (the chains are at most :attr:`max_depth` deep;
    the kitchens' are one or two).
    """

    __slots__ = ("_top", "_value")

    #: How many preconditions deep a chain is followed.
    max_depth = 8

    def __init__(self, inputs: HeuristicInputs) -> None:
        super().__init__(inputs)
        self._value: dict[Fluent, float] = {}  # v(f) of fluents valued without a cut (cycle or depth)
        self._top: dict[Fluent, float] = {}  # v(f) of the goals' fluents, valued from no path

    def estimate(self, node: SearchNode) -> float:
        node.base = sum(self.value(f) for f in node.false)
        return node.base

    def h_child(self, child: SearchNode, parent: SearchNode) -> float:
        _, gone, new_false = self.changes(child, parent)
        child.base = (parent.base - sum(self.value(f) for f in gone.intersection(parent.false))
                      + sum(self.value(f) for f in new_false))
        return child.base

    def value(self, f: Fluent) -> float:
        """``v(f)`` for a fluent false now (see the class): its floor, or its cheapest achiever's chain."""
        v = self._top.get(f)
        if v is None:
            v = self._top[f] = self._valued(f, (), 0)[0]
        return v

    def _valued(self, f: Fluent, path: tuple[Fluent, ...], depth: int) -> tuple[float, bool]:
        """``v(f)`` of a false ``f`` reached through ``path``, and whether a cut shaped it (then not cached).

        A value computed with no cut below it depends on ``f`` only, so it is
        cached; one that met a cycle or the depth bound depends on the path.
        """
        v = self._value.get(f)
        if v is not None:
            return v, False
        floor = float(self.violations(f))
        if depth >= self.max_depth:
            return floor, True
        best, cut = math.inf, False
        levels, inner = self.inputs.levels, (*path, f)
        for op in self.inputs.domain.achievers(f):
            pres = _target_preconditions(op, levels.level(f, op), f)
            total, skip = op.cost, False
            for p in pres:
                if self.is_true(p):
                    continue
                if p in inner:  # a cycle: this achiever is not grounded in the current state
                    skip = cut = True
                    break
                pv, pcut = self._valued(p, inner, depth + 1)
                cut = cut or pcut
                total += pv
            if not skip and total < best:
                best = total
        v = max(floor, best) if best < math.inf else floor
        if not cut:
            self._value[f] = v
        return v, cut


def _target_preconditions(op: Operator, level: int, f: Fluent) -> list[Fluent]:
    """The preconditions of ``op`` at ``level`` that ``f``'s fields alone make (those reading a choose
    variable are left out: they are unknown before a generator runs)."""
    b = Bindings.of(**fluent_fields(f))
    lvl = min(level, op.max_level)
    out: list[Fluent] = []
    for p in op.pre:
        if p.level > lvl:
            continue
        try:
            made = p.make(b)
            fluents = (made,) if isinstance(made, Fluent) else tuple(made)
            for x in fluents:
                hash(x)
        except HPNError:
            raise
        except Exception:  # noqa: BLE001 - reads a choose variable (or cannot be made from the target alone)
            continue
        out.extend(x for x in fluents if isinstance(x, Fluent))
    return out


#: The heuristics ``PlannerConfig(heuristic=NAME)`` (and ``--heuristic NAME`` of the bench) know by name.
HEURISTICS: dict[str, type[Heuristic]] = {
    "regression": GoalRegressionHeuristic,
    "count_false": CountFalse,
    "h_add": RelaxedAdd,
}


def heuristic_named(name: str) -> type[Heuristic]:
    """The heuristic registered as ``name`` in :data:`HEURISTICS`; :class:`InvalidConfig` listing the known ones."""
    try:
        return HEURISTICS[name]
    except (KeyError, TypeError):
        raise InvalidConfig(f"unknown heuristic {name!r}; known: {', '.join(map(repr, HEURISTICS))}") from None


def _makes_false(op: Operator, level: int, b: Bindings, f: Fluent) -> bool:
    """Whether every instance of ``op`` with the target's bindings ``b`` makes ``f`` false.

    Three ways, all declared by the domain: an abstract instance's ``disturbs``
    covers ``f``; the regression rule for ``f``'s kind rejects it (rinsing a
    dish makes it wet); a side effect contradicts it. A rule or side effect
    that needs a *choose* variable (not known from the target alone) does not
    count: the heuristic only charges what is certain.
    """
    if op.disturbs is not None and level < op.max_level and op.may_disturb(b, f):
        return True
    fn = op.regressors.get(type(f))
    if fn is not None and f.subject is not None:
        touched = op.touched(b, partial=True)
        if touched is not None and f.subject not in touched:
            fn = None  # the rules leave fluents about untouched subjects alone
    if fn is not None:
        try:
            if fn(b, f) is REJECT:
                return True
        except Exception:  # noqa: BLE001 - a rule reading a choose variable: unknown from the target
            pass
    if op.side_effects is not None:
        try:
            made = list(op.side_effects(b))
        except Exception:  # noqa: BLE001 - as above
            made = []
        if any(isinstance(e, Fluent) and e.contradicts(f) for e in made):
            return True
    return False


def make_heuristic(factory: HeuristicFactory | str | None, inputs: HeuristicInputs) -> Heuristic | _Checked:
    """The heuristic of one PLAN call: the default for None, a built-in by name, else ``factory``'s, its
    failures named."""
    if factory is None:
        return GoalRegressionHeuristic(inputs)
    if isinstance(factory, str):  # a built-in, by name: on the hot path, not wrapped
        return heuristic_named(factory)(inputs)
    name = heuristic_name(factory)
    try:
        made = factory(inputs)
    except HPNError:
        raise
    except Exception as e:
        raise InvalidDomain(f"heuristic {name!r}: making it raised {type(e).__name__}: {e}") from e
    if not isinstance(made, Heuristic):
        raise InvalidDomain(f"heuristic {name!r} made {made!r}; expected a hpn.heuristic.Heuristic")
    return _Checked(made, name)


def heuristic_name(factory: Callable[..., Any]) -> str:
    """How errors name a user's heuristic: its qualified name, else its repr."""
    return getattr(factory, "__qualname__", None) or repr(factory)


class _Checked:
    """A user's heuristic, whose raises and non-numbers become :class:`InvalidDomain` naming it.

    Only user heuristics are wrapped: the built-in one is on the hot path.
    """

    __slots__ = ("_inner", "_name")

    def __init__(self, inner: Heuristic, name: str) -> None:
        self._inner = inner
        self._name = name

    def h(self, node: SearchNode) -> float:
        try:
            v = self._inner.h(node)
        except HPNError:
            raise
        except Exception as e:
            raise self._raised("h", e) from e
        return self._number("h", v)

    def h_child(self, child: SearchNode, parent: SearchNode) -> float:
        try:
            v = self._inner.h_child(child, parent)
        except HPNError:
            raise
        except Exception as e:
            raise self._raised("h_child", e) from e
        return self._number("h_child", v)

    def _raised(self, method: str, e: Exception) -> InvalidDomain:
        return InvalidDomain(f"heuristic {self._name!r}: {method} raised {type(e).__name__}: {e}")

    def _number(self, method: str, v: Any) -> float:
        # A NaN or a non-number would break the heap's ordering far from its cause.
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or math.isnan(v):
            raise InvalidDomain(f"heuristic {self._name!r}: {method} returned {v!r}; expected a number")
        return float(v)
