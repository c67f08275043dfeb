"""The 2-D kitchen's state: a floor plan seen from above, the boxes on it, the commands and frames of its worlds.

**The model.** The kitchen is a floor plan: walls and fixed furniture are
static obstacles; named regions (counters, tables, the sink, the stove,
pantry shelves) are areas of the floor where objects may rest. Objects are
axis-aligned boxes (crates, trays, pots) with a centre pose and no rotation.
The robot is a low disc-shaped base that drives *under* a box, lifts it,
carries it and sets it down, as warehouse robots carry their shelves: so an
empty base passes beneath boxes and only has to avoid walls, and a carried
box sweeps a volume (the box translated along the path) that must be clear
of every other box. The held box rides centred on the base, which is smaller
than any box, so the robot-plus-load footprint is the box.

:class:`State` is plain, immutable data (loadable without shapely's
prepared caches or pymunk): a physics simulator can produce it from bodies.

The worlds that act on it are :mod:`hpn.world.kitchen_2d.kinematic` (the exact,
fast twin) and :mod:`hpn.world.kitchen_2d.physics` (pymunk, seen from above).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any, ClassVar, TypeVar

import shapely

from hpn.errors import InvalidProblem
from hpn.geometry.plane import PLANE, Area, Box, Pose, Rect, snap_pose
from hpn.numbers import EPS, TOL, is_real, number_error, snap
from hpn.world.kitchen_2d.arm import ARM, SIDES, Arm

__all__ = ["Thing", "FloorPlan", "State", "Carry", "Drive", "Move", "Pick", "Place", "Frame", "Body", "ROBOT_RADIUS",
           "base_fits", "check_layout", "free_spot"]

T = TypeVar("T")

#: Robot base radius (m): smaller than any box, so a carried box covers it.
ROBOT_RADIUS = 0.12


@dataclass(frozen=True, slots=True)
class Thing:
    """One box's observed state: centre ``(x, y)``, size ``w`` × ``h``, and attributes."""

    name: str
    x: float
    y: float
    w: float
    h: float
    clean: bool = False
    cooked: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidProblem(f"object name must be a non-empty string, got {self.name!r}")
        for k in ("x", "y", "w", "h"):
            v = getattr(self, k)
            if not is_real(v):
                raise InvalidProblem(number_error(f"object {self.name!r} {k}", v))
            object.__setattr__(self, k, snap(v))
        for k in ("clean", "cooked"):
            if getattr(self, k).__class__ is not bool:
                raise InvalidProblem(f"object {self.name!r}: {k} must be True or False, got {getattr(self, k)!r}")

    @property
    def pose(self) -> Pose:
        return (self.x, self.y)

    @property
    def rect(self) -> Rect:
        """The footprint ``(x0, y0, x1, y1)``."""
        hw, hh = self.w / 2, self.h / 2
        return (self.x - hw, self.y - hh, self.x + hw, self.y + hh)

    @property
    def obj(self) -> Box:
        """The :class:`~hpn.geometry.plane.Box` naming this object in fluents."""
        return Box(self.name, self.w, self.h)

    def at(self, pose: Pose) -> Thing:
        return replace(self, x=pose[0], y=pose[1])


@dataclass(frozen=True)
class FloorPlan:
    """The static kitchen: the floor's outline, obstacles (walls, fixed furniture), named regions."""

    floor: Area
    obstacles: tuple[Area, ...] = ()
    regions: tuple[Area, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.floor, Area):
            raise InvalidProblem(f"floor plan: floor must be an Area, got {self.floor!r}")
        for what in ("obstacles", "regions"):
            items = getattr(self, what)
            if not isinstance(items, (tuple, list)) or not all(isinstance(a, Area) for a in items):
                raise InvalidProblem(f"floor plan: {what} must be a tuple of Area, got {items!r}")
            object.__setattr__(self, what, tuple(items))
        names = [r.name for r in self.regions]
        if any(not n for n in names):
            raise InvalidProblem("floor plan: every region needs a name")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InvalidProblem(f"floor plan: duplicate region name {dup[0]!r}")
        object.__setattr__(self, "regions", tuple(sorted(self.regions, key=lambda r: r.name)))

    def free(self) -> Any:
        """The floor minus the obstacles, as a shapely geometry (computed once)."""
        return _free(self)


_FREE: dict[int, tuple[FloorPlan, Any]] = {}


