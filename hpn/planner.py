"""PLAN: A* search backwards from the goal over goals (the planner of HPN).

Nodes are goals; the successors of a goal are its pre-images under every
instance of every operator that achieves one of its fluents (and, when a
false fluent is expanded, under the instances achieving another false fluent
whose declared side effects entail it, so that a step making two goal
fluents true is found whichever is tried first); a node is a
solution when all its fluents hold in the current state. The heuristic is
:mod:`hpn.heuristic`'s (by default the number of fluents false now plus the
re-achievement cost of true fluents that achieving them makes false;
``PlannerConfig.heuristic`` replaces it). Ties on f go to
the lower h, then first-in-first-out, so generator order
is a preference order, and fluents are expanded in canonical order, so plans
do not depend on string hashing.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from hpn.checks import check_int, check_real
from hpn.domain import Domain
from hpn.errors import HPNError, InconsistentGoal, InvalidConfig, InvalidDomain, PlanningFailure
from hpn.fluents.base import Fluent, Goal, as_goal, check_evaluable, inference_raised
from hpn.heuristic import (
    HEURISTICS,
    Evaluations,
    Heuristic,
    HeuristicFactory,
    HeuristicInputs,
    SearchNode,
    heuristic_named,
    make_heuristic,
)
from hpn.hierarchy import Levels
from hpn.memory import Memory
from hpn.operators.base import Operator, OperatorInstance, unhashable_made
from hpn.regression import Checker, Rejected, inconsistency, pre_image


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Budgets and weights of one PLAN call.

    Parameters
    ----------
    max_expansions:
        Node budget: at most this many nodes are expanded (a plan that needed
        E expansions is found with ``max_expansions=E``).
    max_seconds:
        Wall-clock budget (the search also stops when the space is exhausted).
    reachieve_penalty:
        Extra cost of achieving a fluent that already holds (only allowed for
        fluent kinds with ``reachievable = True``). None (the default): the
        domain's (:attr:`~hpn.domain.Domain.reachieve_penalty`), else 1.
    heuristic:
        Makes the heuristic of each PLAN call: called once per call with a
        :class:`~hpn.heuristic.HeuristicInputs` (state, fluent values, domain,
        levels, ``reachieve_penalty``, memory), it returns a
        :class:`~hpn.heuristic.Heuristic`, whose ``h(node)`` and
        ``h_child(child, parent)`` give each node's h (a number; f = g + h).
        A ``Heuristic`` subclass is such a factory. A name picks a built-in
        one from :data:`~hpn.heuristic.HEURISTICS`: ``"regression"``
        (:class:`~hpn.heuristic.GoalRegressionHeuristic`, what None, the
        default, uses), ``"count_false"`` (:class:`~hpn.heuristic.CountFalse`,
        the paper's original) or ``"h_add"``
        (:class:`~hpn.heuristic.RelaxedAdd`); an unknown name is an
        :class:`~hpn.errors.InvalidConfig` listing the known ones. A raise or
        a non-number from a factory of one's own becomes
        :class:`~hpn.errors.InvalidDomain` naming it.
    """

    max_expansions: int = 4000
    max_seconds: float = 20.0
    reachieve_penalty: float | None = None
    heuristic: HeuristicFactory | str | None = None

    def __post_init__(self) -> None:
        check_int("PlannerConfig.max_expansions", self.max_expansions, 1)
        check_real("PlannerConfig.max_seconds", self.max_seconds, positive=True)
        if self.reachieve_penalty is not None:
            check_real("PlannerConfig.reachieve_penalty", self.reachieve_penalty)
        h = self.heuristic
        if isinstance(h, str):
            try:
                heuristic_named(h)
            except InvalidConfig as e:
                raise InvalidConfig(f"PlannerConfig.heuristic: {e}") from None
        elif isinstance(h, Heuristic):
            raise InvalidConfig(f"PlannerConfig.heuristic must be callable (a heuristic factory), a name or None, "
                                f"got an instance of {type(h).__name__}, which is bound to one PLAN call's "
                                f"inputs: give its class, {type(h).__name__}")
        elif h is not None and not callable(h):
            raise InvalidConfig(f"PlannerConfig.heuristic must be callable (a heuristic factory), a name "
                                f"({', '.join(map(repr, HEURISTICS))}) or None, got {h!r}")


@dataclass(frozen=True, slots=True)
class Step:
    """One plan step: ``op`` achieves ``goal`` (g_i) from ``pre_image`` (g_{i-1})."""

    op: OperatorInstance
    goal: Goal
    pre_image: Goal


