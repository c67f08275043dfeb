"""Goal regression: the pre-image of a goal under an operator instance."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from hpn.errors import HPNError, InvalidDomain
from hpn.fluents.base import Fluent, Goal, may_contradict, simplify
from hpn.operators.base import REJECT, OperatorInstance, raised, unhashable_made

Checker = Callable[[Iterable[Fluent]], "str | None"]


class Rejected(str):
    """Why a pre-image does not exist (a plain string, kept as a distinct type)."""


def regress(goal: Goal, step: OperatorInstance, checker: Checker | None = None) -> Goal | Rejected:
    """Return the pre-image of ``goal`` under ``step``, or a :class:`Rejected` reason.

    The steps (the ICRA 2011 paper's regression): reject if an effect contradicts a goal fluent;
    drop fluents an effect entails; pass the rest through the operator's
    regression functions (a function may reject, drop or rewrite a fluent);
    add the preconditions at or below the instance's level; reject the result
    if it is inconsistent (pairwise, then the domain's whole-goal ``checker``).
    """
    try:
        r = pre_image(goal, step)
    except TypeError as e:  # hashing the new fluents: a precondition or side effect that is not hashable
        bad = unhashable_made(step)
        if bad is None:
            raise
        raise bad from e
    if isinstance(r, Rejected):
        return r
    pre, new = r
    why = inconsistency(pre, new, checker)
    return pre if why is None else why


def pre_image(goal: Goal, step: OperatorInstance, *, canonical: bool = False,
              extra: tuple[Fluent, ...] = ()) -> tuple[Goal, tuple[Fluent, ...]] | Rejected:
    """The first part of :func:`regress`: the pre-image and its new fluents, not yet checked for consistency.

    The planner checks consistency (:func:`inconsistency`) only for the nodes
    it expands, which is most of the saving of lazy successor evaluation.
    ``canonical=True`` promises that ``goal`` is consistent and simplified (no
    fluent entails another): then an instance whose only effect is its target,
    a member of the goal, can contradict or entail no other goal fluent, and
    those checks are skipped. ``extra`` are preconditions learned for this
    ground instance from failed execution (:mod:`hpn.memory`).
    """
    effects = step.effects()
    regressors = step.op.regressors
    disturbs = None if step.is_concrete else step.op.disturbs
    only_target = canonical and len(effects) == 1 and step.target in goal.fluents
    if only_target:
        return _target_only_pre_image(goal, step, disturbs, extra)
    kept: list[Fluent] = []
    changed: list[Fluent] = []
    touched = step.op.touched(step.bindings) if regressors else None
    for f in goal:
        if any(e.contradicts(f) for e in effects):
            return Rejected(f"{step.name} makes {f} false")
        if any(e.entails(f) for e in effects):
            continue
        if disturbs is not None and _call(step, "disturbs", step.op.may_disturb, f):
            return Rejected(f"{step.name} at level {step.level} may disturb {f}")
        fn = regressors.get(type(f))
        if fn is None or (touched is not None and f.subject is not None and f.subject not in touched):
            kept.append(f)
            continue
        r = _call(step, f"regressor for {type(f).__name__}", fn, f)
        if r is REJECT:
            return Rejected(f"{step.name} makes {f} false")
        if r is None:
            continue
        if not isinstance(r, Fluent):
            raise InvalidDomain(
                f"operator {step.name!r}: regressor for {type(f).__name__} returned {r!r}; "
                "expected a Fluent (the fluent before the step), None (the step achieves it) or REJECT"
            )
        if r == f:
            kept.append(f)
        else:
            changed.append(r)
    # A precondition already among the *kept* fluents adds nothing. Comparing with the whole
    # goal instead would drop a precondition equal to a fluent the step achieves (or that a
    # regression rule rewrote), claiming a pre-image that does not need it.
    survivors = set(kept)
    new = list(dict.fromkeys(changed + [p for p in (*step.preconditions(), *extra) if p not in survivors]))
    if not canonical:
        fluents = simplify(kept + new)
        return Goal(frozenset(fluents)), tuple(f for f in fluents if f not in goal.fluents)
    # ``kept`` comes from a simplified goal: only pairs involving a new fluent can entail.
    new = [a for a in new if not any(b._entails(a) for b in kept)]
    kept = [b for b in kept if not any(a._entails(b) for a in new)]
    if len(new) > 1:
        new = simplify(new)
    pre = Goal(frozenset(kept + new))
    pre.know("simple")
    return pre, tuple(new)


def _target_only_pre_image(goal: Goal, step: OperatorInstance, disturbs: Any,
                           extra: tuple[Fluent, ...]) -> tuple[Goal, tuple[Fluent, ...]] | Rejected:
    """:func:`pre_image` on a canonical goal for an instance whose only effect is a goal fluent.

    The planner's hot path. The target can neither contradict nor entail
    another fluent of a consistent, simplified goal, so only the fluents that
    have a regression rule or that the instance may disturb are visited, and
    entailment is tested only between pairs the goal's index says may entail.
    """
    target, b = step.target, step.bindings
    if disturbs is not None:
        hit = _first_disturbed(goal, step, disturbs)
        if hit is not None:
            return Rejected(f"{step.name} at level {step.level} may disturb {hit}")
    idx = goal.index
    removed = {target}
    changed: list[Fluent] = []
    touched = step.op.touched(b) if step.op.regressors else None
    for cls, fn in step.op.regressors.items():
        for f in idx.about(cls, touched):
            if f == target:
                continue
            r = _call(step, f"regressor for {cls.__name__}", fn, f)
            if r is REJECT:
                return Rejected(f"{step.name} makes {f} false")
            if r is None:
                removed.add(f)
                continue
            if not isinstance(r, Fluent):
                raise InvalidDomain(
                    f"operator {step.name!r}: regressor for {type(f).__name__} returned {r!r}; "
                    "expected a Fluent (the fluent before the step), None (the step achieves it) or REJECT"
                )
            if r != f:
                removed.add(f)
                changed.append(r)
    kept = goal.fluents.difference(removed)
    new = [a for a in dict.fromkeys((*changed, *step.preconditions(), *extra)) if a not in kept]
    # ``kept`` comes from a simplified goal: only pairs involving a new fluent can entail.
    new = [a for a in new if not any(x in kept and x._entails(a) for x in idx.entailers(a))]
    if new:
        drop = {x for a in new for x in idx.entailable(a) if x in kept and a._entails(x)}
        if drop:
            kept = kept.difference(drop)
        if len(new) > 1:
            new = simplify(new)
    pre = goal.derived(kept, new)
    pre.know("simple")
    return pre, tuple(new)


def _first_disturbed(goal: Goal, step: OperatorInstance, disturbs: Any) -> Fluent | None:
    """The first fluent of ``goal`` (canonical order) other than the target that ``step`` may disturb."""
    target, b = step.target, step.bindings
    if isinstance(disturbs, tuple):  # kinds of fluent: the goal's index has them (groups in canonical order)
        for cls, fs in goal.index.by_type.items():
            if issubclass(cls, disturbs):
                hit = next((f for f in fs if f != target), None)
                if hit is not None:
                    return hit
        return None
    try:  # one handler for the whole loop: this runs for every successor of an abstract step
        return next((f for f in goal if f != target and disturbs(b, f)), None)
    except HPNError:
        raise
    except Exception as e:
        raise raised(step.op, "disturbs", e) from e


def _call(step: OperatorInstance, part: str, fn: Any, f: Fluent) -> Any:
    """Call a regression callback of ``step`` on ``f``; a raise becomes an InvalidDomain naming the part."""
    try:
        return fn(step.bindings, f)
    except HPNError:
        raise
    except Exception as e:
        raise raised(step.op, part, e) from e


def inconsistency(pre: Goal, new: tuple[Fluent, ...], checker: Checker | None = None) -> Rejected | None:
    """Why the pre-image ``pre`` (whose fluents other than ``new`` are consistent) cannot hold, or None."""
    groups = pre.index.by_type if new else {}
    earlier: set[Fluent] = set()  # new fluents already checked against everything
    for a in new:
        ta = type(a)
        earlier.add(a)
        for tb, bs in groups.items():  # canonical order: the reason must not depend on hashing
            if not may_contradict(ta, tb):
                continue
            for b in bs:
                if b not in earlier and a.contradicts(b):
                    return Rejected(f"{a} contradicts {b}")
    if checker is not None and new:
        reason = checker(pre)
        if reason is not None:
            return Rejected(reason)
    return None