def _free(plan: FloorPlan) -> Any:
    hit = _FREE.get(id(plan))
    if hit is not None and hit[0] is plan:
        return hit[1]
    g = plan.floor.geom
    if plan.obstacles:
        g = g.difference(shapely.union_all([o.geom for o in plan.obstacles]))
    shapely.prepare(g)
    if len(_FREE) > 64:
        _FREE.clear()
    _FREE[id(plan)] = (plan, g)
    return g


@dataclass(frozen=True, slots=True)
class State:
    """A snapshot of the 2-D kitchen: floor plan, boxes, the robot's pose and what it holds.

    Objects are kept sorted by name so that equal states are equal tuples.
    ``robot`` is the base's centre; left out (None), it is
    :func:`free_spot` of the floor plan: a spot where the base stands on the
    free floor (and, for the :class:`~hpn.world.kitchen_2d.arm.Arm` robot,
    clear of the boxes), the same for every state of one layout (a floor with
    no room for the base is an :class:`~hpn.errors.InvalidProblem` saying to
    pass ``robot=``).

    ``arm``: the robot's body. An :class:`~hpn.world.kitchen_2d.arm.Arm` (the
    default, :data:`~hpn.world.kitchen_2d.arm.ARM`) is the paper's robot, an
    obstacle with a gripper, and ``grip`` is ``(box name, side)`` while it
    grasps a box (which stays where it is until a place moves it). ``None`` is
    the *carrier*, a low base that drives under boxes and carries them centred
    on it (``held`` is set only mid-carry).
    """

    plan: FloorPlan
    objects: tuple[Thing, ...]
    robot: Pose = None  # type: ignore[assignment]  # None: free_spot(plan), set in __post_init__
    held: str | None = None
    #: What the world reports broken; while any is present HPN stops, quoting them.
    faults: tuple[str, ...] = ()
    arm: Arm | None = ARM
    grip: tuple[str, str] | None = None
    _index: dict[str, Thing] = field(init=False, repr=False, compare=False, hash=False)
    _regions: dict[str, Area] = field(init=False, repr=False, compare=False, hash=False)
    _memo: dict[str, object] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        if not isinstance(self.plan, FloorPlan):
            raise InvalidProblem(f"state plan must be a FloorPlan, got {self.plan!r}")
        if not isinstance(self.objects, (tuple, list)) or not all(isinstance(o, Thing) for o in self.objects):
            raise InvalidProblem(f"state objects must be a tuple of Thing, got {self.objects!r}")
        objs = tuple(sorted(self.objects, key=lambda o: o.name))
        object.__setattr__(self, "objects", objs)
        if self.arm is not None and not isinstance(self.arm, Arm):
            raise InvalidProblem(f"state arm must be None (the carrier) or an Arm, got {self.arm!r}")
        if self.robot is not None:
            robot = snap_pose(self.robot, "robot pose")
        elif self.arm is None:
            robot = free_spot(self.plan)
        else:
            robot = free_spot_among(self.plan, tuple(o.rect for o in objs), self.arm.base)
        object.__setattr__(self, "robot", robot)
        object.__setattr__(self, "_index", {o.name: o for o in objs})
        object.__setattr__(self, "_regions", {r.name: r for r in self.plan.regions})
        object.__setattr__(self, "_memo", {})
        if len(self._index) != len(objs):
            dup = next(a.name for a, b in zip(objs, objs[1:]) if a.name == b.name)
            raise InvalidProblem(f"duplicate object name {dup!r} in state")
        if self.held is not None and self.held not in self._index:
            raise InvalidProblem(f"state held must be None or the name of one of its objects, got {self.held!r}")
        if self.grip is not None:
            if self.arm is None:
                raise InvalidProblem("state grip needs an arm: the carrier grips nothing")
            if not (isinstance(self.grip, tuple) and len(self.grip) == 2 and self.grip[0] in self._index
                    and self.grip[1] in SIDES):
                raise InvalidProblem(f"state grip must be None or (object name, side), side one of "
                                     f"{', '.join(SIDES)}; got {self.grip!r}")

    def __getitem__(self, name: str) -> Thing:
        return self._index[name]

    def __contains__(self, name: object) -> bool:
        return name in self._index

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._index)

    @property
    def regions(self) -> tuple[Area, ...]:
        return self.plan.regions

    @property
    def region_names(self) -> tuple[str, ...]:
        return tuple(self._regions)

    def region(self, name: str) -> Area:
        return self._regions[name]

    def memo(self, key: str, make: Callable[[State], T]) -> T:
        """Return ``make(self)``, computed once per state (states are immutable)."""
        v = self._memo.get(key)
        if v is None:
            v = self._memo[key] = make(self)
        return v  # type: ignore[return-value]

    def with_object(self, obj: Thing) -> State:
        return replace(self, objects=tuple(obj if o.name == obj.name else o for o in self.objects))


