"""Hypothesis strategies for kitchen states, fluents and regression cases (one module, shared by the tests).

The strategies build the interesting cases directly instead of drawing
blindly and discarding (an ``assume`` that throws away most examples tests
almost nothing):

* :func:`related_pairs`: two fluents about the *same* object or about
  overlapping / nested spans, with coordinates at the tolerances where the
  inference rules switch (``TOL``, ``SEP``, ``CLEAR``); the first one mostly
  holds in the drawn state (so ``entails`` is tested where it matters).
* :func:`kitchen_cases`: an operator instance (PickPlace, Wash, Cook; concrete
  or abstract at level 0) and a goal made of its target, fluents that hold in
  the state (most survive the step; some the step makes false, which
  regression must catch), fluents that hold after the step, and fluents about
  the moved object and its path, so the pre-image usually holds in the state.
* :func:`thermo_cases`: a user domain (a thermostat) whose operator's
  precondition is drawn *equal to*, *entailed by* or *entailing* its own
  target, at level 0 or 1, with a state that satisfies the pre-image a sound
  regression must give.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hypothesis import strategies as st

from hpn import REJECT, Bindings, Domain, Fluent, Goal, Operator, Outcome, Pre
from hpn.fluents.kitchen import Clean, ClearX, Cooked, In, ObjLoc, Overlaps
from hpn.geometry.line import Interval, swept_volume
from hpn.numbers import CLEAR, EPS, SEP, TOL, snap
from hpn.operators.base import OperatorInstance
from hpn.operators.kitchen_1d import domain as kitchen_domain
from hpn.world.kitchen_1d.state import ObjectState, State

COUNTER = Interval(0.0, 10.0)
REGIONS = (Interval(0.0, 2.5, "warehouse"), Interval(4.0, 5.5, "sink"), Interval(6.0, 7.5, "stove"))
NAMES = ("a", "b", "c", "d")

coord = st.integers(0, 400).map(lambda i: snap(i * 0.025))
width = st.integers(8, 40).map(lambda i: snap(i * 0.025))

#: Distances at which the kitchen's inference rules switch (and a few just beyond).
_EDGES = (0.0, EPS, TOL, SEP, CLEAR, CLEAR + TOL, CLEAR + TOL + 2e-6, 2 * CLEAR, 0.05, 0.3)
#: An offset: exactly at a tolerance edge (either sign) or small and arbitrary.
offset = st.one_of(
    st.sampled_from(sorted({s * e for e in _EDGES for s in (1.0, -1.0)})),
    st.integers(-300, 300).map(lambda i: i * 1e-4),
)


# ------------------------------------------------------------------ states
@st.composite
def states(draw: st.DrawFn, min_objects: int = 1, max_objects: int = 4) -> State:
    """A valid layout: non-overlapping objects on the counter, random attributes."""
    n = draw(st.integers(min_objects, max_objects))
    widths = [draw(width) for _ in range(n)]
    slack = COUNTER.length - sum(widths)
    # Free space before each object and after the last, in shares (the simplest draw spreads them evenly;
    # a share of 0 puts an object against its neighbour or the counter's end).
    shares = [draw(st.integers(0, 8).map(lambda i: (i + 4) % 9)) for _ in range(n + 1)]
    total = sum(shares) or 1
    objs = []
    x = 0.0
    for name, w, share in zip(NAMES, widths, shares):
        x += slack * share / total
        objs.append(ObjectState(name, snap(x), w, draw(st.booleans()), draw(st.booleans())))
        x += w
    s = State(COUNTER, REGIONS, tuple(objs))
    # snapping may create tiny overlaps: reject those layouts
    order = s.in_counter_order()
    if any(a.hi > b.x + 1e-9 for a, b in zip(order, order[1:])) or order[-1].hi > COUNTER.hi:
        return draw(states(min_objects, max_objects))
    return s


def gap_around(s: State, name: str) -> tuple[float, float]:
    """The free stretch of counter that ``name`` lies in: from its left neighbour's right edge to its right one's left edge."""
    order = s.in_counter_order()
    i = [o.name for o in order].index(name)
    lo = order[i - 1].hi if i > 0 else s.counter.lo
    hi = order[i + 1].x if i + 1 < len(order) else s.counter.hi
    return lo, hi


def free_gaps(s: State) -> list[tuple[float, float]]:
    """The free stretches of the counter between objects (and its ends)."""
    out, x = [], s.counter.lo
    for o in s.in_counter_order():
        if o.x > x:
            out.append((x, o.x))
        x = max(x, o.hi)
    if s.counter.hi > x:
        out.append((x, s.counter.hi))
    return out


@st.composite
def placed_in(draw: st.DrawFn, s: State, name: str, region: Interval) -> State:
    """``s`` with ``name`` moved into ``region`` if some free part of it has room (else ``s``)."""
    o = s[name]
    others = State(s.counter, s.regions, tuple(p for p in s.objects if p.name != name))
    room = [(max(a, region.lo), min(b, region.hi)) for a, b in free_gaps(others)]
    room = [(a, b) for a, b in room if b - a >= o.width]
    if not room:
        return s
    a, b = draw(st.sampled_from(room))
    x = snap(a + draw(st.floats(0, 1)) * (b - a - o.width))
    if x + o.width > b + 1e-12:
        x = a
    return s.with_object(ObjectState(name, x, o.width, o.clean, o.cooked))


# ------------------------------------------------------------------ fluents
spans = st.one_of(
    st.sampled_from(REGIONS),
    st.tuples(coord, coord).map(lambda t: Interval(min(t), max(t) + 0.05)),
)


def subsets(names: Any) -> st.SearchStrategy:
    """Sets of object names (the empty set when there are none)."""
    names = sorted(names)
    return st.frozensets(st.sampled_from(names)) if names else st.just(frozenset())


def _interval(lo: float, hi: float) -> Interval:
    lo, hi = snap(lo), snap(hi)
    return Interval(min(lo, hi), max(lo, hi))


#: How far a span reaches into another one: around the distances where "overlaps" and "clear" switch.
INTO = (0.0, EPS, TOL / 2, TOL, SEP, CLEAR - TOL, CLEAR, CLEAR + TOL / 2, CLEAR + TOL, CLEAR + TOL + 2e-6, 0.05)


@st.composite
def perturbed(draw: st.DrawFn, span: Interval) -> Interval:
    """A span related to ``span``: itself (a region keeps its name), its ends moved by tolerance-sized
    offsets, or a span reaching a tolerance-sized distance into it from either side."""
    pick = draw(st.integers(0, 3))
    if pick == 0:
        return _interval(span.lo + draw(offset), span.hi + draw(offset))
    if pick == 1:
        return span
    e, length = draw(st.sampled_from(INTO)), draw(st.sampled_from((0.0, 0.1, 0.5, 2.0)))
    if pick == 2:
        return _interval(span.hi - e, span.hi - e + length)
    return _interval(span.lo + e - length, span.lo + e)


def fluents_for(state: State) -> st.SearchStrategy:
    """Fluents about the objects of ``state`` (true or false in it), unrelated to each other."""
    objs = st.sampled_from([o.obj for o in state.objects])
    names = st.frozensets(st.sampled_from(state.names))
    near = st.one_of(coord, st.sampled_from([o.x for o in state.objects]))
    return st.one_of(
        st.builds(ObjLoc, objs, near),
        st.builds(In, objs, st.sampled_from(REGIONS)),
        st.builds(Overlaps, objs, spans, st.booleans()),
        st.builds(ClearX, spans, names),
        st.builds(Clean, objs),
        st.builds(Cooked, objs),
    )


#: The kinds of kitchen fluent the pair strategies draw (``attr``: Clean or Cooked).
KINDS = ("ObjLoc", "In", "Overlaps", "NotOverlaps", "ClearX", "attr")


@st.composite
def fluent_about(draw: st.DrawFn, s: State, name: str, span: Interval, kind: str | None = None) -> Fluent:
    """A fluent (true or false) about object ``name`` or about ``span``, placed near their edges."""
    o = s[name].obj
    w = o.width
    if kind is None:
        kind = draw(st.sampled_from(("ObjLoc", "In", "Overlaps", "NotOverlaps", "ClearX", "ClearX", "attr")))
    if kind == "ObjLoc":
        anchor = draw(st.sampled_from((s[name].x, span.lo, span.hi - w, span.lo - w, span.hi,
                                       *(p.x for p in s.objects), *(p.hi for p in s.objects))))
        return ObjLoc(o, anchor + draw(offset))
    if kind == "In":
        return In(o, draw(st.one_of(st.just(span), st.sampled_from(REGIONS))))
    if kind in ("Overlaps", "NotOverlaps"):
        return Overlaps(o, span, kind == "Overlaps")
    if kind == "ClearX":
        return ClearX(span, draw(subsets(s.names)))
    return draw(st.sampled_from((Clean, Cooked)))(o)


def span_of(f: Fluent, s: State) -> Interval:
    """The counter interval a fluent is about (an object's place for ObjLoc, Clean and Cooked)."""
    if isinstance(f, ObjLoc):
        return _interval(f.lo, f.hi)
    if isinstance(f, In):
        return f.region
    if isinstance(f, (Overlaps, ClearX)):
        return f.span
    o = s[f.obj.name]  # type: ignore[attr-defined]
    return _interval(o.x, o.hi)


@st.composite
def true_fluent(draw: st.DrawFn, s: State, name: str | None = None, kind: str | None = None) -> Fluent:
    """A fluent that holds in ``s`` by construction (about ``name`` if given), close to where it stops holding."""
    o = s[name] if name is not None else draw(st.sampled_from(s.objects))
    lo, hi = gap_around(s, o.name)
    inside = st.sampled_from((0.0, TOL, SEP, CLEAR, 0.05, 0.3))
    if kind is None:
        kind = draw(st.sampled_from(("ObjLoc", "In", "In", "Overlaps", "NotOverlaps", "ClearX", "ClearX", "attr")))
    if kind == "ObjLoc":
        return ObjLoc(o.obj, o.x + draw(st.sampled_from((0.0, TOL, -TOL, TOL / 2, -TOL / 2))))
    if kind == "In":
        regions = [r for r in s.regions if r.contains(o.x, o.hi, tol=TOL)]
        grown = _interval(o.x - draw(st.sampled_from((-TOL, 0.0, TOL, SEP, 0.05, 0.5))),
                          o.hi + draw(st.sampled_from((-TOL, 0.0, TOL, SEP, 0.05, 0.5))))
        return In(o.obj, draw(st.sampled_from([grown, *regions])))
    if kind == "Overlaps":
        a = o.x + draw(st.floats(-1.0, max(o.width - 2 * CLEAR, 0.0)).map(snap))
        b = max(a, o.x) + 2 * CLEAR + draw(st.floats(0.0, 1.0).map(snap))
        return Overlaps(o.obj, _interval(a, b), True)
    if kind == "NotOverlaps":
        # A span ending at most CLEAR into o, from the left or from the right.
        into = min(CLEAR, draw(inside))
        length = draw(st.floats(0.0, 1.5).map(snap))
        if draw(st.booleans()):
            return Overlaps(o.obj, _interval(o.x + into - length, o.x + into), False)
        return Overlaps(o.obj, _interval(o.hi - into, o.hi - into + length), False)
    if kind == "ClearX":
        # A stretch of the free gap next to o, ends up to CLEAR into the neighbours; o itself excluded or not.
        a = lo - min(CLEAR, draw(inside))
        b = hi + min(CLEAR, draw(inside))
        include_o = draw(st.booleans())
        if include_o:
            return ClearX(_interval(a, b), frozenset({o.name}) | draw(subsets(s.names)))
        left = draw(st.booleans())
        span = _interval(a, o.x + min(CLEAR, draw(inside))) if left else _interval(o.hi - min(CLEAR, draw(inside)), b)
        return ClearX(span, draw(subsets(n for n in s.names if n != o.name)))
    if o.clean or o.cooked:
        return Clean(o.obj) if o.clean and (not o.cooked or draw(st.booleans())) else Cooked(o.obj)
    return draw(st.sampled_from((Clean, Cooked)))(o.obj)  # false: attributes cannot be made true by placing


def witnesses(f: Fluent, s: State) -> list[State]:
    """States made from ``s`` in which ``f`` holds *at the edges of its tolerance* (valid layouts).

    For a fluent about one object's place (ObjLoc, In, Overlaps) the object is
    put at each extreme position where ``f`` still holds (objects it would
    overlap are taken off the counter); for ClearX, each object outside the
    span's exclusions is in turn put where it just touches the span; ``s``
    itself is included when ``f`` holds in it. An inference rule that is too
    generous by a tolerance shows on these states, not on random ones.
    """
    out = [s] if f.holds(s) else []
    placements: list[tuple[str, float]] = []
    if isinstance(f, ObjLoc):
        placements = [(f.obj.name, f.loc + d) for d in (-TOL, TOL)]
    elif isinstance(f, In):
        placements = [(f.obj.name, f.region.lo - TOL), (f.obj.name, f.region.hi - f.obj.width + TOL)]
    elif isinstance(f, Overlaps):
        w, sp = f.obj.width, f.span
        into = CLEAR + 2e-6 if f.value else CLEAR  # just enough / as much as allowed
        placements = [(f.obj.name, sp.lo - w + into), (f.obj.name, sp.hi - into)]
        if not f.value:
            placements += [(f.obj.name, sp.lo - w - 0.1), (f.obj.name, sp.hi + 0.1)]
    elif isinstance(f, ClearX):
        for p in s.objects:
            if p.name not in f.excluded:
                placements += [(p.name, f.span.lo - p.width + CLEAR), (p.name, f.span.hi - CLEAR)]
    for name, x in placements:
        if name not in s:
            continue
        o = s[name]
        x = snap(x)
        if x < s.counter.lo or x + o.width > s.counter.hi:
            continue
        keep = tuple(p for p in s.objects if p.name != name and (p.hi <= x + 1e-9 or p.x >= x + o.width - 1e-9))
        w = State(s.counter, s.regions, (*keep, ObjectState(name, x, o.width, o.clean, o.cooked)))
        if f.holds(w):
            out.append(w)
    return out


def mentions(f: Fluent, s: State) -> bool:
    """True if every object ``f`` names is in ``s`` (so it can be evaluated there)."""
    return all(n in s for n in f.objects()) and (getattr(f, "obj", None) is None or f.obj.name in s)  # type: ignore[attr-defined]


#: Small amounts by which a span is grown (positive) or shrunk (negative) around a containment edge:
#: multiples of TOL / 2 up to 3 TOL, a float-noise nudge, and the CLEAR-sized ones.
_margin = st.one_of(
    st.integers(-6, 6).map(lambda k: k * TOL / 2),
    st.sampled_from((EPS, -EPS, 2 * EPS, CLEAR, -CLEAR, CLEAR + TOL, -(CLEAR + TOL), 0.05, 0.3)),
)


def kind_of(f: Fluent) -> str:
    """The :data:`KINDS` entry of a fluent."""
    if isinstance(f, Overlaps):
        return "Overlaps" if f.value else "NotOverlaps"
    if isinstance(f, (Clean, Cooked)):
        return "attr"
    return type(f).__name__


@st.composite
def weaker(draw: st.DrawFn, f: Fluent, s: State, kind: str | None = None) -> Fluent | None:
    """A fluent of ``kind`` that ``f`` (nearly) entails: same object, spans grown or shrunk by
    tolerance-sized margins; None if ``f`` entails nothing of that kind.

    Near the edges some of these are *not* entailed: that is the point, the
    inference rules must tell which.
    """
    m1, m2 = draw(_margin), draw(_margin)
    options: dict[str, Any] = {}
    if isinstance(f, ObjLoc):
        o, lo, hi = f.obj, f.lo, f.hi
        gap = abs(m1)
        options = {
            "In": lambda: In(o, _interval(lo - m1, hi + m2)),
            "Overlaps": lambda: Overlaps(o, _interval(lo + m1, hi - m2), True),
            "NotOverlaps": lambda: (Overlaps(o, _interval(hi + gap, hi + gap + 0.5), False) if draw(st.booleans())
                                    else Overlaps(o, _interval(lo - gap - 0.5, lo - gap), False)),
        }
    elif isinstance(f, In):
        grown = _interval(f.region.lo - m1, f.region.hi + m2)
        options = {"In": lambda: In(f.obj, grown), "Overlaps": lambda: Overlaps(f.obj, grown, True),
                   "NotOverlaps": lambda: Overlaps(f.obj, _interval(f.region.hi + abs(m1), f.region.hi + 1.0), False)}
    elif isinstance(f, Overlaps):
        if f.value:
            options = {"Overlaps": lambda: Overlaps(f.obj, _interval(f.span.lo - m1, f.span.hi + m2), True)}
        else:
            options = {"NotOverlaps": lambda: Overlaps(f.obj, _interval(f.span.lo + m1, f.span.hi - m2), False)}
    elif isinstance(f, ClearX):
        inner = _interval(f.span.lo + m1, f.span.hi - m2)
        outside = [n for n in s.names if n not in f.excluded]
        options = {"ClearX": lambda: ClearX(inner, f.excluded | draw(subsets(s.names)))}
        if outside:
            options["NotOverlaps"] = lambda: Overlaps(s[draw(st.sampled_from(outside))].obj, inner, False)
    else:
        options = {"attr": lambda: f}
    if kind is None:
        kind = draw(st.sampled_from(sorted(options)))
    make = options.get(kind)
    return None if make is None else make()


@st.composite
def related_pairs(draw: st.DrawFn, kinds: tuple[str, str] | None = None) -> tuple[State, Fluent, Fluent]:
    """A state and two fluents about the same object or overlapping spans; the first mostly holds.

    The second is a (nearly) entailed variant of the first, or any fluent
    about the same object / a span near the first's. ``kinds`` fixes the two
    fluents' :data:`KINDS` (so every combination gets its share of examples).
    """
    kf, kg = kinds if kinds is not None else (None, None)
    s = draw(states())
    o = draw(st.sampled_from(s.objects))
    if draw(st.integers(0, 2)) < 2:
        f = draw(true_fluent(s, o.name, kf))
    else:
        f = draw(fluent_about(s, o.name, draw(perturbed(span_of(ObjLoc(o.obj, o.x), s))), kf))
    if kg is None:
        kg = draw(st.sampled_from(KINDS))
    if draw(st.booleans()):
        g = draw(weaker(f, s, kg))
        if g is not None:
            return s, f, g
    span = draw(perturbed(span_of(f, s)))
    subject = getattr(f, "obj", None)
    same = subject.name if subject is not None and draw(st.integers(0, 3)) < 3 else draw(st.sampled_from(s.names))
    return s, f, draw(fluent_about(s, same, span, kg))


# ------------------------------------------------------------------ kitchen regression cases
@dataclass(frozen=True)
class Case:
    """A regression case: ``inst`` regressed from ``goal``; ``state`` is where the pre-image is tested."""

    state: State
    domain: Domain
    inst: OperatorInstance
    goal: Goal
    kind: str  # for statistics: what was drawn

    def __repr__(self) -> str:  # what Hypothesis prints for a falsifying example
        objs = ", ".join(f"{o.name}[{o.x:g}, {o.hi:g}]{' clean' if o.clean else ''}{' cooked' if o.cooked else ''}"
                         for o in self.state.in_counter_order())
        return f"Case({self.kind}: {self.inst!r}; goal {self.goal}; state {objs})"

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:
        p.text(repr(self))


def _effect_state(s: State, inst: OperatorInstance) -> State:
    """The state the step's effects describe (for drawing goal fluents that hold after it)."""
    o = s[inst.bindings.obj.name]
    if inst.name == "PickPlace":
        return s.with_object(ObjectState(o.name, inst.bindings.loc, o.width, o.clean, o.cooked))
    if inst.name == "Wash":
        return s.with_object(ObjectState(o.name, o.x, o.width, True, o.cooked))
    return s.with_object(ObjectState(o.name, o.x, o.width, o.clean, True))


@st.composite
def kitchen_cases(draw: st.DrawFn, abstract: bool | None = None, operator: str | None = None) -> Case:
    """A kitchen operator instance, a goal it is regressed from, and a state that mostly satisfies the pre-image.

    ``abstract`` True: level 0 (PickPlace without its path precondition, Wash
    and Cook without being in the sink / on the stove); False: concrete;
    None: either. ``operator`` fixes the operator (default: any).
    """
    s = draw(states(min_objects=2))
    kind = operator or draw(st.sampled_from(("PickPlace", "PickPlace", "Wash", "Cook")))
    o = draw(st.sampled_from(s.objects))
    is_abstract = draw(st.booleans()) if abstract is None else abstract
    if kind != "PickPlace":
        # Mostly put it where the concrete step needs it (abstract steps get there by refinement),
        # clean if it is to be cooked, and not yet washed / cooked (so the step has work to do).
        # (Hypothesis favours small integers: "< 3" is the common branch.)
        if draw(st.integers(0, 3)) < 3 and (not is_abstract or draw(st.booleans())):
            s = draw(placed_in(s, o.name, s.region("sink" if kind == "Wash" else "stove")))
        p = s[o.name]
        clean = p.clean if kind == "Wash" else draw(st.integers(0, 3)) < 3
        s = s.with_object(ObjectState(o.name, p.x, p.width,
                                      clean and not (kind == "Wash" and draw(st.integers(0, 3)) < 3),
                                      p.cooked and not (kind == "Cook" and draw(st.integers(0, 3)) < 3)))
        o = s[o.name]
    d = kitchen_domain(s)
    op = d.operator(kind)
    level = 0 if is_abstract else op.max_level
    if kind == "PickPlace":
        lo, hi = gap_around(s, o.name)
        choices = [
            st.floats(0, 1).map(lambda u: snap(lo + u * max(hi - lo - o.width, 0.0))),  # a clear path
            st.sampled_from((lo, hi - o.width)).flatmap(lambda x: offset.map(lambda e: snap(x + e))),  # at a neighbour
            coord,  # anywhere (the path may be blocked)
        ]
        if draw(st.integers(0, 7)) == 7:
            loc = o.x  # no move
        else:
            loc = draw(st.one_of(*choices).filter(lambda x: s.counter.lo <= x and x + o.width <= s.counter.hi))
        pick = draw(st.integers(0, 5))
        # Mostly from where it is; sometimes from where it is to go (the precondition ObjLoc(o, l_start)
        # then equals the target) or from a little off.
        start = loc if pick == 5 else (snap(max(0.0, o.x + draw(offset))) if pick == 4 else o.x)
        target: Fluent = ObjLoc(o.obj, loc)
        b = Bindings.of(obj=o.obj, loc=loc, l_start=start)
        label = f"PickPlace@{level}" + (" start=target" if start == loc else "")
    else:
        target = (Clean if kind == "Wash" else Cooked)(o.obj)
        b = Bindings.of(obj=o.obj)
        label = f"{kind}@{level}"
    inst = OperatorInstance(op, target, b, level)
    after = _effect_state(s, inst)
    path = swept_volume(o.x, after[o.name].x, o.width)
    moved = after[o.name]
    # Spans reaching a tolerance-sized distance into the object's new place, from either side.
    into = st.sampled_from((0.0, TOL, SEP, CLEAR, CLEAR + TOL / 2, CLEAR + TOL, CLEAR + TOL + 2e-6, 0.05))
    edge_span = st.one_of(
        st.tuples(into, st.floats(0.0, 2.0).map(snap)).map(lambda t: _interval(moved.x + t[0] - t[1], moved.x + t[0])),
        st.tuples(into, st.floats(0.0, 2.0).map(snap)).map(lambda t: _interval(moved.hi - t[0], moved.hi - t[0] + t[1])),
    )
    at_edges = st.one_of(
        st.builds(ClearX, edge_span, subsets(n for n in s.names if n != o.name)),
        st.builds(Overlaps, st.just(o.obj), edge_span, st.booleans()),
    )
    sources = st.one_of(
        at_edges,  # where "clear" and "overlaps" switch, at the step's destination
        at_edges,
        true_fluent(s),  # holds before: usually survives (regression must catch those that do not)
        true_fluent(s, o.name),  # ... about the object that moves
        true_fluent(after),  # holds after the step
        true_fluent(after, o.name),
        st.sampled_from(s.names).flatmap(lambda n: fluent_about(s, n, path)),  # about the path
        fluents_for(s),  # unrelated
    )
    # What abstract Wash/Cook keep: attributes (true before or after the step).
    attrs = st.sampled_from([f for p in s.objects for f in (Clean(p.obj), Cooked(p.obj)) if f.holds(s) or f.holds(after)]
                            or [target])
    if level < op.max_level and kind != "PickPlace":
        sources = st.one_of(attrs, attrs, sources)
    extra = draw(st.lists(sources, min_size=0, max_size=4))
    return Case(s, d, inst, Goal(frozenset([target, *extra])), label)


# ------------------------------------------------------------------ a user domain: a thermostat
@dataclass(frozen=True, slots=True)
class AtLeast(Fluent):
    """temp >= t (entails AtLeast(u) for u <= t)."""

    t: float

    def holds(self, state: Any) -> bool:
        return bool(state["temp"] >= self.t - 1e-9)

    def _entails(self, other: Fluent) -> bool:
        return isinstance(other, AtLeast) and other.t <= self.t

    def _contradicts(self, other: Fluent) -> bool:
        return isinstance(other, AtMost) and other.t < self.t


@dataclass(frozen=True, slots=True)
class AtMost(Fluent):
    """temp <= t."""

    t: float

    def holds(self, state: Any) -> bool:
        return bool(state["temp"] <= self.t + 1e-9)

    def _entails(self, other: Fluent) -> bool:
        return isinstance(other, AtMost) and other.t >= self.t


def _below(b: Bindings, f: Fluent) -> Fluent | object:
    """AtMost(u) through heating to t: still true before if t <= u, made false otherwise."""
    assert isinstance(f, AtMost)
    return f if b.t <= f.t else REJECT


class Thermostat:
    """The thermostat world: ``("heat", t, need)`` raises the temperature to ``t`` if it is at least ``need``."""

    def __init__(self, temp: float) -> None:
        self.temp = temp

    def observe(self) -> dict:
        return {"temp": self.temp}

    def execute(self, command: tuple) -> Outcome:
        _, t, need = command
        if self.temp < need - 1e-9:
            return Outcome(False, "too cold", f"heating to {t} needs {need}, it is {self.temp}")
        self.temp = max(self.temp, t)
        return Outcome(True)


def heat_operator(delta: float, level: int) -> Operator:
    """``H``: achieves AtLeast(t); precondition AtLeast(t - delta) at ``level``.

    ``delta == 0``: the precondition is the target itself; ``delta > 0``: it is
    entailed by the target; ``delta < 0``: it entails the target.
    """
    return Operator(
        name="H",
        target=AtLeast,
        pre=(Pre(level, lambda b: AtLeast(b.t - delta), "warm enough"),),
        primitive=lambda b: ("heat", b.t, b.t - delta),
        regressors={AtMost: _below},
    )


@dataclass(frozen=True)
class ThermoCase:
    temp: float
    domain: Domain
    inst: OperatorInstance
    goal: Goal
    delta: float

    def __repr__(self) -> str:
        return (f"ThermoCase(temp={self.temp:g}; {self.inst!r} needs {self.inst.preconditions()} "
                f"(delta={self.delta:g}, level {self.inst.op.pre[0].level}); goal {self.goal})")

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:
        p.text(repr(self))


@st.composite
def thermo_cases(draw: st.DrawFn) -> ThermoCase:
    """A concrete H instance whose precondition is equal to / entailed by / entailing its target, and a goal."""
    delta = draw(st.sampled_from((0.0, 0.0, 1.0, 0.5, -1.0)))
    op = heat_operator(delta, draw(st.sampled_from((0, 1))))
    t = float(draw(st.integers(0, 6)))
    goal = [AtLeast(t)]
    if draw(st.booleans()):
        goal.append(AtMost(float(draw(st.integers(0, 8)))))
    if draw(st.booleans()):
        goal.append(AtLeast(float(draw(st.integers(0, 8)))))
    # Temperatures around every threshold in play (where a missing precondition shows).
    marks = sorted({t, t - delta, *(g.t for g in goal)})
    temp = draw(st.sampled_from(marks).flatmap(lambda m: st.sampled_from((m - 1.0, m - 0.5, m, m + 0.5))))
    inst = OperatorInstance(op, AtLeast(t), Bindings.of(t=t), op.max_level)
    return ThermoCase(temp, Domain("thermo", (op,)), inst, Goal(frozenset(goal)), delta)


# ------------------------------------------------------------------ polygons and boxes on the plane (2-D)

import shapely as _shapely  # noqa: E402
import shapely.affinity as _affinity  # noqa: E402

from hpn.geometry.minkowski import erode_box as _erode_box  # noqa: E402
from hpn.geometry.plane import Area as _Area  # noqa: E402

#: The kinds of polygon :func:`plane_polygons` draws: every one valid by construction.
POLYGON_KINDS = ("box", "convex", "triangle", "L", "U", "holed", "pinched_hole", "two_parts", "touching_parts",
                 "slanted")
#: Polygon vertices lie on a 5 cm grid (except the slanted kind, rotated off it), inside [0, 3] × [0, 3].
_PG = 0.05
#: How far a box drawn near an area is put from one of its vertices (each axis): at the tolerances.
NEAR_OFFSETS = tuple(sorted({s * d for d in (0.0, 2e-6, TOL, SEP, CLEAR, CLEAR + TOL, 0.01, 0.1) for s in (1, -1)}))


def _g(i: int) -> float:
    return snap(i * _PG)


@st.composite
def _grid_rect(draw: st.DrawFn, lo: int = 0, hi: int = 60, min_side: int = 6, max_side: int = 30) -> tuple[int, ...]:
    x0 = draw(st.integers(lo, hi - min_side))
    y0 = draw(st.integers(lo, hi - min_side))
    x1 = draw(st.integers(x0 + min_side, min(hi, x0 + max_side)))
    y1 = draw(st.integers(y0 + min_side, min(hi, y0 + max_side)))
    return x0, y0, x1, y1


def _box(x0: int, y0: int, x1: int, y1: int) -> Any:
    return _shapely.box(_g(x0), _g(y0), _g(x1), _g(y1))


@st.composite
def plane_polygons(draw: st.DrawFn, kind: str | None = None, name: str = "") -> _Area:
    """A valid polygonal :class:`~hpn.geometry.plane.Area` of a drawn kind (see :data:`POLYGON_KINDS`).

    Built so that it is valid without discarding: corners cut off a box (convex, slanted edges),
    a triangle, a box with a corner or a notch cut out (L, U), with one or two holes (one of them
    touching the outline at a point), two parts apart or touching at a corner, a rotated box.
    """
    kind = kind or draw(st.sampled_from(POLYGON_KINDS))
    if kind == "box":
        return _Area(_box(*draw(_grid_rect())), name)
    if kind == "convex":
        x0, y0, x1, y1 = draw(_grid_rect(min_side=8))
        c = [draw(st.integers(0, 3)) for _ in range(8)]
        pts = [(x0 + c[0], y0), (x1 - c[1], y0), (x1, y0 + c[2]), (x1, y1 - c[3]), (x1 - c[4], y1),
               (x0 + c[5], y1), (x0, y1 - c[6]), (x0, y0 + c[7])]
        return _Area(_shapely.Polygon([(_g(x), _g(y)) for x, y in pts]).convex_hull, name)
    if kind == "triangle":
        x0, y0, x1, y1 = draw(_grid_rect())
        k = draw(st.integers(x0, x1))
        pts = [(x0, y0), (x1, y0), (k, y1)] if draw(st.booleans()) else [(x0, y1), (x1, y1), (k, y0)]
        return _Area(_shapely.Polygon([(_g(x), _g(y)) for x, y in pts]), name)
    if kind in ("L", "U"):
        x0, y0, x1, y1 = draw(_grid_rect(min_side=8))
        ym = draw(st.integers(y0 + 2, y1 - 2))
        if kind == "L":
            xm = draw(st.integers(x0 + 2, x1 - 2))
            cut = _box(xm, ym, x1, y1)
        else:
            xa = draw(st.integers(x0 + 2, x1 - 4))
            cut = _box(xa, ym, draw(st.integers(xa + 2, x1 - 2)), y1)
        g = _shapely.difference(_box(x0, y0, x1, y1), cut)
        turn = draw(st.sampled_from((0, 90, 180, 270)))
        return _Area(_affinity.rotate(g, turn, origin=(1.5, 1.5)) if turn else g, name)
    if kind in ("holed", "pinched_hole"):
        x0, y0, x1, y1 = draw(_grid_rect(min_side=10))
        hx0 = draw(st.integers(x0 + 2, x1 - 4))
        hy0 = draw(st.integers(y0 + 2, y1 - 4))
        hx1 = draw(st.integers(hx0 + 2, x1 - 2))
        hy1 = draw(st.integers(hy0 + 2, y1 - 2))
        if kind == "holed":
            hole = [(hx0, hy0), (hx1, hy0), (hx1, hy1), (hx0, hy1)]
            if draw(st.booleans()):
                hole = hole[:3]  # a triangular hole
        else:  # a triangular hole with a vertex on the outline's bottom edge (valid: they touch at a point)
            hole = [(hx0, hy1), ((hx0 + hx1) // 2, y0), (hx1, hy1)]
        shell = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        return _Area(_shapely.Polygon([(_g(x), _g(y)) for x, y in shell], [[(_g(x), _g(y)) for x, y in hole]]), name)
    if kind in ("two_parts", "touching_parts"):
        x0, y0, x1, y1 = draw(_grid_rect(hi=30, max_side=20))
        if kind == "two_parts":
            gap = draw(st.integers(1, 6))
            dy = draw(st.integers(-y0, 30 - y1 + y0))
            second = _box(x1 + gap, y0 + dy, x1 + gap + draw(st.integers(4, 20)), y1 + dy)
        else:  # the second part's lower left corner on the first's upper right one
            second = _box(x1, y1, x1 + draw(st.integers(4, 20)), y1 + draw(st.integers(4, 20)))
        return _Area(_shapely.MultiPolygon([_box(x0, y0, x1, y1), second]), name)
    # slanted: a box rotated about its centre, every edge off the axes and every vertex off the grid
    x0, y0, x1, y1 = draw(_grid_rect(lo=10, hi=50, max_side=20))
    angle = draw(st.sampled_from((10.0, 30.0, 45.0, 60.0, 75.0)))
    return _Area(_affinity.rotate(_box(x0, y0, x1, y1), angle, origin="centroid"), name)


def area_vertices(area: _Area) -> list[tuple[float, float]]:
    """Every vertex of ``area`` (outlines and holes, every part)."""
    return [(float(x), float(y)) for x, y in _shapely.get_coordinates(area.geom)]


@st.composite
def plane_boxes_near(draw: st.DrawFn, area: _Area) -> tuple[float, float, float, float]:
    """A box footprint ``(x0, y0, x1, y1)`` (centre and size on the 1e-6 grid, like a state's boxes):
    often with a corner or its centre at one of ``area``'s vertices, or centred at a vertex of where
    the box just fits in ``area``, offset by a tolerance."""
    w = snap(draw(st.integers(2, 32)) * 0.025)
    h = snap(draw(st.integers(2, 32)) * 0.025)
    how = draw(st.sampled_from(("corner", "corner", "centre", "placed", "anywhere")))
    fits = _erode_box(area.geom, w / 2 - 1e-6, h / 2 - 1e-6) if how == "placed" else None
    if fits is not None and not fits.is_empty:  # centred at a vertex of where the box just fits
        vx, vy = draw(st.sampled_from(_shapely.get_coordinates(fits).tolist()))
        x = vx + draw(st.sampled_from(NEAR_OFFSETS))
        y = vy + draw(st.sampled_from(NEAR_OFFSETS))
    elif how in ("anywhere", "placed"):
        bx0, by0, bx1, by1 = area.bounds
        x = bx0 - w / 2 + (bx1 - bx0 + w) * draw(st.integers(0, 100)) / 100
        y = by0 - h / 2 + (by1 - by0 + h) * draw(st.integers(0, 100)) / 100
    else:
        vx, vy = draw(st.sampled_from(area_vertices(area)))
        sx, sy = (0, 0) if how == "centre" else (draw(st.sampled_from((-1, 1))), draw(st.sampled_from((-1, 1))))
        x = vx + sx * w / 2 + draw(st.sampled_from(NEAR_OFFSETS))
        y = vy + sy * h / 2 + draw(st.sampled_from(NEAR_OFFSETS))
    x, y = snap(x), snap(y)
    return (x - w / 2, y - h / 2, x + w / 2, y + h / 2)


def assert_inference_sound(f: Fluent, g: Fluent, states: Any) -> None:
    """Symmetric contradiction; if ``f`` entails ``g``, ``g`` holds in every one of ``states`` where ``f``
    does; if they contradict, none of ``states`` satisfies both (``states``: an iterable, or a function
    making one, called only when there is something to check)."""
    assert f.contradicts(g) == g.contradicts(f), (f, g)
    entails, contradicts = f.entails(g), f.contradicts(g)
    if not (entails or contradicts):
        return
    for w in states() if callable(states) else states:
        if not f.holds(w):
            continue
        if entails:
            assert g.holds(w), f"{f} entails {g} but it fails in {w.objects}"
        if contradicts:
            assert not g.holds(w), f"{f} contradicts {g} but both hold in {w.objects}"
