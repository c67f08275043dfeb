"""What both kitchens' kinematic twins share: the World protocol's loop, washing and cooking, seeded nudges.

A kinematic world is exact and fast: no physics, the same semantics as the
pymunk world (a carry whose swept volume hits something is refused as a
collision, washing cleans only what is in the sink, cooking cooks only clean
objects on the stove). :class:`KinematicWorld` runs the loop every kitchen
shares (execute a command, then the disturbances, then record a trace entry);
a kitchen supplies its layout check, its motion commands (``_act``), what "in
a region" means for one object (``_inside``), and how a nudge moves an object
(``_push``, ``_random_delta``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar, Generic, TypeVar

import numpy as np

from hpn.errors import InvalidConfig
from hpn.numbers import EPS, TOL
from hpn.world.commands import Outcome, RunCook, RunWash
from hpn.world.kitchen.disturbances import pick

__all__ = ["KinematicWorld"]

S = TypeVar("S")


@dataclass
class KinematicWorld(Generic[S]):
    """The base of each kitchen's kinematic world (:class:`~hpn.world.base.World`): see the module docstring."""

    # Each kitchen declares the fields ``initial``, ``faults`` and ``trace`` with its own types.
    initial: S
    faults: Any
    trace: list[Any]

    #: The kitchen's disturbance config (its ``Faults``) and trace entry.
    FAULTS: ClassVar[type[Any]]  # a DisturbanceConfig with nudges, nudge_rate, nudge_scale
    ENTRY: ClassVar[type]

    def __post_init__(self) -> None:
        self._check_layout(self.initial)
        faults: Any = self.faults
        if not isinstance(faults, self.FAULTS):
            raise InvalidConfig(f"KinematicWorld faults must be a Faults, got {faults!r}")
        if not isinstance(self.trace, list):
            raise InvalidConfig(f"KinematicWorld trace must be a list, got {self.trace!r}")
        names = self.initial.names  # type: ignore[attr-defined]
        faults.check_objects(names)
        if faults.nudge_rate > 0 and not names:
            raise InvalidConfig("Faults.nudge_rate > 0 needs an object to nudge; the kitchen has none")
        self._state = self.initial
        self._rng = np.random.default_rng(faults.seed)
        self._steps = 0

    def observe(self) -> S:
        return self._state

    def execute(self, command: Any) -> Outcome:
        self._steps += 1
        outcome = self._process(command) if isinstance(command, (RunWash, RunCook)) else self._act(command)
        disturbed = self._disturb()
        self.trace.append(self.ENTRY(self._steps, command, outcome, self._state, disturbed))
        return outcome

    def _process(self, command: RunWash | RunCook) -> Outcome:
        """Run the sink or the stove: everything in it is washed, or cooked if clean; then judge ``command.obj``."""
        s: Any = self._state
        where = "sink" if isinstance(command, RunWash) else "stove"
        if where not in s.region_names:
            return Outcome(False, f"no {where}", f"this kitchen has no region named {where!r}")
        region = s.region(where)
        inside = [o for o in s.objects if self._inside(region, o, TOL + EPS)]
        new = s
        for o in inside:
            if isinstance(command, RunWash):
                new = new.with_object(replace(o, clean=True))
            elif o.clean:
                new = new.with_object(replace(o, cooked=True))
        self._state = new
        subject = s[command.obj] if command.obj in s else None
        if subject is None or subject not in inside:
            return Outcome(False, f"not in {where}", f"{command.obj} is not in the {where}")
        if isinstance(command, RunCook) and not subject.clean:
            return Outcome(False, "not clean", f"{command.obj} is not clean; only clean objects cook")
        return Outcome(True)

    def _disturb(self) -> tuple[str, ...]:
        """The scheduled nudges of this step, then a random one with probability ``nudge_rate``."""
        moved = []
        state: Any = self._state
        for n in self.faults.nudges:
            if n.after_step == self._steps and n.obj in state:
                self._push(n.obj, n.delta)
                moved.append(n.obj)
        name = pick(self._rng, self.faults.nudge_rate, state.names)
        if name is not None:
            self._push(name, self._random_delta())
            moved.append(name)
        return tuple(moved)

    # What each kitchen supplies.
    def _check_layout(self, state: S) -> None:
        raise NotImplementedError

    def _act(self, command: Any) -> Outcome:
        """Run a motion command (a transfer, a carry, a drive); any other command is an unknown one."""
        raise NotImplementedError

    def _inside(self, region: Any, obj: Any, tol: float) -> bool:
        raise NotImplementedError

    def _push(self, name: str, delta: tuple[float, ...]) -> None:
        raise NotImplementedError

    def _random_delta(self) -> tuple[float, ...]:
        raise NotImplementedError