@dataclass(frozen=True, slots=True)
class Plan:
    """A plan ``[(ω1, g1), ..., (ωn, gn)]`` and what it cost to find."""

    goal: Goal
    steps: tuple[Step, ...]
    expansions: int
    seconds: float

    def __len__(self) -> int:
        return len(self.steps)


def plan(
    state: Any,
    goal: Goal | Fluent | Iterable[Fluent],
    domain: Domain,
    levels: Levels = Levels(),
    config: PlannerConfig = PlannerConfig(),
    memory: Memory | None = None,
    evaluations: Evaluations | None = None,
    *,
    check_state: bool = True,
) -> Plan:
    """Return a plan achieving ``goal`` from ``state``; raise :class:`PlanningFailure` if none.

    ``goal`` is a :class:`Goal` (a single fluent or an iterable of fluents is
    turned into one). ``memory`` holds what failed execution taught (excluded
    instances, learned preconditions; see :mod:`hpn.memory`); ``evaluations``
    holds fluent values already computed on ``state`` (and receives the ones
    this call computes). The search stops
    at ``config.max_expansions`` expansions or ``config.max_seconds`` seconds,
    whichever comes first; the clock is read between successors and between
    generator candidates, so a slow generator or heuristic cannot overrun it
    by more than one candidate. Validation counts against ``max_seconds``
    too: the domain's validators are passed the deadline when they take one
    (see :class:`~hpn.domain.Domain`), and the clock is read once they are
    done; running out there is the same ``PlanningFailure`` (``reason="time
    budget"``, no expansions).

    Raises :class:`~hpn.errors.InvalidProblem` for a state the domain's
    ``validate_state`` refuses (unless ``check_state`` is False: the
    executive checks only its first observation), for a malformed goal (or
    one the domain's ``validate_goal`` refuses, or whose fluents cannot be
    evaluated on ``state``) and :class:`~hpn.errors.InconsistentGoal` for a
    goal that can never hold.

    >>> from hpn.problems import kitchen_1d as problems
    >>> from hpn import plan
    >>> p = problems.make("wash", seed=0)
    >>> len(plan(p.state, p.goal, p.domain()).steps) > 0
    True
    """
    t0 = time.perf_counter()
    goal = as_goal(goal)
    if not isinstance(domain, Domain):
        raise InvalidDomain(f"plan() needs a Domain, got {type(domain).__name__}")
    if not isinstance(levels, Levels):
        raise InvalidConfig(f"levels must be a Levels, got {type(levels).__name__}")
    if not isinstance(config, PlannerConfig):
        raise InvalidConfig(f"config must be a PlannerConfig, got {type(config).__name__}")
    if not isinstance(check_state, bool):
        raise InvalidConfig(f"check_state must be True or False, got {check_state!r}")
    deadline = t0 + config.max_seconds
    if evaluations is None:
        evaluations = Evaluations(state)
    elif not isinstance(evaluations, Evaluations) or evaluations.state is not state:
        raise InvalidConfig("evaluations must be an Evaluations made for this very state object")
    try:
        if check_state:
            domain.validate("validate_state", state, deadline=deadline)
        domain.validate("validate_goal", goal, state, deadline=deadline)
    except TimeoutError as e:  # the goal was not checked: it may not even be readable on the state
        raise _out_of_time(goal, tuple(goal), str(e)) from None
    check_evaluable(goal, state, evaluations.holds)
    try:
        if time.perf_counter() > deadline:
            raise TimeoutError("validating the state and the goal")
        return _search(state, goal, domain, levels, config, memory, t0, deadline, evaluations)
    except TimeoutError as e:  # raised by the quadratic goal checks when the budget runs out
        raise _out_of_time(goal, goal.false_in(state), str(e)) from None
    except HPNError:
        raise
    except Exception as e:  # a fluent's _entails / _contradicts, called unguarded on the hot path
        bad = inference_raised(e)
        if bad is None:
            raise
        raise bad from e


def _out_of_time(goal: Goal, unachieved: tuple[Fluent, ...], doing: str) -> PlanningFailure:
    """The failure of a PLAN call whose time budget ran out before the search expanded anything."""
    return PlanningFailure(f"no plan for {_short(unachieved)} (time budget ran out while {doing})",
                           unachieved=unachieved, reason="time budget")


def reachieve_penalty(config: PlannerConfig, domain: Domain) -> float:
    """The extra cost of re-achieving a true fluent: the config's, else the domain's, else 1."""
    if config.reachieve_penalty is not None:
        return float(config.reachieve_penalty)
    return float(domain.reachieve_penalty) if domain.reachieve_penalty is not None else 1.0


