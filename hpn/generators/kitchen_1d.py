"""Generators for the kitchen's choose variables.

Each generator is a pure function of (bindings, current state, goal being
regressed) that returns a short, deterministic list of candidate left edges,
best first (the planner's FIFO tie-breaking turns this order into a
preference). They never propose a place that the goal already needs for
something else (``ClearX`` spans, other objects' ``ObjLoc``), nor one the
object could only reach by passing another object.
"""

from __future__ import annotations

import bisect
from collections import OrderedDict
from collections.abc import Iterable

from hpn.fluents.base import Goal
from hpn.fluents.kitchen import PLACEMENTS, Clean, ClearX, Cooked, In, ObjLoc, Overlaps
from hpn.fluents.kitchen_1d import OrderingChecker
from hpn.geometry.line import Interval
from hpn.numbers import CLEAR, EPS, TOL, snap
from hpn.operators.base import Bindings
from hpn.world.kitchen_1d.state import Layout, Obj, State

Pieces = list[tuple[float, float]]

#: Regions nothing is parked in (they are where the work happens).
WORK_REGIONS = ("sink", "stove")
#: Region parked in only when nothing else is free (targets return there).
STORAGE = "warehouse"
#: Clearance left between a parked object and its neighbours (a physical robot does not
#: place boxes touching; contact error then never adds up to an overlap).
PARK_GAP = 4e-3


def layout(state: State) -> Layout:
    """The :class:`~hpn.world.kitchen_1d.state.Layout` of ``state`` (memoised on the state)."""
    return state.layout()


def _cut(pieces: Pieces, lo: float, hi: float) -> Pieces:
    """Remove the open interval (lo, hi) of left edges."""
    out: Pieces = []
    for a, b in pieces:
        if b <= lo + EPS or a >= hi - EPS:
            out.append((a, b))
            continue
        if a <= lo:
            out.append((a, lo))
        if b >= hi:
            out.append((hi, b))
    return out


def _subtract(pieces: Pieces, cuts: list[tuple[float, float]]) -> Pieces:
    """Remove every open interval of ``cuts`` from ``pieces`` (as :func:`_cut` does for one).

    One sweep over the cuts sorted by their left end: a piece's part left of
    a cut is final (every later cut starts further right), so the cost is
    linear after sorting instead of pieces times cuts.
    """
    if not cuts:
        return pieces
    cuts = sorted(cuts)
    out: Pieces = []
    for a, b in pieces:
        start, alive = a, True
        for lo, hi in cuts:
            if b <= lo + EPS:
                break
            if start >= hi - EPS:
                continue
            if start <= lo:
                out.append((start, lo))
            if b < hi:
                alive = False
                break
            start = hi
        if alive:
            out.append((start, b))
    return out


def allowed_pieces(obj: Obj, within: Interval, state: State, goal: Goal,
                   avoid: tuple[Interval, ...] = ()) -> Pieces:
    """Return the ranges of left edges for ``obj`` inside ``within`` that the goal leaves free.

    Positions that would need ``obj`` to pass another object are removed too,
    and so are positions overlapping a span of ``avoid``; :func:`free_of_others`
    also removes other objects' current places.
    """
    w = obj.width
    pieces: Pieces = [(within.lo, within.hi - w)] if within.hi - w >= within.lo - EPS else []
    by_type = goal.index.by_type
    cuts = [(r.lo - w, r.hi) for r in avoid]
    clear: list[ClearX] = by_type.get(ClearX, [])  # type: ignore[assignment]
    away: list[Overlaps] = by_type.get(Overlaps, [])  # type: ignore[assignment]
    placed: list[ObjLoc] = by_type.get(ObjLoc, [])  # type: ignore[assignment]
    cuts += [(f.span.lo - w, f.span.hi) for f in clear if obj.name not in f.excluded]
    cuts += [(f.span.lo - w, f.span.hi) for f in away if f.obj == obj and not f.value]
    cuts += [(f.loc - w, f.loc + f.obj.width) for f in placed if f.obj != obj]
    pieces = _subtract(pieces, cuts)
    # No passing: everything left of obj must fit to its left, and likewise right.
    lay = layout(state)
    i = lay.rank[obj.name]
    lo_bound = state.counter.lo + lay.width_between(0, i)
    hi_bound = state.counter.hi - lay.width_between(i + 1, len(lay.order)) - w
    return [(max(a, lo_bound), min(b, hi_bound)) for a, b in pieces if min(b, hi_bound) >= max(a, lo_bound) - EPS]


