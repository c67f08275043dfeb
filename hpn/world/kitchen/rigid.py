"""The rigid-body machinery both kitchens' pymunk worlds share.

:class:`RigidBodyWorld` holds what runs the same whether the kitchen is seen
from the side (gravity, a counter) or from above (floor friction, a floor
plan): stepping the space at a fixed time step, recording frames, the
``execute`` skeleton (run the primitive, apply the disturbances due, record a
trace entry), washing and cooking, shoves, holding a grasped box still, and
which boxes a carried box touched. Each kitchen's ``PhysicsWorld`` derives
from it and keeps what differs: the scene it builds, its controller, its
perception and its notion of "at rest".
"""

from __future__ import annotations

import random
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Collection
from typing import Any, ClassVar, Protocol

import pymunk

from hpn.errors import InvalidConfig
from hpn.world.commands import Outcome, RunCook, RunWash


class SimConfig(Protocol):
    """What :class:`RigidBodyWorld` reads of a kitchen's ``PhysicsConfig``."""

    @property
    def dt(self) -> float: ...
    @property
    def frame_rate(self) -> float: ...
    @property
    def settle_speed(self) -> float: ...
    @property
    def wash_seconds(self) -> float: ...
    @property
    def cook_seconds(self) -> float: ...


class ShoveConfig(Protocol):
    """What :class:`RigidBodyWorld` reads of a kitchen's ``Disturbances``: the shoves and their stream."""

    @property
    def shoves(self) -> tuple[ScheduledShove, ...]: ...
    @property
    def shove_rate(self) -> float: ...
    @property
    def shove_speed(self) -> float: ...
    @property
    def seed(self) -> int: ...
    def check_objects(self, names: Collection[str]) -> None: ...


class ScheduledShove(Protocol):
    """A scheduled shove of either kitchen: a :class:`~hpn.world.kitchen.disturbances.Scheduled` with a velocity."""

    @property
    def after_step(self) -> int: ...
    @property
    def obj(self) -> str: ...
    @property
    def velocity(self) -> tuple[float, float]: ...


def new_space(gravity: tuple[float, float]) -> pymunk.Space:
    """Return an empty space with the solver settings of both kitchens (20 iterations, 0.1 mm slop)."""
    space = pymunk.Space()
    space.gravity = gravity
    space.iterations = 20
    space.collision_slop = 1e-4
    return space