def check_layout(state: State, deadline: float = math.inf) -> None:
    """Raise :class:`InvalidProblem` naming the object or region if the layout is impossible.

    Impossible: a region off the floor; the robot base not on the free floor
    (the arm's base also not overlapping a box); a box of non-positive size,
    smaller than the carrier's base (which must fit under it), or not on the free
    floor (in a wall, in fixed furniture, off the floor); two boxes
    overlapping by more than the pose tolerance. Raises :class:`TimeoutError`
    once ``time.perf_counter()`` passes ``deadline`` (read between objects).
    """
    if not isinstance(state, State):
        raise InvalidProblem(f"a 2-D kitchen needs a hpn.world.kitchen_2d.state.State, got {type(state).__name__}")
    free = state.plan.free()
    for r in state.plan.regions:
        if not state.plan.floor.covers_geom(r.geom):
            raise InvalidProblem(f"region {r.name!r} lies outside the floor")
    arm = state.arm
    if arm is None and not base_fits(free, state.robot):
        raise InvalidProblem(f"the robot at {state.robot} is not on the free floor")
    if arm is not None:
        x0, y0, x1, y1 = arm.parts(state.robot)[0]
        if not free.covers(shapely.box(x0 + TOL, y0 + TOL, x1 - TOL, y1 - TOL)):
            raise InvalidProblem(f"the robot's base at {state.robot} is not on the free floor")
    for o in state.objects:
        _past(deadline, "checking the layout")
        for side in ("w", "h"):
            if getattr(o, side) <= 0:
                raise InvalidProblem(f"object {o.name!r}: {side} must be positive, got {getattr(o, side):g}")
        if arm is not None:
            if PLANE.footprints_overlap(arm.parts(state.robot)[0], o.rect, TOL + EPS):
                raise InvalidProblem(f"the robot's base at {state.robot} overlaps object {o.name!r}")
        elif o.w <= 2 * ROBOT_RADIUS or o.h <= 2 * ROBOT_RADIUS:
            raise InvalidProblem(f"object {o.name!r} ({o.w:g} × {o.h:g}) is smaller than the robot base "
                                 f"(diameter {2 * ROBOT_RADIUS:g}), which must fit under it")
        x0, y0, x1, y1 = o.rect
        if not free.covers(shapely.box(x0 + TOL, y0 + TOL, x1 - TOL, y1 - TOL)):
            raise InvalidProblem(f"object {o.name!r} at ({o.x:g}, {o.y:g}) is off the free floor "
                                 "(in a wall or fixed furniture)")
    objs = state.objects
    for i, a in enumerate(objs):
        _past(deadline, "checking the layout")
        for b in objs[i + 1:]:
            if PLANE.footprints_overlap(a.rect, b.rect, TOL + EPS):
                raise InvalidProblem(f"objects {a.name!r} and {b.name!r} overlap at the start "
                                     f"(touching objects may overlap by at most {1000 * TOL:g} mm)")


def _past(deadline: float, doing: str) -> None:
    if deadline < math.inf and time.perf_counter() > deadline:
        raise TimeoutError(doing)


def base_fits(free: Any, p: Pose) -> bool:
    """Whether the robot base centred at ``p`` stands on the free floor ``free``."""
    return bool(free.covers(shapely.Point(p).buffer(ROBOT_RADIUS - EPS)))


@lru_cache(maxsize=64)
def free_spot(plan: FloorPlan) -> Pose:
    """A spot where the robot base stands on the free floor of ``plan``, the same every time.

    shapely's ``point_on_surface`` of the free floor eroded by the square
    around the base (:func:`~hpn.geometry.minkowski.erode_box`, exact for any
    polygon), else by the base's disc (a round buffer), snapped; raises
    :class:`InvalidProblem` if the base fits nowhere.
    """
    from hpn.geometry.minkowski import erode_box

    free = plan.free()
    r = ROBOT_RADIUS + TOL
    for room in (erode_box(free, r, r), free.buffer(-r)):
        if room.is_empty:
            continue
        c = room.point_on_surface()
        p = snap_pose((c.x, c.y))
        if base_fits(free, p):
            return p
    raise InvalidProblem(f"the robot base (radius {ROBOT_RADIUS:g}) fits nowhere on the free floor; "
                         "pass robot=(x, y)")


