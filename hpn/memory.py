"""Failure memory: what HPN learns when a primitive or a refinement fails.

Plans are deterministic, so replanning from the same state with the same
knowledge repeats a failed step forever. HPN therefore turns every failure
into knowledge that the planner consults (in the spirit of the interface
layer of Srivastava et al., ICRA 2014, and of IDTMP's failure-driven
constraints):

* a **primitive** that the world refuses (``Outcome(ok=False, ...)``), or that
  runs but leaves its subgoal false, is retried where it is (transient faults
  such as a slipped grasp); when the same ground instance has failed
  ``HPNConfig.max_attempts`` times, its binding is **excluded** at every level
  (this object, from this place, to this place) and the frame is replanned;
* an **abstract step** whose refinement cannot be planned is excluded at its
  level; its parent replans with the step's target one level more concrete;
* a domain may instead explain a refused primitive (``Domain.explain``): the
  fluents it returns (say "the door is unlocked") become extra preconditions
  of that ground instance, so the planner achieves them before trying again.
  An instance that fails once more with nothing new to learn is excluded.

Each failure is recorded (:class:`Failure`) in the plan tree with what was
concluded, and an unsolved run quotes the last one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hpn.fluents.base import Fluent
from hpn.operators.base import OperatorInstance


@dataclass(frozen=True, slots=True)
class Failure:
    """One failure HPN learned from.

    Attributes
    ----------
    plan:
        Id of the PLAN call (plan-tree record) whose step failed.
    step:
        Index (0-based) of the failed step in that plan.
    instance:
        The failed operator instance, as text.
    reason:
        The world's reason (``fault: detail``) or why the refinement failed.
    primitives:
        Primitive steps run when it failed.
    learned:
        What was concluded: ``"retry"``, ``"excluded ..."`` or ``"requires ..."``.
    kind:
        ``"primitive"`` (the world refused it, or it ran without effect),
        ``"no progress"`` (chosen again and again, its subgoal still false) or
        ``"refinement"`` (no plan for an abstract step's subgoal).
    """

    plan: int
    step: int
    instance: str
    reason: str
    primitives: int
    learned: str
    kind: str = "primitive"

    def __str__(self) -> str:
        return f"step {self.step + 1} of plan {self.plan}, {self.instance}: {self.reason} -> {self.learned}"


def _key(inst: OperatorInstance) -> tuple[str, Any]:
    return (inst.name, inst.bindings)


@dataclass
class Memory:
    """Exclusions and learned preconditions, keyed by ground operator instance.

    The planner asks :meth:`blocks` for every candidate instance and adds
    :meth:`extra` to its preconditions; both are set lookups.
    """

    excluded: set[tuple[Any, ...]] = field(default_factory=set)
    required: dict[tuple[str, Any], tuple[Fluent, ...]] = field(default_factory=dict)
    counts: dict[tuple[str, Any], int] = field(default_factory=dict)
    failures: list[Failure] = field(default_factory=list)

    def __bool__(self) -> bool:
        return bool(self.excluded or self.required)

    def blocks(self, inst: OperatorInstance) -> bool:
        """Return True if ``inst`` is excluded (at every level, or at its own)."""
        key = _key(inst)
        return key in self.excluded or (*key, inst.level) in self.excluded

    def extra(self, inst: OperatorInstance) -> tuple[Fluent, ...]:
        """Return the preconditions learned for ``inst`` (empty if none)."""
        return self.required.get(_key(inst), ())

    def primitive_failed(self, inst: OperatorInstance, max_attempts: int,
                         explained: tuple[Fluent, ...]) -> tuple[str, bool]:
        """Count a failure of a primitive instance; return (what was learned, replan now?).

        ``explained`` are the fluents the domain says the instance needs (may be empty).
        """
        key = _key(inst)
        n = self.counts[key] = self.counts.get(key, 0) + 1
        known = self.required.get(key, ())
        new = tuple(f for f in explained if f not in known)
        if new:
            self.required[key] = known + new
            return "requires " + ", ".join(map(repr, new)), True
        if n < max_attempts:
            return f"retry (failure {n} of {max_attempts})", False
        return self.exclude(inst), True

    def exclude(self, inst: OperatorInstance) -> str:
        """Exclude a concrete instance at every level; return what was learned."""
        self.excluded.add(_key(inst))
        return f"excluded {inst!r} at every level"

    def refinement_failed(self, inst: OperatorInstance) -> str:
        """Exclude an abstract instance at its level; return what was learned."""
        self.excluded.add((*_key(inst), inst.level))
        return f"excluded {inst!r} at level {inst.level}"
