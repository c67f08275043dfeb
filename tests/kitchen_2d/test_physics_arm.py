"""The arm robot in the 2-D pymunk world: Move, Pick and Place as bodies and joints, with the kinematic world's outcomes.

The robot is a body that collides with walls and boxes; a grasp is a joint.
Each command's outcomes (done, a collision naming the box, not at the
grasping pose, the gripper obstructed) are checked in both worlds on the same
fixed cases, the physics world's own (a slip, a shove of the robot or of the
box it grips) here; then HPN runs the named problems in the physics world,
undisturbed and with the default disturbances.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from hpn import HPNConfig, hpn
from hpn.errors import InvalidConfig, InvalidProblem
from hpn.geometry.plane import PLANE, Area
from hpn.numbers import CLEAR, TOL
from hpn.problems import kitchen_2d as problems_2d
from hpn.world.kitchen_2d.arm import ARM
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.physics import Disturbances, PhysicsConfig, PhysicsWorld, Shove
from hpn.world.kitchen_2d.state import Carry, Drive, FloorPlan, Move, Pick, Place, State, Thing

WORLDS = [KinematicWorld, PhysicsWorld]
#: A room 5 × 4 m with a rail (fixed furniture 2 cm deep) on the floor.
ROOM = FloorPlan(Area.rect(0.0, 0.0, 5.0, 4.0, "floor"), (Area.rect(3.75, 0.9, 3.77, 1.1, "rail"),))
#: Where the robot stands to grip box a (at (2, 2)) from its left side.
GRASP_A = ARM.grasp_pose((2.0, 2.0), 0.4, 0.4, "left")


def state(*extra: Thing, robot: tuple[float, float] = (1.0, 2.0)) -> State:
    return State(ROOM, (Thing("a", 2.0, 2.0, 0.4, 0.4), *extra), robot, arm=ARM)


def robot_rect(s: State) -> tuple[float, float, float, float]:
    return ARM.parts(s.robot)[0]


# ------------------------------------------------------------------ Move
@pytest.mark.parametrize("world", WORLDS)
def test_a_move_takes_the_robot_along_its_path(world: type) -> None:
    w = world(state())
    out = w.execute(Move(((1.0, 2.0), (1.0, 1.0), GRASP_A)))
    assert out.ok, out
    s = w.observe()
    assert PLANE.pose_gap(s.robot, GRASP_A) <= TOL and s.grip is None and s.arm == ARM
    assert PLANE.pose_gap(s["a"].pose, (2.0, 2.0)) <= TOL  # flush beside a, and a did not move


def test_the_motor_keeps_up_with_the_fastest_controller() -> None:
    """At the fast end of the config ranges (20 Hz steps, 10 m/s, 100 m/s²) the robot follows its course: a
    motor bounded by four times its weight alone fell behind and every move was reported held back."""
    fast = PhysicsConfig(dt=0.05, drive_speed=10.0, carry_speed=10.0, accel=100.0, frame_rate=0.0)
    w = PhysicsWorld(state(robot=(1.0, 1.0)), fast)
    out = w.execute(Move(((1.0, 1.0), (1.0, 3.5), (4.5, 3.5))))
    assert out.ok, out
    assert PLANE.pose_gap(w.observe().robot, (4.5, 3.5)) <= TOL


@pytest.mark.parametrize("world", WORLDS)
def test_a_move_into_a_box_is_a_collision_naming_it_and_the_robot_backs_off(world: type) -> None:
    w = world(state(Thing("c", 1.0, 0.8, 0.4, 0.4)))
    out = w.execute(Move(((1.0, 2.0), (1.0, 0.9))))
    assert not out.ok and out.fault == "collision" and out.contacts == ("c",), out
    s = w.observe()
    assert not PLANE.footprints_overlap(robot_rect(s), s["c"].rect, CLEAR)
    assert robot_rect(s)[1] >= 1.0 - 0.015  # backed off to its last clear pose (or never left)
    bumped(world, s, "c", (1.0, 0.8))
    if world is PhysicsWorld:
        assert 1.0 < s.robot[1] < 1.5  # it got part of the way, and backed off to where it was clear


def bumped(world: type, s: State, name: str, was: tuple[float, float]) -> None:
    """The kinematic world refuses before anything moves; in physics the box bumped slides on a little."""
    gap = PLANE.pose_gap(s[name].pose, was)
    assert gap <= (CLEAR + TOL if world is KinematicWorld else 0.2), gap
    assert abs(s[name].x - was[0]) <= TOL  # bumped from above: pushed straight down


@pytest.mark.parametrize("world", WORLDS)
def test_a_move_into_the_wall_is_a_collision_naming_it(world: type) -> None:
    w = world(state())
    out = w.execute(Move(((1.0, 2.0), (1.0, 3.95))))
    assert not out.ok and out.fault == "collision" and out.contacts == () and "the wall" in out.detail, out
    assert robot_rect(w.observe())[3] <= 4.0 + CLEAR


@pytest.mark.parametrize("world", WORLDS)
def test_a_move_from_elsewhere_is_refused(world: type) -> None:
    w = world(state())
    out = w.execute(Move(((1.5, 2.0), (1.0, 1.0))))
    assert not out.ok and out.fault == "not at start"
    assert w.observe().robot == (1.0, 2.0)


# ------------------------------------------------------------------ Pick
@pytest.mark.parametrize("world", WORLDS)
def test_a_pick_from_the_grasping_pose_grips_the_box_where_it_is(world: type) -> None:
    w = world(state(robot=GRASP_A))
    out = w.execute(Pick("a", "left"))
    assert out.ok, out
    s = w.observe()
    assert s.grip == ("a", "left") and s.held is None
    assert PLANE.pose_gap(s["a"].pose, (2.0, 2.0)) <= TOL and PLANE.pose_gap(s.robot, GRASP_A) <= TOL
    again = w.execute(Pick("a", "left"))
    assert not again.ok and again.fault == "hand full"
    move = w.execute(Move((s.robot, (1.0, 1.0))))
    assert not move.ok and move.fault == "hand full"


@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("side", ["left", "below"])
def test_a_pick_away_from_the_grasping_pose_is_refused(world: type, side: str) -> None:
    w = world(state())
    out = w.execute(Pick("a", side))
    assert not out.ok and out.fault == "not at grasp" and f"{side} side" in out.detail
    assert w.observe().grip is None


@pytest.mark.parametrize("world", WORLDS)
def test_a_pick_whose_gripper_meets_a_box_is_obstructed_naming_it(world: type) -> None:
    """A thin box stands in the 6 cm between the robot's base and a's left face, where the gripper reaches."""
    thin = Thing("t", GRASP_A[0] + 0.12 + 0.03, 2.0, 0.03, 0.3)
    w = world(state(thin, robot=GRASP_A))
    out = w.execute(Pick("a", "left"))
    assert not out.ok and out.fault == "obstructed" and out.contacts == ("t",) and "t in the way" in out.detail, out
    assert w.observe().grip is None


@pytest.mark.parametrize("world", WORLDS)
def test_a_pick_whose_gripper_meets_fixed_furniture_is_obstructed_naming_it(world: type) -> None:
    """The rail stands between the robot and box e's left face."""
    gp = ARM.grasp_pose((4.0, 1.0), 0.4, 0.4, "left")
    w = world(State(ROOM, (Thing("e", 4.0, 1.0, 0.4, 0.4),), gp, arm=ARM))
    out = w.execute(Pick("e", "left"))
    assert not out.ok and out.fault == "obstructed" and "rail in the way" in out.detail and out.contacts == (), out


