"""Failure memory: what HPN learns when a primitive or a refinement fails.

Plans are deterministic, so replanning from the same state with the same
knowledge repeats a failed step forever. HPN therefore turns every failure
into knowledge that the planner consults (in the spirit of the interface
layer of Srivastava et al., ICRA 2014, and of IDTMP's failure-driven
constraints):

* a **primitive** that the world refuses (``Outcome(ok=False, ...)``), or that
  runs but leaves its subgoal false, is retried where it is (transient faults
  such as a slipped grasp); when the same ground instance has failed
  ``HPNConfig.max_attempts`` times for the same reason, its binding is
  **excluded** at every level (this object, from this place, to this place)
  and the frame is replanned. "The same" is matched within
  ``HPNConfig.failure_tol``: a box that each refused carry nudges a little
  still makes the same failure, and the exclusion covers every binding that
  close (without it a nudged box gave a new binding each time, and a swap
  ran nearly 2000 refused primitives);
* an **abstract step** whose refinement cannot be planned is excluded at its
  level; its parent replans with the step's target one level more concrete;
* a domain may instead explain a refused primitive (``Domain.explain``): the
  fluents it returns (say "the door is unlocked") become extra preconditions
  of that ground instance, so the planner achieves them before trying again.
  An instance that fails once more with nothing new to learn is excluded.

A failure is evidence against a step only if the world stood still. When the
world reports that a disturbance followed a primitive (a shove, a nudge: see
:func:`hpn.executive.hpn`), a failure of that primitive is **not counted**
(the world undid the step, not the step itself; :meth:`Memory.primitive_failed`
with ``disturbed``), and the counts of earlier failures are **forgotten**
(:meth:`Memory.world_changed`): they were observed in a world that is gone.
Exclusions and learned preconditions stay. A failure that repeats with no
disturbance between is counted and excluded as before.

Each failure is recorded (:class:`Failure`) in the plan tree with what was
concluded, and an unsolved run quotes the last one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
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


#: A binding's shape: its structure with every number replaced by this mark, and its numbers in order.
_NUMBER = "#"


@lru_cache(maxsize=65536)
def _shape(bindings: Any) -> tuple[Any, tuple[float, ...]]:
    """Split ``bindings`` into its structure (numbers marked) and its numbers, for matching within a tolerance.

    Tuples and lists are opened; a number (not a bool) becomes a mark; anything
    else (a name, a box, a region, a fluent) stays as it is and must be equal.
    """
    numbers: list[float] = []

    def walk(v: Any) -> Any:
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            numbers.append(float(v))
            return _NUMBER
        if isinstance(v, (tuple, list)):
            return tuple(walk(x) for x in v)
        return v

    items = getattr(bindings, "items", bindings)
    return walk(items), tuple(numbers)


@dataclass
class Memory:
    """Exclusions and learned preconditions, keyed by ground operator instance.

    The planner asks :meth:`blocks` for every candidate instance and adds
    :meth:`extra` to its preconditions. A failed concrete instance is
    remembered by its operator, its bindings' structure (the object names,
    boxes, regions it binds) and the world's reason, with every number
    matched within ``tol``: a box that each refused carry nudges by 2 mm is
    still the same failure, counted towards its exclusion, and an excluded
    instance blocks every candidate within ``tol`` of it (0: exact matching,
    set lookups only). Abstract instances excluded after a failed refinement
    and learned preconditions match exactly.
    """

    excluded: set[tuple[Any, ...]] = field(default_factory=set)
    required: dict[tuple[str, Any], tuple[Fluent, ...]] = field(default_factory=dict)
    counts: dict[tuple[Any, ...], int] = field(default_factory=dict)
    failures: list[Failure] = field(default_factory=list)
    #: How far (in the bindings' own units: metres in the kitchens) numbers may differ in one failure.
    tol: float = 0.0
    #: Excluded concrete instances by (operator, structure): the numbers of each.
    near: dict[tuple[str, Any], list[tuple[float, ...]]] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return bool(self.excluded or self.required)

    def blocks(self, inst: OperatorInstance) -> bool:
        """Return True if ``inst`` is excluded (at every level, or at its own), or lies within ``tol`` of one."""
        key = _key(inst)
        if key in self.excluded or (*key, inst.level) in self.excluded:
            return True
        if not self.near:
            return False
        return self._near(inst) is not None

    def _near(self, inst: OperatorInstance) -> tuple[float, ...] | None:
        """The numbers of an excluded instance within ``tol`` of ``inst`` (same operator and structure), or None."""
        structure, numbers = _shape(inst.bindings)
        for other in self.near.get((inst.name, structure), ()):
            if _within(numbers, other, self.tol):
                return other
        return None

    def extra(self, inst: OperatorInstance) -> tuple[Fluent, ...]:
        """Return the preconditions learned for ``inst`` (empty if none)."""
        return self.required.get(_key(inst), ())

    def primitive_failed(self, inst: OperatorInstance, max_attempts: int,
                         explained: tuple[Fluent, ...], reason: str = "",
                         disturbed: tuple[str, ...] = ()) -> tuple[str, bool]:
        """Count a failure of a primitive instance; return (what was learned, replan now?).

        ``explained`` are the fluents the domain says the instance needs (may
        be empty); ``reason`` is the world's (its ``Outcome.fault``): failures
        of instances within ``tol`` of each other for the same reason count
        as one instance failing again. ``disturbed`` names what a disturbance
        moved right after the primitive: the failure is then not counted
        (what the domain explains is still learned: it names what the world
        saw), and earlier counts are forgotten (:meth:`world_changed`).
        """
        if disturbed:
            self.world_changed()
        key = _key(inst)
        known = self.required.get(key, ())
        new = tuple(f for f in explained if f not in known)
        if not disturbed:
            count = self._count_key(inst, reason)
            n = self.counts[count] = self.counts.get(count, 0) + 1
        if new:
            self.required[key] = known + new
            return "requires " + ", ".join(map(repr, new)), True
        if disturbed:
            return f"not counted: disturbed ({', '.join(disturbed)}) right after it", False
        if n < max_attempts:
            return f"retry (failure {n} of {max_attempts})", False
        return self.exclude(inst), True

    def _count_key(self, inst: OperatorInstance, reason: str) -> tuple[Any, ...]:
        """The key counting the failures of ``inst``: its own, or that of an earlier one within ``tol``."""
        key = (*_key(inst), reason)
        if key in self.counts or self.tol <= 0:
            return key
        structure, numbers = _shape(inst.bindings)
        for other in self.counts:
            if other[0] == inst.name and other[2] == reason:
                s2, n2 = _shape(other[1])
                if s2 == structure and _within(numbers, n2, self.tol):
                    return other
        return key

    def world_changed(self) -> None:
        """Forget the failure counts (not the exclusions, nor what was learned): a disturbance moved things."""
        self.counts.clear()

    def exclude(self, inst: OperatorInstance) -> str:
        """Exclude a concrete instance at every level (and, with ``tol``, any within it); return what was learned."""
        self.excluded.add(_key(inst))
        if self.tol <= 0:
            return f"excluded {inst!r} at every level"
        structure, numbers = _shape(inst.bindings)
        self.near.setdefault((inst.name, structure), []).append(numbers)
        return f"excluded {inst!r} at every level, and any within {self.tol:g} of it"

    def refinement_failed(self, inst: OperatorInstance) -> str:
        """Exclude an abstract instance at its level; return what was learned."""
        self.excluded.add((*_key(inst), inst.level))
        return f"excluded {inst!r} at level {inst.level}"


def _within(a: tuple[float, ...], b: tuple[float, ...], tol: float) -> bool:
    return len(a) == len(b) and all(abs(x - y) <= tol for x, y in zip(a, b, strict=True))