def free_of_others(pieces: Pieces, obj: Obj, state: State) -> Pieces:
    """Remove the left edges at which ``obj`` would overlap another object's current place."""
    if not pieces:
        return pieces
    w, lay = obj.width, layout(state)
    # Only objects whose cut (x - w, hi) can reach a piece matter: bisect for them.
    lo = bisect.bisect_left(lay.xs, min(a for a, _ in pieces) - lay.max_width)
    hi = bisect.bisect_right(lay.xs, max(b for _, b in pieces) + w + EPS)
    return _subtract(pieces, [(o.x - w, o.hi) for o in lay.order[lo:hi] if o.name != obj.name])


def _points(pieces: Pieces, near: float) -> list[float]:
    """Candidate points of each piece: the point nearest ``near`` and both ends."""
    pts: list[float] = []
    for a, b in pieces:
        for p in (min(max(near, a), b), a, b):
            p = snap(p)
            if p not in pts:
                pts.append(p)
    return pts


def _nearest(pieces: Pieces, near: float, exclude: float | None = None) -> list[float]:
    pts = _points(pieces, near)
    if exclude is not None:
        pts = [p for p in pts if abs(p - exclude) > 1e-6]
    return sorted(pts, key=lambda p: (abs(p - near), p))


def locs_in_region(obj: Obj, region: Interval, state: State, goal: Goal, *, exclude_current: bool) -> list[float]:
    """Places inside ``region``: free now first (nearest first), then ones needing clutter moved."""
    x = state[obj.name].x
    exclude = x if exclude_current else None
    pieces = allowed_pieces(obj, region, state, goal)
    free = _nearest(free_of_others(pieces, obj, state), x, exclude)
    busy = _nearest(pieces, x, exclude)
    lay = layout(state)
    # A busy place must overlap each neighbour clearly (it is then an offender that
    # ClearX makes move) or not at all: a sliver below the contact tolerance would be
    # ignored by ClearX and planned as a real overlap.
    return free + [p for p in busy if p not in free and not lay.grazes(p, p + obj.width, obj.name, CLEAR)]


def generate_locs_in_region(b: Bindings, state: State, goal: Goal) -> Iterable[float]:
    """Choose ``l`` for ``In(obj, region)``: places in the region, never where it is now."""
    return locs_in_region(b.obj, b.region, state, goal, exclude_current=True)


def generate_overlapping_locs(b: Bindings, state: State, goal: Goal) -> Iterable[float]:
    """Choose ``l`` for ``Overlaps(obj, span)``: left edges at which ``obj`` overlaps ``span`` clearly.

    Inside the span when the object fits (nearest first), else straddling it;
    "clearly" is more than the contact tolerance, so that ``holds`` agrees.
    """
    obj: Obj = b.obj
    span: Interval = b.span
    margin = CLEAR + TOL + 1e-5  # beyond the snapping grid (1e-6)
    lo, hi = span.lo + margin - obj.width, span.hi - margin  # open range of left edges
    if hi <= lo:
        return []
    reach = Interval(max(state.counter.lo, lo), min(state.counter.hi, hi + obj.width))
    return locs_in_region(obj, reach, state, goal, exclude_current=True)


def generate_start_locs(b: Bindings, state: State, goal: Goal) -> Iterable[float]:
    """Choose ``l_start`` for PickPlace: here first; elsewhere only when the goal needs it.

    A start other than the object's current place is offered in two cases:
    the goal implies the object must first visit a region (the sink when it
    must get clean, the stove when it must get cooked), or staying here is
    incompatible with the rest of the goal (the object must make way first
    and come back). Offering other starts freely lets abstract plans hide a
    move's swept volume in a level-0 step before it (a "ladder" of short
    moves) — the cheat that dominated planning time and plan length.
    """
    obj: Obj = b.obj
    here = state[obj.name].x
    out: list[float] = [] if abs(here - b.loc) <= 1e-6 else [here]
    wanted: list[str] = []
    if Cooked(obj) in goal and not state[obj.name].cooked:
        wanted.append("stove")
    if Clean(obj) in goal and not state[obj.name].clean:
        wanted.append("sink")
    pending = anticipated(state, goal)
    blocked = _here_blocked(obj, here, state, goal, pending)
    if blocked:
        for name in ("stove", "sink", STORAGE):
            if name not in wanted:
                wanted.append(name)
    for name in wanted:
        if name not in state.region_names:
            continue
        for p in locs_in_region(obj, state.region(name), state, goal, exclude_current=True):
            if abs(p - b.loc) > 1e-6 and p not in out:
                out.append(p)
                break
    if blocked:
        for p in free_counter_spots(obj, state, goal):
            if abs(p - b.loc) > 1e-6 and p not in out:
                out.append(p)
    # Prefer starts compatible with the work the goal still needs (objects to be
    # cooked on the stove, washed in the sink): a stable sort keeps the rest in order.
    if pending:
        check = OrderingChecker.for_state(state)
        out.sort(key=lambda p: check([*pending, ObjLoc(obj, p)]) is not None)
    return out


