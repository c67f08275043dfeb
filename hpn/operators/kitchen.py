"""The operators both kitchens share: the definitional In, Clear, Park, Overlap, and Wash and Cook.

They are written over the shared placement fluents; a kitchen supplies its
generators (where to put an object in a region, where to park it, where it
overlaps a span, which objects a Clear must move) and says what refining an
abstract step may disturb. Each kitchen adds its own move operator (the 1-D
``PickPlace`` along the counter, the 2-D one along a roadmap route).

In, Clear, Park and Overlap are definitional: no primitive, cost 0, their
preconditions postponed to level 1 (so an abstract plan can order them after
the abstract Wash/Cook steps that move things around). Wash and Cook postpone
being in the sink / on the stove to level 1.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hpn.errors import InconsistentGoal
from hpn.fluents.base import Fluent
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.operators.base import Bindings, Choose, Operator, Pre
from hpn.world.commands import RunCook, RunWash

__all__ = ["clear_pre", "kitchen_operators"]

Generator = Callable[..., Any]


def clear_pre(b: Bindings) -> list[Fluent]:
    """Only the objects in r now must leave it; ClearX(r, X ∪ P) keeps everyone else out."""
    out: list[Fluent] = [ClearX(b.span, b.excluded | {o.name for o in b.offenders})]
    out.extend(Overlaps(o, b.span, False) for o in b.offenders)
    return out


def kitchen_operators(*, places: Generator, parking: Generator, overlapping: Generator, offenders: Generator,
                      sink: Any, stove: Any, work_disturbs: tuple[type[Fluent], ...],
                      step_disturbs: tuple[type[Fluent], ...] | None = None) -> tuple[Operator, ...]:
    """In, Clear, Park, Overlap, then Wash (if there is a ``sink``) and Cook (if there is a ``stove``).

    Each generator is called as ``generator(b, state, goal)`` (see
    :class:`~hpn.operators.base.Choose`) with the bindings ``b`` of the target
    fluent's fields only (each operator has one choose variable), the state
    at PLAN time and the goal being regressed, and yields hashable candidates
    in a deterministic order, the first ``limit`` of which are tried:

    ================  ==========================================  =====================  =====
    generator         for (target)                                reads                  limit
    ================  ==========================================  =====================  =====
    ``places``        ``In(obj, region)``: ``l``, a pose of obj   ``b.obj``, ``b.region``  3
                      inside the region
    ``parking``       ``Overlaps(obj, span, False)``: ``l``, a    ``b.obj``, ``b.span``    3
                      pose of obj clear of the span
    ``overlapping``   ``Overlaps(obj, span, True)``: ``l``, a     ``b.obj``, ``b.span``    3
                      pose of obj over the span
    ``offenders``     ``ClearX(span, excluded)``: ``offenders``,  ``b.span``,              2
                      a tuple of objects (each an ``obj`` of the  ``b.excluded``
                      kitchen, hashable; not names) that must     (a frozenset of
                      leave the span; possibly empty              names)
    ================  ==========================================  =====================  =====

    Clear's level-1 precondition is ``ClearX(span, excluded ∪ {o.name})`` plus
    ``Overlaps(o, span, False)`` for each offender ``o`` (:func:`clear_pre`),
    so an offender needs a ``name`` and must be what ``Overlaps`` takes.

    The poses are what the kitchen's ``ObjLoc`` takes (a left edge on the
    line, a centre on the plane). ``l`` is bound at level 0, although the only
    precondition reading it (``ObjLoc(obj, l)``) is planned at level 1, against
    the contracts page's general advice: an abstract In is one instance per
    candidate place, and the abstract plan picks places that suit its later
    steps. Measured: binding it from level 1 (``Choose(level=1)``) leaves the
    1-D kitchen's counts and the named 2-D problems unchanged, but 2-D
    cook(32, 16) seed 1 then expands 1736 nodes instead of 1064 (one primitive
    more) and cook(40, 20) seed 0 1721 instead of 1671.

    ``work_disturbs``: what an abstract Wash or Cook may make false (its refinement carries
    objects around); ``step_disturbs``: the same for the definitional steps (None: nothing
    declared; the 2-D kitchen declares that they move the robot).
    """
    ops = [
        Operator(name="In", target=In, choose=(Choose("l", places, limit=3),),
                 pre=(Pre(1, lambda b: ObjLoc(b.obj, b.l), "placed inside"),), disturbs=step_disturbs, cost=0.0),
        Operator(name="Clear", target=ClearX, choose=(Choose("offenders", offenders, limit=2),),
                 pre=(Pre(1, clear_pre, "offenders out, nothing else in"),), disturbs=step_disturbs, cost=0.0),
        Operator(name="Park", target=Overlaps, applies=lambda f: not f.value,  # type: ignore[attr-defined]
                 choose=(Choose("l", parking, limit=3),),
                 pre=(Pre(1, lambda b: ObjLoc(b.obj, b.l), "parked"),), disturbs=step_disturbs, cost=0.0),
        Operator(name="Overlap", target=Overlaps, applies=lambda f: f.value,  # type: ignore[attr-defined]
                 choose=(Choose("l", overlapping, limit=3),),
                 pre=(Pre(1, lambda b: ObjLoc(b.obj, b.l), "placed over"),), disturbs=step_disturbs, cost=0.0),
    ]
    if sink is not None:
        ops.append(Operator(name="Wash", target=Clean, pre=(Pre(1, lambda b: In(b.obj, sink), "in sink"),),
                            primitive=lambda b: RunWash(b.obj.name), disturbs=work_disturbs))
    if stove is not None:
        ops.append(Operator(name="Cook", target=Cooked,
                            pre=(Pre(0, lambda b: Clean(b.obj), "clean"), Pre(1, lambda b: In(b.obj, stove), "on stove")),
                            primitive=lambda b: RunCook(b.obj.name), disturbs=work_disturbs))
    return tuple(ops)


def work_visits(f: Fluent, obj: Any, region_names: tuple[str, ...]) -> list[tuple[str, str]]:
    """The work regions a ``Clean`` or ``Cooked`` goal fluent about ``obj`` (its observed state, with
    ``clean`` and ``cooked``) still needs: ``[("sink", "washed"), ("stove", "cooked")]`` or a part.

    Raises :class:`~hpn.errors.InconsistentGoal` when the kitchen has no region of that name.
    """
    visits = [] if obj.clean else [("sink", "washed")]
    if isinstance(f, Cooked) and not obj.cooked:
        visits.append(("stove", "cooked"))
    for region, done in visits:
        if region not in region_names:
            raise InconsistentGoal(f"{f} can never hold: {obj.name} must be {done}, and this kitchen has no "
                                   f"region named {region!r} (regions: {', '.join(region_names)})", (f,))
    return visits
