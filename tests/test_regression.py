"""Regression soundness: if s satisfies regress(g, ω) and ω runs from s, g holds after."""

from __future__ import annotations

from hypothesis import assume, given, settings
from hypothesis import strategies as st

from hpn import Bindings, Goal, KinematicKitchen, kitchen_domain, regress
from hpn.operators.base import OperatorInstance
from hpn.regression import Rejected
from tests.strategies import coord, fluents_for, states


@st.composite
def cases(draw: st.DrawFn):
    s = draw(states(min_objects=2))
    d = kitchen_domain(s)
    kind = draw(st.sampled_from(["PickPlace", "Wash", "Cook"]))
    o = draw(st.sampled_from(s.objects))
    op = d.operator(kind)
    if kind == "PickPlace":
        target = draw(coord)
        assume(target + o.width <= s.counter.hi)
        from hpn import ObjLoc

        b = Bindings.of(obj=o.obj, loc=target, l_start=o.x)
        inst = OperatorInstance(op, ObjLoc(o.obj, target), b, op.max_level)
    else:
        from hpn import Clean, Cooked

        f = (Clean if kind == "Wash" else Cooked)(o.obj)
        inst = OperatorInstance(op, f, Bindings.of(obj=o.obj), op.max_level)
    goal = Goal(frozenset(draw(st.lists(fluents_for(s), min_size=1, max_size=4))))
    return s, d, inst, goal


@settings(max_examples=300, deadline=None)
@given(cases())
def test_regression_is_sound(case) -> None:
    s, d, inst, goal = case
    pre = regress(goal, inst, d.checker(s) if d.checker else None)
    assume(not isinstance(pre, Rejected))
    assume(pre.holds(s))
    world = KinematicKitchen(s)
    outcome = world.execute(inst.primitive())
    assert outcome.ok, f"{inst} refused from a state satisfying its pre-image: {outcome}"
    after = world.observe()
    assert goal.holds(after), f"{inst}: pre-image {pre} held, but {goal.false_in(after)} false after"


def test_clearx_regression_rule() -> None:
    from hpn import ClearX, Interval, Obj, ObjLoc, REJECT
    from hpn.operators.kitchen import regress_clearx_through_pickplace as rule

    a = Obj("a", 0.5)
    b = Bindings.of(obj=a, loc=3.0, l_start=1.0)
    r = Interval(2.0, 2.9)
    assert rule(b, ClearX(r, frozenset())) == ClearX(r, {"a"})  # a's old place no longer matters
    assert rule(b, ClearX(Interval(3.2, 4.0), frozenset())) is REJECT  # a lands in it
    assert rule(b, ClearX(r, {"a"})) == ClearX(r, {"a"})
    assert ObjLoc(a, 3.0).contradicts(ClearX(Interval(3.2, 4.0), frozenset()))
