"""The paper's robot in the 2-D kitchen: the body and its grasps, the kinematic world's Move / Pick / Place,
the robot fluents, and HPN making room for the robot's own approach."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hpn import hpn
from hpn.errors import InvalidConfig, InvalidProblem
from hpn.fluents.kitchen_2d import HandEmpty, Holding
from hpn.geometry.plane import PLANE, Area
from hpn.problems import kitchen_2d as problems_2d
from hpn.world.kitchen_2d.arm import ARM, SIDES, Arm
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.state import Carry, FloorPlan, Move, Pick, Place, State, Thing

sizes = st.floats(0.05, 1.0).map(lambda v: round(v, 3))


@settings(max_examples=60, deadline=None)
@given(w=sizes, h=sizes, x=st.floats(-5, 5), y=st.floats(-5, 5), side=st.sampled_from(SIDES))
def test_a_grasp_fixes_the_robot_relative_to_the_box(w: float, h: float, x: float, y: float, side: str) -> None:
    box = (round(x, 3), round(y, 3))
    robot = ARM.grasp_pose(box, w, h, side)
    assert PLANE.pose_gap(ARM.box_pose(robot, w, h, side), box) <= 2e-6
    base, gripper, held = ARM.parts(robot, w, h, side)
    # The gripper joins the base to the box's face on that side; nothing overlaps.
    assert PLANE.footprints_overlap(base, gripper, -1e-9) and PLANE.footprints_overlap(gripper, held, -1e-9)
    assert not PLANE.footprints_overlap(base, held, 1e-9)
    # The planning footprint bounds the three parts and is no larger than their bounding box.
    bw, bh, cx, cy = ARM.carry_box(w, h, side)
    x0, y0 = robot[0] + cx - bw / 2, robot[1] + cy - bh / 2
    for r in (base, gripper, held):
        assert x0 - 1e-9 <= r[0] and r[2] <= x0 + bw + 1e-9 and y0 - 1e-9 <= r[1] and r[3] <= y0 + bh + 1e-9
    assert ARM.swept([robot], w, h, side).geom.area == pytest.approx(
        sum((r[2] - r[0]) * (r[3] - r[1]) for r in (base, gripper, held)), rel=1e-6)


def test_the_body_is_validated() -> None:
    with pytest.raises(InvalidConfig, match="Arm.base"):
        Arm(base=-1.0)
    with pytest.raises(InvalidProblem, match="no wider than the base"):
        Arm(base=0.05, finger=0.2)
    with pytest.raises(InvalidProblem, match="grasp side must be one of"):
        ARM.grasp_pose((0, 0), 0.4, 0.4, "behind")


def room(*things: Thing, robot: tuple[float, float] = (0.5, 0.5)) -> State:
    plan = FloorPlan(Area.rect(0, 0, 4, 3, "floor"), (), (Area.rect(3.0, 0.1, 3.9, 1.0, "table"),))
    return State(plan, things, robot, arm=ARM)


def test_move_pick_place_in_the_kinematic_world() -> None:
    s = room(Thing("a", 2.0, 1.5, 0.4, 0.4))
    w = KinematicWorld(s)
    gp = ARM.grasp_pose((2.0, 1.5), 0.4, 0.4, "left")
    assert w.execute(Pick("a", "left")).fault == "not at grasp"
    assert w.execute(Move(((0.5, 0.5), (gp[0], 0.5), gp))).ok
    assert w.execute(Carry("a", ((2.0, 1.5), (2.0, 2.0)))).fault == "no carrier"
    assert w.execute(Move((gp, (gp[0], 1.0)))).ok and w.execute(Move(((gp[0], 1.0), gp))).ok
    assert w.execute(Pick("a", "left")).ok
    assert Holding("a", "left").holds(w.observe()) and not HandEmpty().holds(w.observe())
    assert w.execute(Pick("a", "left")).fault == "hand full"
    assert w.execute(Move((gp, (gp[0], 1.0)))).fault == "hand full"
    end = ARM.grasp_pose((3.4, 0.5), 0.4, 0.4, "left")
    assert w.execute(Place("a", (gp, (gp[0], 0.5), end))).ok
    s = w.observe()
    assert PLANE.pose_gap(s["a"].pose, (3.4, 0.5)) <= 1e-6 and s.robot == end and s.grip is None
    assert HandEmpty().holds(s) and Holding(None).holds(s)


def test_the_robot_is_an_obstacle_a_collision_names_the_box() -> None:
    s = room(Thing("a", 2.0, 1.5, 0.4, 0.4), Thing("b", 1.2, 0.5, 0.4, 0.4))
    w = KinematicWorld(s)
    out = w.execute(Move(((0.5, 0.5), (2.0, 0.5))))  # straight through b
    assert not out.ok and out.fault == "collision" and out.contacts == ("b",)
    out = w.execute(Move(((0.5, 0.5), (-1.0, 0.5))))
    assert not out.ok and "the wall" in out.detail
    # Carrying a with the robot behind it: robot, gripper and box sweep the route; b is hit by the box.
    gp = ARM.grasp_pose((2.0, 1.5), 0.4, 0.4, "above")
    assert w.execute(Move(((0.5, 0.5), (0.5, gp[1]), gp))).ok and w.execute(Pick("a", "above")).ok
    out = w.execute(Place("a", (gp, (1.2, gp[1]), (1.2, 0.8 + 0.38))))  # a would end at y 0.8, over b
    assert not out.ok and out.contacts == ("b",) and w.observe().grip == ("a", "above")


def test_a_pick_whose_gripper_would_meet_a_box_is_obstructed() -> None:
    # A thin box in the 6 cm between the base at the grasping pose and a's face.
    gp = ARM.grasp_pose((2.0, 1.5), 0.4, 0.4, "left")
    s = room(Thing("a", 2.0, 1.5, 0.4, 0.4), Thing("slat", 1.77, 1.5, 0.03, 0.3), robot=gp)
    out = KinematicWorld(s).execute(Pick("a", "left"))
    assert out.fault == "obstructed" and out.contacts == ("slat",)


def test_a_state_with_the_base_on_a_box_is_refused() -> None:
    with pytest.raises(InvalidProblem, match="overlaps object 'a'"):
        from hpn.world.kitchen_2d.state import check_layout

        check_layout(room(Thing("a", 0.5, 0.5, 0.4, 0.4)))
    with pytest.raises(InvalidProblem, match="grip needs an arm"):
        State(room().plan, (Thing("a", 2, 2, 0.4, 0.4),), arm=None, grip=("a", "left"))


def test_holding_and_hand_empty_contradict() -> None:
    assert Holding("a", "left").contradicts(HandEmpty())
    assert Holding("a", "left").contradicts(Holding("a", "right"))
    assert Holding("a", "left").contradicts(Holding("b", "left"))
    assert not Holding("a", "left").contradicts(Holding("a"))
    assert not HandEmpty().contradicts(Holding(None))
    with pytest.raises(InvalidProblem, match="side must be None"):
        Holding("a", "sideways")


def solve(name: str, **kw: object):
    p = problems_2d.make(name, **kw)  # type: ignore[arg-type]
    w = KinematicWorld(p.state, hidden=p.hidden)
    r = hpn(w, p.goal, p.domain())
    assert r.solved, r.failure
    assert p.goal.holds(w.trace[-1].state)
    return r, w


def test_the_grasp_is_chosen_for_the_doorway() -> None:
    r, w = solve("doorway_grasp")
    kinds = [type(e.command).__name__ for e in w.trace]
    assert kinds == ["Move", "Pick", "Place"]
    assert w.trace[1].command.side in ("left", "right")  # robot, gripper and box across: 0.4 m, not 0.7


def test_a_box_in_a_nook_is_grasped_from_its_open_side() -> None:
    r, w = solve("corner_grasp")
    assert [e.command.side for e in w.trace if isinstance(e.command, Pick)] == ["right"]


def test_a_hidden_obstruction_is_learned_and_moved_first() -> None:
    """The interface layer's example: the move to b1's only grasp is refused because b2 (unseen) stands
    there; the refusal becomes ¬Overlaps(b2, the way to pick b1 ...), and the replan moves b2 first."""
    r, w = solve("obstructed_grasp")
    first = w.trace[0]
    assert isinstance(first.command, Move) and first.outcome.fault == "collision" and first.outcome.contacts == ("b2",)
    refused = [f for f in r.failures if f.kind == "primitive"]
    assert len(refused) == 1 and "requires" in refused[0].learned
    assert "¬Overlaps(b2, the way to pick b1 from its above side)" in refused[0].learned
    picks = [e.command.obj for e in w.trace if isinstance(e.command, Pick) and e.outcome.ok]
    assert picks == ["b2", "b1"]
    # The plan tree shows it: the refused instance's PLAN call, then the replan that parks b2.
    outline = r.tree.outline(max_goal_chars=300)
    assert "¬Overlaps(b2, the way to pick b1 from its above side)" in outline
    # Seen from the start, b2 is simply cleared: no refusal.
    p = problems_2d.make("obstructed_grasp")
    w2 = KinematicWorld(p.state)
    r2 = hpn(w2, p.goal, p.domain())
    assert r2.solved and not [f for f in r2.failures if f.kind == "primitive"]


@pytest.mark.parametrize("name", ["swap", "wash", "pass"])
def test_every_carry_is_a_move_a_pick_and_a_place(name: str) -> None:
    r, w = solve(name)
    motions = [type(e.command).__name__ for e in w.trace if type(e.command).__name__ in ("Move", "Pick", "Place")]
    # A Place follows its Pick; a Pick follows a Move unless the robot is already at the grasp (it just put
    # the box down there, as when washing it and taking it out again).
    for i, k in enumerate(motions):
        if k == "Place":
            assert motions[i - 1] == "Pick"
    assert motions.count("Pick") == motions.count("Place") and "Carry" not in motions


def test_a_box_no_single_grasp_can_carry_is_set_down_and_grasped_again() -> None:
    """An L-shaped corridor: the box starts against the wall at the end of one arm (graspable from its
    left or top), its goal is at the dead end of the other (graspable from below only): one carry brings
    it to where both grasps have room, a second takes it on (a regrasp)."""
    import shapely

    from hpn.fluents.base import Goal
    from hpn.fluents.placement import ObjLoc

    floor = Area(shapely.Polygon([(0, 0), (0, 3.183), (0.722, 3.183), (0.722, 0.901), (4.373, 0.901), (4.373, 0)]),
                 "floor")
    s = State(FloorPlan(floor, (), ()), (Thing("box", 4.177, 0.247, 0.392, 0.494),), (2.052, 0.44))
    goal = Goal.of(ObjLoc(s["box"].obj, (0.43, 2.92)))
    w = KinematicWorld(s)
    from hpn.operators.kitchen_2d import domain

    r = hpn(w, goal, domain(s))
    assert r.solved and goal.holds(w.observe()), r.failure
    sides = [e.command.side for e in w.trace if isinstance(e.command, Pick)]
    assert len(sides) == 2 and sides[0] != sides[1] and sides[-1] == "below"
    assert all(e.outcome.ok for e in w.trace)


def test_no_way_round_a_set_down_box_when_the_robot_would_stand_on_another(monkeypatch: pytest.MonkeyPatch) -> None:
    """The regrasp test of whether the robot can walk from one grasp of a set-down box to another refuses,
    without a route search, when its base at either grasp would stand on a box; otherwise it searches."""
    from hpn.generators import kitchen_2d as gen
    from hpn.world.kitchen_2d import roadmap

    # b stands just above a: grasping a from above puts the robot's base on b.
    s = room(Thing("a", 2.0, 1.5, 0.4, 0.4), Thing("b", 2.0, 2.0, 0.4, 0.4), robot=(3.0, 0.5))
    box = s["a"].obj
    calls: list[object] = []
    real = roadmap.Roadmap.routes

    def counted(self: object, *args: object, **kwargs: object) -> object:
        calls.append(args)
        return real(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(roadmap.Roadmap, "routes", counted)
    assert not gen._walks_round(s, box, s["a"].pose, "left", "above")
    assert not gen._walks_round(s, box, s["a"].pose, "above", "right")
    assert calls == []
    assert gen._walks_round(s, box, s["a"].pose, "left", "below")  # round a's free side: searched
    assert len(calls) == 1


def test_a_nudge_stops_at_the_robot() -> None:
    from hpn.world.kitchen_2d.kinematic import Faults, Nudge

    # The robot stands 0.3 m right of a; a nudge of 1 m to the right stops a against the robot's base.
    s = room(Thing("a", 2.0, 1.5, 0.4, 0.4), robot=(2.62, 1.5))
    w = KinematicWorld(s, Faults(nudges=(Nudge(1, "a", 1.0, 0.0),)))
    assert w.execute(Move(((2.62, 1.5), (2.62, 1.6)))).ok
    a = w.observe()["a"]
    assert a.x + 0.2 <= 2.62 - 0.12 + 1e-6 and a.x > 2.2  # moved, up to the base and no further


def test_a_robot_left_gripping_a_box_can_let_go_where_it_is() -> None:
    from hpn.fluents.base import Goal
    from hpn.operators.kitchen_2d import domain

    gp = ARM.grasp_pose((2.0, 1.5), 0.4, 0.4, "left")
    s = room(Thing("a", 2.0, 1.5, 0.4, 0.4), robot=gp)
    s = State(s.plan, s.objects, gp, arm=ARM, grip=("a", "left"))
    w = KinematicWorld(s)
    r = hpn(w, Goal.of(HandEmpty()), domain(s))
    assert r.solved and [type(e.command).__name__ for e in w.trace] == ["Place"]
    end = w.observe()
    assert end.grip is None and end["a"].pose == (2.0, 1.5) and end.robot == gp