def test_a_pick_of_an_unknown_box_or_from_an_unknown_side_is_refused() -> None:
    w = PhysicsWorld(state(robot=GRASP_A))
    assert w.execute(Pick("zz", "left")).fault == "unknown object"
    with pytest.raises(InvalidProblem, match="grasp side must be one of left, right, below, above, got 'up'"):
        w.execute(Pick("a", "up"))


# ------------------------------------------------------------------ Place
def gripped(*extra: Thing, world: type = PhysicsWorld, disturb: Disturbances | None = None):
    """A world where the robot has just picked a from its left side."""
    s = state(*extra, robot=GRASP_A)
    w = PhysicsWorld(s, disturb=disturb or Disturbances()) if world is PhysicsWorld else world(s)
    assert w.execute(Pick("a", "left")).ok
    return w


@pytest.mark.parametrize("world", WORLDS)
def test_a_place_carries_the_box_and_lets_go(world: type) -> None:
    w = gripped(world=world)
    end = (GRASP_A[0], 1.0)
    out = w.execute(Place("a", (GRASP_A, (GRASP_A[0], 3.0), end)))
    assert out.ok, out
    s = w.observe()
    assert PLANE.pose_gap(s["a"].pose, ARM.box_pose(end, 0.4, 0.4, "left")) <= TOL
    assert PLANE.pose_gap(s.robot, end) <= TOL and s.grip is None and s.held is None and not s.faults
    through = w.execute(Move((s.robot, (end[0] + 0.6, end[1]))))  # the robot cannot drive through the box it let go
    assert not through.ok and through.fault == "collision" and through.contacts == ("a",), through