class RigidBodyWorld(ABC):
    """Run primitives as controllers on a pymunk space; the base of both kitchens' ``PhysicsWorld``.

    A kitchen's world is a dataclass with the fields ``initial`` (its layout
    ``State``), ``config``, ``disturb``, ``trace`` and ``frames``, and names
    their types in ``CONFIG``, ``DISTURBANCES`` and ``ENTRY`` (the trace entry,
    built as ``ENTRY(step, command, outcome, observed state, disturbed)``).
    Construction validates (:meth:`_validate`), builds the space
    (:meth:`_build`), lets it come to rest and records a first frame.

    ``execute`` runs one command to completion: ``RunWash`` / ``RunCook`` here
    (only boxes the kitchen's :meth:`_inside` places in the sink get clean, only
    clean ones on the stove cook), anything else by the kitchen's :meth:`_act`;
    then the shoves due (:meth:`_disturb`), then one trace entry. Simulated time
    is :attr:`sim_seconds`; ``wall_seconds`` the real time spent in ``execute``.
    """

    CONFIG: ClassVar[type]
    DISTURBANCES: ClassVar[type]
    ENTRY: ClassVar[Callable[..., Any]]

    initial: Any
    config: SimConfig
    disturb: ShoveConfig
    trace: list[Any]
    frames: list[Any]
    #: Real seconds spent in ``execute`` so far.
    wall_seconds: float
    #: The box bodies by name (filled by :meth:`_build`).
    _bodies: dict[str, pymunk.Body]
    #: The kinematic body that grasps and carries a box: the 1-D gripper, the 2-D robot base.
    _carrier: pymunk.Body

    def __post_init__(self) -> None:
        self._validate()
        self._rng = random.Random(self.disturb.seed)
        self._attrs: dict[str, tuple[bool, bool]] = {o.name: (o.clean, o.cooked) for o in self.initial.objects}
        self._steps = 0
        self._t = 0.0
        self._next_frame = 0.0
        self._label = ""
        self._held: str | None = None
        self.wall_seconds = 0.0
        self._bodies = {}
        self._space = self._build()
        self._names_by_body = {id(b): n for n, b in self._bodies.items()}
        self._settle()
        self._frame(force=True)

    # ------------------------------------------------------------------ what a kitchen provides
    @abstractmethod
    def observe(self) -> Any:
        """Return the state read from the bodies (actual poses, never commanded ones)."""

    @abstractmethod
    def _build(self) -> pymunk.Space:
        """Return the populated space; fill ``_bodies`` and set ``_carrier``."""

    @abstractmethod
    def _act(self, command: Any) -> Outcome:
        """Run one of the kitchen's own primitives; raise ``TypeError`` for a command it does not know."""

    @abstractmethod
    def _settle(self) -> None:
        """Step until every box is at rest (or the config's ``max_settle`` seconds pass)."""

    @abstractmethod
    def _inside(self, region: Any, obj: Any) -> bool:
        """Whether the observed object ``obj`` lies in ``region`` (within the perception tolerance)."""

    @abstractmethod
    def _heading(self) -> tuple[float, float]:
        """Draw the unit direction of a random shove from the disturbance stream."""

    @abstractmethod
    def _snapshot(self) -> Any:
        """Return a frame of the kitchen as it is now."""

    # ------------------------------------------------------------------ protocol
    def _validate(self) -> None:
        """Refuse parts of the wrong type, a shove of a box the kitchen lacks, random shoves with no box (InvalidConfig).

        A kitchen checks its layout before calling this and its own limits after.
        """
        for what, part, kind in (("config", self.config, self.CONFIG), ("disturb", self.disturb, self.DISTURBANCES)):
            if not isinstance(part, kind):
                raise InvalidConfig(f"PhysicsWorld {what} must be a {kind.__name__}, got {part!r}")
        for what, record in (("trace", self.trace), ("frames", self.frames)):
            if not isinstance(record, list):
                raise InvalidConfig(f"PhysicsWorld {what} must be a list, got {record!r}")
        self.disturb.check_objects(self.initial.names)
        if self.disturb.shove_rate > 0 and not self.initial.names:
            raise InvalidConfig("Disturbances.shove_rate > 0 needs a box to shove; the kitchen has none")

    def annotate(self, label: str) -> None:
        """Say what is running (the executive calls this before each primitive); shown in frames."""
        self._label = label

    def mark(self, label: str) -> None:
        """Record a frame now with ``label`` as its caption (e.g. "goal reached" at the end)."""
        self._label = label
        self._frame(force=True)
        self._label = ""

    @property
    def sim_seconds(self) -> float:
        """Simulated time so far."""
        return self._t

    def execute(self, command: Any) -> Outcome:
        """Run one primitive to completion, then apply any disturbance, and record it."""
        t0 = time.perf_counter()
        self._steps += 1
        if not self._label:
            self._label = repr(command)
        outcome = self._process(command) if isinstance(command, (RunWash, RunCook)) else self._act(command)
        disturbed = self._disturb()
        self.trace.append(self.ENTRY(self._steps, command, outcome, self.observe(), disturbed))
        self._label = ""
        self.wall_seconds += time.perf_counter() - t0
        return outcome

    # ------------------------------------------------------------------ primitives
    def _process(self, cmd: RunWash | RunCook) -> Outcome:
        """Run the sink or heat the stove; every box in it is washed or (if clean) cooked, not only ``cmd.obj``."""
        washing = isinstance(cmd, RunWash)
        where = "sink" if washing else "stove"
        if where not in self.initial.region_names:
            return Outcome(False, f"no {where}", f"this kitchen has no region named {where!r}")
        region = self.initial.region(where)
        self._run(self.config.wash_seconds if washing else self.config.cook_seconds)
        inside = {o.name for o in self.observe().objects if self._inside(region, o)}
        for name in sorted(inside):
            clean, cooked = self._attrs[name]
            self._attrs[name] = (True, cooked) if washing else (clean, cooked or clean)
        if cmd.obj not in inside:
            return Outcome(False, f"not in {where}", f"{cmd.obj} is not in the {where}")
        if not washing and not self._attrs[cmd.obj][0]:
            return Outcome(False, "not clean", f"{cmd.obj} is not clean; only clean objects cook")
        return Outcome(True)

    def _disturb(self) -> tuple[str, ...]:
        """Apply the shoves due after this primitive, let the boxes come to rest, and name the boxes shoved.

        Scheduled shoves replace the random one at their step; a random shove
        strikes with probability ``shove_rate`` a box drawn uniformly, at
        ``shove_speed`` in the kitchen's :meth:`_heading`.
        """
        d = self.disturb
        planned = [sh for sh in d.shoves if sh.after_step == self._steps and sh.obj in self._bodies]
        if planned:
            for sh in planned:
                self._bodies[sh.obj].velocity = sh.velocity
            self._settle()
            return tuple(sh.obj for sh in planned)
        if d.shove_rate <= 0 or self._rng.random() >= d.shove_rate:
            return ()
        names = sorted(self._bodies)
        name = names[self._rng.randrange(len(names))]
        ux, uy = self._heading()
        self._bodies[name].velocity = (d.shove_speed * ux, d.shove_speed * uy)
        self._settle()
        return (name,)

    def _hold(self, body: pymunk.Body, target: Callable[[], pymunk.Vec2d] | None = None) -> None:
        """Keep the carrier still until ``body`` has caught up with ``target()`` (the carrier's position when
        not given) and come to rest (half a second at most)."""
        c = self._carrier
        at = target if target is not None else (lambda: c.position)
        for _ in range(round(0.5 / self.config.dt)):
            self._step()
            if (body.position - at()).length < 1e-4 and body.velocity.length < self.config.settle_speed:
                return

    def _contacts(self, body: pymunk.Body, out: list[str]) -> float | None:
        """Add to ``out`` the boxes touching ``body`` not yet in it; say how deep it is in anything else.

        Anything else is static: a wall, the counter, fixed furniture. Returns
        None when ``body`` touches nothing static, else the deepest penetration
        (m) of its contacts with static shapes (0 or a little more, the
        solver's slop, for a box resting against a wall).
        """
        depth: float | None = None

        def seen(arb: pymunk.Arbiter) -> None:
            nonlocal depth
            for shape in arb.shapes:
                if shape.body is body:
                    continue
                other = self._names_by_body.get(id(shape.body))
                if other is None:
                    deepest = max((-p.distance for p in arb.contact_point_set.points), default=0.0)
                    depth = max(depth or 0.0, deepest)
                elif other not in out:
                    out.append(other)

        body.each_arbiter(seen)
        return depth

    # ------------------------------------------------------------------ stepping
    def _step(self) -> None:
        self._space.step(self.config.dt)
        self._t += self.config.dt
        self._frame()

    def _run(self, seconds: float) -> None:
        for _ in range(max(1, round(seconds / self.config.dt))):
            self._step()

    def _frame(self, force: bool = False) -> None:
        """Record a frame if one is due at the config's ``frame_rate`` (0: never), or now if ``force``."""
        rate = self.config.frame_rate
        if rate <= 0 or (not force and self._t + 1e-12 < self._next_frame):
            return
        self._next_frame = self._t + 1.0 / rate
        self.frames.append(self._snapshot())
