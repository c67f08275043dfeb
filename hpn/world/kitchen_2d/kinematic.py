"""The 2-D kitchen's kinematic world: the exact, fast twin of the physics world.

:class:`KinematicWorld` refuses a :class:`Carry` whose swept volume overlaps another box or a
wall by more than the contact tolerance CLEAR (the rule of ``ClearX``, and of the physics
world) as a collision naming what it hit; a box flush against either may leave it. Washing cleans only
boxes in the sink, cooking cooks only clean boxes on the stove (same semantics as the 1-D kitchen).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import shapely

from hpn.checks import check_real
from hpn.errors import InvalidInput
from hpn.geometry.plane import PLANE, Area, Pose, Rect, snap_pose, sweep
from hpn.numbers import CLEAR, EPS, TOL, snap
from hpn.world.commands import Outcome
from hpn.world.kitchen import kinematic
from hpn.world.kitchen.disturbances import DisturbanceConfig, Scheduled
from hpn.world.kitchen_2d.state import (
    ROBOT_RADIUS,
    Carry,
    Drive,
    FloorPlan,
    Move,
    Pick,
    Place,
    State,
    Thing,
    check_layout,
)


@dataclass(frozen=True, slots=True)
class Nudge(Scheduled):
    """After primitive number ``after_step`` (1-based), push ``obj`` by ``(dx, dy)`` (stopping at contact)."""

    dx: float
    dy: float = 0.0

    def __post_init__(self) -> None:
        Scheduled.__post_init__(self)
        check_real("Nudge.dx", self.dx, lo=-float("inf"))
        check_real("Nudge.dy", self.dy, lo=-float("inf"))

    @property
    def delta(self) -> tuple[float, float]:
        """The displacement, as the kinematic world applies it."""
        return (self.dx, self.dy)


@dataclass(frozen=True, slots=True)
class Faults(DisturbanceConfig):
    """Disturbances: scheduled nudges, plus random ones with probability ``nudge_rate`` per step.

    A random nudge moves a random box by ``(dx, dy)``, each a normal draw of
    standard deviation ``nudge_scale`` (m). ``Faults.default(seed)``: a nudge
    after 15% of the primitives, 0.2 m.
    """

    nudges: tuple[Nudge, ...] = ()
    nudge_rate: float = 0.0
    nudge_scale: float = 0.2
    seed: int = 0

    SCHEDULE = "nudges"
    ITEM = Nudge
    RANGES = (("nudge_rate", 0.0, 1.0), ("nudge_scale", 0.0, 1e3))
    DEFAULT = (("nudge_rate", 0.15), ("nudge_scale", 0.2))



@dataclass(frozen=True, slots=True)
class TraceEntry:
    """One executed command, its outcome, and the state observed after it."""

    step: int
    command: Any
    outcome: Outcome
    state: State
    disturbed: tuple[str, ...] = ()


def on_free_floor(plan: FloorPlan, w: float, h: float, path: tuple[Pose, ...], margin: float) -> bool:
    """Whether a ``w`` × ``h`` box moved along ``path`` overlaps walls and fixed furniture by at most ``margin``.

    "Overlaps by more than ``margin``" is the rule of
    :meth:`~hpn.geometry.plane.Plane.overlaps` (and so of ``ClearX``): the
    box shrunk by ``margin`` on every side meets them. So the box's sweep,
    shrunk so, must lie on the free floor: exact for walls at any angle, and a
    box flush against a wall (0 mm, or up to ``margin`` into it) may leave it.
    """
    inner = sweep(w - 2 * margin, h - 2 * margin, path)
    return bool(plan.free().covers(inner.geom))


def blockers(plan: FloorPlan, rect: Rect, margin: float, path: tuple[Pose, ...] | None = None) -> str:
    """Name what the box ``rect`` (moved along ``path``, if given) overlaps by more than ``margin``.

    Fixed furniture by name ("fixed furniture" when it has none), and "the
    wall" for the edge of the floor; "a wall or fixed furniture" if nothing is
    found (an overlap within rounding).
    """
    x0, y0, x1, y1 = rect
    w, h = x1 - x0 - 2 * margin, y1 - y0 - 2 * margin
    inner = sweep(w, h, path if path is not None else (((x0 + x1) / 2, (y0 + y1) / 2),)).geom
    names = [o.name or "fixed furniture" for o in plan.obstacles
             if inner.intersects(o.geom) and inner.intersection(o.geom).area > 0]
    if not plan.floor.geom.covers(inner):
        names.append("the wall")
    return ", ".join(dict.fromkeys(names)) or "a wall or fixed furniture"


def arm_blockers(state: State, path: tuple[Pose, ...], name: str | None = None,
                 side: str | None = None) -> tuple[str, tuple[str, ...]]:
    """What the arm robot moving along ``path`` (gripping ``name`` from ``side``, if given) hits: a
    description of the walls or fixed furniture it overlaps by more than CLEAR ("" if none), and the
    names of the boxes it does (the exact parts, base, gripper and box, each swept)."""
    arm = state.arm
    assert arm is not None
    w = h = None
    if name is not None:
        w, h = state[name].w, state[name].h
    walls = ""
    for x0, y0, x1, y1 in arm.parts(path[0], w, h, side):
        cx, cy = (x0 + x1) / 2 - path[0][0], (y0 + y1) / 2 - path[0][1]
        moved = tuple((p[0] + cx, p[1] + cy) for p in path)
        if not on_free_floor(state.plan, x1 - x0, y1 - y0, moved, CLEAR):
            walls = blockers(state.plan, (x0, y0, x1, y1), CLEAR, moved)
            break
    hit: list[str] = []
    for vol in arm.sweeps(path, w, h, side):
        hit += [n for n in PLANE.offenders(state, vol, CLEAR + EPS) if n != name and n not in hit]
    return walls, tuple(sorted(hit))


def _robot(state: State, what: str) -> str:
    return f"the robot {what}" if state.grip is None else f"the robot with {state.grip[0]} {what}"


def collisions(state: State, name: str, path: tuple[Pose, ...]) -> tuple[str, ...]:
    """The boxes (other than ``name``) that carrying ``name`` along ``path`` would hit."""
    o = state[name]
    vol = sweep(o.w, o.h, path)
    return tuple(n for n in PLANE.offenders(state, vol, CLEAR + EPS) if n != name)


@dataclass
class KinematicWorld(kinematic.KinematicWorld[State]):
    """An idealised 2-D kitchen implementing the :class:`~hpn.world.base.World` protocol.

    >>> from hpn.problems import kitchen_2d as problems_2d
    >>> w = KinematicWorld(problems_2d.make("swap").state)
    >>> w.observe().held is None
    True
    """

    initial: State
    faults: Faults = field(default_factory=Faults)
    trace: list[TraceEntry] = field(default_factory=list)
    #: Boxes the robot's sensors miss (occluded) until a move, pick or place of the arm robot is refused
    #: because it meets one: :meth:`observe` leaves them out until then. The trace records the true state.
    hidden: tuple[str, ...] = ()

    FAULTS: ClassVar[type[Faults]] = Faults
    ENTRY: ClassVar[type[TraceEntry]] = TraceEntry

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.hidden, tuple) or not all(isinstance(n, str) for n in self.hidden):
            raise InvalidInput(f"KinematicWorld hidden must be a tuple of object names, got {self.hidden!r}")
        unknown = [n for n in self.hidden if n not in self.initial]
        if unknown:
            raise InvalidInput(f"KinematicWorld hidden names {unknown[0]!r}, which is not in the kitchen")
        self._unseen = set(self.hidden)

    def observe(self) -> State:
        s = self._state
        if not self._unseen:
            return s
        return replace(s, objects=tuple(o for o in s.objects if o.name not in self._unseen))

    def execute(self, command: Any) -> Outcome:
        out = super().execute(command)
        if not out.ok and out.contacts:
            self._unseen -= set(out.contacts)  # the robot has found what stopped it
        return out

    def _check_layout(self, state: State) -> None:
        check_layout(state)

    def _act(self, command: Any) -> Outcome:
        s = self._state
        if isinstance(command, (Carry, Drive)) and s.arm is not None:
            return Outcome(False, "no carrier", f"this robot is the arm; it runs Move, Pick and Place, not {command!r}")
        if isinstance(command, Carry):
            if command.obj not in s:
                return Outcome(False, "unknown object", command.obj)
            o = s[command.obj]
            path = command.path
            if len(path) < 2 or PLANE.pose_gap(path[0], o.pose) > TOL + EPS:
                return Outcome(False, "not at start", f"{o.name} is at ({o.x:g}, {o.y:g}), not at the path's start")
            # The same contact tolerance as ClearX, against walls too.
            if not on_free_floor(s.plan, o.w, o.h, path, CLEAR):
                return Outcome(False, "collision", f"{o.name} would hit {blockers(s.plan, o.rect, CLEAR, path)}")
            hit = collisions(s, o.name, path)
            if hit:
                return Outcome(False, "collision", f"{o.name} would hit {', '.join(hit)}", hit)
            end = snap_pose(path[-1])
            self._state = replace(s.with_object(o.at(end)), robot=end)
            return Outcome(True)
        if isinstance(command, Drive):
            target = snap_pose(command.target, "Drive target")
            if not s.plan.free().covers(shapely.Point(target).buffer(ROBOT_RADIUS - EPS)):
                return Outcome(False, "off the floor", f"the base cannot stand at {target}")
            self._state = replace(s, robot=target)
            return Outcome(True)
        if isinstance(command, (Move, Pick, Place)):
            return self._arm_act(command)
        raise InvalidInput(f"the 2-D kinematic world runs Carry, Drive, Move, Pick, Place, RunWash and RunCook, "
                           f"not {command!r}")

    def _arm_act(self, command: Move | Pick | Place) -> Outcome:
        s = self._state
        arm = s.arm
        if arm is None:
            return Outcome(False, "no arm", f"this robot is the carrier; it runs Carry and Drive, not {command!r}")
        if isinstance(command, Pick):
            if command.obj not in s:
                return Outcome(False, "unknown object", command.obj)
            if s.grip is not None:
                return Outcome(False, "hand full", f"the robot already grips {s.grip[0]}")
            o = s[command.obj]
            gp = arm.grasp_pose(o.pose, o.w, o.h, command.side)
            if PLANE.pose_gap(gp, s.robot) > TOL + EPS:
                return Outcome(False, "not at grasp",
                               f"to pick {o.name} from its {command.side} side the robot must stand at "
                               f"({gp[0]:g}, {gp[1]:g}), not ({s.robot[0]:g}, {s.robot[1]:g})")
            walls, hit = arm_blockers(s, (s.robot,), o.name, command.side)
            if walls or hit:
                names = [walls] if walls else []
                return Outcome(False, "obstructed",
                               f"the gripper cannot reach {o.name}'s {command.side} side: "
                               f"{', '.join(names + list(hit))} in the way", hit)
            self._state = replace(s, grip=(o.name, command.side))
            return Outcome(True)
        path = tuple(snap_pose(p, "path point") for p in command.path)
        if len(path) < 2 or PLANE.pose_gap(path[0], s.robot) > TOL + EPS:
            return Outcome(False, "not at start", f"the robot is at ({s.robot[0]:g}, {s.robot[1]:g}), not at the "
                           "path's start")
        if isinstance(command, Move):
            if s.grip is not None:
                return Outcome(False, "hand full", f"the robot grips {s.grip[0]}: a Place moves it")
            walls, hit = arm_blockers(s, path)
            if walls:
                return Outcome(False, "collision", f"the robot would hit {walls}")
            if hit:
                return Outcome(False, "collision", f"the robot would hit {', '.join(hit)}", hit)
            self._state = replace(s, robot=path[-1])
            return Outcome(True)
        if s.grip is None or s.grip[0] != command.obj:
            return Outcome(False, "not gripped", f"the robot does not grip {command.obj}")
        o = s[command.obj]
        side = s.grip[1]
        walls, hit = arm_blockers(s, path, o.name, side)
        if walls:
            return Outcome(False, "collision", f"{_robot(s, 'would hit')} {walls}")
        if hit:
            return Outcome(False, "collision", f"{_robot(s, 'would hit')} {', '.join(hit)}", hit)
        end = arm.box_pose(path[-1], o.w, o.h, side)
        self._state = replace(s.with_object(o.at(end)), robot=path[-1], grip=None)
        return Outcome(True)

    def _inside(self, region: Area, obj: Thing, tol: float) -> bool:
        return PLANE.inside(region, obj.rect, tol)

    def _random_delta(self) -> tuple[float, float]:
        dx, dy = (float(v) for v in self._rng.normal(0.0, self.faults.nudge_scale, size=2))
        return dx, dy

    def _push(self, name: str, delta: tuple[float, ...]) -> None:
        """Slide a box by ``(dx, dy)``, stopping short of the first box or wall in the way."""
        dx, dy = delta
        s = self._state
        o = s[name]
        lo, hi = 0.0, 1.0
        if self._free_at(s, o, 1.0, dx, dy):
            lo = 1.0
        else:
            for _ in range(20):  # bisect the largest fraction that stays free
                mid = (lo + hi) / 2
                if self._free_at(s, o, mid, dx, dy):
                    lo = mid
                else:
                    hi = mid
        if lo > 0:
            s = s.with_object(o.at((snap(o.x + lo * dx), snap(o.y + lo * dy))))
            # A gripped box shoved out of the hand is let go (the robot is no longer at its grasp).
            self._state = replace(s, grip=None) if s.grip is not None and s.grip[0] == name else s

    @staticmethod
    def _free_at(s: State, o: Thing, frac: float, dx: float, dy: float) -> bool:
        path = (o.pose, (o.x + frac * dx, o.y + frac * dy))
        if not on_free_floor(s.plan, o.w, o.h, path, TOL):
            return False
        vol = sweep(o.w, o.h, path)
        if s.arm is not None and PLANE.overlaps(vol, s.arm.parts(s.robot)[0], EPS):
            return False  # the arm robot's base is in the way
        return not any(n != o.name for n in PLANE.offenders(s, vol, EPS))
