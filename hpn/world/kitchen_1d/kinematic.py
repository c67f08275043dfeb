"""The kinematic twin of the kitchen: exact placements, no physics, same semantics.

It enforces what the physics world enforces: a transfer whose swept volume
holds another object is a collision (reported; nothing moves), washing only
cleans an object in the sink, cooking only cooks a clean object on the stove.
Faults are optional and deterministic: scheduled nudges, or seeded random
ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from hpn.checks import check_real
from hpn.errors import InvalidInput, InvalidProblem
from hpn.geometry.line import Interval, swept_volume
from hpn.numbers import CLEAR, EPS, TOL, snap
from hpn.world.commands import Command, Outcome, Transfer
from hpn.world.kitchen import kinematic
from hpn.world.kitchen.disturbances import DisturbanceConfig, Scheduled
from hpn.world.kitchen_1d.state import ObjectState, State

#: Every coordinate of a layout lies within ±MAX_COORD (m): beyond, a float's resolution
#: approaches the 1e-9 slack of symbolic inference.
MAX_COORD = 1e6


def check_layout(state: State) -> None:
    """Raise :class:`InvalidProblem` naming the object or region if the layout is impossible."""
    if not isinstance(state, State):
        raise InvalidProblem(f"a 1-D kitchen world needs a hpn.world.kitchen_1d.state.State as its layout, got {type(state).__name__}")
    c = state.counter
    if c.length <= 0:
        raise InvalidProblem(f"counter [{c.lo:g}, {c.hi:g}] has no length")
    if max(-c.lo, c.hi) > MAX_COORD:
        raise InvalidProblem(f"counter [{c.lo:g}, {c.hi:g}] reaches beyond ±{MAX_COORD:g} m, where coordinates "
                             "lose the precision the planner compares them with")
    for r in state.regions:
        if not r.name:
            raise InvalidProblem(f"region {r!r} has no name")
        if r.length <= 0:
            raise InvalidProblem(f"region {r.name!r} has non-positive size {r.length:g}")
        if not c.contains(r.lo, r.hi):
            raise InvalidProblem(f"region {r.name!r} [{r.lo:g}, {r.hi:g}] lies outside the counter [{c.lo:g}, {c.hi:g}]")
    for o in state.objects:
        if o.width <= 0:
            raise InvalidProblem(f"object {o.name!r} has non-positive width {o.width:g}")
        if not c.contains(o.x, o.hi):
            raise InvalidProblem(f"object {o.name!r} [{o.x:g}, {o.hi:g}] is off the counter [{c.lo:g}, {c.hi:g}]")
    order = state.in_counter_order()
    for a, b in zip(order, order[1:]):
        # Touching boxes, as a physical world perceives them, may overlap by its tolerance
        # (TOL): any state a world can end in must be a valid start. More is an overlap.
        if a.hi > b.x + TOL + EPS:
            raise InvalidProblem(
                f"objects {a.name!r} and {b.name!r} overlap at the start by {1000 * (a.hi - b.x):.2f} mm "
                f"(touching objects may overlap by at most the perception tolerance, {1000 * TOL:g} mm)")


@dataclass(frozen=True, slots=True)
class Nudge(Scheduled):
    """After primitive number ``after_step`` (1-based), push ``obj`` by ``dx`` (stopping at contact)."""

    dx: float

    def __post_init__(self) -> None:
        Scheduled.__post_init__(self)
        check_real("Nudge.dx", self.dx, lo=-float("inf"))

    @property
    def delta(self) -> tuple[float]:
        """The displacement, as the kinematic world applies it."""
        return (self.dx,)


@dataclass(frozen=True, slots=True)
class Faults(DisturbanceConfig):
    """Disturbances: scheduled nudges, plus random ones with probability ``nudge_rate`` per step.

    A random nudge moves a random box by a normal draw of standard deviation
    ``nudge_scale`` (m). ``Faults.default(seed)``: a nudge after 15% of the
    primitives, 0.3 m.
    """

    nudges: tuple[Nudge, ...] = ()
    nudge_rate: float = 0.0
    nudge_scale: float = 0.3
    seed: int = 0

    SCHEDULE = "nudges"
    ITEM = Nudge
    RANGES = (("nudge_rate", 0.0, 1.0), ("nudge_scale", 0.0, 1e6))
    DEFAULT = (("nudge_rate", 0.15), ("nudge_scale", 0.3))



@dataclass(frozen=True, slots=True)
class TraceEntry:
    """One executed command, its outcome, and the state observed after it."""

    step: int
    command: Command
    outcome: Outcome
    state: State
    disturbed: tuple[str, ...] = ()


@dataclass
class KinematicWorld(kinematic.KinematicWorld[State]):
    """An idealised kitchen world implementing the :class:`~hpn.world.base.World` protocol.

    >>> from hpn.problems import kitchen_1d as problems
    >>> w = KinematicWorld(problems.make("wash", seed=0).state)
    >>> w.observe().held is None
    True
    """

    initial: State
    faults: Faults = field(default_factory=Faults)
    trace: list[TraceEntry] = field(default_factory=list)

    FAULTS: ClassVar[type[Faults]] = Faults
    ENTRY: ClassVar[type[TraceEntry]] = TraceEntry

    def _check_layout(self, state: State) -> None:
        check_layout(state)

    def _act(self, command: Command) -> Outcome:
        s = self._state
        if not isinstance(command, Transfer):
            raise InvalidInput(f"the 1-D kinematic world runs Transfer, RunWash and RunCook, not {command!r}")
        if command.obj not in s:
            return Outcome(False, "unknown object", command.obj)
        o = s[command.obj]
        if not s.counter.contains(command.target, command.target + o.width):
            return Outcome(False, "off counter", f"{o.name} would leave the counter")
        sweep = swept_volume(o.x, command.target, o.width)
        # The same contact tolerance as ClearX (what the planner may count as a clear path);
        # the generators never *choose* a place that grazes a neighbour within it.
        hit = tuple(p.name for p in s.objects if p.name != o.name and sweep.overlap(p.x, p.hi) > CLEAR + EPS)
        if hit:
            return Outcome(False, "collision", f"{o.name} would hit {', '.join(hit)}", hit)
        self._state = s.with_object(ObjectState(o.name, command.target, o.width, o.clean, o.cooked))
        return Outcome(True)

    def _inside(self, region: Interval, obj: ObjectState, tol: float) -> bool:
        return region.contains(obj.x, obj.hi, tol=tol)

    def _random_delta(self) -> tuple[float]:
        return (float(self._rng.normal(0.0, self.faults.nudge_scale)),)

    def _push(self, name: str, delta: tuple[float, ...]) -> None:
        """Slide an object by ``dx``, stopping at its neighbour or the counter's end."""
        (dx,) = delta
        s = self._state
        o = s[name]
        order = s.in_counter_order()
        i = order.index(o)
        lo = order[i - 1].hi if i > 0 else s.counter.lo
        hi = (order[i + 1].x if i + 1 < len(order) else s.counter.hi) - o.width
        x = snap(min(max(o.x + dx, lo), hi))
        self._state = s.with_object(ObjectState(o.name, x, o.width, o.clean, o.cooked))
