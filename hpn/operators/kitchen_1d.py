"""The kitchen's operators: PickPlace, In, Clear, Park, Overlap, Wash, Cook.

Levels give the hierarchy. PickPlace plans at level 0 as "get o to loc",
with no precondition: being at the start and the swept volume being clear are
postponed to level 1 (where the hierarchy pays; an own level for
``ObjLoc(o, l_start)``, which nearly always holds, would cost a PLAN call per
move for nothing). Postponing the start too lets an abstract plan wash or
cook an object and then move it to an exact place (the abstract Wash and Cook
may move things, so no placement can be required to survive them). Wash and
Cook postpone being in the sink / on the stove to level 1. In, Clear, Park and Overlap are definitional: they have no
primitive, and executing them only checks their subgoal. In, Clear and
Overlap postpone their preconditions to level 1, so that an abstract plan can
order them after the abstract Wash/Cook steps that move things around (a
goal ``{Clean(a), ClearX(sink)}`` washes ``a`` first, then clears the sink
of whatever is in it *then*). All but PickPlace are built by
:func:`hpn.operators.kitchen.kitchen_operators`, which the 2-D kitchen uses too.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from hpn.domain import Domain
from hpn.errors import InconsistentGoal, InvalidProblem
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen import PLACEMENTS, Clean, ClearX, Cooked, In, ObjLoc, Overlaps
from hpn.fluents.kitchen_1d import OrderingChecker
from hpn.fluents.placement import (
    PICKPLACE_REGRESSORS,
    pickplace_touches,
    regress_clearx_through_pickplace,
    regress_placement_through_pickplace,
)
from hpn.generators.kitchen_1d import (
    anticipated,
    generate_locs_in_region,
    generate_overlapping_locs,
    generate_park_locs,
    generate_start_locs,
)
from hpn.geometry.line import Interval, swept_volume
from hpn.numbers import CLEAR, EPS
from hpn.operators.base import Bindings, Choose, Operator, Pre
from hpn.operators.kitchen import kitchen_operators, work_visits
from hpn.world.commands import Transfer
from hpn.world.kitchen_1d.state import Obj, State

__all__ = ["domain", "regress_clearx_through_pickplace", "regress_placement_through_pickplace",
           "validate_kitchen_goal", "validate_kitchen_state"]


def _offenders(b: Bindings, state: State, goal: Goal) -> Iterable[tuple[Obj, ...]]:
    """Choose P for Clear(r, X): the objects now in r and not in X.

    Possibly none: an abstract Clear may be planned for a region that is
    clear now but that the plan fills before (washing in the sink, then
    ``ClearX(sink)``); its refinement, planned in the state of that time,
    sees the offenders then.
    """
    p = ClearX(b.span, b.excluded).offenders(state)
    now = tuple(state[n].obj for n in sorted(p))
    # Second choice: also the objects the goal's unfinished work will put there (the cup to be
    # washed in the sink that must end clear). A flat plan has no later refinement to see them.
    later = sorted({f.obj.name for f in anticipated(state, goal)
                    if f.obj.name not in p and f.obj.name not in b.excluded
                    and b.span.overlap(f.region.lo, f.region.hi) > CLEAR})
    if not later:
        return [now]
    return [now, tuple(state[n].obj for n in sorted({*p, *later}))]





def domain(state: State) -> Domain:
    """Build the kitchen domain for the regions of ``state``.

    A region named ``sink`` brings the ``Wash`` operator, one named ``stove``
    the ``Cook`` operator; a kitchen without them can still place, clear and
    park (goals that need washing or cooking are then refused up front).

    >>> from hpn.problems import kitchen_1d as problems
    >>> d = domain(problems.make("wash", seed=0).state)
    >>> " ".join(op.name for op in d.operators)
    'PickPlace In Clear Park Overlap Wash Cook'
    """
    if not isinstance(state, State):
        raise InvalidProblem(f"domain needs a kitchen State, got {type(state).__name__}")
    sink = state.region("sink") if "sink" in state.region_names else None
    stove = state.region("stove") if "stove" in state.region_names else None

    pick_place = Operator(
        name="PickPlace",
        target=ObjLoc,
        choose=(Choose("l_start", generate_start_locs, limit=6, level=1),),  # the start matters from level 1
        pre=(
            Pre(1, lambda b: ObjLoc(b.obj, b.l_start), "at start"),
            Pre(1, lambda b: ClearX(swept_volume(b.l_start, b.loc, b.obj.width), frozenset({b.obj.name})), "path clear"),
        ),
        primitive=lambda b: Transfer(b.obj.name, b.l_start, b.loc),
        regressors=PICKPLACE_REGRESSORS,
        touches=pickplace_touches,
        cost=1.0,
    )
    shared = kitchen_operators(places=generate_locs_in_region, parking=generate_park_locs,
                               overlapping=generate_overlapping_locs, offenders=_offenders, sink=sink, stove=stove,
                               work_disturbs=PLACEMENTS)  # refining Wash / Cook carries objects around
    return Domain(
        "kitchen_1d",
        (pick_place, *shared),
        # Both depend on the state only: PLAN calls made from one observation share them.
        checker=lambda s: s.memo("ordering", OrderingChecker.for_state),
        validate_goal=validate_kitchen_goal,
        goal_order=lambda s: s.memo("counter_order", counter_order),
        validate_state=validate_kitchen_state,
    )


def validate_kitchen_state(state: State) -> None:
    """The worlds' start check (:func:`~hpn.world.kitchen_1d.kinematic.check_layout`), once per state object."""
    from hpn.world.kitchen_1d.kinematic import check_layout  # loads numpy: only when planning

    if not isinstance(state, State):
        # A TypeError, as reading a state of another shape raises: the executive blames the world.
        raise TypeError(f"the 1-D kitchen plans on a hpn.world.kitchen_1d.state.State, got {type(state).__name__}")

    def check(s: State) -> bool:
        check_layout(s)
        return True

    state.memo("layout checked", check)