@pytest.mark.parametrize("world", WORLDS)
def test_a_place_into_a_box_is_a_collision_naming_it(world: type) -> None:
    w = gripped(Thing("c", 2.0, 0.8, 0.4, 0.4), world=world)
    out = w.execute(Place("a", (GRASP_A, (GRASP_A[0], 1.0))))  # a would end at (2, 1), 20 cm into c
    assert not out.ok and out.fault == "collision" and out.contacts == ("c",) and "the robot with a" in out.detail
    s = w.observe()
    bumped(world, s, "c", (2.0, 0.8))
    assert not PLANE.footprints_overlap(s["a"].rect, s["c"].rect, CLEAR)


def test_after_a_collision_the_physics_robot_has_set_the_box_down() -> None:
    w = gripped(Thing("c", 2.0, 0.8, 0.4, 0.4))
    w.execute(Place("a", (GRASP_A, (GRASP_A[0], 1.0))))
    s = w.observe()
    assert s.grip is None and 1.0 < s["a"].y < 1.5  # part of the way, clear of c (bumped on, a little)
    assert not PLANE.footprints_overlap(s["a"].rect, s["c"].rect, CLEAR)
    robot, (ox, oy) = s.robot, ARM.offset(0.4, 0.4, "left")
    assert PLANE.pose_gap(s["a"].pose, (robot[0] + ox, robot[1] + oy)) <= TOL  # beside the gripper


def test_a_place_of_a_box_not_gripped_is_refused() -> None:
    w = PhysicsWorld(state(Thing("c", 3.0, 3.0, 0.4, 0.4), robot=GRASP_A))
    assert w.execute(Place("a", (GRASP_A, (1.0, 1.0)))).fault == "not gripped"
    assert w.execute(Pick("a", "left")).ok
    assert w.execute(Place("c", (GRASP_A, (1.0, 1.0)))).fault == "not gripped"
    assert w.execute(Place("a", ((1.0, 1.0), (1.0, 0.5)))).fault == "not at start"
    assert w.observe().grip == ("a", "left")


def test_a_slip_drops_the_box_part_way() -> None:
    w = gripped(disturb=Disturbances(slip_rate=1.0, seed=3))
    out = w.execute(Place("a", (GRASP_A, (GRASP_A[0], 0.8))))
    assert not out.ok and out.fault == "grasp slipped" and "a" in out.detail
    s = w.observe()
    assert s.grip is None and s.held is None
    assert 0.8 + 0.2 * 1.2 - 0.05 <= s["a"].y <= 2.0 - 0.2 * 1.2 + 0.05  # dropped in the route's middle 60%
    assert abs(s["a"].x - 2.0) <= TOL and not s.faults


