"""A classical planner beside HPN: the 1-D kitchen discretised into slots, solved by Fast Downward.

The counter is cut into **slots**: each region (storage, sink, stove) and each
stretch of free counter between them into as many equal slots as objects of
the widest width fit, the rest of a stretch too narrow for one slot dropped.
An object occupies one slot (the one holding its centre at the start; the next
free one in counter order if two would share). Start positions are rounded to
slots, so the peer's plans are plans of the discretised kitchen: they are
checked there (by unified-planning's plan validator, in the tests), not
executed in the continuous one. The PDDL actions, written with
`unified-planning <https://github.com/aiplan4eu/unified-planning>`_ and solved
by Fast Downward through ``up-fast-downward`` (``pip install -e '.[peer]'``):

- ``move(o, a, b)``: ``o`` in slot ``a``, slot ``b`` free, and every slot
  strictly between them free (objects never pass each other, and a carried
  object sweeps the slots on its way);
- ``wash(o, s)``: ``o`` in a sink slot; ``cook(o, s)``: ``o`` clean, in a
  stove slot.

A plan's length is its number of primitives, as HPN's (a move is one
``Transfer``). What the discretisation gives the peer: exact, finitely many
places, so no continuous choice and no tolerances. What it takes away:
places finer than a slot (a region holds fewer objects than it would), and any
reasoning about swept volumes beyond "the slots on the way". Goals of kinds
other than ``Clean``, ``Cooked`` and ``In`` are not posed.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from hpn.fluents.base import Goal
from hpn.fluents.kitchen import Clean, Cooked, In
from hpn.world.kitchen_1d.state import State


@dataclass(frozen=True)
class Slots:
    """The discretised counter: slot intervals in order, the regions' slots, the objects' start slots."""

    bounds: tuple[tuple[float, float], ...]
    regions: dict[str, tuple[int, ...]]
    start: dict[str, int]


class NotPosable(Exception):
    """The problem cannot be written in the discretised kitchen (says why)."""


def discretise(state: State) -> Slots:
    """Cut ``state``'s counter into slots as wide as its widest object (see the module docstring)."""
    w = max(o.width for o in state.objects)
    cuts = sorted({state.counter.lo, state.counter.hi, *(x for r in state.regions for x in (r.lo, r.hi))})
    bounds: list[tuple[float, float]] = []
    for a, b in zip(cuts, cuts[1:]):
        k = math.floor((b - a) / w + 1e-9)
        bounds += [(a + i * (b - a) / k, a + (i + 1) * (b - a) / k) for i in range(k)]
    regions = {r.name: tuple(i for i, (a, b) in enumerate(bounds) if a >= r.lo - 1e-9 and b <= r.hi + 1e-9)
               for r in state.regions}
    start: dict[str, int] = {}
    last = -1
    for o in state.in_counter_order():
        centre = o.x + o.width / 2
        i = next((i for i, (a, b) in enumerate(bounds) if a <= centre < b), None)
        if i is None:  # in a stretch too narrow for a slot: the next slot to its right
            i = next((i for i, (a, _) in enumerate(bounds) if a >= centre), len(bounds))
        i = max(i, last + 1)
        if i >= len(bounds):
            raise NotPosable(f"the {len(bounds)} slots of width {w:g} cannot hold the objects in their order")
        start[o.name] = last = i
    return Slots(tuple(bounds), regions, start)