def _here_blocked(obj: Obj, here: float, state: State, goal: Goal, pending: list[In]) -> bool:
    """Return True if ``obj`` staying where it is contradicts the goal's other objects.

    Fluents about ``obj`` itself are what the move achieves, and ``ClearX``
    spans ignore the mover's old place (it regresses to ``ClearX(r, X ∪ {obj})``),
    so only other objects' placements can make "start here" impossible.
    """
    stay = ObjLoc(obj, here)
    rest: list = []
    for cls, fs in goal.index.by_type.items():  # groups in canonical order
        if not issubclass(cls, PLACEMENTS):
            continue  # Clean, Cooked: neither contradict a place nor enter the ordering check
        for f in fs:
            if isinstance(f, ClearX):
                rest.append(ClearX(f.span, f.excluded | {obj.name}))
            elif obj.name not in f.objects():
                rest.append(f)
    if any(stay.contradicts(f) for f in rest):
        return True
    # The work still pending (another object's visit to the sink or stove) counts too:
    # the need to make way appears deeper in the regression than the current goal.
    others = [f for f in pending if f.obj != obj]
    return OrderingChecker.for_state(state)([*rest, *others, stay]) is not None


def anticipated(state: State, goal: Goal) -> list[In]:
    """The placements the goal's unfinished work will need: cooking on the stove, washing in the sink."""
    out: list[In] = []
    for f in goal:
        if isinstance(f, Cooked) and not state[f.obj.name].cooked and "stove" in state.region_names:
            if state[f.obj.name].clean or Clean(f.obj) not in goal:
                out.append(In(f.obj, state.region("stove")))
                break
        elif isinstance(f, Clean) and not state[f.obj.name].clean and "sink" in state.region_names:
            out.append(In(f.obj, state.region("sink")))
            break
    return out


def free_counter_spots(obj: Obj, state: State, goal: Goal) -> list[float]:
    """Out-of-the-way places on free counter: the far end of each stretch outside every region.

    "Far" is away from the sink and stove; an object parked there, packed
    against its neighbours, leaves the most room for the work in between.
    """
    w = obj.width
    pieces = allowed_pieces(obj, state.counter, state, goal)
    for r in state.regions:
        pieces = _cut(pieces, r.lo - w, r.hi)
    work = [state.region(n) for n in WORK_REGIONS if n in state.region_names]
    centre = sum((r.lo + r.hi) / 2 for r in work) / len(work) if work else state.counter.lo
    spots = [snap(a if abs(a - centre) > abs(b - centre) else b) for a, b in pieces]
    return sorted(set(spots), key=lambda p: (-abs(p - centre), p))


def generate_park_locs(b: Bindings, state: State, goal: Goal) -> Iterable[float]:
    """Choose ``l`` for ``¬Overlaps(obj, span)``: a parking place out of the way.

    Preference: no knock-on pushes (the path and the spot are free now), out
    of storage, then farthest from where the object is (tight against the next
    object, less room for the objects in between, which keeps free counter
    contiguous and lets independently planned parkings pack without
    colliding); then, in the same order, places that need other objects
    moved. Last of all, places in the sink or on the stove: where the work
    happens, but parking may use any place the goal being regressed does not
    need (a cooked object parked on the stove's far end while the next one
    cooks beside it, when the counter ends there).
    """
    obj: Obj = b.obj
    span: Interval = b.span
    w = obj.width
    here = state[obj.name].x
    work = tuple(state.region(n) for n in WORK_REGIONS if n in state.region_names)
    busy = allowed_pieces(obj, state.counter, state, goal, (span,))

    storage = state.region(STORAGE) if STORAGE in state.region_names else None

    def in_storage(p: float) -> bool:
        return storage is not None and storage.overlap(p, p + w) > EPS

    lay = layout(state)

    def knock_on(p: float) -> bool:
        return lay.hits(min(here, p), max(here, p) + w, obj.name)

    def in_work(p: float) -> bool:
        return any(r.overlap(p, p + w) > EPS for r in work)

    def preference(p: float) -> tuple[bool, bool, bool, float, float]:
        return (in_work(p), knock_on(p), in_storage(p), -abs(p - here), p)

    free = free_of_others(busy, obj, state)
    cands = _park_points(free, obj, here, state) + [
        p for p in _park_points(busy, obj, here, state) if not lay.grazes(p, p + w, obj.name, CLEAR)]
    return sorted(set(cands), key=preference)


