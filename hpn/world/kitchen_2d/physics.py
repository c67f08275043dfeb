"""The 2-D kitchen in pymunk, seen from above: a base that drives under a box, lifts it and carries it.

The scene is a top-down one, so there is no gravity. Floor friction is
modelled the way top-down pymunk scenes do it: each box is tied to the static
body by a pivot joint and a gear joint with no bias and bounded force and
torque, which act as sliding and turning friction (the force bound is the
friction coefficient times the box's weight). The gear joint's bound is high:
boxes do not turn (the 2-D kitchen's model has no rotation), and a box that
turns anyway is reported by perception.

Walls and fixed furniture are static shapes: convex pieces of everything
near the floor that is not free floor (so holes, a multi-part floor and a
non-convex island are walled as they are; pymunk would turn one non-convex
``Poly`` into its hull). The robot is a kinematic disc driven along its path
by a controller with bounded speed and acceleration, braking into its last
step; an empty base collides with walls only (it passes under boxes). A grasp
is a pivot and a gear joint between base and box; while a box is carried its
floor friction is released.

Contact follows the kinematic world's rule (a sweep may overlap a wall or a
box by the contact tolerance CLEAR): a carried box that is pressed more than
CLEAR into a wall or fixed furniture, pushes a box it touches by more than
CLEAR + TOL, or is stopped, is a reported collision naming what it hit; the
base backs off to where the box was last clear and sets it down. A box flush
against a wall or a box may leave it, slide along it or be set down against
it. Washing and cooking act only on boxes in the sink / on the stove, as in
the kinematic world.

**The arm robot** (``initial.arm`` an :class:`~hpn.world.kitchen_2d.arm.Arm`)
is a dynamic body, its square base (and, while it grips, its gripper on the
grasp side) colliding with walls and boxes. A kinematic control body runs
the same bounded-speed, bounded-acceleration controller along the robot's
poses of a ``Move`` or a ``Place`` and pulls the robot after it through a
pivot joint of bounded force; between primitives the motor is off and the
robot stands on floor friction like a box, so a shove (``robot_shove_rate``)
leaves it where physics does. A ``Pick`` from the grasping pose, with the
gripper's rectangle clear, joins the box to the robot (a pivot at the box's
place beside the gripper and a gear); a ``Place`` carries it along the route
and lets it go. The contact rule is the carrier's, applied to base, gripper
and box: pressed more than CLEAR into a wall, a box pushed more than
CLEAR + TOL, or the robot or its box held back, stops the primitive; the
robot backs off to its last clear pose and (in a ``Place``) sets the box
down. A slip drops the box part-way along the route; a shove of the robot
or of the box it grips moves both (the grasp holds).

Perception (:meth:`PhysicsWorld.observe`) reads the bodies, never the
commanded targets; what it cannot map onto the model (a box turned, off the
floor, pressed into another) is a ``State.faults`` entry, a
:class:`~hpn.world.base.Fault` naming the boxes it concerns. Stepping, frames,
washing and cooking, shoves and contact bookkeeping are the rigid-body base
both kitchens share (:class:`~hpn.world.kitchen.rigid.RigidBodyWorld`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from itertools import pairwise
from typing import Any

import pymunk

from hpn.checks import check_real
from hpn.errors import InvalidInput
from hpn.geometry.plane import PLANE, Area, Pose, snap_pose, sweep
from hpn.numbers import CLEAR, EPS, TOL, snap
from hpn.world.base import Fault
from hpn.world.commands import Outcome
from hpn.world.kitchen.disturbances import DisturbanceConfig, Scheduled
from hpn.world.kitchen.rigid import RigidBodyWorld, new_space
from hpn.world.kitchen_2d.arm import Arm
from hpn.world.kitchen_2d.kinematic import TraceEntry, blockers, on_free_floor
from hpn.world.kitchen_2d.state import (
    ROBOT_RADIUS,
    Carry,
    Drive,
    FloorPlan,
    Frame,
    Move,
    Pick,
    Place,
    State,
    Thing,
    check_layout,
)
from hpn.world.kitchen_2d.state import Body as Body

__all__ = ["PhysicsConfig", "Shove", "Disturbances", "PhysicsWorld", "Frame", "Body"]

_WALL, _BOX, _ROBOT = 0b001, 0b010, 0b100
#: A box displaced more than this (along either axis) while touching the carried one was pushed: a
#: collision. The contact rule lets a sweep overlap a box by CLEAR, which pushes it by as much; TOL
#: more is the settling noise.
_PUSHED = CLEAR + TOL
#: A carried box this far (m) behind where it rides (one step behind the base's centre) was stopped.
_STUCK = 0.05
#: The arm robot's longest stride per physics step (m): its speed is bounded by ``_ARM_STRIDE / dt`` too.
_ARM_STRIDE = 0.03
#: The grasp's error bias (the fraction of a box's drift from the base left after a second): pymunk's
#: default (0.18%) corrects 10% a step, so a box braked against a wall rode 5 mm ahead of the base, into it.
_GRIP_BIAS = 1e-12
#: Pressed into a wall or a box by more than this (m), a box is no longer one the model can use where it
#: is seen (its fault is not ``usable``); less, and it is still a box, a few mm out of the model's tolerance.
_DEEP = 0.02
#: Bodies at rest that overlap each other by more than this (m) are still being pushed apart: settling
#: goes on (the solver leaves its slop, 0.1 mm).
_OVERLAP = TOL / 2
#: Turned more than this (rad) is not a pose of the model.
_TURNED = 0.05
_G = 9.81
#: Fastest shove (m/s).
_MAX_SHOVE_SPEED = 5.0
#: The arm robot's mass (kg): a dozen boxes' worth, so a box it bumps gives way and it does not.
_ROBOT_MASS = 40.0
#: The arm robot's motor force bound, in units of its weight, or (if more) of its mass times the controller's
#: acceleration bound: it keeps the robot with its box on the controller's course many times over, and
#: pushing a wall or a box it is held back (a collision).
_MOTOR = 4.0
#: The collision group of the arm robot's shapes and of the box it grips (they do not collide).
_ARM_GROUP = 1
#: Where along a Place's route a slip drops the box: a uniform fraction of the route's length in this range.
_SLIP_AT = (0.2, 0.8)


#: Ranges of the PhysicsConfig fields: (name, lowest, highest). The slow ends bound one primitive's
#: simulation steps (the longest route at the lowest speed, the longest waits, all over ``dt``) to
#: what runs in about a second: the executive cannot interrupt a primitive, so this is what a run
#: may overrun its ``max_seconds`` by (a 0.1 ms step at 1 cm/s with minute-long waits ran 28 s
#: on a 2 s budget).
_CONFIG_RANGES = (
    ("dt", 1e-3, 0.05),
    ("density", 1e-3, 1e4),
    ("mu", 0.01, 5.0),
    ("carry_speed", 0.1, 10.0),
    ("drive_speed", 0.1, 10.0),
    ("accel", 0.1, 100.0),
    ("settle_speed", 1e-6, 1.0),
    ("max_settle", 0.01, 10.0),
    ("wash_seconds", 0.0, 10.0),
    ("cook_seconds", 0.0, 10.0),
    ("frame_rate", 0.0, 240.0),
    ("start_tol", 0.0, 1.0),
)


@dataclass(frozen=True, slots=True)
class PhysicsConfig:
    """Simulation and controller parameters (m, s, kg).

    ``dt`` the physics step; ``density`` mass per square metre of box; ``mu``
    the floor friction coefficient (sliding friction force ``mu * m * g``);
    ``carry_speed`` / ``drive_speed`` the base's top speed loaded / empty and
    ``accel`` its acceleration bound; ``settle_speed`` / ``max_settle`` when
    boxes count as at rest and how long to wait at most; ``wash_seconds`` /
    ``cook_seconds`` how long the sink runs and the stove heats; ``frame_rate``
    trace frames per simulated second (0: none); ``start_tol`` how far a box
    may be from a carry's expected start (it is picked where it is).
    """

    dt: float = 1.0 / 60.0
    density: float = 20.0
    mu: float = 0.6
    carry_speed: float = 1.0
    drive_speed: float = 1.5
    accel: float = 3.0
    settle_speed: float = 1e-3
    max_settle: float = 2.0
    wash_seconds: float = 1.0
    cook_seconds: float = 1.5
    frame_rate: float = 10.0
    start_tol: float = 0.05

    def __post_init__(self) -> None:
        for name, lo, hi in _CONFIG_RANGES:
            check_real(f"PhysicsConfig.{name}", getattr(self, name), lo=lo, hi=hi)


@dataclass(frozen=True, slots=True)
class Shove(Scheduled):
    """After primitive number ``after_step`` (1-based), give ``obj`` the velocity ``(vx, vy)`` (m/s)."""

    vx: float
    vy: float = 0.0

    def __post_init__(self) -> None:
        Scheduled.__post_init__(self)
        check_real("Shove.vx", self.vx, lo=-_MAX_SHOVE_SPEED, hi=_MAX_SHOVE_SPEED)
        check_real("Shove.vy", self.vy, lo=-_MAX_SHOVE_SPEED, hi=_MAX_SHOVE_SPEED)

    @property
    def velocity(self) -> tuple[float, float]:
        """The velocity the shove gives, as a vector."""
        return (self.vx, self.vy)


@dataclass(frozen=True, slots=True)
class Disturbances(DisturbanceConfig):
    """Seeded disturbances (all off by default), the 1-D kitchen's vocabulary.

    ``shoves`` scheduled shoves; ``place_noise`` the standard deviation (m,
    per coordinate) of each placement; ``shove_rate`` the probability after
    each primitive that a random box is shoved, at ``shove_speed`` (m/s) in a
    random direction; ``slip_rate`` the probability that a grasp slips (the
    carrier's carry fails and nothing moves; the arm drops the box part-way
    along a Place's route); ``seed`` the random stream's seed;
    ``robot_shove_rate`` the probability after each primitive that the arm
    robot is shoved (at ``shove_speed``, in a random direction, drawn after
    the box shove; the trace entry's ``disturbed`` names ``"robot"``; the
    carrier, a kinematic base, is never shoved).
    ``Disturbances.default(seed)`` is the documented profile: 0.5 mm placement
    noise (the planner's tolerance is 1 mm), a shove of a box after 15% of
    primitives (0.6 m/s, random direction), 5% grasp slips, and a shove of the
    arm robot after 5% of primitives.
    """

    shoves: tuple[Shove, ...] = ()
    place_noise: float = 0.0
    shove_rate: float = 0.0
    shove_speed: float = 0.5
    slip_rate: float = 0.0
    seed: int = 0
    robot_shove_rate: float = 0.0

    SCHEDULE = "shoves"
    ITEM = Shove
    RANGES = (("place_noise", 0.0, 0.1), ("shove_rate", 0.0, 1.0), ("shove_speed", 0.0, _MAX_SHOVE_SPEED),
              ("slip_rate", 0.0, 1.0), ("robot_shove_rate", 0.0, 1.0))
    DEFAULT = (("place_noise", 0.0005), ("shove_rate", 0.15), ("shove_speed", 0.6), ("slip_rate", 0.05),
               ("robot_shove_rate", 0.05))


@dataclass
class PhysicsWorld(RigidBodyWorld):
    """The simulated 2-D kitchen, implementing the :class:`~hpn.world.base.World` protocol.

    >>> from hpn.problems import kitchen_2d as problems_2d
    >>> w = PhysicsWorld(problems_2d.make("swap").state)
    >>> abs(w.observe()["a"].x - problems_2d.make("swap").state["a"].x) < 1e-3
    True
    """

    initial: State
    config: PhysicsConfig = field(default_factory=PhysicsConfig)
    disturb: Disturbances = field(default_factory=Disturbances)
    trace: list[TraceEntry] = field(default_factory=list)
    frames: list[Frame] = field(default_factory=list)

    CONFIG = PhysicsConfig
    DISTURBANCES = Disturbances
    ENTRY = TraceEntry

    # ------------------------------------------------------------------ setup
    def _validate(self) -> None:
        """Refuse a layout the 2-D kitchen cannot hold, then what every rigid-body world refuses."""
        check_layout(self.initial)
        super()._validate()

    def _build(self) -> pymunk.Space:
        cfg, s = self.config, self.initial
        self._sizes = {o.name: (o.w, o.h) for o in s.objects}
        self._shapes: dict[str, pymunk.Shape] = {}
        # The arm robot (None: the carrier), the box it grips and from which side, and the grasp's gripper
        # shape and joints.
        self._arm: Arm | None = s.arm
        self._grip: tuple[str, str] | None = None
        self._grasp_parts: tuple[Any, ...] = ()
        # The running carry's route and swept volume, drawn in frames (none while no carry runs).
        self._path: tuple[tuple[float, float], ...] = ()
        self._sweep: tuple[tuple[float, float], ...] = ()
        # How deep the carried box was in walls when the carry began (see _carry).
        self._start_depth = 0.0
        space = new_space((0.0, 0.0))  # seen from above: no gravity
        static = space.static_body
        walls: list[pymunk.Shape] = [pymunk.Poly(static, piece) for piece in _blocked_pieces(s.plan)]
        for w in walls:
            w.friction = 0.5
            w.elasticity = 0.0
            w.filter = pymunk.ShapeFilter(categories=_WALL, mask=_BOX | _ROBOT)
        space.add(*walls)
        self._friction: dict[str, tuple[pymunk.PivotJoint, pymunk.GearJoint]] = {}
        for o in s.objects:
            m = cfg.density * o.w * o.h
            body = pymunk.Body(m, pymunk.moment_for_box(m, (o.w, o.h)))
            body.position = (o.x, o.y)
            shape = pymunk.Poly.create_box(body, (o.w, o.h), 0.0)
            shape.friction = 0.4
            shape.elasticity = 0.0
            shape.filter = pymunk.ShapeFilter(categories=_BOX, mask=_BOX | _WALL | (_ROBOT if s.arm else 0))
            slide = pymunk.PivotJoint(static, body, (0.0, 0.0), (0.0, 0.0))
            slide.max_bias = 0.0
            slide.max_force = cfg.mu * m * _G
            turn = pymunk.GearJoint(static, body, 0.0, 1.0)
            turn.max_bias = 0.0
            turn.max_force = 1e4 * m  # boxes do not turn
            space.add(body, shape, slide, turn)
            self._bodies[o.name] = body
            self._friction[o.name] = (slide, turn)
            self._shapes[o.name] = shape
        # The carrier's base, or the arm robot's control body: kinematic, driven by the controller.
        self._carrier = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self._carrier.position = s.robot
        if s.arm is None:
            # The carrier: a disc that meets walls only (it drives under boxes).
            disc = pymunk.Circle(self._carrier, ROBOT_RADIUS)
            disc.filter = pymunk.ShapeFilter(categories=_ROBOT, mask=_WALL)
            space.add(self._carrier, disc)
        else:
            space.add(self._carrier)
            self._add_arm(space, s.arm)
        return space

    def _add_arm(self, space: pymunk.Space, arm: Arm) -> None:
        """The arm robot: a dynamic square base that does not turn, on floor friction (its motor is off)."""
        cfg, s = self.config, self.initial
        robot = pymunk.Body(_ROBOT_MASS, math.inf)
        robot.position = s.robot
        base = pymunk.Poly.create_box(robot, (arm.size, arm.size), 0.0)
        grip = pymunk.ShapeFilter(group=_ARM_GROUP, categories=_ROBOT, mask=_WALL | _BOX)
        base.filter, base.friction, base.elasticity = grip, 0.0, 0.0
        slide = pymunk.PivotJoint(space.static_body, robot, (0.0, 0.0), (0.0, 0.0))
        slide.max_bias = 0.0
        slide.max_force = cfg.mu * _ROBOT_MASS * _G
        space.add(robot, base, slide)
        self._robot, self._robot_slide, self._robot_filter = robot, slide, grip
        if s.grip is not None:  # a state that starts gripping a box
            self._space = space  # (_grasp adds to it; the base class keeps the same space)
            self._grasp(*s.grip)

    # ------------------------------------------------------------------ protocol
    def observe(self) -> State:
        """Read the state from the bodies (actual poses, never commanded ones); what does not fit the
        model is reported in ``faults``."""
        things, faults = [], []
        free = self.initial.plan.free()
        import shapely

        for name, body in self._bodies.items():
            w, h = self._sizes[name]
            clean, cooked = self._attrs[name]
            x, y = float(body.position.x), float(body.position.y)
            if not (math.isfinite(x) and math.isfinite(y)):
                faults.append(Fault(f"{name}: the simulation diverged", (name,)))
                x, y = self.initial[name].x, self.initial[name].y
            turned = abs(math.remainder(float(body.angle), 2 * math.pi))
            if turned > _TURNED and name != self._held:
                faults.append(Fault(f"{name} turned by {turned:.2f} rad (boxes do not rotate in this model)",
                                    (name,)))
            t = Thing(name, x, y, w, h, clean, cooked)
            x0, y0, x1, y1 = t.rect
            if not free.covers(shapely.box(x0 + CLEAR, y0 + CLEAR, x1 - CLEAR, y1 - CLEAR)):
                # A box on the floor, pressed a little into a wall, is still a box where it is seen.
                on_floor = free.covers(shapely.box(x0 + _DEEP, y0 + _DEEP, x1 - _DEEP, y1 - _DEEP))
                where = "pressed into a wall" if on_floor else "off the floor"
                faults.append(Fault(f"{name} is {where} at ({x:.3f}, {y:.3f})", (name,), usable=on_floor))
            things.append(t)
        for i, a in enumerate(things):
            for b in things[i + 1:]:
                if PLANE.footprints_overlap(a.rect, b.rect, CLEAR + TOL):
                    deep = PLANE.footprints_overlap(a.rect, b.rect, _DEEP)
                    faults.append(Fault(f"{a.name} and {b.name} are pressed into each other", (a.name, b.name),
                                        usable=not deep))
        if self._arm is not None:
            rx, ry = float(self._robot.position.x), float(self._robot.position.y)
            robot = self.initial.robot
            if math.isfinite(rx) and math.isfinite(ry):
                robot = (snap(rx), snap(ry))
            else:
                faults.append(Fault("the robot: the simulation diverged", ()))
            return State(self.initial.plan, tuple(things), robot, self._held, tuple(faults), self._arm, self._grip)
        rx, ry = float(self._carrier.position.x), float(self._carrier.position.y)
        return State(self.initial.plan, tuple(things), (rx, ry), self._held, tuple(faults))

    def _act(self, command: Any) -> Outcome:
        if isinstance(command, (Move, Pick, Place)):
            if self._arm is None:
                return Outcome(False, "no arm", f"this robot is the carrier; it runs Carry and Drive, not {command!r}")
            return self._arm_act(command)
        if isinstance(command, (Carry, Drive)) and self._arm is not None:
            return Outcome(False, "no carrier", f"this robot is the arm; it runs Move, Pick and Place, not {command!r}")
        if isinstance(command, Carry):
            return self._carry(command)
        if isinstance(command, Drive):
            return self._drive_to(command.target)
        raise InvalidInput(f"the 2-D physics world runs Carry, Drive, Move, Pick, Place, RunWash and RunCook, "
                           f"not {command!r}")

    # ------------------------------------------------------------------ primitives
    def _base_route(self, goal: tuple[float, float]) -> list[tuple[float, float]]:
        """A route for the empty base (it passes under boxes; only walls count)."""
        from hpn.world.kitchen_2d.roadmap import roadmap

        start = (snap(float(self._carrier.position.x)), snap(float(self._carrier.position.y)))
        goal = (snap(goal[0]), snap(goal[1]))
        rm = roadmap(self.initial.plan, 2 * ROBOT_RADIUS, 2 * ROBOT_RADIUS)
        empty = replace(self.initial, objects=())
        routes = rm.routes(empty, "", start, goal)
        return list(routes[0]) if routes else [start, goal]

    def _drive_to(self, goal: tuple[float, float]) -> Outcome:
        import shapely

        if not self.initial.plan.free().covers(shapely.Point(goal).buffer(ROBOT_RADIUS - EPS)):
            return Outcome(False, "off the floor", f"the base cannot stand at {goal}")
        for p in self._base_route(goal)[1:]:
            self._move(p, self.config.drive_speed)
        return Outcome(True)

    def _carry(self, cmd: Carry) -> Outcome:
        cfg, d = self.config, self.disturb
        if cmd.obj not in self._bodies:
            return Outcome(False, "unknown object", cmd.obj)
        body = self._bodies[cmd.obj]
        w, h = self._sizes[cmd.obj]
        here = (float(body.position.x), float(body.position.y))
        if len(cmd.path) < 2 or PLANE.pose_gap(here, cmd.path[0]) > cfg.start_tol:
            return Outcome(False, "not where expected",
                           f"{cmd.obj} is at ({here[0]:.4f}, {here[1]:.4f}), the carry expected {cmd.path[0]}")
        self._drive_to(here)
        if d.slip_rate > 0 and self._rng.random() < d.slip_rate:
            return Outcome(False, "grasp slipped", f"the grasp on {cmd.obj} slipped")
        path = [here, *cmd.path[1:]]
        if d.place_noise > 0:
            ex, ey = path[-1]
            path[-1] = (ex + self._rng.gauss(0.0, d.place_noise), ey + self._rng.gauss(0.0, d.place_noise))
        self._path = tuple(path)
        self._sweep = tuple((float(c[0]), float(c[1]))
                            for c in sweep(w, h, cmd.path).geom.convex_hull.exterior.coords)
        # Grasp: release the box's floor friction, pin it to the base, keep it straight.
        slide, turn = self._friction[cmd.obj]
        slide.max_force, turn.max_force = 0.0, 0.0
        self._carrier.position = body.position
        pivot = pymunk.PivotJoint(self._carrier, body, (0.0, 0.0), (0.0, 0.0))
        pivot.error_bias = _GRIP_BIAS
        gear = pymunk.GearJoint(self._carrier, body, 0.0, 1.0)
        self._space.add(pivot, gear)
        self._held = cmd.obj
        before = {n: (float(b.position.x), float(b.position.y)) for n, b in self._bodies.items()}
        # A box a shove left pressed into a wall deeper than the contact tolerance may still leave it:
        # what counts is pressing in deeper than it already was.
        self._start_depth = self._contacts(body, []) or 0.0
        stop: _Stop | None = None

        def check(late: bool, behind: float) -> _Stop | None:
            lag = (body.position - self._carrier.position).length > behind
            return self._stopped((body,), before, late, lag, "being carried", lambda: self._walls_at(body))

        try:
            for p in path[1:]:
                stop = self._move(p, cfg.carry_speed, check=check, clear=lambda: _at(body))
                if stop is not None:
                    break
            self._hold(body)
        finally:
            self._space.remove(pivot, gear)
            m = body.mass
            slide.max_force, turn.max_force = cfg.mu * m * _G, 1e4 * m
            body.velocity, body.angular_velocity = (0.0, 0.0), 0.0
            self._held = None
        self._settle()
        self._path, self._sweep = (), ()
        if stop is not None:
            return Outcome(False, "collision", f"{cmd.obj} {stop.what}", stop.boxes)
        return Outcome(True)

    def _inside(self, region: Any, obj: Any) -> bool:
        return PLANE.inside(region, obj.rect, TOL + EPS)

    def _heading(self) -> tuple[float, float]:
        a = self._rng.uniform(0.0, 2 * math.pi)
        return (math.cos(a), math.sin(a))

    # ------------------------------------------------------------------ the arm robot
    def _robot_pose(self) -> Pose:
        return (snap(float(self._robot.position.x)), snap(float(self._robot.position.y)))

    def _arm_act(self, command: Move | Pick | Place) -> Outcome:
        """Run a Move, Pick or Place of the arm robot, refusing as the kinematic world's ``_arm_act`` does."""
        if isinstance(command, Pick):
            return self._pick(command)
        path = tuple(snap_pose(p, "path point") for p in command.path)
        here = self._robot_pose()
        if len(path) < 2 or PLANE.pose_gap(path[0], here) > TOL + EPS:
            return Outcome(False, "not at start", f"the robot is at ({here[0]:g}, {here[1]:g}), not at the "
                           "path's start")
        if isinstance(command, Move):
            if self._grip is not None:
                return Outcome(False, "hand full", f"the robot grips {self._grip[0]}: a Place moves it")
            self._show(path)
            stop = self._drive_arm((here, *path[1:]), None)
            self._show(())
            return Outcome(True) if stop is None else Outcome(False, "collision", f"the robot {stop.what}", stop.boxes)
        if self._grip is None or self._grip[0] != command.obj:
            return Outcome(False, "not gripped", f"the robot does not grip {command.obj}")
        return self._place(command.obj, here, path)

    def _pick(self, cmd: Pick) -> Outcome:
        """Grasp ``cmd.obj`` from ``cmd.side``: the robot at its grasping pose, the gripper's rectangle clear."""
        arm = self._arm
        assert arm is not None
        if cmd.obj not in self._bodies:
            return Outcome(False, "unknown object", cmd.obj)
        if self._grip is not None:
            return Outcome(False, "hand full", f"the robot already grips {self._grip[0]}")
        s = self.observe()
        o = s[cmd.obj]
        gp = arm.grasp_pose(o.pose, o.w, o.h, cmd.side)
        if PLANE.pose_gap(gp, s.robot) > TOL + EPS:
            return Outcome(False, "not at grasp",
                           f"to pick {o.name} from its {cmd.side} side the robot must stand at "
                           f"({gp[0]:g}, {gp[1]:g}), not ({s.robot[0]:g}, {s.robot[1]:g})")
        gripper = arm.parts(s.robot, o.w, o.h, cmd.side)[1]
        (x0, y0, x1, y1), centre = gripper, ((gripper[0] + gripper[2]) / 2, (gripper[1] + gripper[3]) / 2)
        walls = "" if on_free_floor(s.plan, x1 - x0, y1 - y0, (centre,), CLEAR) else blockers(s.plan, gripper, CLEAR)
        hit = tuple(n for n in PLANE.offenders(s, arm.sweeps((s.robot,), o.w, o.h, cmd.side)[1], CLEAR + EPS)
                    if n != o.name)
        if walls or hit:
            return Outcome(False, "obstructed", f"the gripper cannot reach {o.name}'s {cmd.side} side: "
                           f"{', '.join(([walls] if walls else []) + list(hit))} in the way", hit)
        self._grasp(o.name, cmd.side)
        robot, (ox, oy) = self._robot, arm.offset(o.w, o.h, cmd.side)
        self._hold(self._bodies[o.name], lambda: robot.position + (ox, oy))  # the fingers close: the box aligns
        return Outcome(True)

    def _place(self, name: str, here: Pose, path: tuple[Pose, ...]) -> Outcome:
        """Carry the gripped ``name`` along the robot's ``path`` (from ``here``) and let it go; a slip drops it
        part-way; a collision backs off and sets it down."""
        d = self.disturb
        route = [here, *path[1:]]
        slipped = d.slip_rate > 0 and self._rng.random() < d.slip_rate
        if slipped:
            route = _cut(route, self._rng.uniform(*_SLIP_AT))
        elif d.place_noise > 0:
            ex, ey = route[-1]
            route[-1] = (ex + self._rng.gauss(0.0, d.place_noise), ey + self._rng.gauss(0.0, d.place_noise))
        self._show(path, name)
        self._held = name
        stop = self._drive_arm(tuple(route), name)
        self._release()
        self._show(())
        self._settle()
        if stop is not None:
            return Outcome(False, "collision", f"the robot with {name} {stop.what}", stop.boxes)
        if slipped:
            return Outcome(False, "grasp slipped", f"the grasp on {name} slipped part-way along the route")
        return Outcome(True)

    def _drive_arm(self, route: tuple[Pose, ...], carried: str | None) -> _Stop | None:
        """Drive the robot (with the gripped box ``carried``) along ``route``, its motor on, stopping at a
        collision (see :meth:`_stopped`) after backing off to its last clear pose; the motor is off again after."""
        arm, robot, c = self._arm, self._robot, self._carrier
        assert arm is not None
        before = {n: _at(b) for n, b in self._bodies.items()}
        parts: tuple[pymunk.Body, ...] = (robot,)
        offset = pymunk.Vec2d(0.0, 0.0)
        if carried is not None:
            assert self._grip is not None and self._grip[0] == carried
            offset = pymunk.Vec2d(*arm.offset(*self._sizes[carried], self._grip[1]))
            parts = (robot, self._bodies[carried])
        c.position, c.velocity = robot.position, (0.0, 0.0)
        motor = pymunk.PivotJoint(c, robot, (0.0, 0.0), (0.0, 0.0))
        motor.max_force = _MOTOR * _ROBOT_MASS * max(_G, self.config.accel)
        motor.error_bias = _GRIP_BIAS
        self._robot_slide.max_force = 0.0
        self._space.add(motor)
        self._start_depth = max((d for b in parts if (d := self._contacts(b, [])) is not None), default=0.0)

        def check(late: bool, behind: float) -> _Stop | None:
            lag = (robot.position - c.position).length > behind or (
                carried is not None and (parts[1].position - robot.position - offset).length > behind)
            return self._stopped(parts, before, late, lag, "moving", lambda: self._arm_walls(carried))

        stop: _Stop | None = None
        speed = self.config.drive_speed if carried is None else self.config.carry_speed
        # The arm robot is a dynamic body: a stride longer than _ARM_STRIDE per physics step runs it into
        # walls it should slide along (at the largest dt and speeds, 0.5 m a step); at the defaults
        # (1.5 m/s, 1/60 s) the stride is 2.5 cm and the bound does not bite.
        speed = min(speed, _ARM_STRIDE / self.config.dt)
        try:
            for p in route[1:]:
                stop = self._move(p, speed, check=check, clear=lambda: _at(robot))
                if stop is not None:
                    break
                # The robot answers its motor a step late: at the fastest settings (20 Hz, 10 m/s) it
                # overshot a corner by half a metre, so the controller waits for it at every waypoint.
                self._hold(robot)
            if carried is not None:
                self._hold(parts[1], lambda: robot.position + offset)
        finally:
            self._space.remove(motor)
            self._robot_slide.max_force = self.config.mu * _ROBOT_MASS * _G
            robot.velocity = (0.0, 0.0)
        return stop

    def _arm_walls(self, carried: str | None) -> str:
        """Name the walls and fixed furniture the robot (and the box it carries) touches now (within CLEAR / 2:
        a robot held back by a wall is against it, not pressed into it)."""
        arm, plan = self._arm, self.initial.plan
        assert arm is not None
        w, h = self._sizes[carried] if carried is not None else (None, None)
        side = self._grip[1] if carried is not None and self._grip else None
        names = []
        for r in arm.parts(_at(self._robot), w, h, side):
            centre = ((r[0] + r[2]) / 2, (r[1] + r[3]) / 2)
            if not on_free_floor(plan, r[2] - r[0], r[3] - r[1], (centre,), -CLEAR / 2):
                names.append(blockers(plan, r, -CLEAR / 2))
        return ", ".join(dict.fromkeys(names)) or "a wall or fixed furniture"

    def _grasp(self, name: str, side: str) -> None:
        """Join box ``name`` to the robot, gripped from ``side``: the gripper's shape, a pivot and a gear."""
        arm, robot = self._arm, self._robot
        assert arm is not None
        w, h = self._sizes[name]
        x0, y0, x1, y1 = arm.parts((0.0, 0.0), w, h, side)[1]
        gripper = pymunk.Poly(robot, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
        gripper.filter, gripper.friction, gripper.elasticity = self._robot_filter, 0.0, 0.0
        body = self._bodies[name]
        pivot = pymunk.PivotJoint(robot, body, arm.offset(w, h, side), (0.0, 0.0))
        pivot.error_bias = _GRIP_BIAS
        gear = pymunk.GearJoint(robot, body, 0.0, 1.0)
        self._shapes[name].filter = pymunk.ShapeFilter(group=_ARM_GROUP, categories=_BOX, mask=_BOX | _WALL | _ROBOT)
        self._space.add(gripper, pivot, gear)
        self._grasp_parts = (gripper, pivot, gear)
        self._grip = (name, side)
        slide, turn = self._friction[name]
        slide.max_force, turn.max_force = 0.0, 0.0  # the box rides on the gripper now

    def _release(self) -> None:
        """Let go of the gripped box (if any): it stands on the floor again, at rest where it is."""
        if self._grip is None:
            return
        name = self._grip[0]
        self._space.remove(*self._grasp_parts)
        body = self._bodies[name]
        slide, turn = self._friction[name]
        slide.max_force, turn.max_force = self.config.mu * body.mass * _G, 1e4 * body.mass
        body.velocity, body.angular_velocity = (0.0, 0.0), 0.0
        self._shapes[name].filter = pymunk.ShapeFilter(categories=_BOX, mask=_BOX | _WALL | _ROBOT)
        self._grip, self._grasp_parts, self._held = None, (), None

    def _show(self, path: tuple[Pose, ...], carried: str | None = None) -> None:
        """Draw ``path`` (the robot's poses) and its swept volume in the frames from now (none: ``()``)."""
        arm = self._arm
        assert arm is not None
        self._path = tuple(path)
        if not path:
            self._sweep = ()
            return
        w, h = self._sizes[carried] if carried is not None else (None, None)
        side = self._grip[1] if carried is not None and self._grip else None
        self._sweep = _outline(arm.swept(path, w, h, side))

    def _disturb(self) -> tuple[str, ...]:
        """The box shoves, then (the arm robot only, drawn after them) a shove of the robot: ``"robot"``.

        The grasp holds: a box shoved in the hand drags the robot a little, a
        robot shoved slides with its box."""
        shoved = super()._disturb()
        d = self.disturb
        if self._arm is None or d.robot_shove_rate <= 0 or self._rng.random() >= d.robot_shove_rate:
            return shoved
        ux, uy = self._heading()
        self._robot.velocity = (d.shove_speed * ux, d.shove_speed * uy)
        self._settle()
        return (*shoved, "robot")

    # ------------------------------------------------------------------ controller
    def _move(self, goal: tuple[float, float], speed: float, *,
              check: Callable[[bool, float], _Stop | None] | None = None,
              clear: Callable[[], tuple[float, float]] | None = None) -> _Stop | None:
        """Drive the base (the arm's control body) to ``goal`` in a straight line (bounded speed, braking
        before the goal).

        With ``check`` (given whether a minute has passed and how far, in m, the
        load may lag) and ``clear`` (the carrier's pose now), the move stops at
        a collision that ``check`` reports (see :meth:`_stopped`): the base backs
        off to where ``clear`` last said, box in hand, and the stop is
        returned; None when the base got to ``goal``.
        """
        r, dt, acc = self._carrier, self.config.dt, self.config.accel
        v_now = 0.0
        limit = self._t + 60.0
        # Where the carried box was last clear (the base backs off to put it there again).
        clear_at = clear() if clear is not None else goal
        while True:
            dx, dy = goal[0] - r.position.x, goal[1] - r.position.y
            dist = math.hypot(dx, dy)
            # Braking before the goal bounds the last step's speed too: a base that stopped dead from
            # full speed let a carried box overshoot by a step (1 cm), into a wall it was set down against.
            v_now = min(speed, v_now + acc * dt, math.sqrt(2.0 * acc * dist))
            if dist <= v_now * dt + 1e-9:
                r.velocity = (dx / dt, dy / dt)
                self._step()
                r.velocity = (0.0, 0.0)
                r.position = goal
                return None
            r.velocity = (dx / dist * v_now, dy / dist * v_now)
            self._step()
            if check is not None and clear is not None:
                stop = check(self._t > limit, _STUCK + v_now * dt)
                if stop is not None:
                    r.velocity = (0.0, 0.0)
                    self._move(clear_at, speed)
                    return stop
                clear_at = clear()
            elif self._t > limit:
                r.velocity = (0.0, 0.0)
                return _Stop("did not get there in a minute")

    def _stopped(self, parts: tuple[pymunk.Body, ...], before: dict[str, tuple[float, float]], late: bool,
                 lag: bool, doing: str, walls: Callable[[], str]) -> _Stop | None:
        """Whether the moving ``parts`` (the carried box; the arm robot and the box it carries) just collided,
        and with what.

        A collision: pressed into a wall or fixed furniture by more than the
        contact tolerance CLEAR (deeper than at the start), a box they touch
        pushed by more than ``_PUSHED`` since ``before`` (every box's pose when
        the primitive began), or held back (``lag``: the box rides about one
        step behind the base, the robot behind its control body) or ``late``.
        A resting contact they move away from or slide along is none of
        these. ``walls()`` names what they press into.
        """
        now: list[str] = []
        depth = max((d for b in parts if (d := self._contacts(b, now)) is not None), default=None)
        if depth is not None and depth > max(CLEAR, self._start_depth + TOL):
            return _Stop(f"hit {walls()} (pressed {1000 * depth:.1f} mm into it)")
        # Pushed while touching it: a box grazed within CLEAR may slide on a little once it is left.
        pushed = tuple(n for n in now if _displaced(before[n], self._bodies[n]) > _PUSHED)
        if pushed:
            return _Stop(f"hit {', '.join(pushed)} while {doing}", pushed)
        if late or lag:
            what = ", ".join(now) if now else walls()
            return _Stop(f"was stopped by {what} while {doing}", tuple(now))
        return None

    def _walls_at(self, body: pymunk.Body) -> str:
        """Name the walls and fixed furniture the box of ``body`` presses into now."""
        name = self._names_by_body[id(body)]
        w, h = self._sizes[name]
        x, y = float(body.position.x), float(body.position.y)
        return blockers(self.initial.plan, (x - w / 2, y - h / 2, x + w / 2, y + h / 2), CLEAR / 2)

    def _settle(self) -> None:
        """Step until every box (and the arm robot) is at rest and no two of them overlap by more than
        ``_OVERLAP`` (or the config's ``max_settle`` seconds pass).

        A shove that drives one box into another leaves them interpenetrating
        (7 mm, seen) with no velocity: the solver pushes them apart over the
        next half second, with floor friction holding them. Observed at once
        they were "pressed into each other", a fault of a pose they were
        about to leave, and the planner worked (and ran out of time) to
        separate boxes that physics was separating.
        """
        cfg = self.config
        limit = self._t + cfg.max_settle
        for _ in range(3):
            self._step()
        moving = [*self._bodies.values(), *([self._robot] if self._arm is not None else [])]
        while self._t < limit:
            if all(b.velocity.length < cfg.settle_speed and abs(b.angular_velocity) < cfg.settle_speed
                   for b in moving) and _overlap(moving) <= _OVERLAP:
                return
            self._step()

    def _snapshot(self) -> Frame:
        bodies = tuple(Body(n, float(b.position.x), float(b.position.y), *self._sizes[n], float(b.angle),
                            *self._attrs[n]) for n, b in self._bodies.items())
        if self._arm is None:
            rp = self._carrier.position
            return Frame(self._t, self._steps, self._label, bodies, (float(rp.x), float(rp.y)), self._held,
                         self._path, self._sweep)
        rp, (gripped, side) = self._robot.position, self._grip or ("", "")
        return Frame(self._t, self._steps, self._label, bodies, (float(rp.x), float(rp.y)), self._held,
                     self._path, self._sweep, self._arm.base, side, gripped)


@dataclass(frozen=True, slots=True)
class _Stop:
    """Why a carry stopped short: what the box did (``"hit the wall"``) and the boxes it names."""

    what: str
    boxes: tuple[str, ...] = ()


def _at(body: pymunk.Body) -> tuple[float, float]:
    return (float(body.position.x), float(body.position.y))


def _cut(route: list[Pose], frac: float) -> list[Pose]:
    """The first ``frac`` of ``route`` (by length), ending at the point that far along it."""
    legs = [math.dist(a, b) for a, b in pairwise(route)]
    left = frac * sum(legs)
    out = [route[0]]
    for (a, b), leg in zip(pairwise(route), legs):
        if leg >= left:
            t = left / leg if leg > 0 else 0.0
            out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
            return out
        left -= leg
        out.append(b)
    return out


def _overlap(bodies: list[pymunk.Body]) -> float:
    """The deepest penetration (m) of a contact between two of ``bodies`` (0: none)."""
    ids = {id(b) for b in bodies}
    deepest = 0.0

    def seen(arb: pymunk.Arbiter) -> None:
        nonlocal deepest
        a, b = arb.shapes
        if id(a.body) in ids and id(b.body) in ids and a.body is not b.body:
            deepest = max(deepest, max((-p.distance for p in arb.contact_point_set.points), default=0.0))

    for body in bodies:
        body.each_arbiter(seen)
    return deepest


def _outline(area: Area) -> tuple[tuple[float, float], ...]:
    """A swept volume's outline as points (its convex hull's, if it is not one polygon)."""
    g = area.geom if area.geom.geom_type == "Polygon" else area.geom.convex_hull
    return tuple((float(x), float(y)) for x, y in g.exterior.coords)


def _displaced(start: tuple[float, float], body: pymunk.Body) -> float:
    """How far ``body`` moved from ``start`` along either axis (the model's pose gap)."""
    return PLANE.pose_gap(start, (float(body.position.x), float(body.position.y)))


#: How far beyond the floor's bounds the static pieces reach (m): thick enough that nothing tunnels.
_MARGIN = 1.0


def _blocked_pieces(plan: FloorPlan) -> list[list[tuple[float, float]]]:
    """Convex pieces covering everything that is not free floor, near the floor: the static shapes.

    The blocked part is a box around the floor minus the free floor (the
    floor minus the obstacles), so every ring of the floor (its outline, its
    holes, every part of a multi-part floor) and of every obstacle is a wall,
    and a non-convex obstacle (an L-shaped island) keeps its notch: pymunk
    turns a ``Poly`` into its convex hull, so each piece must be convex.
    """
    return _convex_pieces(_blocked(plan))


def _blocked(plan: FloorPlan) -> Any:
    import shapely

    x0, y0, x1, y1 = plan.floor.bounds
    around = shapely.box(x0 - _MARGIN, y0 - _MARGIN, x1 + _MARGIN, y1 + _MARGIN)
    return around.difference(plan.free())


def _convex_pieces(geom: Any) -> list[list[tuple[float, float]]]:
    """An exact convex decomposition of a polygonal geometry (holes and several parts allowed).

    A constrained Delaunay triangulation (no new vertices), then neighbouring
    pieces merged while their union stays convex (the idea of Hertel and
    Mehlhorn's decomposition: drop the triangulation's diagonals that are not
    needed for convexity). Deterministic: pieces are merged in the
    triangulation's order.
    """
    import shapely

    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(geom))
    pieces = [t for t in tris if t.area > EPS * EPS]
    merged = True
    while merged:
        merged = False
        i = 0
        while i < len(pieces):
            j = i + 1
            while j < len(pieces):
                u = _convex_union(pieces[i], pieces[j])
                if u is None:
                    j += 1
                    continue
                pieces[i] = u
                del pieces[j]
                merged = True
                j = i + 1
            i += 1
    return [[(float(x), float(y)) for x, y in p.exterior.coords[:-1]] for p in pieces]


def _convex_union(a: Any, b: Any) -> Any:
    """The union of two convex pieces sharing an edge, if it is convex; else None."""
    import shapely

    (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = a.bounds, b.bounds
    if ax0 > bx1 + EPS or bx0 > ax1 + EPS or ay0 > by1 + EPS or by0 > ay1 + EPS:
        return None
    if shapely.intersection(a, b).length <= EPS:
        return None  # not neighbours along an edge
    u = shapely.union(a, b)
    if u.geom_type != "Polygon" or u.convex_hull.area - u.area > EPS * max(1.0, u.area):
        return None
    return u.convex_hull