def test_the_physics_placement_noise_is_seen() -> None:
    w = gripped(disturb=Disturbances(place_noise=0.0008, seed=1))
    end = (GRASP_A[0], 1.0)
    assert w.execute(Place("a", (GRASP_A, end))).ok
    seen, meant = w.observe()["a"].pose, ARM.box_pose(end, 0.4, 0.4, "left")
    assert 2e-4 < PLANE.pose_gap(seen, meant) < 0.01  # undisturbed, a place is within 0.03 mm


# ------------------------------------------------------------------ shoves
def test_a_shoved_robot_ends_where_physics_leaves_it_and_is_observed() -> None:
    w = PhysicsWorld(state(), disturb=Disturbances(robot_shove_rate=1.0, shove_speed=0.6, seed=2))
    end = (1.0, 1.0)
    assert w.execute(Move(((1.0, 2.0), end))).ok
    entry = w.trace[-1]
    assert entry.disturbed == ("robot",)
    s = w.observe()
    gap = PLANE.pose_gap(s.robot, end)
    assert 0.01 < gap < 0.1  # 0.6 m/s against floor friction slides about 3 cm
    assert entry.state.robot == s.robot and not s.faults
    out = w.execute(Move((end, (1.0, 0.5))))
    assert not out.ok and out.fault == "not at start"  # the plan's start is no longer where the robot is


@pytest.mark.parametrize("shove", ["robot", "box"])
def test_a_shove_while_gripping_moves_robot_and_box_together(shove: str) -> None:
    """The grasp is a joint: it holds through a shove of the robot (both slide) or of the box (it barely moves)."""
    d = Disturbances(robot_shove_rate=1.0, seed=2) if shove == "robot" else Disturbances(shoves=(Shove(1, "a", 0.0, 0.6),))
    w = gripped(disturb=d)
    s = w.observe()
    assert w.trace[-1].disturbed == (("robot",) if shove == "robot" else ("a",))
    assert s.grip == ("a", "left")
    ox, oy = ARM.offset(0.4, 0.4, "left")
    assert PLANE.pose_gap(s["a"].pose, (s.robot[0] + ox, s.robot[1] + oy)) <= TOL  # still beside the gripper
    moved = PLANE.pose_gap(s.robot, GRASP_A)
    assert 0.01 < moved < 0.1 if shove == "robot" else moved < 0.01
    out = w.execute(Place("a", (s.robot, (s.robot[0], 1.0))))  # carried on from where it is
    assert out.ok, out


def test_robot_shoves_are_refused_out_of_range_naming_the_field() -> None:
    with pytest.raises(InvalidConfig, match="Disturbances.robot_shove_rate"):
        Disturbances(robot_shove_rate=1.5)
    assert Disturbances.default(0).robot_shove_rate == 0.05


@pytest.mark.parametrize("seed", [0, 5])
def test_the_carrier_is_never_shoved_and_its_stream_is_unchanged(seed: int) -> None:
    p = problems_2d.make("wash", robot="carrier")
    runs = []
    for d in (Disturbances.default(seed), replace(Disturbances.default(seed), robot_shove_rate=0.0)):
        w = PhysicsWorld(p.state, disturb=d)
        hpn(w, p.goal, p.domain(), HPNConfig())
        runs.append([(e.command, e.outcome, e.disturbed) for e in w.trace])
    assert runs[0] == runs[1] and not any("robot" in d for *_, d in runs[0])


# ------------------------------------------------------------------ which robot runs what
def test_each_robot_refuses_the_others_commands() -> None:
    arm = PhysicsWorld(state())
    assert arm.execute(Carry("a", ((2.0, 2.0), (2.0, 1.0)))).fault == "no carrier"
    assert arm.execute(Drive((1.0, 1.0))).fault == "no carrier"
    carrier = PhysicsWorld(problems_2d.make("swap", robot="carrier").state)
    assert carrier.execute(Move(((3.5, 0.9), (3.0, 0.9)))).fault == "no arm"
    assert carrier.execute(Pick("a", "left")).fault == "no arm"


