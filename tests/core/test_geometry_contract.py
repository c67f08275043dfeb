"""The geometry contract: spaces, spans and objects a user's state of any type can implement.

Spans and objects take their line as ``space=``; each space has its own
tolerances; a state need not have ``held``; a domain checks its declared
spaces at build; the no-passing check works on any line, in neutral words.
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass

import pytest

from hpn import ClearX, Domain, Goal, In, InconsistentGoal, InvalidDomain, InvalidProblem, ObjLoc, Operator, Overlaps
from hpn.checks import NoPassing
from hpn.fluents.kitchen_1d import OrderingChecker
from hpn.fluents.placement import SPACE_MEMBERS, SPACE_OPTIONAL, Space, check_space
from hpn.geometry.line import LINE, Interval, Line, Obj
from hpn.geometry.plane import PLANE
from hpn.numbers import CLEAR, TOL
from hpn.world.kitchen_1d.state import ObjectState, State

#: Every member the protocol class declares: its annotated attributes and its methods.
PROTOCOL = sorted({*Space.__annotations__, *(m for m, v in vars(Space).items()
                                               if callable(v) and not m.startswith("_"))})
REQUIRED = sorted(set(PROTOCOL) - set(SPACE_OPTIONAL))


@dataclass(frozen=True)
class Rec:
    name: str
    x: float
    width: float


@dataclass(frozen=True)
class Row:  # a user's state: records by name and all of them, nothing else
    objects: tuple[Rec, ...]

    def __getitem__(self, name: str) -> Rec:
        return next(o for o in self.objects if o.name == name)


class Without:
    """The kitchen's line with one member missing (or replaced)."""

    def __init__(self, missing: str, **replaced: object) -> None:
        self.missing, self.replaced = missing, replaced

    def __getattr__(self, member: str) -> object:
        if member == self.missing:
            raise AttributeError(member)
        return self.replaced[member] if member in self.replaced else getattr(LINE, member)


def _domain(*spaces: object) -> Domain:
    return Domain("shelf", (Operator("Put", ObjLoc, primitive=lambda b: ("put",)),), spaces=spaces)


def test_the_member_lists_are_the_protocols() -> None:
    assert sorted({*SPACE_MEMBERS, *SPACE_OPTIONAL}) == PROTOCOL
    assert check_space(LINE) is None and check_space(PLANE) is None and check_space(Line("shelf")) is None
    assert _domain(LINE, Line("shelf"), PLANE).spaces == (LINE, Line("shelf"), PLANE)


@pytest.mark.parametrize("member", REQUIRED)
def test_a_space_missing_a_required_member_is_refused_at_domain_build(member: str) -> None:
    space = Without(member)
    with pytest.raises(InvalidDomain, match=f"domain 'shelf': space '(line|Without)' lacks the required member '{member}'"):
        _domain(space)


@pytest.mark.parametrize(("member", "value", "says"), [
    ("name", 3, "name must be a non-empty string"),
    ("reachieve_poses", "yes", "reachieve_poses must be True or False"),
    ("offenders", [], "offenders must be a method"),
    ("snap_pose", 0.5, "snap_pose must be a method"),
    ("tol", -1.0, "tol must be a finite number >= 0"),
    ("clear", float("nan"), "clear must be a finite number >= 0"),
])
def test_a_member_of_the_wrong_kind_is_refused_naming_it(member: str, value: object, says: str) -> None:
    with pytest.raises(InvalidDomain, match=says):
        _domain(Without("", **{member: value}))


def test_optional_members_may_be_missing() -> None:
    for member in SPACE_OPTIONAL:
        assert check_space(Without(member)) is None
    with pytest.raises(InvalidDomain, match="spaces must be a sequence"):
        Domain("shelf", (Operator("Put", ObjLoc, primitive=lambda b: ("put",)),), spaces=LINE)


def test_a_line_checks_its_fields() -> None:
    for bad, says in (({"name": ""}, "name"), ({"tol": -0.1}, "tol"), ({"clear": "4 mm"}, "clear"),
                      ({"reachieve_poses": 1}, "reachieve_poses")):
        with pytest.raises(InvalidProblem, match=says):
            Line(**bad)  # type: ignore[arg-type]


def test_spans_and_objects_belong_to_their_line() -> None:
    shelf = Line("shelf")
    assert Interval(0, 1, "desk", space=shelf) != Interval(0, 1, "desk")
    assert Obj("b", 0.1, space=shelf) != Obj("b", 0.1)
    assert Interval(0, 1).space is LINE and Obj("b", 0.1).space is LINE
    with pytest.raises(InvalidProblem, match="same geometry"):
        In(Obj("b", 0.1, space=shelf), Interval(0, 1, "desk"))
    # Lines are values: a copy (pickled, deep-copied) is still the same line.
    f = In(Obj("b", 0.1, space=shelf), Interval(0, 1, "desk", space=shelf))
    assert pickle.loads(pickle.dumps(f)) == f and Line("shelf") == shelf


def test_a_state_without_held_holds_nothing() -> None:
    b = Obj("b", 1.0)
    row = Row((Rec("b", 2.0, 1.0), Rec("c", 5.0, 1.0)))
    assert ObjLoc(b, 2.0).holds(row) and In(b, Interval(1, 4, "r")).holds(row)
    assert ClearX(Interval(0, 4.5)).offenders(row) == ["b"]
    assert not Overlaps(b, Interval(4, 6)).holds(row)
    kitchen = State(Interval(0, 10), (), (ObjectState("b", 2.0, 1.0),), held="b")
    assert not ObjLoc(b, 2.0).holds(kitchen) and not In(b, Interval(1, 4, "r")).holds(kitchen)