def pddl_problem(state: State, goal: Goal):  # noqa: ANN201 - a unified_planning Problem
    """The discretised problem as a unified-planning ``Problem`` (raises NotPosable)."""
    from unified_planning.shortcuts import (
        BoolType,
        Fluent,
        Forall,
        Implies,
        InstantaneousAction,
        Object,
        Or,
        Problem,
        UserType,
        Variable,
    )

    slots = discretise(state)
    Slot, Thing = UserType("Slot"), UserType("Thing")
    at = Fluent("at", BoolType(), o=Thing, s=Slot)
    free = Fluent("free", BoolType(), s=Slot)
    clean = Fluent("clean", BoolType(), o=Thing)
    cooked = Fluent("cooked", BoolType(), o=Thing)
    sink = Fluent("sink", BoolType(), s=Slot)
    stove = Fluent("stove", BoolType(), s=Slot)
    between = Fluent("between", BoolType(), a=Slot, s=Slot, b=Slot)

    move = InstantaneousAction("move", o=Thing, a=Slot, b=Slot)
    o, a, b = move.parameters
    v = Variable("v", Slot)
    move.add_precondition(at(o, a))
    move.add_precondition(free(b))
    move.add_precondition(Forall(Implies(between(a, v, b), free(v)), v))
    move.add_effect(at(o, a), False)
    move.add_effect(at(o, b), True)
    move.add_effect(free(a), True)
    move.add_effect(free(b), False)
    wash = InstantaneousAction("wash", o=Thing, s=Slot)
    o, s = wash.parameters
    wash.add_precondition(at(o, s))
    wash.add_precondition(sink(s))
    wash.add_effect(clean(o), True)
    cook = InstantaneousAction("cook", o=Thing, s=Slot)
    o, s = cook.parameters
    cook.add_precondition(at(o, s))
    cook.add_precondition(stove(s))
    cook.add_precondition(clean(o))
    cook.add_effect(cooked(o), True)

    p = Problem("kitchen_slots")
    for f in (at, free, clean, cooked, sink, stove, between):
        p.add_fluent(f, default_initial_value=False)
    p.add_actions([move, wash, cook])
    ss = [Object(f"s{i}", Slot) for i in range(len(slots.bounds))]
    things = {x.name: Object(x.name, Thing) for x in state.objects}
    p.add_objects(ss + list(things.values()))
    taken = set(slots.start.values())
    for i, slot in enumerate(ss):
        p.set_initial_value(free(slot), i not in taken)
        p.set_initial_value(sink(slot), i in slots.regions.get("sink", ()))
        p.set_initial_value(stove(slot), i in slots.regions.get("stove", ()))
        for j in range(len(ss)):
            for k in range(min(i, j) + 1, max(i, j)):
                p.set_initial_value(between(slot, ss[k], ss[j]), True)
    for x in state.objects:
        p.set_initial_value(at(things[x.name], ss[slots.start[x.name]]), True)
        p.set_initial_value(clean(things[x.name]), x.clean)
        p.set_initial_value(cooked(things[x.name]), x.cooked)
    for f in goal:
        if isinstance(f, Clean):
            p.add_goal(clean(things[f.obj.name]))
        elif isinstance(f, Cooked):
            p.add_goal(cooked(things[f.obj.name]))
        elif isinstance(f, In):
            inside = slots.regions.get(f.region.name, ())
            if not inside:
                raise NotPosable(f"{f}: region {f.region.name!r} holds no slot of the discretised counter")
            p.add_goal(Or(*(at(things[f.obj.name], ss[i]) for i in inside)) if len(inside) > 1
                       else at(things[f.obj.name], ss[inside[0]]))
        else:
            raise NotPosable(f"{f}: the discretised kitchen poses only Clean, Cooked and In goals")
    return p


@dataclass(frozen=True)
class PeerResult:
    """What the peer did: solved, its plan's primitives, planning seconds (wall clock), and why not."""

    solved: bool
    steps: int
    seconds: float
    note: str = ""
    #: The plan: each action's name and its arguments' names (``("move", "t0", "s3", "s9")``).
    actions: tuple[tuple[str, ...], ...] = ()


def solve(state: State, goal: Goal, budget: float) -> PeerResult:
    """Discretise, then solve with Fast Downward within ``budget`` seconds.

    The seconds reported include building the problem; the budget bounds Fast
    Downward's own run (building the problem is not cut off).
    """
    try:  # imported before the clock starts: the first episode of a process must not pay for it
        import unified_planning.shortcuts as up
        from unified_planning.engines import PlanGenerationResultStatus as Status
    except ImportError:
        return PeerResult(False, 0, 0.0, "the peer needs pip install -e '.[peer]' (unified-planning, up-fast-downward)")
    t0 = time.perf_counter()
    try:
        problem = pddl_problem(state, goal)
    except NotPosable as e:
        return PeerResult(False, 0, time.perf_counter() - t0, f"not posable: {e}")
    up.get_environment().credits_stream = None
    with up.OneshotPlanner(name="fast-downward") as planner:
        result = planner.solve(problem, timeout=budget)
    secs = time.perf_counter() - t0
    if result.status in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY) and result.plan is not None:
        acts = tuple((a.action.name, *(str(x) for x in a.actual_parameters)) for a in result.plan.actions)
        return PeerResult(True, len(acts), secs, actions=acts)
    return PeerResult(False, 0, secs, f"Fast Downward on the slot model: {result.status.name.lower().replace('_', ' ')}")