def _search(state: Any, goal: Goal, domain: Domain, levels: Levels, config: PlannerConfig,
            memory: Memory | None, t0: float, deadline: float, evaluations: Evaluations) -> Plan:
    """The A* search of :func:`plan`, on a validated goal."""
    checker = _check_consistent(goal, state, domain, deadline)
    return _Search(state, domain, levels, config, memory, deadline, evaluations, checker).run(goal, t0)


def _check_consistent(goal: Goal, state: Any, domain: Domain, deadline: float) -> Checker | None:
    """Raise :class:`InconsistentGoal` if ``goal`` can never hold; return the domain's feasibility test."""
    pair = goal.contradiction(deadline)
    if pair is not None:
        raise InconsistentGoal(f"goal is contradictory: {pair[0]} contradicts {pair[1]}", pair)
    checker = domain.feasibility_test(state)
    if checker is not None:
        reason = checker(goal)
        if reason is not None:
            raise InconsistentGoal(f"goal cannot hold in this world: {reason}", tuple(goal))
    return checker


class _Search:
    """The A* of one PLAN call: the open heap of nodes, the goals closed, and why pre-images were dropped."""

    __slots__ = (
        "_achievers",
        "_ranks",
        "_side_achievers",
        "best_g",
        "checker",
        "closed",
        "config",
        "counter",
        "dead_ends",
        "deadline",
        "domain",
        "heuristic",
        "is_true",
        "levels",
        "memory",
        "open_heap",
        "penalty",
        "rank",
        "side_effects",
        "state",
    )

    def __init__(self, state: Any, domain: Domain, levels: Levels, config: PlannerConfig, memory: Memory | None,
                 deadline: float, evaluations: Evaluations, checker: Checker | None) -> None:
        self.state, self.domain, self.levels, self.config = state, domain, levels, config
        self.memory, self.deadline, self.checker = memory, deadline, checker
        self.penalty = reachieve_penalty(config, domain)
        self.heuristic = make_heuristic(config.heuristic, HeuristicInputs(
            state, evaluations, domain, levels, self.penalty, memory))
        self.is_true = evaluations.is_true
        self.rank = domain.call("goal_order", state) if domain.goal_order is not None else None
        self.side_effects = any(op.side_effects is not None for op in domain.operators)
        self._ranks: dict[Fluent, Any] = {}
        self._achievers: dict[Fluent, tuple[Operator, ...]] = {}
        self._side_achievers: dict[Fluent, tuple[Operator, ...]] = {}
        # Entries: (f, h, FIFO counter, node, resume); resume=True continues a partial expansion.
        self.open_heap: list[tuple[float, float, int, SearchNode, bool]] = []
        self.best_g: dict[Goal, float] = {}
        self.closed: set[Goal] = set()
        self.dead_ends: Counter[str] = Counter()
        self.counter = itertools.count()

    def run(self, goal: Goal, t0: float) -> Plan:
        """PLAN: pop the node of least f; return its plan if its goal holds now; else expand it."""
        # Regression keeps goals free of fluents entailed by others; start that way.
        root = SearchNode(goal.simplified(self.deadline), 0.0, 0, None, None)
        root.h = self.heuristic.h(root)
        self.push(root)
        self.best_g[root.goal] = 0.0
        best = root
        expansions = 0
        stop = "exhausted"
        while self.open_heap:
            *_, node, resume = heapq.heappop(self.open_heap)
            if not resume:  # a resumed node was checked when it was first chosen
                if not self.admit(node):
                    continue
                if not node.false:  # every fluent of its goal holds now
                    return Plan(goal, _extract(node), expansions, time.perf_counter() - t0)
                self.closed.add(node.goal)
                if node.h < best.h:
                    best = node
            if expansions >= self.config.max_expansions:  # max_expansions nodes expanded: no more
                stop = "node budget"
                break
            expansions += 1
            if time.perf_counter() > self.deadline or not self.expand(node):
                stop = "time budget"
                break
        if stop == "exhausted" and time.perf_counter() > self.deadline:
            stop = "time budget"  # generators cut at the deadline may have emptied the frontier
        raise self.failure(goal, best, stop, expansions)

    def push(self, node: SearchNode, resume: bool = False) -> None:
        # Keys rounded: float noise in cost sums must not break FIFO ties.
        heapq.heappush(self.open_heap, (round(node.g + node.h, 9), round(node.h, 9), next(self.counter), node, resume))

    def admit(self, node: SearchNode) -> bool:
        """Return False if ``node``'s goal is closed or inconsistent (it is then dropped)."""
        if node.goal in self.closed:
            return False
        if node.new:
            # Lazy successor evaluation: consistency is checked when a node is chosen.
            bad = inconsistency(node.goal, node.new, self.checker)
            if bad is not None:
                self.dead_ends[str(bad)] += 1
                self.closed.add(node.goal)
                return False
        # Its parent was consistent, and no new fluent contradicts another (with none, the goal is
        # a subset of the parent's): a subgoal handed down from this node is not checked again.
        node.goal.know("consistent")
        return True

    def expand(self, node: SearchNode) -> bool:
        """Push the successors of ``node`` for its next fluents; False if the deadline passed meanwhile.

        Partial expansion: the successors achieving one fluent (in rank
        order) are pushed, and if others remain the node goes back on the
        heap behind them with its own f and h, to generate the next fluent's
        successors only if the search returns to it. Nothing is lost
        (every successor is generated eventually), but a node with fifty
        false fluents no longer costs fifty fluents' worth of regressions
        when its first choice leads on.
        """
        if node.pending is None:
            # False fluents first (they must be achieved); true ones only to re-achieve, listed
            # when the false ones are done (most nodes never get there). Each part is put in
            # rank order on its own (the same order as sorting the whole goal).
            node.pending = self.in_rank_order(node.false)
        pending = node.pending
        while True:
            if not pending:
                if node.again:
                    return True
                node.again = True
                pending.extend(self.in_rank_order(f for f in node.goal.fluents if f.reachievable and f not in node.false))
                if not pending:
                    return True
            f = pending.pop()
            pushed = self.push_successors(node, f)
            if pushed is None:
                return False
            if pushed and (pending or (not node.again and any(f.reachievable for f in node.goal.fluents - node.false))):
                self.push(node, resume=True)
                return True

    def in_rank_order(self, fluents: Iterable[Fluent]) -> list[Fluent]:
        """``fluents`` in the domain's rank order, reversed (they are popped from the end).

        Canonical order first, then rank (a stable sort): a domain's rank may remember what it
        was asked first (the kitchen's parking direction per span), so the asking order must
        not depend on string hashing.
        """
        out = sorted(fluents, key=Fluent.sort_key)
        if self.rank is not None:
            out.sort(key=self.rank_of)
        out.reverse()
        return out

    def rank_of(self, f: Fluent) -> Any:
        r = self._ranks.get(f)
        if r is None:
            r = self._ranks[f] = (self.rank(f), f.sort_key())  # type: ignore[misc]
        return r

    def achievers(self, f: Fluent) -> tuple[Operator, ...]:
        ops = self._achievers.get(f)
        if ops is None:
            ops = self._achievers[f] = self.domain.achievers(f)
        return ops

    def push_successors(self, node: SearchNode, f: Fluent) -> int | None:
        """Push the successors of ``node`` that achieve ``f``; return how many (None: out of time).

        Those are the instances of ``f``'s achievers and, for a false ``f``,
        the instances achieving another false fluent of the goal whose
        declared side effects entail ``f`` (:meth:`credited`).
        """
        pushed = 0
        extra = self.penalty if self.is_true(f) else 0.0
        deadline = self.deadline  # read per candidate
        for op in self.achievers(f):
            for inst in op.instances(f, self.state, node.goal, self.levels.level(f, op), deadline):
                if time.perf_counter() > deadline:
                    return None
                pushed += self.push_child(node, inst, op.cost + extra)
        if self.side_effects and not extra:
            more = self.credited(node, f)
            if more is None:
                return None
            pushed += more
        return pushed

    def credited(self, node: SearchNode, f: Fluent) -> int | None:
        """Push the instances achieving another false fluent of ``node``'s goal whose side effects entail ``f``.

        A step that makes two goal fluents true (a Label that also dusts the
        book) is then a successor whichever of the two is expanded first: the
        search no longer depends on the goal order to find the shorter plan.
        Only operators that declare ``side_effects`` are asked, so a domain
        without them searches as before. Returns how many were pushed (None:
        out of time).
        """
        pushed = 0
        deadline = self.deadline
        others = [g for g in node.false if g != f and self.side_achievers(g)]
        for g in sorted(others, key=Fluent.sort_key):  # canonical order: pushes do not depend on hashing
            for op in self.side_achievers(g):
                for inst in op.instances(g, self.state, node.goal, self.levels.level(g, op), deadline):
                    if time.perf_counter() > deadline:
                        return None
                    if any(e.entails(f) for e in inst.effects()[1:]):
                        pushed += self.push_child(node, inst, op.cost)
        return pushed

    def side_achievers(self, g: Fluent) -> tuple[Operator, ...]:
        """The achievers of ``g`` that declare side effects (computed once per fluent)."""
        ops = self._side_achievers.get(g)
        if ops is None:
            ops = self._side_achievers[g] = tuple(op for op in self.achievers(g) if op.side_effects is not None)
        return ops

    def push_child(self, node: SearchNode, inst: OperatorInstance, cost: float) -> bool:
        """Push the successor of ``node`` through ``inst`` at ``cost``; False if it is a dead end or no better."""
        r = self.pre_image(node, inst)
        if r is None:
            return False
        pre, new = r
        g = node.g + cost
        if g >= self.best_g.get(pre, float("inf")):
            return False
        self.best_g[pre] = g
        child = SearchNode(pre, g, 0.0, node, inst, new)
        child.h = self.heuristic.h_child(child, node)
        self.push(child)
        return True

    def pre_image(self, node: SearchNode, inst: OperatorInstance) -> tuple[Goal, tuple[Fluent, ...]] | None:
        """The pre-image of ``node``'s goal under ``inst`` and its new fluents; None (counted) if it is a dead end."""
        learned: tuple[Fluent, ...] = ()
        if self.memory:
            if self.memory.blocks(inst):
                self.dead_ends["excluded after a failure"] += 1
                return None
            learned = self.memory.extra(inst)
        try:
            r = pre_image(node.goal, inst, canonical=True, extra=learned)
        except TypeError as e:  # hashing the new fluents: a precondition that is not hashable
            bad = unhashable_made(inst)
            if bad is None:
                raise
            raise bad from e
        if isinstance(r, Rejected):
            self.dead_ends[str(r)] += 1
            return None
        if r[0] in self.closed:
            self.dead_ends["pre-image already explored"] += 1
            return None
        if _dominates_ancestor(r[0], node):
            self.dead_ends["achieves nothing: pre-image as strong as an earlier goal"] += 1
            return None
        return r

    def failure(self, goal: Goal, best: SearchNode, stop: str, expansions: int) -> PlanningFailure:
        """The error of a search that stopped (``stop``) without a plan; ``best`` came closest."""
        unachieved = best.goal.false_in(self.state)
        common = self.dead_ends.most_common(3)
        why = "; ".join(f"{r} (x{n})" for r, n in common) if common else "no operator applies"
        return PlanningFailure(
            f"no plan for {_short(goal.false_in(self.state))} ({stop} after {expansions} expansions); "
            f"closest pre-image still needs {_short(unachieved)}; most common dead ends: {why}",
            unachieved=unachieved,
            reason=stop,
            expansions=expansions,
            dead_ends=common,
        )


