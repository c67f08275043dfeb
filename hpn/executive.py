"""HPN, in the now: plan abstractly, commit, refine the first step, execute, observe, go on.

The recursion of the ICRA 2011 paper runs here on an explicit stack of plan
frames (the recursion gets deep: one frame per refinement level of every
abstract step). Two things the 2011 pseudo-code leaves out are added:

* **Execution monitoring.** After every primitive the state is observed. In
  each frame the next step to run is the *last* one whose pre-image holds now
  (so steps whose subgoals already hold are skipped, and undone progress is
  redone); if no pre-image holds the state has left the plan's envelope and
  the frame is popped: its parent re-refines from the new state, popping up as
  far as needed; at the top the goal is replanned.
* **Failure recovery.** If a PLAN call fails (refining a step, or the top-level
  call), the subproblem is re-solved flat (the serializability fallback, with
  a small budget); if that fails
  too, the parent replans with the failed step's target at a more concrete
  level (replanning at the same levels would repeat the same failure).
  Failures are remembered (:mod:`hpn.memory`): a primitive the world keeps
  refusing has its binding excluded, a refinement that failed excludes its
  abstract instance, and the frame above replans without them; when nothing
  is left the run ends quoting the world's reason and naming the step.

A world's perception faults (``State.faults``, see :class:`~hpn.world.base.World`)
stop the run only when they concern the goal: a :class:`~hpn.world.base.Fault`
about objects the goal never mentions is planned around.

Budgets hold: the whole run stops at ``max_seconds`` (each PLAN call gets at
most the time left), ``max_plan_calls`` or ``max_primitive_steps``; a
primitive cannot be interrupted, so the run may overrun ``max_seconds`` by one
primitive's duration. A world
whose ``execute`` raises or returns something other than an
:class:`~hpn.world.commands.Outcome`, or whose ``observe`` raises or returns a
state the domain cannot read (see :class:`~hpn.world.base.World`), ends the
run with an :class:`~hpn.errors.ExecutionFault` that carries the partial result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

from hpn.checks import check_int, check_real
from hpn.domain import Domain
from hpn.errors import (
    ExecutionFault,
    HPNError,
    InconsistentGoal,
    InvalidConfig,
    InvalidDomain,
    InvalidProblem,
    PlanningFailure,
)
from hpn.fluents.base import Fluent, Goal, as_goal, check_evaluable
from hpn.fluents.base import truth as truth_of
from hpn.heuristic import CountFalse
from hpn.hierarchy import Levels, next_level
from hpn.intent import running
from hpn.memory import Failure, Memory
from hpn.operators.base import OperatorInstance
from hpn.plan_tree import PlanRecord, PlanTree
from hpn.planner import Evaluations, Plan, PlannerConfig, plan
from hpn.world.base import World, blocks_goal
from hpn.world.commands import Outcome


@dataclass(frozen=True, slots=True)
class HPNConfig:
    """Budgets and switches of an HPN run.

    Parameters
    ----------
    planner:
        Budgets of each PLAN call.
    fallback:
        Budgets of the flat re-solve run whenever a hierarchical PLAN call fails
        on its node budget or the space runs out (not on its time budget): after
        a failed refinement, and also when the top-level call fails, before the
        run gives up (one setting for both; the plan tree records the call as
        ``"fallback"``). Small by default (300 expansions): it rarely rescues.
    flat:
        Plan every operator at its most concrete level from the start (no
        hierarchy). Flat PLAN calls use :class:`~hpn.heuristic.CountFalse`
        unless ``planner.heuristic`` names a heuristic (:attr:`search`): the
        default's offender counts and re-achievement charges steer the
        hierarchy's short abstract plans well, but in one long flat search
        they cost about five times the expansions (cook(4, 1): 73756 against
        14471; see the README's flat figures).
    max_plan_calls:
        Bound on the PLAN calls of the whole run; exceeding it ends the run as unsolved.
    max_primitive_steps:
        Bound on the primitives the whole run sends to the world (refused ones
        included); exceeding it ends the run as unsolved.
    max_seconds:
        Wall-clock bound on the whole run's planning; each PLAN call gets at
        most what is left of it.
    max_attempts:
        How often one step may be started in one frame before the frame is
        replanned, and how often one ground primitive may fail before its
        binding is excluded (a first failure is retried: slips are transient).
    failure_tol:
        How far the numbers of two failed ground primitives (poses, in the
        kitchens: metres) may differ for them to count as the same failure
        (:mod:`hpn.memory`), and how close a candidate must be to an excluded
        binding to be excluded with it. 0 matches exactly.
    """

    planner: PlannerConfig = PlannerConfig()
    fallback: PlannerConfig = PlannerConfig(max_expansions=300, max_seconds=5.0)
    flat: bool = False
    max_plan_calls: int = 3000
    max_primitive_steps: int = 2000
    max_seconds: float = 600.0
    max_attempts: int = 2
    failure_tol: float = 0.01

    def __post_init__(self) -> None:
        for name in ("planner", "fallback"):
            if not isinstance(getattr(self, name), PlannerConfig):
                raise InvalidConfig(f"HPNConfig.{name} must be a PlannerConfig, got {getattr(self, name)!r}")
        if not isinstance(self.flat, bool):
            raise InvalidConfig(f"HPNConfig.flat must be a bool, got {self.flat!r}")
        check_int("HPNConfig.max_plan_calls", self.max_plan_calls, 1)
        check_int("HPNConfig.max_primitive_steps", self.max_primitive_steps, 0)
        check_int("HPNConfig.max_attempts", self.max_attempts, 1)
        check_real("HPNConfig.max_seconds", self.max_seconds, positive=True)
        check_real("HPNConfig.failure_tol", self.failure_tol, lo=0.0)

    @property
    def search(self) -> PlannerConfig:
        """The config of the run's PLAN calls: ``planner``, with flat mode's heuristic filled in.

        Only a flat run changes it; the serializability fallback of a
        hierarchical run keeps ``fallback`` as given, so hierarchical
        planning is untouched.
        """
        if self.flat and self.planner.heuristic is None:
            return replace(self.planner, heuristic=CountFalse)
        return self.planner


@dataclass
class _Frame:
    goal: Goal
    levels: Levels
    plan: Plan
    record: int
    depth: int
    parent_step: int | None
    attempts: dict[int, int] = field(default_factory=dict)


@dataclass
class HPNResult:
    """What an HPN run did: solved or not, the final observed state, and its effort."""

    solved: bool
    goal: Goal
    state: Any
    tree: PlanTree
    primitive_steps: int
    failure: str = ""
    unachieved: tuple[Fluent, ...] = ()

    @property
    def failures(self) -> tuple[Failure, ...]:
        """Every failure HPN learned from, in order (also shown in the plan tree)."""
        return tuple(self.tree.failures)

    @property
    def plan_calls(self) -> int:
        return len(self.tree)

    @property
    def longest_plan(self) -> int:
        return max((len(r.steps) for r in self.tree.records if r.ok), default=0)

    @property
    def expansions(self) -> int:
        return sum(r.expansions for r in self.tree.records)

    @property
    def plan_seconds(self) -> float:
        return sum(r.seconds for r in self.tree.records)

    @property
    def replans(self) -> int:
        return sum(1 for r in self.tree.records if r.kind == "replan")

    @property
    def timed_out(self) -> int:
        """PLAN calls cut by their time budget. Where there are any, what the run did depends on the
        machine's speed (a faster one might have found those plans): node budgets alone are deterministic."""
        return sum(1 for r in self.tree.records if r.stop == "time budget")


def _levels_summary(levels: Levels) -> tuple[tuple[str, int], ...]:
    return tuple(sorted((repr(f), n) for f, n in levels.table))


def hpn(world: World, goal: Goal | Fluent, domain: Domain, config: HPNConfig = HPNConfig()) -> HPNResult:
    """Achieve ``goal`` in ``world`` by Hierarchical Planning in the Now.

    Raises :class:`~hpn.errors.InvalidProblem` (or its subclass
    :class:`~hpn.errors.InconsistentGoal`) for goals that name unknown things
    or can never hold, and :class:`~hpn.errors.ExecutionFault` when the world
    breaks its protocol (``execute`` raises, or returns something other than
    an ``Outcome``; ``observe`` raises, or returns None, a state of another
    type than its first, or one the domain cannot read); the fault's
    ``result`` is the partial :class:`HPNResult` (plan tree, primitives run,
    last observed state; ``unachieved`` is the whole goal when that state
    cannot be read). A user callback that raises is an
    :class:`~hpn.errors.InvalidDomain` naming the part. Any other failure is
    returned as an unsolved result whose ``failure`` says why, quoting the
    world's last refusal, and ``unachieved`` which fluents.

    >>> from hpn.problems import kitchen_1d as problems
    >>> from hpn.world.kitchen_1d.kinematic import KinematicWorld
    >>> from hpn import hpn
    >>> p = problems.make("wash", seed=0)
    >>> r = hpn(KinematicWorld(p.state), p.goal, p.domain())
    >>> r.solved, p.goal.holds(r.state)
    (True, True)
    """
    goal = as_goal(goal)
    if not isinstance(domain, Domain):
        raise InvalidDomain(f"hpn() needs a Domain, got {type(domain).__name__}")
    if not isinstance(config, HPNConfig):
        raise InvalidConfig(f"config must be an HPNConfig, got {type(config).__name__}")
    for method in ("observe", "execute"):
        if not callable(getattr(world, method, None)):
            raise InvalidProblem(f"the world ({type(world).__name__}) has no {method}() method")
    with running(goal):  # generators may read the run's goal (hpn.intent)
        return _Executive(world, goal, domain, config).run()


class _Executive:
    """One HPN run: the plan stack, the failure memory, and the budgets."""

    def __init__(self, world: World, goal: Goal, domain: Domain, config: HPNConfig) -> None:
        self.world, self.goal, self.domain, self.config = world, goal, domain, config
        self.deadline = time.perf_counter() + config.max_seconds
        self.tree = PlanTree()
        self.memory = Memory(failures=self.tree.failures, tol=config.failure_tol)
        self.stack: list[_Frame] = []
        self.steps_run = 0
        self.state: Any = None
        self._state_type: type | None = None  # the first observation's: every later one must match
        self.state = self._observed("at the start")
        self._state_type = type(self.state)
        self._out_of_time = ""  # set if validating the start ran out of the run's time
        self._values = Evaluations(self.state)  # fluent values on self.state (new on observing)
        self._read_first_state()
        # The objects the goal mentions: a fault about any other object is planned around.
        self.needed: frozenset[str] = frozenset().union(*(f.objects() for f in goal))
        # Per goal, the fluent found false last time: usually still false, so a monitored
        # pre-image that does not hold is usually answered by one lookup (a watched literal).
        self._witness: dict[Goal, Fluent] = {}
        # Worlds that record frames may take a label for what is running (optional).
        self.annotate = getattr(world, "annotate", None)

    def observe(self) -> None:
        """Read the world's state after a primitive (a world may reuse and mutate its state object:
        forget all values), and check that the domain can still read it."""
        when = f"after primitive {self.steps_run}"
        self.state = self._observed(when)
        self._values = Evaluations(self.state)
        # The goal's fluents read the first observation; one that cannot read this one (of the same
        # type) was handed a state missing parts it had: the world's fault, not the domain's.
        truth = self._values.holds
        f: Fluent | None = None
        try:
            for f in self.goal:
                truth[f] = truth_of(f, self.state)
        except _UNREADABLE as e:
            raise self.fault(f"{self._world_returned(when)}, which the domain cannot read: goal fluent {f} "
                             f"raised {type(e).__name__}: {e} (it read the first observation)") from e
        except HPNError:
            raise
        except Exception as e:
            raise _holds_raised(f, e) from e

    def _observed(self, when: str) -> Any:
        """``world.observe()``; a raise, None, or a state of another type than the first is a fault."""
        try:
            state = self.world.observe()
        except Exception as e:
            raise self.fault(f"{type(self.world).__name__}.observe() raised {type(e).__name__} {when}: {e}") from e
        if state is None:
            self.state = None
            raise self.fault(f"{type(self.world).__name__}.observe() returned None {when}; "
                             "a World must return its state")
        if self._state_type is not None and type(state) is not self._state_type:
            self.state = state
            raise self.fault(f"{self._world_returned(when)}, but its first observation was a "
                             f"{_qualified(self._state_type)}: a World must observe one type of state")
        return state

    def _world_returned(self, when: str) -> str:
        return (f"{type(self.world).__name__}.observe() returned a {_qualified(type(self.state))} {when} "
                f"({_clip(repr(self.state))})")

    def _read_first_state(self) -> None:
        """Refuse bad goals before any work; a first state the domain cannot read is the world's fault.

        An attribute or type error while ``validate_goal`` and the goal's
        fluents read the state means it has another shape than the one they
        read (a dict for the kitchen, the other kitchen's ``State``): an
        :class:`ExecutionFault` naming the world and what it returned, not an
        ``InvalidDomain`` blaming the domain. A ``KeyError`` keeps its old
        meaning here (the goal names a key the state lacks: an
        :class:`InvalidProblem`, or a broken ``validate_goal``): on the first
        state nothing tells it from a world that lost the key. After a
        primitive it does: the goal's fluents read the first state (see
        :meth:`observe`).
        """
        try:
            # The state once per run (later observations come from the world); both against the run's clock.
            self.domain.validate("validate_state", self.state, deadline=self.deadline)
            self.domain.validate("validate_goal", self.goal, self.state, deadline=self.deadline)
            check_evaluable(self.goal, self.state, self._values.holds)
        except TimeoutError as e:
            self._out_of_time = f"time budget ({self.config.max_seconds:g} s) exhausted while {e}"
        except (InvalidDomain, InvalidProblem) as e:
            # Only the wrappers of a raise (domain.call, check_evaluable); a subclass (InconsistentGoal)
            # is the domain's own verdict.
            cause = e.__cause__
            if not isinstance(cause, (AttributeError, TypeError)) or type(e) not in (InvalidDomain, InvalidProblem):
                raise
            raise self.fault(f"{self._world_returned('at the start')}, which the domain cannot read: {e} "
                             "(the state has another shape than the domain reads)") from cause

    def holds(self, goal: Goal) -> bool:
        """Evaluate ``goal`` on the observed state, each fluent once per observation.

        Monitoring tests the pre-image of every step of every open frame after
        each primitive; the frames share most of their fluents.
        """
        truth = self._values.holds
        f = self._witness.get(goal)
        try:  # one handler around both loops: free unless a user's holds() raises
            if f is not None:
                v = truth.get(f)
                if v is None:
                    v = truth[f] = truth_of(f, self.state)
                if not v:
                    return False
            for f in goal.fluents:  # any order: the answer is the same, and no sorting is needed
                v = truth.get(f)
                if v is None:
                    v = truth[f] = truth_of(f, self.state)
                if not v:
                    self._witness[goal] = f
                    return False
        except HPNError:
            raise
        except Exception as e:
            raise _holds_raised(f, e) from e
        return True

    def false_in(self, goal: Goal) -> tuple[Fluent, ...]:
        """``goal.false_in(state)`` from the observation's values; a raising holds() is named."""
        truth = self._values.holds
        out: list[Fluent] = []
        f: Fluent | None = None
        try:
            for f in goal:
                v = truth.get(f)
                if v is None:
                    v = truth[f] = truth_of(f, self.state)
                if not v:
                    out.append(f)
        except HPNError:
            raise
        except Exception as e:
            raise _holds_raised(f, e) from e
        return tuple(out)

    # ------------------------------------------------------------ results
    def result(self, solved: bool, msg: str = "") -> HPNResult:
        failures = self.memory.failures
        world = next((f for f in reversed(failures) if f.kind == "primitive"), None)
        if msg and world is not None:
            msg += f"; the world last refused {world.instance} (step {world.step + 1} of plan {world.plan}): {world.reason}"
        if msg and failures and failures[-1] is not world:
            msg += f"; last failure: {failures[-1]}"
        faults = tuple(map(str, getattr(self.state, "faults", None) or ()))
        if msg and not solved and faults and not msg.startswith("the world reports a fault"):
            msg += "; the world reports faults it planned around: " + "; ".join(faults)
        unachieved = () if solved else self._unachieved()
        return HPNResult(solved, self.goal, self.state, self.tree, self.steps_run, msg, unachieved)

    def _unachieved(self) -> tuple[Fluent, ...]:
        """The goal fluents false in the last observed state (all of them if it cannot be read)."""
        try:
            return self.goal.false_in(self.state)
        except Exception:  # noqa: BLE001 - a state the domain cannot read: the fault says so already
            return tuple(self.goal)

    def run(self) -> HPNResult:
        try:
            return self._run()
        except HPNError as e:
            if e.result is None:
                e.result = self.result(False, f"{type(e).__name__}: {e}")
            raise

    def _run(self) -> HPNResult:
        if self._out_of_time:
            return self.result(False, self._out_of_time)
        if (why := _faults(self.state, self.needed)) is not None:
            return self.result(False, why)
        cfg = self.config
        left_envelope = ""  # set when a frame was popped: the parent's next refinement is a replan
        err = self.open_frame(self.goal, Levels(flat=cfg.flat), None, None, "plan")
        if err is not None:
            return self.result(False, str(err))
        stack = self.stack
        while stack:
            if len(self.tree) > cfg.max_plan_calls:
                return self.result(False, f"plan-call budget ({cfg.max_plan_calls}) exhausted")
            if self.steps_run >= cfg.max_primitive_steps:
                return self.result(False, f"primitive-step budget ({cfg.max_primitive_steps}) exhausted")
            if time.perf_counter() > self.deadline:
                return self.result(False, f"time budget ({cfg.max_seconds:g} s) exhausted")
            frame = stack[-1]
            if self.holds(frame.goal):
                stack.pop()
                continue
            steps = frame.plan.steps
            j = next((i for i in range(len(steps) - 1, -1, -1) if self.holds(steps[i].pre_image)), None)
            k = len(stack) - 1
            if j is None:
                if k > 0:
                    stack.pop()  # left the envelope: the parent re-refines its step from the new state
                    left_envelope = (f"the state left the envelope of plan {frame.record} "
                                     f"after primitive {self.steps_run}")
                    continue
                err = self.replan(k, None)
            elif frame.attempts.get(j, 0) >= cfg.max_attempts:
                step = steps[j]
                if step.op.is_concrete:
                    # A concrete step keeps being chosen and its subgoal stays false: it does not work.
                    pending = self.false_in(step.goal)
                    self.learn(frame, j, f"started {frame.attempts[j]} times, its subgoal still needs "
                                         f"{_short(pending)}", exclude=True, kind="no progress")
                    err = self.replan(k, None)
                else:
                    err = self.replan(k, j)  # refined repeatedly without progress: one level more concrete
            else:
                frame.attempts[j] = frame.attempts.get(j, 0) + 1
                step = steps[j]
                err = None
                if step.op.is_primitive:
                    if self.execute(frame, j):
                        err = self.replan(len(stack) - 1, None)
                    left_envelope = ""
                elif not step.op.is_concrete:
                    kind = "replan" if left_envelope else "plan"
                    err = self.open_frame(step.goal, next_level(frame.levels, step.op), frame, j, kind, left_envelope)
                    left_envelope = ""
                    if err is not None and time.perf_counter() < self.deadline:  # out of time is no lesson
                        self.learn(frame, j, f"its refinement failed: {err.reason}", exclude=True, kind="refinement")
                        err = self.replan(len(stack) - 1, j)
                # A concrete definitional step does nothing: its subgoal is checked next round.
            if err is not None:
                return self.result(False, str(err))
            if (why := _faults(self.state, self.needed)) is not None:
                return self.result(False, why)
        if not self.holds(self.goal):
            return self.result(False, "HPN finished its plans but the goal does not hold")
        return self.result(True)

    # ------------------------------------------------------------ execution
    def execute(self, frame: _Frame, j: int) -> bool:
        """Run primitive step ``j`` of ``frame``, observe; return True if the frame must be replanned."""
        step = frame.plan.steps[j]
        if self.annotate is not None:
            pending = self.false_in(step.goal) or tuple(step.goal)
            self.annotate(f"{step.op!r}  [plan {frame.record}, step {j + 1}/{len(frame.plan.steps)}, "
                          f"depth {frame.depth}]\nsubgoal: {', '.join(map(repr, pending[:3]))}"
                          f"{' ...' if len(pending) > 3 else ''}")
        try:
            command = step.op.primitive()
        except HPNError:
            raise
        except Exception as e:
            raise self.fault(f"the primitive of {step.op!r} raised {type(e).__name__}: {e}") from e
        before = _trace_length(self.world)
        try:
            outcome = self.world.execute(command)
        except Exception as e:
            self.steps_run += 1
            try:
                self.observe()
            except ExecutionFault:
                pass  # the raise of execute() is the fault to report; the result keeps what observe() gave
            raise self.fault(f"world.execute({command!r}) raised {type(e).__name__}: {e}") from e
        self.steps_run += 1
        self.observe()
        if not isinstance(outcome, Outcome):
            raise self.fault(f"world.execute({command!r}) returned {outcome!r}; a World must return an Outcome")
        disturbed = _disturbed(self.world, before)
        if disturbed:
            self.world_changed()
        if outcome.ok and self._values.is_true(step.op.target):
            return False
        reason = (f"refused by the world: {outcome.fault}" + (f" ({outcome.detail})" if outcome.detail else "")
                  if not outcome.ok else f"ran, but {step.op.target} is false afterwards")
        return self.learn(frame, j, reason, outcome=outcome, disturbed=disturbed)

    def world_changed(self) -> None:
        """A disturbance moved things after a primitive: forget what counted towards giving up on a step.

        The failure counts of the memory (:meth:`Memory.world_changed`) and how
        often each open frame started each step: a step started again because
        a shove undid it is not a step that makes no progress.
        """
        self.memory.world_changed()
        for frame in self.stack:
            frame.attempts.clear()

    def fault(self, msg: str) -> ExecutionFault:
        e = ExecutionFault(msg)
        e.result = self.result(False, msg)
        return e

    def learn(self, frame: _Frame, j: int, reason: str, *, outcome: Outcome | None = None,
              exclude: bool = False, kind: str = "primitive", disturbed: tuple[str, ...] = ()) -> bool:
        """Record the failure of step ``j`` of ``frame``; return True if the frame must be replanned.

        ``disturbed`` names what a disturbance moved right after the primitive: the failure is not counted.
        """
        inst = frame.plan.steps[j].op
        if exclude:
            learned = (self.memory.refinement_failed(inst) if not inst.is_concrete
                       else self.memory.exclude(inst))
            again = True
        else:
            explained: tuple[Fluent, ...] = ()
            if outcome is not None and self.domain.explain is not None:
                explained = _explained(self.domain, inst, outcome, self.state)
            why = (outcome.fault if outcome is not None and not outcome.ok else "no effect")
            learned, again = self.memory.primitive_failed(inst, self.config.max_attempts, explained, why, disturbed)
        self.memory.failures.append(Failure(frame.record, j, repr(inst), reason, self.steps_run, learned, kind))
        return again

    # ------------------------------------------------------------ planning
    def call_plan(self, g: Goal, levels: Levels, parent: int | None, parent_step: int | None,
                  depth: int, kind: str, cfg: PlannerConfig, why: str) -> Plan | PlanningFailure:
        t0 = time.perf_counter()
        left = self.deadline - t0
        summary = _levels_summary(levels)
        if left <= 0:
            e = PlanningFailure(f"no time left in the run's budget ({self.config.max_seconds:g} s)",
                                unachieved=self.false_in(g), reason="time budget")
            self.tree.add(PlanRecord(len(self.tree), parent, parent_step, depth, kind, g, summary,
                                     (), 0, 0.0, False, str(e), e.reason))
            return e
        if left < cfg.max_seconds:
            cfg = replace(cfg, max_seconds=left)
        # Evaluated here, as plan() would: there a raising holds() is a goal that cannot be
        # evaluated (InvalidProblem); mid-run, on a subgoal the domain made, it is the domain's.
        self.false_in(g)
        try:
            try:
                p = plan(self.state, g, self.domain, levels, cfg, self.memory, self._values, check_state=False)
            except InconsistentGoal as bad:
                if parent is None and not self.tree.records:
                    raise  # the user's goal itself: refused before any work
                # A subgoal (or the goal, after the world moved on) that can no longer hold is a
                # failed PLAN call like any other: the frame above replans.
                raise PlanningFailure(str(bad), unachieved=self.false_in(g), reason="inconsistent") from bad
        except PlanningFailure as e:
            self.tree.add(PlanRecord(len(self.tree), parent, parent_step, depth, kind, g, summary,
                                     (), e.expansions, time.perf_counter() - t0, False, str(e), e.reason))
            return e
        self.tree.add(PlanRecord(len(self.tree), parent, parent_step, depth, kind, g, summary,
                                 tuple(repr(s.op) for s in p.steps), p.expansions, p.seconds, True, why))
        return p

    def open_frame(self, g: Goal, levels: Levels, parent: _Frame | None, parent_step: int | None,
                   kind: str, why: str = "") -> PlanningFailure | None:
        """PLAN for ``g`` and push the frame; on failure try the flat fallback.

        ``why`` says why this call is a replan (recorded in the plan tree).
        """
        depth = 0 if parent is None else parent.depth + 1
        pid = None if parent is None else parent.record
        p = self.call_plan(g, levels, pid, parent_step, depth, kind, self.config.search, why)
        if isinstance(p, PlanningFailure) and not levels.flat and p.reason != "time budget":
            flat = Levels(flat=True)
            q = self.call_plan(g, flat, pid, parent_step, depth, "fallback", self.config.fallback,
                               f"{'refining' if parent is not None else 'top-level planning'} at levels failed: "
                               f"{p.reason}")
            if not isinstance(q, PlanningFailure):
                p, levels = q, flat
        if isinstance(p, PlanningFailure):
            return p
        self.stack.append(_Frame(g, levels, p, len(self.tree) - 1, depth, parent_step))
        return None

    def replan(self, k: int, raise_step: int | None) -> PlanningFailure | None:
        """Replace frame ``k`` by a new PLAN call (raising one step's level); pop up on failure.

        A frame that cannot be replanned means the step of its parent that it
        refines failed: that abstract instance is excluded at its level and the
        parent replans with the step's target one level more concrete.
        """
        stack = self.stack
        while True:
            frame = stack[k]
            del stack[k:]
            parent = stack[k - 1] if k > 0 else None
            levels = frame.levels
            why = f"plan {frame.record} could not go on"
            if raise_step is not None and not levels.flat:
                op = frame.plan.steps[raise_step].op
                if not op.is_concrete:
                    levels = next_level(levels, op)
                    why += f" (step {raise_step + 1} failed; its target is now planned at level {op.level + 1})"
            if self.memory.failures and self.memory.failures[-1].plan == frame.record:
                why += f" (after: {self.memory.failures[-1].reason} -> {self.memory.failures[-1].learned})"
            err = self.open_frame(frame.goal, levels, parent, frame.parent_step, "replan", why)
            if err is None:
                return None
            if parent is None or frame.parent_step is None or time.perf_counter() > self.deadline:
                return err
            self.learn(parent, frame.parent_step, f"its refinement could not be replanned: {err.reason}",
                       exclude=True, kind="refinement")
            k, raise_step = k - 1, frame.parent_step


#: What reading a state of the wrong shape raises (a missing attribute, key or method).
_UNREADABLE = (AttributeError, KeyError, TypeError)


def _qualified(t: type) -> str:
    """``module.Name``: both kitchens call their state ``State``."""
    return f"{t.__module__}.{t.__qualname__}"


def _clip(text: str, n: int = 80) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _holds_raised(f: Fluent | None, e: Exception) -> InvalidDomain:
    """The error for a fluent's holds() that raised while the executive monitored the run."""
    return InvalidDomain(f"{type(f).__name__}.holds raised {type(e).__name__} on {f}: {e}")


def _faults(state: Any, needed: frozenset[str]) -> str | None:
    """Why the observed state can no longer satisfy the goal (``State.faults``), or None.

    A fault concerning only objects the goal does not mention (``needed``), or
    leaving them usable, is planned around, not a reason to stop (see
    :class:`~hpn.world.base.World`).
    """
    faults = getattr(state, "faults", ())
    if not faults:
        return None
    fatal = [f for f in faults if blocks_goal(f, needed)]
    if not fatal:
        return None
    return "the world reports a fault, so the goal cannot hold: " + "; ".join(map(str, faults))


def _trace_length(world: World) -> int | None:
    """How many entries the world's ``trace`` has (None: it keeps no list trace)."""
    trace = getattr(world, "trace", None)
    return len(trace) if isinstance(trace, list) else None


def _disturbed(world: World, before: int | None) -> tuple[str, ...]:
    """What a disturbance moved right after the primitive just run, as the world reports it (empty: nothing).

    A world reports it in the entry its ``execute`` appended to ``trace``:
    ``entry.disturbed``, the names of what was moved (the kitchens: boxes,
    and ``"robot"``) or a bool; a :class:`~hpn.world.generic.FunctionWorld`
    lists the step in ``disturbances``. A world that says nothing is never
    disturbed.
    """
    trace = getattr(world, "trace", None)
    if before is None or not isinstance(trace, list) or len(trace) <= before:
        return ()
    moved = getattr(trace[-1], "disturbed", None)
    if moved is None:
        steps = getattr(world, "disturbances", None)
        moved = isinstance(steps, list) and bool(steps) and steps[-1] == len(trace)
    if isinstance(moved, bool):
        return ("the world",) if moved else ()
    if isinstance(moved, str):
        return (moved,)
    try:
        return tuple(sorted(map(str, moved)))
    except TypeError:  # not a collection: the world says something, so something moved
        return ("the world",) if moved else ()


def _explained(domain: Domain, inst: OperatorInstance, outcome: Outcome, state: Any) -> tuple[Fluent, ...]:
    """The fluents ``domain.explain`` says a refused instance needs (validated)."""
    assert domain.explain is not None
    made = domain.call("explain", inst, outcome, state)
    if made is None:
        return ()
    out = (made,) if isinstance(made, Fluent) else tuple(made) if isinstance(made, (list, tuple, set, frozenset)) else None
    if out is None or not all(isinstance(f, Fluent) for f in out):
        raise InvalidDomain(f"domain {domain.name!r}: explain() returned {made!r}; "
                            "expected None, a Fluent or a collection of Fluents")
    return tuple(sorted(out, key=Fluent.sort_key))


def _short(fluents: tuple[Fluent, ...], n: int = 3) -> str:
    return "{" + ", ".join(map(repr, fluents[:n])) + (", ..." if len(fluents) > n else "") + "}"
