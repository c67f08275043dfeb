"""The pymunk kitchen: primitives run as controllers on a 2-D rigid-body simulation.

A side view: x along the counter, y up. The counter is a static floor with
end walls; low wall cabinets hang just above the objects, so an object can be
lifted only a little (``lift``) and carried *along* the counter, never over
another object. Objects are boxes (width from the problem, one height, mass
from a density unless given). The gripper is a kinematic body without a
shape (a hand reaching in from the front); grasping pins the object to it
with a pivot and a gear joint.

Primitives are controllers stepping the simulation at a fixed time step:

* ``Transfer``: approach above the object, grasp, lift, carry at bounded
  speed, lower, release, wait for everything to come to rest. Contacts of the
  carried box with other boxes during the carry are reported as a
  ``"collision"`` fault naming them (the other box really gets shoved).
* ``RunWash`` / ``RunCook``: run the sink / heat the stove for a while; only
  objects lying in the sink get clean, only clean objects on the stove cook.

``observe()`` reads the :class:`~hpn.world.kitchen_1d.state.State` from the bodies (intervals
from actual positions), never from commanded targets. Disturbances are
seeded and off by default. Stepping, frames, washing and cooking, shoves and
contact bookkeeping are the rigid-body base both kitchens share
(:class:`~hpn.world.kitchen.rigid.RigidBodyWorld`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import pymunk

from hpn.checks import check_real
from hpn.errors import InvalidConfig, InvalidInput, InvalidProblem
from hpn.numbers import CLEAR, TOL, is_real
from hpn.world.commands import Outcome, Transfer
from hpn.world.kitchen.disturbances import DisturbanceConfig, Scheduled
from hpn.world.kitchen.rigid import RigidBodyWorld, new_space
from hpn.world.kitchen_1d.kinematic import TraceEntry, check_layout
from hpn.world.kitchen_1d.state import ObjectState, State
from hpn.world.trace import BodyPose, Frame

_OBJECT = 1  # collision type of the boxes
#: Each box's collision shape is this much narrower than its interval on each side.
#: A box that the carried one touched counts as hit when this moved it (m).
_SHOVED = 2e-4
_SKIN = 4e-4  # touching boxes then overlap by < TOL, which the planner tolerates
#: How far a box may sink into an end wall or the counter top (solver penetration after a
#: shove) and still be read as lying against it; beyond that it has left the counter (m).
_WALL_SINK = 1e-2
#: Beyond an end wall by more than this (m), a box is off the counter altogether.
_GONE = 0.05
#: A box turned by more than this (rad) has tipped over.
_TIPPED = 0.2


#: Boxes lower than this fall through the counter top (m).
_MIN_HEIGHT = 0.01
#: A box narrower than ``height / _MAX_ASPECT`` (plus its skin) topples when carried or set down.
_MAX_ASPECT = 20.0
#: The most simulation steps one primitive may need (worst case, from the counter's length,
#: the speeds, the waits and ``dt``); a world that could exceed it is refused at construction.
MAX_PRIMITIVE_STEPS = 1_000_000
#: Ranges of the PhysicsConfig fields not checked otherwise: (name, lowest, highest).
_CONFIG_RANGES = (
    ("dt", 1e-4, 0.05),
    ("lift", 0.0, 10.0),
    ("carry_speed", 0.01, 10.0),
    ("approach_speed", 0.01, 20.0),
    ("accel", 0.01, 1000.0),
    ("friction", 0.0, 100.0),
    ("settle_speed", 0.0, 1.0),
    ("max_settle", 0.0, 60.0),
    ("wash_seconds", 0.0, 60.0),
    ("cook_seconds", 0.0, 60.0),
    ("frame_rate", 0.0, 1000.0),
    ("start_tol", 0.0, 100.0),
)
#: Fastest shove (m/s).
_MAX_SHOVE_SPEED = 10.0


@dataclass(frozen=True, slots=True)
class PhysicsConfig:
    """Simulation and controller parameters (SI-like units: m, s, kg).

    Parameters
    ----------
    dt:
        Fixed physics time step.
    height:
        Height of every box.
    density:
        Mass per unit area of a box (mass = density * width * height) unless
        ``masses`` gives it.
    lift:
        How high a carried box is lifted (well below ``height``: boxes cannot pass).
    carry_speed:
        Bounded gripper speed while carrying a box.
    approach_speed:
        Bounded gripper speed while moving empty.
    accel:
        The deceleration with which the gripper brakes before a goal.
    friction:
        Friction of boxes and counter.
    settle_speed:
        "At rest" means every box slower than this.
    max_settle:
        Waiting for rest stops after this many seconds regardless.
    wash_seconds:
        How long the sink runs.
    cook_seconds:
        How long the stove heats.
    frame_rate:
        Trace frames per simulated second (0: no frames).
    start_tol:
        How far an object may be from a transfer's expected start before the
        transfer is refused as "not where expected".
    """

    dt: float = 1.0 / 120.0
    height: float = 0.25
    density: float = 40.0
    lift: float = 0.03
    carry_speed: float = 1.5
    approach_speed: float = 4.0
    accel: float = 6.0
    friction: float = 0.9
    settle_speed: float = 1e-3
    max_settle: float = 2.0
    wash_seconds: float = 1.0
    cook_seconds: float = 1.5
    frame_rate: float = 10.0
    start_tol: float = 0.05

    def __post_init__(self) -> None:
        # The boxes' size and mass describe the world (InvalidProblem); the rest configures the
        # simulator and the controllers (InvalidConfig). Every range keeps an episode bounded.
        for name, lo, hi in (("height", _MIN_HEIGHT, 10.0), ("density", 1e-6, 1e6)):
            value = getattr(self, name)
            if not is_real(value):
                raise InvalidProblem(f"PhysicsConfig.{name} must be a finite number, got {value!r}")
            if value <= 0:
                raise InvalidProblem(f"PhysicsConfig.{name} must be positive, got {value!r}")
            if not lo <= value <= hi:
                raise InvalidProblem(f"PhysicsConfig.{name} must be in [{lo:g}, {hi:g}], got {value!r}")
        for name, lo, hi in _CONFIG_RANGES:
            check_real(f"PhysicsConfig.{name}", getattr(self, name), lo=lo, hi=hi)
        for name in ("lift", "settle_speed", "max_settle"):
            check_real(f"PhysicsConfig.{name}", getattr(self, name), positive=True)
        if self.lift >= self.height:
            raise InvalidConfig(f"PhysicsConfig.lift ({self.lift:g}) must be below the box height "
                                f"({self.height:g}): boxes must not pass")


@dataclass(frozen=True, slots=True)
class Shove(Scheduled):
    """After primitive number ``after_step`` (1-based), give ``obj`` the horizontal velocity ``vx`` (m/s)."""

    vx: float

    def __post_init__(self) -> None:
        Scheduled.__post_init__(self)
        check_real("Shove.vx", self.vx, lo=-_MAX_SHOVE_SPEED, hi=_MAX_SHOVE_SPEED)

    @property
    def velocity(self) -> tuple[float, float]:
        """The velocity the shove gives, as a vector."""
        return (self.vx, 0.0)


@dataclass(frozen=True, slots=True)
class Disturbances(DisturbanceConfig):
    """Seeded disturbances of the physics world (all off by default).

    ``Disturbances.default(seed)`` is the documented profile: 0.5 mm placement
    noise (the planner's tolerance is 1 mm), a shove after 15% of primitives
    (0.6 m/s), 5% grasp slips.

    Parameters
    ----------
    shoves:
        Scheduled shoves (deterministic, e.g. for a demo of recovery).
    place_noise:
        Standard deviation (m) of the error of each placement.
    shove_rate:
        Probability, after each primitive, that a random box is shoved.
    shove_speed:
        Speed (m/s) given to a shoved box (it slides, and may push its neighbour).
    slip_rate:
        Probability that a grasp slips (the transfer fails, nothing moves).
    seed:
        Seed of the disturbance random stream.
    """

    shoves: tuple[Shove, ...] = ()
    place_noise: float = 0.0
    shove_rate: float = 0.0
    shove_speed: float = 0.5
    slip_rate: float = 0.0
    seed: int = 0

    SCHEDULE = "shoves"
    ITEM = Shove
    RANGES = (("place_noise", 0.0, 1.0), ("shove_rate", 0.0, 1.0), ("shove_speed", 0.0, _MAX_SHOVE_SPEED),
              ("slip_rate", 0.0, 1.0))
    DEFAULT = (("place_noise", 0.0005), ("shove_rate", 0.15), ("shove_speed", 0.6), ("slip_rate", 0.05))

    @property
    def active(self) -> bool:
        """Whether any disturbance is on."""
        return bool(self.shoves) or self.place_noise > 0 or self.shove_rate > 0 or self.slip_rate > 0


@dataclass
class PhysicsWorld(RigidBodyWorld):
    """The simulated kitchen, implementing the :class:`~hpn.world.base.World` protocol.

    >>> from hpn.problems import kitchen_1d as problems
    >>> w = PhysicsWorld(problems.make("wash", seed=0).state)
    >>> abs(w.observe()["t0"].x - problems.make("wash", seed=0).state["t0"].x) < 1e-3
    True
    """

    initial: State
    config: PhysicsConfig = field(default_factory=PhysicsConfig)
    disturb: Disturbances = field(default_factory=Disturbances)
    masses: Mapping[str, float] | None = None
    trace: list[TraceEntry] = field(default_factory=list)
    frames: list[Frame] = field(default_factory=list)

    CONFIG = PhysicsConfig
    DISTURBANCES = Disturbances
    ENTRY = TraceEntry

    # ------------------------------------------------------------------ setup
    def _validate(self) -> None:
        """Refuse, before building anything, a world the simulator cannot run (or not in bounded time)."""
        check_layout(self.initial)
        super()._validate()
        if self.masses is not None and not isinstance(self.masses, Mapping):
            raise InvalidProblem(f"masses must be a mapping from object names to masses, got {self.masses!r}")
        for name, m in dict(self.masses or {}).items():
            if not isinstance(name, str) or name not in self.initial:
                raise InvalidProblem(f"mass given for unknown object {name!r}")
            if not is_real(m):
                raise InvalidProblem(f"object {name!r}: mass must be a finite number, got {m!r}")
            if m <= 0:
                raise InvalidProblem(f"object {name!r} has non-positive mass {m!r}")
            if m > 1e9:
                raise InvalidProblem(f"object {name!r} has a mass of {m!r} kg, more than 1e9")
        cfg, s, d = self.config, self.initial, self.disturb
        if not s.objects:
            return
        need = cfg.height / _MAX_ASPECT + 2 * _SKIN
        narrow = min(s.objects, key=lambda o: o.width)
        if narrow.width < need:
            raise InvalidProblem(
                f"object {narrow.name!r} is {1000 * narrow.width:.1f} mm wide: boxes {1000 * cfg.height:g} mm high "
                f"must be at least {1000 * need:.1f} mm wide (height / {_MAX_ASPECT:g} + the collision skin), "
                "narrower ones topple when carried")
        # Boxes must not pass through each other (or the end walls) between two steps.
        half = (narrow.width - 2 * _SKIN) / 2
        fastest = max([cfg.carry_speed, d.shove_speed if d.shove_rate > 0 else 0.0,
                       *(abs(sh.vx) for sh in d.shoves)])
        if fastest * cfg.dt > half:
            raise InvalidConfig(
                f"PhysicsConfig.dt = {cfg.dt:g} s: a box moving at {fastest:g} m/s (carried or shoved) moves "
                f"{1000 * fastest * cfg.dt:.1f} mm per step, more than half the narrowest box ({narrow.name!r}, "
                f"{1000 * half:.1f} mm), so boxes could pass through each other; lower dt or the speeds")
        # One primitive, worst case: an empty approach and a carry along the whole counter,
        # braking, the holds, settling twice (after it and after a disturbance), a wash or cook.
        reach = s.counter.length + 1.0
        slow = min(cfg.carry_speed, cfg.approach_speed)
        seconds = (2 * reach / slow + 6 * max(cfg.carry_speed, cfg.approach_speed) / cfg.accel + 1.0
                   + 2 * cfg.max_settle + max(cfg.wash_seconds, cfg.cook_seconds))
        steps = seconds / cfg.dt
        if steps > MAX_PRIMITIVE_STEPS:
            raise InvalidConfig(
                f"one primitive could need {steps:.3g} simulation steps (counter {s.counter.length:g} m long, "
                f"carry_speed {cfg.carry_speed:g} m/s, approach_speed {cfg.approach_speed:g} m/s, accel "
                f"{cfg.accel:g} m/s^2, max_settle {cfg.max_settle:g} s, dt {cfg.dt:g} s), more than "
                f"{MAX_PRIMITIVE_STEPS:,}: shorten the counter, or raise dt or the speeds")

    def _build(self) -> pymunk.Space:
        cfg, s = self.config, self.initial
        space = new_space((0.0, -9.81))
        space.collision_bias = 0.4**60  # push resting overlaps out fast (60% per 1/60 s)
        space.idle_speed_threshold = 0.0
        lo, hi = s.counter.lo, s.counter.hi
        static = space.static_body
        self._cabinet_y = cfg.height + cfg.lift + 0.04
        segments = [
            pymunk.Segment(static, (lo - 1.0, 0.0), (hi + 1.0, 0.0), 0.0),  # counter top
            # End walls, inset by the boxes' skin so that a box's true interval stays on the counter.
            pymunk.Segment(static, (lo + _SKIN, 0.0), (lo + _SKIN, self._cabinet_y), 0.0),
            pymunk.Segment(static, (hi - _SKIN, 0.0), (hi - _SKIN, self._cabinet_y), 0.0),
            pymunk.Segment(static, (lo, self._cabinet_y), (hi, self._cabinet_y), 0.0),  # cabinets
        ]
        for seg in segments:
            seg.friction = cfg.friction
            seg.elasticity = 0.0
        space.add(*segments)
        self._widths: dict[str, float] = {}
        masses = dict(self.masses or {})
        for o in s.objects:
            m = masses.get(o.name, cfg.density * o.width * cfg.height)
            # The collision box is a skin narrower on each side so that boxes placed
            # side by side (within placement accuracy) do not rub; observed intervals use the true width.
            w = o.width - 2 * _SKIN
            body = pymunk.Body(m, pymunk.moment_for_box(m, (w, cfg.height)))
            body.position = (o.x + o.width / 2, cfg.height / 2)
            shape = pymunk.Poly.create_box(body, (w, cfg.height), 0.0)
            shape.friction = cfg.friction
            shape.elasticity = 0.0
            shape.collision_type = _OBJECT
            space.add(body, shape)
            self._bodies[o.name] = body
            self._widths[o.name] = o.width
        # The gripper: a kinematic body without a shape (a hand reaching in from the front).
        self._carrier = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self._carrier.position = (lo + 0.1, self._cabinet_y - 0.01)
        space.add(self._carrier)
        return space

    # ------------------------------------------------------------- protocol
    def observe(self) -> State:
        """Read the state from the bodies: actual positions, never commanded ones.

        What perception cannot map onto the counter is reported in
        ``State.faults``, never hidden: a box off the counter or below its top
        (fallen), tipped over, or pressed into its neighbour by more than the
        planner's contact tolerance. Only solver penetration into an end wall
        (at most :data:`_WALL_SINK`) is read as lying against the wall.
        """
        c = self.initial.counter
        objs = []
        faults = []
        for name, body in self._bodies.items():
            w = self._widths[name]
            clean, cooked = self._attrs[name]
            x, y = float(body.position.x) - w / 2, float(body.position.y)
            where = f"body at x={x:.3f}, y={y - self.config.height / 2:.3f}"
            if x < c.lo - _GONE or x + w > c.hi + _GONE or y < self.config.height / 2 - _WALL_SINK:
                faults.append(f"{name} left the counter ({where})")
            elif x < c.lo - _WALL_SINK or x + w > c.hi + _WALL_SINK:
                sink = max(c.lo - x, x + w - c.hi)
                faults.append(f"{name} is pressed into an end wall by {1000 * sink:.1f} mm ({where})")
            elif abs(math.remainder(float(body.angle), 2 * math.pi)) > _TIPPED and name != self._held:
                faults.append(f"{name} tipped over (angle {float(body.angle):.2f} rad, {where})")
            if math.isfinite(x):
                x = min(max(x, c.lo), c.hi - w)  # solver penetration into an end wall
            else:
                x = c.lo
                faults.append(f"{name}: the simulation diverged")
            objs.append(ObjectState(name, x, w, clean, cooked))
        order = sorted(objs, key=lambda o: o.x)
        for a, b in zip(order, order[1:]):
            if a.hi - b.x > CLEAR + TOL:
                faults.append(f"{a.name} and {b.name} are pressed into each other by {1000 * (a.hi - b.x):.1f} mm")
        return State(c, self.initial.regions, tuple(objs), self._held, tuple(faults))

    def _act(self, command: Any) -> Outcome:
        if isinstance(command, Transfer):
            return self._transfer(command)
        raise InvalidInput(f"the 1-D physics world runs Transfer, RunWash and RunCook, not {command!r}")

    # ------------------------------------------------------------ primitives
    def _transfer(self, cmd: Transfer) -> Outcome:
        cfg = self.config
        if cmd.obj not in self._bodies:
            return Outcome(False, "unknown object", cmd.obj)
        body = self._bodies[cmd.obj]
        w = self._widths[cmd.obj]
        c = self.initial.counter
        if not (c.lo - 1e-9 <= cmd.target and cmd.target + w <= c.hi + 1e-9):
            return Outcome(False, "off counter", f"{cmd.obj} would leave the counter")
        x_now = float(body.position.x) - w / 2
        if abs(x_now - cmd.start) > cfg.start_tol:
            return Outcome(False, "not where expected",
                           f"{cmd.obj} is at {x_now:.4f}, the transfer expected {cmd.start:.4f}")
        rest_y = cfg.height / 2
        self._move_gripper((float(body.position.x), rest_y), cfg.approach_speed)
        if self.disturb.slip_rate > 0 and self._rng.random() < self.disturb.slip_rate:
            self._move_gripper((float(body.position.x), self._cabinet_y - 0.01), cfg.approach_speed)
            return Outcome(False, "grasp slipped", f"the grasp on {cmd.obj} slipped")
        target = cmd.target
        if self.disturb.place_noise > 0:
            target += self._rng.gauss(0.0, self.disturb.place_noise)
            target = min(max(target, c.lo), c.hi - w)
        # Grasp: pin the box to the gripper at its centre, and keep it upright.
        self._carrier.position = body.position
        pivot = pymunk.PivotJoint(self._carrier, body, (0.0, 0.0), (0.0, 0.0))
        gear = pymunk.GearJoint(self._carrier, body, 0.0, 1.0)
        body.angle = 0.0
        self._space.add(pivot, gear)
        self._held = cmd.obj
        contacts: list[str] = []
        before = {n: float(b.position.x) for n, b in self._bodies.items()}
        try:
            self._move_gripper((float(body.position.x), rest_y + cfg.lift), cfg.approach_speed)
            self._move_gripper((target + w / 2, rest_y + cfg.lift), cfg.carry_speed, watch=body, contacts=contacts)
            self._hold(body)
            self._move_gripper((target + w / 2, rest_y + 5e-4), cfg.approach_speed)
            self._hold(body)
        finally:
            self._space.remove(pivot, gear)
            self._held = None
        self._move_gripper((target + w / 2, self._cabinet_y - 0.01), cfg.approach_speed)
        self._settle()
        # A touch that moved nothing (boxes resting side by side) is not a collision.
        contacts = [n for n in contacts if abs(float(self._bodies[n].position.x) - before[n]) > _SHOVED]
        if contacts:
            names = ", ".join(contacts)
            return Outcome(False, "collision", f"{cmd.obj} hit {names} while being carried", tuple(contacts))
        return Outcome(True)

    def _inside(self, region: Any, obj: Any) -> bool:
        return bool(region.contains(obj.x, obj.hi, tol=TOL))

    def _heading(self) -> tuple[float, float]:
        return (1.0 if self._rng.random() < 0.5 else -1.0, 0.0)  # along the counter, either way

    # ------------------------------------------------------------ controller
    def _move_gripper(self, goal: tuple[float, float], speed: float, *, watch: pymunk.Body | None = None,
                      contacts: list[str] | None = None) -> None:
        """Drive the kinematic gripper to ``goal`` in a straight line at ``speed``."""
        g = self._carrier
        dt = self.config.dt
        while True:
            dx, dy = goal[0] - g.position.x, goal[1] - g.position.y
            dist = math.hypot(dx, dy)
            if dist <= speed * dt:
                g.velocity = (dx / dt, dy / dt)
                self._step()
                g.velocity = (0.0, 0.0)
                g.position = goal
                break
            v = min(speed, math.sqrt(2.0 * self.config.accel * dist))  # brake before the goal
            g.velocity = (dx / dist * v, dy / dist * v)
            self._step()
            if watch is not None and contacts is not None:
                self._contacts(watch, contacts)
        if watch is not None and contacts is not None:
            self._contacts(watch, contacts)

    def _settle(self) -> None:
        """Step until every box is at rest (or ``max_settle`` seconds pass)."""
        cfg = self.config
        limit = self._t + cfg.max_settle
        min_steps = 3
        while True:
            self._step()
            min_steps -= 1
            if min_steps <= 0 and all(
                abs(b.velocity.x) < cfg.settle_speed and abs(b.velocity.y) < cfg.settle_speed
                and abs(b.angular_velocity) < cfg.settle_speed
                for b in self._bodies.values()
            ):
                return
            if self._t >= limit:
                return

    def _snapshot(self) -> Frame:
        bodies = tuple(
            BodyPose(n, float(b.position.x), float(b.position.y), float(b.angle), self._widths[n],
                     self.config.height, *self._attrs[n])
            for n, b in self._bodies.items()
        )
        g = self._carrier.position
        return Frame(self._t, self._steps, self._label, bodies, (float(g.x), float(g.y)), self._held)