def test_each_line_has_its_own_tolerances() -> None:
    """The same numbers in centimetres on a line with 1 mm / 4 mm tolerances, and on the kitchen's."""
    cm = Line("cm", tol=0.1, clear=0.4)
    assert (LINE.tol, LINE.clear) == (TOL, CLEAR)
    row = Row((Rec("b", 2.05, 1.0), Rec("c", 3.3, 1.0)))  # b 0.5 mm (in cm) off; c presses 0.3 into b's span
    for line, holds in ((cm, True), (LINE, False)):
        b = Obj("b", 1.0, space=line)
        assert ObjLoc(b, 2.0).holds(row) is holds
        assert In(b, Interval(2.0, 3.0, "r", space=line)).holds(row) is holds
        assert ClearX(Interval(3.0, 3.6, space=line), {"b"}).holds(row) is holds  # c is 0.3 in
        # Inference reads the same tolerances: 0.15 apart is one place within 2 tol on cm.
        assert ObjLoc(b, 2.0).contradicts(ObjLoc(b, 2.15)) is not holds
        c = Obj("c", 1.0, space=line)
        assert ObjLoc(b, 2.0).contradicts(ObjLoc(c, 2.7)) is not holds  # 0.3 interpenetration: contact on cm


def test_no_passing_works_on_any_line_in_neutral_words() -> None:
    shelf = Line("shelf", tol=0.1, clear=0.4)
    extent = Interval(0, 20, space=shelf)
    row = Row((Rec("b", 2.0, 3.0), Rec("a", 8.0, 4.0)))  # b left of a
    a, b = Obj("a", 4.0, space=shelf), Obj("b", 3.0, space=shelf)
    left, right = Interval(0, 6, "left", space=shelf), Interval(10, 20, "right", space=shelf)
    check = NoPassing.on(row, extent)
    assert check.order == (("b", 3.0), ("a", 4.0)) and check.overlap == shelf.clear
    assert check([In(b, left), In(a, right)]) is None
    why = check([In(a, left), In(b, right)])
    assert why is not None and "never pass each other along the shelf" in why and "counter" not in why
    assert NoPassing.on(row, extent) is check  # shared by every state with that order
    # Three fluents, each pair fine: a 4.5 cm gap holds b (3) but not b and a ObjLoc'd out of order.
    why = check([ObjLoc(a, 0.0), In(b, Interval(0, 10, "r", space=shelf))])
    assert why is not None and "shelf" in why
    # The kitchen's checker is the same test on its counter, and says "line".
    s = State(Interval(0, 2), (), (ObjectState("t0", 0.2, 0.5), ObjectState("t1", 1.0, 0.5)))
    why = OrderingChecker.for_state(s)([In(Obj("t1", 0.5), Interval(0, 0.6, "r")),
                                        In(Obj("t0", 0.5), Interval(1.2, 2, "q"))])
    assert why is not None and "along the line" in why and "counter" not in why
    with pytest.raises(InvalidProblem, match="extent must be an Interval"):
        NoPassing(extent=(0, 20), order=())  # type: ignore[arg-type]


def test_no_passing_as_a_domain_checker_refuses_a_user_goal_up_front() -> None:
    from hpn import plan

    shelf = Line("shelf")
    row = Row((Rec("b", 2.0, 3.0), Rec("a", 8.0, 4.0)))
    a, b = Obj("a", 4.0, space=shelf), Obj("b", 3.0, space=shelf)
    d = Domain("shelf", (Operator("Put", ObjLoc, primitive=lambda bb: ("put",)),), spaces=(shelf,),
               checker=lambda s: NoPassing.on(s, Interval(0, 20, space=shelf)))
    with pytest.raises(InconsistentGoal, match="along the shelf"):
        plan(row, Goal(frozenset({In(a, Interval(0, 6, "left", space=shelf)),
                                   In(b, Interval(10, 20, "right", space=shelf))})), d)


@pytest.mark.parametrize("edge", [0.25, 0.35, 0.45, 0.55])
def test_no_passing_fast_sweep_and_explanation_agree_on_a_line_of_other_tolerances(edge: float) -> None:
    """The packing's fast path and its exact step read the line's ``clear`` (0.4 cm), not the kitchen's:
    a clear span reaching ``edge`` into the leftmost place is contact below 0.4, overlap above."""
    cm = Line("cm", tol=0.1, clear=0.4)
    check = NoPassing.of(Interval(0, 10, space=cm), [("a", 3.0), ("b", 2.0)], overlap=0.0)
    span = ClearX(Interval(3.0 - edge, 10.0, space=cm), {"b"})  # b may lie beyond a
    a = Obj("a", 3.0, space=cm)
    for fluents in ([span], [span, In(a, Interval(0, 3.2, "r", space=cm))]):
        per_obj: dict[str, list] = {}
        for f in fluents:
            if not isinstance(f, ClearX):
                per_obj.setdefault(f.obj.name, []).append(f)
        clears = [f for f in fluents if isinstance(f, ClearX)]
        feasible = check._feasible(per_obj, clears)
        assert feasible == (check._explain(per_obj, clears) is None) == (edge < 0.4), fluents