def counter_order(state: State) -> Callable[[Fluent], float]:
    """Rank fluents so that the planner achieves them in an order objects can follow.

    Objects never pass each other, so the order of work is geometry. The
    planner achieves the first-ranked fluent *last*. Fluents are ranked by
    their object's position, left first, so the work nearest the sink and
    stove (right of storage) is done first; objects that a ``Clear`` parks
    to their left (the put-away at the end) the other way round, so the
    leftmost goes first. (By name instead, t10 went after t9 ... t2 and
    cook(22, 11) took 116 primitives instead of 76; ranking the put-away
    left-first made its PLAN call try every wrong order, quadratic in n,
    and cook(100, 50) failed its node budget.)
    """
    leftward: dict[Interval, bool] = {}

    def parks_left(f: Overlaps) -> bool:
        """Whether objects leaving ``f.span`` go left: the Park generator's first choice for the first
        object asked (the offenders of one Clear leave its span the same way)."""
        v = leftward.get(f.span)
        if v is None:
            b = Bindings.of(obj=f.obj, span=f.span, value=False)
            spots = list(generate_park_locs(b, state, Goal.of(f)))
            v = leftward[f.span] = bool(spots) and spots[0] < state[f.obj.name].x
        return v

    ranks: dict[Fluent, float] = {}

    def rank(f: Fluent) -> float:
        r = ranks.get(f)
        if r is None:
            r = ranks[f] = _rank(f)
        return r

    def _rank(f: Fluent) -> float:
        obj = getattr(f, "obj", None)
        if obj is None or obj.name not in state:
            span = getattr(f, "span", None)
            return float(span.lo) if span is not None else float("inf")
        x = float(state[obj.name].x)
        if isinstance(f, Overlaps) and not f.value and parks_left(f):
            return -x  # parked to the left: the leftmost goes first
        return x

    return rank


def validate_kitchen_goal(goal: Goal, state: State) -> None:
    """Raise InvalidProblem if a goal fluent names an unknown object or region, or a wrong width.

    Also raise :class:`~hpn.errors.InconsistentGoal` for work that can never
    be done in this layout: an object that must get clean (cooked) must at
    some time lie in the sink (on the stove), with every other object where
    the no-passing order lets it be; if even that visit alone is impossible,
    no plan exists, and the goal is refused before any primitive runs.
    """
    # Exact, not the search's relaxation: a visit packed only by letting neighbours overlap (CLEAR
    # each) passed here, and HPN acted until the parking generators could not realise it.
    check = state.memo("ordering_exact", lambda s: OrderingChecker.for_state(s, overlap=0.0))
    # A fluent that passed once passes again in this layout (fewer visits remain as work gets
    # done): each PLAN call checks only what is new, in canonical order.
    passed = check.validated.setdefault(state.regions, set())
    if len(passed) > OrderingChecker.MAX_CACHED:
        passed.clear()
    todo = sorted(goal.fluents.difference(passed), key=Fluent.sort_key)
    _validate_names(todo, state)
    for f in todo:
        if not isinstance(f, (Clean, Cooked)):
            continue
        o = state[f.obj.name]
        visits = work_visits(f, o, state.region_names)
        for region, done in visits:
            why = check([In(f.obj, state.region(region))])
            if why is not None:
                raise InconsistentGoal(
                    f"{f} can never hold: {o.name} must be in the {region} to be {done}, and {why}", (f,))
    passed.update(todo)


def _validate_names(goal: Iterable[Fluent], state: State) -> None:
    regions = {state.region(n) for n in state.region_names}
    for f in goal:
        for name in sorted(f.objects()):
            if name not in state:
                raise InvalidProblem(
                    f"goal fluent {f} names object {name!r}, which is not in the kitchen "
                    f"(objects: {', '.join(state.names)})"
                )
        obj = getattr(f, "obj", None)
        if obj is not None and obj.name in state and abs(obj.width - state[obj.name].width) > EPS:
            raise InvalidProblem(f"goal fluent {f}: {obj.name} has width {state[obj.name].width:g}, not {obj.width:g}")
        region = getattr(f, "region", None)
        if isinstance(region, Interval) and region not in regions:
            raise InvalidProblem(
                f"goal fluent {f} names region {region!r}, which is not in the kitchen "
                f"(regions: {', '.join(state.region_names)})"
            )