def park_gap(state: State) -> float:
    """The clearance parking leaves between neighbours: ``PARK_GAP``, or 0 on a tight counter.

    The counter is tight when some visit still to be made (an object not yet
    clean to the sink, one not yet cooked to the stove) fits with the objects
    packed abutting but not with ``PARK_GAP`` between neighbours. Gaps left by
    earlier parkings cannot be closed later (closing one is a push by at most
    the contact tolerance, a graze no ``ClearX`` asks for), so on a tight counter
    they would use up the room the visit needs and HPN would act, then fail.
    Problems with room for the gaps park exactly as before.
    """
    return state.memo("park_gap", _park_gap)


#: Per order of objects (counter, widths, regions): whether each object's visit to the sink or the
#: stove fits abutting but not with parking gaps. A checker's verdict depends on the order only,
#: never on positions or on what is clean, so a run computes each at most once (a few orders are kept).
_TIGHT: OrderedDict[tuple, dict[tuple[str, str], bool]] = OrderedDict()


def _park_gap(state: State) -> float:
    """:func:`park_gap`, computed once per state from verdicts kept per order of objects."""
    names = state.region_names
    key = (state.counter.lo, state.counter.hi, tuple((o.name, o.width) for o in state.in_counter_order()),
           tuple((r.name, r.lo, r.hi) for r in state.regions))
    verdicts = _TIGHT.get(key)
    if verdicts is None:
        verdicts = _TIGHT[key] = {}
        if len(_TIGHT) > 8:
            _TIGHT.popitem(last=False)
    for o in state.objects:
        for region, done in (("sink", o.clean), ("stove", o.cooked)):
            if done or region not in names:
                continue
            tight = verdicts.get((o.name, region))
            if tight is None:
                visit = [In(o.obj, state.region(region))]
                tight = verdicts[(o.name, region)] = (
                    OrderingChecker.for_state(state, overlap=-PARK_GAP)(visit) is not None
                    and OrderingChecker.for_state(state, overlap=0.0)(visit) is None)
            if tight:
                return 0.0
    return PARK_GAP


def _park_points(pieces: Pieces, obj: Obj, here: float, state: State) -> list[float]:
    """Candidate parking spots of each piece: nearest to ``here``, and the far end less a reserve.

    The objects between ``obj`` and the far end of a piece cannot be passed,
    so if they must make way too (typically they are the other offenders of
    the same ``Clear``) they will be packed there beside it: the far spot
    leaves room for them (the no-passing bounds already do at the counter's
    ends), with :func:`park_gap` clearance between neighbours. Without the reserve, two objects whose parking is
    planned independently (each in the other's regression past) would be
    sent to the same far spot.
    """
    pts: list[float] = []
    w = obj.width
    lay = layout(state)
    n = len(lay.order)
    # Others strictly right of ``here`` are order[r:], strictly left order[:l] (obj itself excluded).
    r = bisect.bisect_right(lay.xs, here)
    l_ = bisect.bisect_left(lay.xs, here)
    # The no-passing bounds already leave room for every object beyond obj at the counter's ends.
    hi_bound = state.counter.hi - lay.width_between(r, n) - w
    lo_bound = state.counter.lo + lay.width_between(0, l_)
    n_right = n - r
    n_left = n - 1 - n_right
    gap = park_gap(state)
    for a, b in pieces:
        near = min(max(here, a), b)
        if a >= here:
            if b >= hi_bound - EPS:
                far = b - gap * n_right
            else:
                j = bisect.bisect_left(lay.xs, b + w)  # here < o.x < b + w
                far = b - lay.width_between(r, j) - gap * (max(j - r, 0) + 1)
        else:
            if a <= lo_bound + EPS:
                far = a + gap * n_left
            else:
                i = bisect.bisect_right(lay.his, a)  # a < o.hi and o.x < here
                far = a + lay.width_between(i, l_) + gap * (max(l_ - i, 0) + 1)
        for p in (near, far):
            p = snap(p)
            if a - EPS <= p <= b + EPS and p not in pts:
                pts.append(p)
    return pts
