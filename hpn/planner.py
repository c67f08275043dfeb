"""PLAN: A* search backwards from the goal over goals (the planner of HPN).

Nodes are goals; the successors of a goal are its pre-images under every
instance of every operator that achieves one of its fluents; a node is a
solution when all its fluents hold in the current state. The heuristic is the
number of fluents false now (``Fluent.violations``: a ``ClearX`` counts each
offending object), plus the re-achievement cost of true fluents that every
achiever of a false one makes false: by ``Operator.disturbs`` (abstract
instances), by a regression rule that rejects the fluent, or by a side effect
that contradicts it (rinsing a dish wets it: a dry dish still to rinse costs
its re-drying now, not when A* finds out). Ties on f go to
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
from dataclasses import dataclass, field
from typing import Any

from hpn.checks import check_int, check_real
from hpn.domain import Domain
from hpn.errors import HPNError, InconsistentGoal, InvalidConfig, InvalidDomain, PlanningFailure
from hpn.fluents.base import Fluent, Goal, as_goal, check_evaluable, fluent_fields
from hpn.hierarchy import Levels
from hpn.memory import Memory
from hpn.operators.base import REJECT, Bindings, Operator, OperatorInstance
from hpn.regression import Rejected, inconsistency, pre_image


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Budgets and weights of one PLAN call.

    Parameters
    ----------
    max_expansions:
        Node budget.
    max_seconds:
        Wall-clock budget (the search also stops when the space is exhausted).
    reachieve_penalty:
        Extra cost of achieving a fluent that already holds (only allowed for
        fluent kinds with ``reachievable = True``).
    """

    max_expansions: int = 4000
    max_seconds: float = 20.0
    reachieve_penalty: float = 1.0

    def __post_init__(self) -> None:
        check_int("PlannerConfig.max_expansions", self.max_expansions, 1)
        check_real("PlannerConfig.max_seconds", self.max_seconds, positive=True)
        check_real("PlannerConfig.reachieve_penalty", self.reachieve_penalty)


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


@dataclass(slots=True)
class _Node:
    goal: Goal
    g: float
    h: float
    parent: _Node | None
    op: OperatorInstance | None
    new: tuple[Fluent, ...] = ()  # fluents not yet checked for consistency
    pending: list[Fluent] | None = None  # fluents whose successors are not yet generated (reversed)
    base: float = 0.0  # sum of the violations of the goal's fluents (h without re-achievement charges)
    dooming: bool = False  # some false fluent's achievers all disturb: h needs the full computation
    again: bool = False  # the true (re-achievable) fluents have been added to ``pending``
    false: frozenset[Fluent] = frozenset()  # the goal's fluents false in the state (set with h)


