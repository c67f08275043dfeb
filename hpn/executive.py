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
* **Failure recovery.** If refining a step fails, the subproblem is re-solved
  flat (the serializability fallback, with a small budget); if that fails
  too, the parent replans with the failed step's target at a more concrete
  level (replanning at the same levels would repeat the same failure).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from hpn.domain import Domain
from hpn.errors import PlanningFailure
from hpn.fluents.base import Fluent, Goal
from hpn.hierarchy import Levels, next_level
from hpn.plan_tree import PlanRecord, PlanTree
from hpn.planner import Plan, PlannerConfig, plan
from hpn.world.base import World


@dataclass(frozen=True, slots=True)
class HPNConfig:
    """Budgets and switches of an HPN run.

    Parameters
    ----------
    planner:
        Budgets of each PLAN call.
    fallback:
        Budgets of the flat re-solve after a failed refinement (small: it rarely rescues).
    flat:
        Plan every operator at its most concrete level from the start (no hierarchy).
    max_plan_calls, max_primitive_steps:
        Bounds on the whole run; exceeding one ends it as unsolved.
    max_attempts:
        How often one step may be started in one frame before the frame is replanned.
    """

    planner: PlannerConfig = PlannerConfig()
    fallback: PlannerConfig = PlannerConfig(max_expansions=300, max_seconds=5.0)
    flat: bool = False
    max_plan_calls: int = 3000
    max_primitive_steps: int = 2000
    max_attempts: int = 2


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


def _levels_summary(levels: Levels) -> tuple[tuple[str, int], ...]:
    return tuple(sorted((repr(f), n) for f, n in levels.table))


