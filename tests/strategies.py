"""Hypothesis strategies for kitchen states and fluents (one module, shared by the tests)."""

from __future__ import annotations

from hypothesis import strategies as st

from hpn.fluents.kitchen import Clean, ClearX, Cooked, In, ObjLoc, Overlaps
from hpn.geometry import Interval, snap
from hpn.state import ObjectState, State

COUNTER = Interval(0.0, 10.0)
REGIONS = (Interval(0.0, 2.5, "warehouse"), Interval(4.0, 5.5, "sink"), Interval(6.0, 7.5, "stove"))
NAMES = ("a", "b", "c", "d")

coord = st.integers(0, 400).map(lambda i: snap(i * 0.025))
width = st.integers(8, 40).map(lambda i: snap(i * 0.025))


@st.composite
def states(draw: st.DrawFn, min_objects: int = 1, max_objects: int = 4) -> State:
    """A valid layout: non-overlapping objects on the counter, random attributes."""
    n = draw(st.integers(min_objects, max_objects))
    widths = [draw(width) for _ in range(n)]
    slack = COUNTER.length - sum(widths)
    cuts = sorted(draw(st.lists(st.floats(0, 1), min_size=n, max_size=n)))
    objs = []
    x = 0.0
    prev = 0.0
    for name, w, c in zip(NAMES, widths, cuts):
        x += (c - prev) * slack
        prev = c
        objs.append(ObjectState(name, snap(x), w, draw(st.booleans()), draw(st.booleans())))
        x += w
    s = State(COUNTER, REGIONS, tuple(objs))
    # snapping may create tiny overlaps: reject those layouts
    order = s.in_counter_order()
    if any(a.hi > b.x + 1e-9 for a, b in zip(order, order[1:])) or order[-1].hi > COUNTER.hi:
        return draw(states(min_objects, max_objects))
    return s


spans = st.one_of(
    st.sampled_from(REGIONS),
    st.tuples(coord, coord).map(lambda t: Interval(min(t), max(t) + 0.05)),
)


def fluents_for(state: State) -> st.SearchStrategy:
    """Fluents about the objects of ``state`` (true or false in it)."""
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