def plan(
    state: Any,
    goal: Goal | Fluent | Iterable[Fluent],
    domain: Domain,
    levels: Levels = Levels(),
    config: PlannerConfig = PlannerConfig(),
    memory: Memory | None = None,
    evaluations: Evaluations | None = None,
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
    by more than one candidate.

    Raises :class:`~hpn.errors.InvalidProblem` for a malformed goal (or one
    the domain's ``validate_goal`` refuses, or whose fluents cannot be
    evaluated on ``state``) and :class:`~hpn.errors.InconsistentGoal` for a
    goal that can never hold.

    >>> from hpn.problems import kitchen_1d as problems
    >>> from hpn import plan
    >>> p = problems.make("wash", seed=0)
    >>> len(plan(p.state, p.goal, p.domain()).steps) > 0
    True
    """
    t0 = time.perf_counter()
    deadline = t0 + config.max_seconds
    goal = as_goal(goal)
    if not isinstance(domain, Domain):
        raise InvalidDomain(f"plan() needs a Domain, got {type(domain).__name__}")
    if not isinstance(levels, Levels):
        raise InvalidConfig(f"levels must be a Levels, got {type(levels).__name__}")
    if not isinstance(config, PlannerConfig):
        raise InvalidConfig(f"config must be a PlannerConfig, got {type(config).__name__}")
    if domain.validate_goal is not None:
        domain.call("validate_goal", goal, state)
    if evaluations is None:
        evaluations = Evaluations(state)
    elif not isinstance(evaluations, Evaluations) or evaluations.state is not state:
        raise InvalidConfig("evaluations must be an Evaluations made for this very state object")
    check_evaluable(goal, state, evaluations.holds)
    try:
        return _search(state, goal, domain, levels, config, memory, t0, deadline, evaluations)
    except TimeoutError as e:  # raised by the quadratic goal checks when the budget runs out
        raise PlanningFailure(f"no plan for {_short(goal.false_in(state))} (time budget ran out while {e})",
                              unachieved=goal.false_in(state), reason="time budget") from None


def _search(state: Any, goal: Goal, domain: Domain, levels: Levels, config: PlannerConfig,
            memory: Memory | None, t0: float, deadline: float, evaluations: Evaluations) -> Plan:
    """The A* search of :func:`plan`, on a validated goal."""
    pair = goal.contradiction(deadline)
    if pair is not None:
        raise InconsistentGoal(f"goal is contradictory: {pair[0]} contradicts {pair[1]}", pair)
    checker = domain.feasibility_test(state)
    if checker is not None:
        reason = checker(goal)
        if reason is not None:
            raise InconsistentGoal(f"goal cannot hold in this world: {reason}", tuple(goal))

    holds = evaluations.holds  # the goal's fluents were evaluated by check_evaluable
    viol = evaluations.violations

    def is_true(f: Fluent) -> bool:
        v = holds.get(f)
        if v is None:
            v = holds[f] = bool(_evaluate(f, "holds"))
        return v

    def violations(f: Fluent) -> int:
        v = viol.get(f)
        if v is None:
            v = viol[f] = _evaluate(f, "violations")
        return v

    def _evaluate(f: Fluent, method: str) -> Any:
        """``f.holds(state)`` or ``f.violations(state)``; a raise names the fluent (a user's fluent may)."""
        try:
            return getattr(f, method)(state)
        except HPNError:
            raise
        except Exception as e:
            raise InvalidDomain(f"{type(f).__name__}.{method} raised {type(e).__name__} on {f}: {e}") from e

    def h_of(node: _Node, false: frozenset[Fluent] | None = None,
             change: tuple[_Node, frozenset[Fluent], frozenset[Fluent]] | None = None) -> float:
        """Set ``node.base``, ``node.dooming`` and ``node.false``; return h (false fluents, plus what they doom).

        ``false``: the goal's false fluents, if known; ``change``: (parent, fluents
        gone, fluents added), if ``node`` is a successor of an expanded node.
        """
        goal = node.goal.fluents
        if false is None:
            false = frozenset(f for f in goal if not is_true(f))
        node.false = false
        total: float = 0
        dooming: list[Fluent] = []
        for f in false:
            total += violations(f)
            if may_doom(f):
                dooming.append(f)
        node.base, node.dooming = total, bool(dooming)
        if config.reachieve_penalty and dooming:
            # True fluents that every way of achieving a false one disturbs will have
            # to be re-achieved: count their penalty now, not when it is paid (otherwise
            # A* enumerates every subset of re-achievements before going on).
            bound = reach(dooming)
            if bound is None:
                candidates: Iterable[Fluent] = goal - false
            elif change is None:
                candidates = [f for f in goal - false if f.subject is None or f.subject in bound]
            else:  # only fluents about the subjects the achievers touch (or about none) can be doomed
                parent, gone, added = change
                near = set(parent.goal.index.subjects(bound))
                near.difference_update(gone)
                near.update(f for f in added if f.subject is None or f.subject in bound)
                candidates = near.difference(false)
            for f in candidates:
                if f.reachievable and any(_doomed(x, f) for x in dooming):
                    total += config.reachieve_penalty + _cheapest(f)
        return total

    reach_of: dict[Fluent, frozenset[Any] | None] = {}

    def reach(xs: list[Fluent]) -> frozenset[Any] | None:
        """The subjects of the fluents that achieving the ``xs`` may make false (None: any subject).

        Fluents with no subject are always candidates. An achiever bounds the
        set when the only fluents it can make false are those its regression
        rules reject and it declares ``touches``; a fluent is doomed only if
        every achiever makes it false, so the bounds of an ``x``'s achievers
        intersect, and the ``xs`` unite.
        """
        out: set[Any] = set()
        for x in xs:
            if x not in reach_of:
                bound: frozenset[Any] | None = None
                for op in achievers(x):
                    if (op.disturbs is not None and levels.level(x, op) < op.max_level) or op.side_effects is not None:
                        continue
                    t = op.touched(bindings_of(x), partial=True) if op.regressors else frozenset()
                    if t is not None:
                        bound = t if bound is None else bound & t
                reach_of[x] = bound
            b = reach_of[x]
            if b is None:
                return None
            out |= b
        return frozenset(out)

    def bindings_of(x: Fluent) -> Bindings:
        b = target_bindings.get(x)
        if b is None:
            b = target_bindings[x] = Bindings.of(**fluent_fields(x))
        return b

    def h_child(child: _Node, parent: _Node) -> float:
        """h of a successor from its parent's, visiting only the fluents that changed."""
        before, after = parent.goal.fluents, child.goal.fluents
        added, gone = after - before, before - after
        new_false = [f for f in added if not is_true(f)]
        false = parent.false - gone
        if new_false:
            false = false.union(new_false)
        if parent.dooming or any(may_doom(f) for f in new_false):
            return h_of(child, false, (parent, gone, added))
        child.false = false
        child.base = (parent.base - sum(violations(f) for f in gone.intersection(parent.false))
                      + sum(violations(f) for f in new_false))
        return child.base

    achievers_of: dict[Fluent, tuple[Operator, ...]] = {}

    def achievers(f: Fluent) -> tuple[Operator, ...]:
        ops = achievers_of.get(f)
        if ops is None:
            ops = achievers_of[f] = domain.achievers(f)
        return ops

    dooms: dict[Fluent, bool] = {}

    def may_doom(x: Fluent) -> bool:
        """Return True if every achiever of ``x`` may make other fluents false: it declares
        ``disturbs`` (and is abstract at its level), has regression rules, or has side effects."""
        v = dooms.get(x)
        if v is None:
            ops = achievers(x)
            v = dooms[x] = bool(ops) and all(
                (op.disturbs is not None and levels.level(x, op) < op.max_level)
                or bool(op.regressors) or op.side_effects is not None for op in ops)
        return v

    doomed: dict[tuple[Fluent, Fluent], bool] = {}
    target_bindings: dict[Fluent, Bindings] = {}

    def _cheapest(f: Fluent) -> float:
        return min((op.cost for op in achievers(f)), default=0.0)

    def _doomed(x: Fluent, f: Fluent) -> bool:
        """Return True if every achiever of ``x`` (at its level) makes ``f`` false."""
        key = (x, f)
        v = doomed.get(key)
        if v is None:
            b = bindings_of(x)
            v = doomed[key] = all(_makes_false(op, levels.level(x, op), b, f) for op in achievers(x))
        return v

    rank = domain.call("goal_order", state) if domain.goal_order is not None else None
    ranks: dict[Fluent, Any] = {}

    def rank_of(f: Fluent) -> Any:
        r = ranks.get(f)
        if r is None:
            r = ranks[f] = (rank(f), f.sort_key())  # type: ignore[misc]
        return r

    def expand(node: _Node) -> bool:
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
            # Canonical order first, then rank (a stable sort): a domain's rank may remember what it
            # was asked first (the kitchen's parking direction per span), so the asking order must
            # not depend on string hashing.
            false = sorted(node.false, key=Fluent.sort_key)
            if rank is not None:
                false.sort(key=rank_of)
            false.reverse()  # popped from the end
            node.pending = false
        pending = node.pending
        while True:
            if not pending:
                if node.again:
                    return True
                node.again = True
                pending.extend(f for f in node.goal.fluents if f.reachievable and f not in node.false)
                if not pending:
                    return True
                pending.sort(key=Fluent.sort_key)
                if rank is not None:
                    pending.sort(key=rank_of)
                pending.reverse()
            f = pending.pop()
            pushed = push_successors(node, f)
            if pushed is None:
                return False
            if pushed and (pending or (not node.again and any(f.reachievable for f in node.goal.fluents - node.false))):
                heapq.heappush(open_heap, (round(node.g + node.h, 9), round(node.h, 9), next(counter), node, True))
                return True

    def push_successors(node: _Node, f: Fluent) -> int | None:
        """Push the successors of ``node`` that achieve ``f``; return how many (None: out of time)."""
        pushed = 0
        true_now = is_true(f)
        for op in achievers(f):
            lvl = levels.level(f, op)
            extra = config.reachieve_penalty if true_now else 0.0
            for inst in op.instances(f, state, node.goal, lvl, deadline):
                if time.perf_counter() > deadline:
                    return None
                learned: tuple[Fluent, ...] = ()
                if memory:
                    if memory.blocks(inst):
                        dead_ends["excluded after a failure"] += 1
                        continue
                    learned = memory.extra(inst)
                r = pre_image(node.goal, inst, canonical=True, extra=learned)
                if isinstance(r, Rejected):
                    dead_ends[str(r)] += 1
                    continue
                pre, new = r
                if pre in closed:
                    dead_ends["pre-image already explored"] += 1
                    continue
                if _dominates_ancestor(pre, node):
                    dead_ends["achieves nothing: pre-image as strong as an earlier goal"] += 1
                    continue
                g = node.g + op.cost + extra
                if g >= best_g.get(pre, float("inf")):
                    continue
                best_g[pre] = g
                child = _Node(pre, g, 0.0, node, inst, new)
                child.h = h_child(child, node)
                # Keys rounded: float noise in cost sums must not break FIFO ties.
                heapq.heappush(open_heap, (round(g + child.h, 9), round(child.h, 9), next(counter), child, False))
                pushed += 1
        return pushed

    counter = itertools.count()
    # Regression keeps goals free of fluents entailed by others; start that way.
    root = _Node(goal.simplified(deadline), 0.0, 0, None, None)
    root.h = h_of(root)
    # Entries: (f, h, FIFO counter, node, resume); resume=True continues a partial expansion.
    open_heap: list[tuple[float, float, int, _Node, bool]] = [
        (round(root.h, 9), round(root.h, 9), next(counter), root, False)]
    best_g: dict[Goal, float] = {root.goal: 0.0}
    closed: set[Goal] = set()
    dead_ends: Counter[str] = Counter()
    best = root
    expansions = 0
    stop = "exhausted"
    while open_heap:
        *_, node, resume = heapq.heappop(open_heap)
        if not resume:  # a resumed node was checked when it was first chosen
            if node.goal in closed:
                continue
            if node.new:
                # Lazy successor evaluation: consistency is checked when a node is chosen.
                bad = inconsistency(node.goal, node.new, checker)
                if bad is not None:
                    dead_ends[str(bad)] += 1
                    closed.add(node.goal)
                    continue
            # Its parent was consistent, and no new fluent contradicts another (with none, the goal is
            # a subset of the parent's): a subgoal handed down from this node is not checked again.
            node.goal.know("consistent")
            if node.h == 0 and not node.false:
                return Plan(goal, _extract(node), expansions, time.perf_counter() - t0)
            closed.add(node.goal)
            if node.h < best.h:
                best = node
        expansions += 1
        if expansions >= config.max_expansions:
            stop = "node budget"
            break
        if time.perf_counter() > deadline or not expand(node):
            stop = "time budget"
            break
    if stop == "exhausted" and time.perf_counter() > deadline:
        stop = "time budget"  # generators cut at the deadline may have emptied the frontier
    unachieved = best.goal.false_in(state)
    top = goal.false_in(state)
    common = dead_ends.most_common(3)
    why = "; ".join(f"{r} (x{n})" for r, n in common) if common else "no operator applies"
    raise PlanningFailure(
        f"no plan for {_short(top)} ({stop} after {expansions} expansions); "
        f"closest pre-image still needs {_short(unachieved)}; most common dead ends: {why}",
        unachieved=unachieved,
        reason=stop,
        expansions=expansions,
        dead_ends=common,
    )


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


def _dominates_ancestor(pre: Goal, node: _Node, depth: int = 4) -> bool:
    """Return True if ``pre`` entails the goal of ``node`` or of one of its close ancestors.

    Such a step sequence achieves nothing (a typical one: re-achieving a true
    ``In(o, r)`` by moving ``o`` from where it is to elsewhere in ``r``); A*
    finds it attractive because its pre-image holds now.
    """
    # The parent is skipped: a definitional step legitimately strengthens a
    # fluent (In -> ObjLoc). Two or more steps that end as strong as where they
    # began are dominated by planning for the earlier goal directly.
    n: _Node | None = node.parent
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


def _extract(node: _Node) -> tuple[Step, ...]:
    """Walk from the solution node (holds now) to the root: step 1 first."""
    steps = []
    while node.parent is not None:
        assert node.op is not None
        steps.append(Step(node.op, node.parent.goal, node.goal))
        node = node.parent
    return tuple(steps)