def hpn(world: World, goal: Goal, domain: Domain, config: HPNConfig = HPNConfig()) -> HPNResult:
    """Achieve ``goal`` in ``world`` by Hierarchical Planning in the Now.

    Raises :class:`~hpn.errors.InvalidProblem` (or its subclass
    :class:`~hpn.errors.InconsistentGoal`) for goals that name unknown things
    or can never hold; any other failure is returned as an unsolved result
    whose ``failure`` says why and ``unachieved`` which fluents.

    >>> from hpn import problems, KinematicKitchen, hpn
    >>> p = problems.make("wash", seed=0)
    >>> r = hpn(KinematicKitchen(p.state), p.goal, p.domain())
    >>> r.solved, p.goal.holds(r.state)
    (True, True)
    """
    state = world.observe()
    if domain.validate_goal is not None:
        domain.validate_goal(goal, state)
    tree = PlanTree()
    steps_run = 0
    root_levels = Levels(flat=config.flat)
    stack: list[_Frame] = []

    def call_plan(g: Goal, levels: Levels, parent: int | None, parent_step: int | None,
                  depth: int, kind: str, cfg: PlannerConfig, why: str) -> Plan | PlanningFailure:
        t0 = time.perf_counter()
        try:
            p = plan(state, g, domain, levels, cfg)
        except PlanningFailure as e:
            tree.add(PlanRecord(len(tree), parent, parent_step, depth, kind, g, _levels_summary(levels),
                                (), e.expansions, time.perf_counter() - t0, False, str(e)))
            return e
        tree.add(PlanRecord(len(tree), parent, parent_step, depth, kind, g, _levels_summary(levels),
                            tuple(repr(s.op) for s in p.steps), p.expansions, p.seconds, True, why))
        return p

    def open_frame(g: Goal, levels: Levels, parent: _Frame | None, parent_step: int | None,
                   kind: str, why: str = "") -> PlanningFailure | None:
        """PLAN for ``g`` and push the frame; on failure try the flat fallback.

        ``why`` says why this call is a replan (recorded in the plan tree).
        """
        depth = 0 if parent is None else parent.depth + 1
        pid = None if parent is None else parent.record
        p = call_plan(g, levels, pid, parent_step, depth, kind, config.planner, why)
        if isinstance(p, PlanningFailure) and not levels.flat:
            flat = Levels(flat=True)
            q = call_plan(g, flat, pid, parent_step, depth, "fallback", config.fallback,
                          f"refining at levels failed: {p.reason}")
            if not isinstance(q, PlanningFailure):
                p, levels = q, flat
        if isinstance(p, PlanningFailure):
            return p
        stack.append(_Frame(g, levels, p, len(tree) - 1, depth, parent_step))
        return None

    def fail(msg: str, g: Goal) -> HPNResult:
        return HPNResult(False, goal, state, tree, steps_run, msg, g.false_in(state))

    def replan(k: int, raise_step: int | None) -> PlanningFailure | None:
        """Replace frame ``k`` by a new PLAN call (raising one step's level); pop up on failure."""
        while True:
            frame = stack[k]
            del stack[k:]
            parent = stack[k - 1] if k > 0 else None
            levels = frame.levels
            if raise_step is not None and not levels.flat:
                op = frame.plan.steps[raise_step].op
                levels = next_level(levels, op)
            why = f"plan {frame.record} could not go on" + (
                f" (step {raise_step + 1} failed; its target is now planned one level more concretely)"
                if raise_step is not None else "")
            err = open_frame(frame.goal, levels, parent, frame.parent_step, "replan", why)
            if err is None:
                return None
            if k == 0:
                return err
            k, raise_step = k - 1, frame.parent_step

    # Worlds that record frames may take a label for what is running (optional).
    annotate = getattr(world, "annotate", None)
    left_envelope = ""  # set when a frame was popped: the parent's next refinement is a replan
    err = open_frame(goal, root_levels, None, None, "plan")
    if err is not None:
        return fail(str(err), goal)

    while stack:
        if len(tree) > config.max_plan_calls:
            return fail(f"plan-call budget ({config.max_plan_calls}) exhausted", goal)
        if steps_run >= config.max_primitive_steps:
            return fail(f"primitive-step budget ({config.max_primitive_steps}) exhausted", goal)
        frame = stack[-1]
        if frame.goal.holds(state):
            stack.pop()
            continue
        steps = frame.plan.steps
        j = next((i for i in range(len(steps) - 1, -1, -1) if steps[i].pre_image.holds(state)), None)
        if j is None or frame.attempts.get(j, 0) >= config.max_attempts:
            # Left the envelope (or a step keeps failing): re-refine one level up.
            k = len(stack) - 1
            if j is None and k > 0:
                stack.pop()  # the parent re-refines its step from the new state
                left_envelope = f"the state left the envelope of plan {frame.record} after primitive {steps_run}"
                continue
            err = replan(k, j)
            if err is not None:
                return fail(str(err), goal)
            continue
        frame.attempts[j] = frame.attempts.get(j, 0) + 1
        step = steps[j]
        if step.op.is_primitive:
            if annotate is not None:
                pending = step.goal.false_in(state) or tuple(step.goal)
                annotate(f"{step.op!r}  [plan {frame.record}, step {j + 1}/{len(steps)}, depth {frame.depth}]\n"
                         f"subgoal: {', '.join(map(repr, pending[:3]))}{' ...' if len(pending) > 3 else ''}")
            world.execute(step.op.primitive())
            steps_run += 1
            state = world.observe()
            left_envelope = ""
        elif not step.op.is_concrete:
            kind = "replan" if left_envelope else "plan"
            err = open_frame(step.goal, next_level(frame.levels, step.op), frame, j, kind, left_envelope)
            left_envelope = ""
            if err is not None:
                err = replan(len(stack) - 1, j)
                if err is not None:
                    return fail(str(err), goal)
        # A concrete definitional step does nothing: its subgoal is checked next round.
    if not goal.holds(state):
        return fail("HPN finished its plans but the goal does not hold", goal)
    return HPNResult(True, goal, state, tree, steps_run)