def test_a_path_point_that_is_not_a_number_is_refused_naming_it() -> None:
    w = PhysicsWorld(state())
    with pytest.raises(InvalidProblem, match="path point"):
        w.execute(Move(((1.0, 2.0), (math.nan, 1.0))))


# ------------------------------------------------------------------ frames
def test_frames_show_the_robot_its_grasp_and_the_running_sweep() -> None:
    w = gripped()
    end = (GRASP_A[0], 1.0)
    w.execute(Place("a", (GRASP_A, end)))
    w.execute(Move((w.observe().robot, (1.0, 1.0))))
    carry = [f for f in w.frames if f.step == 2 and f.sweep]
    move = [f for f in w.frames if f.step == 3 and f.sweep]
    assert carry and move and all(f.base == ARM.base for f in w.frames)
    assert all(f.gripped == "a" and f.side == "left" and f.held == "a" for f in carry)
    assert all(f.gripped == "" and f.side == "" and f.held is None for f in move)
    import shapely

    hull = shapely.Polygon(carry[0].sweep)
    for pose in (GRASP_A, end):  # the carry's swept volume holds robot, gripper and box at both ends
        for part in ARM.parts(pose, 0.4, 0.4, "left"):
            assert hull.buffer(1e-6).covers(shapely.box(*part))
    assert shapely.Polygon(move[0].sweep).area < hull.area
    w.mark("done")
    assert not w.frames[-1].sweep and not w.frames[-1].path


# ------------------------------------------------------------------ HPN in the arm physics world
def run(p: problems_2d.Problem, disturb: Disturbances | None = None):
    w = PhysicsWorld(p.state, disturb=disturb or Disturbances())
    r = hpn(w, p.goal, p.domain(), HPNConfig())
    return r, w


PROBLEMS = [("swap", {}), ("wash", {}), ("wash_all", {}), ("cook", {"objects": 8, "cook": 4})]


@pytest.mark.parametrize(("name", "kw"), PROBLEMS, ids=[n for n, _ in PROBLEMS])
def test_hpn_solves_in_the_arm_physics_world(name: str, kw: dict) -> None:
    p = problems_2d.make(name, **kw)
    assert p.state.arm is not None
    r, w = run(p)
    assert r.solved, r.failure
    s = w.observe()
    assert p.goal.holds(s) and not s.faults and s.grip is None
    assert all(e.outcome.ok for e in w.trace), [e.outcome for e in w.trace if not e.outcome.ok]
    kinds = {type(e.command).__name__ for e in w.trace}
    assert {"Move", "Pick", "Place"} <= kinds and not kinds & {"Carry", "Drive"}


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize(("name", "kw"), PROBLEMS, ids=[n for n, _ in PROBLEMS])
def test_hpn_recovers_from_the_default_disturbances(name: str, kw: dict, seed: int) -> None:
    """(swap, seed 1: a shove leaves box a 0.1 mm into the wall; its carry leaves that contact.)"""
    p = problems_2d.make(name, seed=seed, **kw)
    r, w = run(p, Disturbances.default(seed))
    assert r.solved, r.failure
    assert p.goal.holds(w.observe())


def test_a_robot_shoved_off_its_route_is_replanned_for() -> None:
    p = problems_2d.make("wash_all")
    r, w = run(p, Disturbances(robot_shove_rate=0.5, seed=1))
    assert r.solved and p.goal.holds(w.observe())
    shoved = [e.step for e in w.trace if "robot" in e.disturbed]
    assert len(shoved) >= 3 and r.replans >= 1


def test_same_seed_same_trace_and_frames() -> None:
    _, w1 = run(problems_2d.make("wash", seed=4), Disturbances.default(4))
    _, w2 = run(problems_2d.make("wash", seed=4), Disturbances.default(4))
    assert [(e.command, e.outcome, e.disturbed, e.state) for e in w1.trace] == [
        (e.command, e.outcome, e.disturbed, e.state) for e in w2.trace]
    assert w1.frames == w2.frames