@lru_cache(maxsize=64)
def free_spot_among(plan: FloorPlan, rects: tuple[Rect, ...], half: float) -> Pose:
    """A spot where a square base of half-side ``half`` stands on the free floor of ``plan``, clear of the
    boxes ``rects`` by 2 cm where there is room, the same every time (raises :class:`InvalidProblem` if none)."""
    from hpn.geometry.minkowski import dilate_box, erode_box

    free = plan.free()
    for gap in (0.02, TOL):
        room = erode_box(free, half + gap, half + gap)
        if rects:
            room = room.difference(shapely.union_all([dilate_box(shapely.box(*r), half + gap, half + gap)
                                                      for r in rects]))
        if room.is_empty:
            continue
        c = room.point_on_surface()
        return snap_pose((c.x, c.y))
    raise InvalidProblem(f"the robot's base (side {2 * half:g}) fits nowhere on the free floor clear of the boxes; "
                         "pass robot=(x, y)")


@dataclass(frozen=True, slots=True)
class Carry:
    """Drive under ``obj`` (at ``path[0]``), lift it, carry it along ``path``, set it down at ``path[-1]``."""

    obj: str
    path: tuple[Pose, ...]

    @property
    def target(self) -> Pose:
        return self.path[-1]


@dataclass(frozen=True, slots=True)
class Drive:
    """Drive the empty base to ``target`` (it passes under boxes; only walls stop it)."""

    target: Pose


@dataclass(frozen=True, slots=True)
class Move:
    """Drive the arm robot, its hand empty, along ``path`` (its base sweeps the path; it cannot pass boxes)."""

    path: tuple[Pose, ...]

    @property
    def target(self) -> Pose:
        return self.path[-1]


@dataclass(frozen=True, slots=True)
class Pick:
    """Grasp ``obj`` from ``side`` (the robot must stand at that side's grasping pose)."""

    obj: str
    side: str


@dataclass(frozen=True, slots=True)
class Place:
    """Carry the gripped ``obj`` along ``path`` (the robot's poses: base, gripper and box sweep it) and let go."""

    obj: str
    path: tuple[Pose, ...]

    @property
    def target(self) -> Pose:
        return self.path[-1]


@dataclass(frozen=True, slots=True)
class Body:
    """One box in one frame: centre, size, angle, attributes."""

    #: The fields that are the box's size (positive, the same in every frame of a trace).
    TRACE_SIZE: ClassVar[tuple[str, ...]] = ("w", "h")

    name: str
    x: float
    y: float
    w: float
    h: float
    angle: float
    clean: bool
    cooked: bool


@dataclass(frozen=True, slots=True)
class Frame:
    """The 2-D kitchen at simulated time ``t``: plain data (drawn without pymunk).

    ``step`` is the primitive running (1-based, 0 before the first), ``label``
    what is running (the plan step and its level when the executive says so);
    ``path`` and ``sweep`` are the running carry's route and swept volume (the
    sweep as its outline's points), empty when none runs; for the arm robot
    also a move's. ``base``, ``side`` and ``gripped`` draw the arm (its base
    half-side, the grasp side, the box it grips). Saved and loaded by
    :mod:`hpn.world.trace` (``load_frames(path, Frame)``).
    """

    #: The kitchen written in a trace file of these frames.
    TRACE_KIND: ClassVar[str] = "kitchen_2d"

    t: float
    step: int
    label: str
    bodies: tuple[Body, ...]
    robot: tuple[float, float]
    held: str | None
    path: tuple[tuple[float, float], ...] = ()
    sweep: tuple[tuple[float, float], ...] = ()
    #: The arm robot's base half-side (0: the carrier, drawn as a disc of ROBOT_RADIUS).
    base: float = 0.0
    #: The side the arm grasps ``held`` (or the box it grips) from, "" when it grips nothing.
    side: str = ""
    #: The box the arm grips (at rest or carried), "" when none.
    gripped: str = ""