def _entails_goal(a: Goal, b: Goal) -> bool:
    """Return True if every fluent of ``b`` is entailed by some fluent of ``a``.

    Search goals are simplified, so a fluent the two share cannot entail
    another fluent of ``b``: only ``a``'s own fluents need be tried.
    """
    missing = b.fluents - a.fluents
    if not missing:
        return True
    extra = a.fluents - b.fluents
    return all(any(g._entails(f) for g in extra) for f in missing)


def _dominates_ancestor(pre: Goal, node: SearchNode, depth: int = 4) -> bool:
    """Return True if ``pre`` entails the goal of ``node`` or of one of its close ancestors.

    Such a step sequence achieves nothing (a typical one: re-achieving a true
    ``In(o, r)`` by moving ``o`` from where it is to elsewhere in ``r``); A*
    finds it attractive because its pre-image holds now.
    """
    # The parent is skipped: a definitional step legitimately strengthens a
    # fluent (In -> ObjLoc). Two or more steps that end as strong as where they
    # began are dominated by planning for the earlier goal directly.
    n: SearchNode | None = node.parent
    for _ in range(depth):
        if n is None:
            return False
        if len(n.goal) <= len(pre) + 1 and _entails_goal(pre, n.goal):
            return True
        n = n.parent
    return False


def _short(fluents: tuple[Fluent, ...], n: int = 4) -> str:
    s = ", ".join(map(repr, fluents[:n]))
    return "{" + s + (", ..." if len(fluents) > n else "") + "}"


def _extract(node: SearchNode) -> tuple[Step, ...]:
    """Walk from the solution node (holds now) to the root: step 1 first."""
    steps = []
    while node.parent is not None:
        assert node.op is not None
        steps.append(Step(node.op, node.parent.goal, node.goal))
        node = node.parent
    return tuple(steps)
