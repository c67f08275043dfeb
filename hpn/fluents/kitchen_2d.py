"""The 2-D kitchen's fluents: the shared placement fluents, ``Clean`` and ``Cooked``, and the robot's.

The placement fluents are :mod:`hpn.fluents.placement`'s, on the plane
(:mod:`hpn.geometry.plane`); ``Clean`` and ``Cooked`` are the 1-D kitchen's. Two more
describe the robot: where its base is (``RobotAt``) and what it holds
(``Holding``, and ``HandEmpty``). The carrier carries a box from start to end
in one primitive, so between primitives it holds nothing (``Holding`` is there
for goals and for worlds that stop mid-carry); the arm robot grips a box with
a ``Pick`` and lets go at the end of a ``Place``, so ``Holding(o, side)`` holds
between the two.
"""

from __future__ import annotations

from typing import Any, ClassVar

from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, fluent_class
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.geometry.plane import PLANE, snap_pose
from hpn.numbers import EPS, TOL
from hpn.world.kitchen_2d.arm import SIDES

__all__ = ["ObjLoc", "In", "Overlaps", "ClearX", "Clean", "Cooked", "RobotAt", "Holding", "HandEmpty"]


@fluent_class
class RobotAt(Fluent):
    """The robot's base is at ``pose`` (within the pose tolerance)."""

    pose: Any
    rivals: ClassVar[tuple[type, ...]] = ()  # set below

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", snap_pose(self.pose, "RobotAt pose"))

    def holds(self, state: Any) -> bool:
        return PLANE.pose_gap(state.robot, self.pose) <= TOL + EPS

    def _contradicts(self, other: Fluent) -> bool:
        return isinstance(other, RobotAt) and PLANE.pose_gap(self.pose, other.pose) > 2 * TOL + 2 * EPS

    def __repr__(self) -> str:
        return f"RobotAt({self.pose[0]:g}, {self.pose[1]:g})"


@fluent_class
class Holding(Fluent):
    """The robot holds the box named ``obj`` (``None``: nothing), gripped from ``side`` (None: any side).

    The carrier holds a box only mid-carry (``state.held``); the arm robot
    holds the box it grips (``state.grip``), from a side.
    """

    obj: str | None = None
    side: str | None = None
    rivals: ClassVar[tuple[type, ...]] = ()  # set below

    def __post_init__(self) -> None:
        if self.obj is not None and not isinstance(self.obj, str) and isinstance(getattr(self.obj, "name", None), str):
            object.__setattr__(self, "obj", self.obj.name)  # Holding(problem.obj("d0")) names it
        if self.obj is not None and (not isinstance(self.obj, str) or not self.obj):
            raise InvalidProblem(f"Holding: expected an object, its name or None, got {self.obj!r}")
        if self.side is not None and (self.obj is None or self.side not in SIDES):
            raise InvalidProblem(f"Holding: side must be None or, with an object, one of {', '.join(SIDES)}; "
                                 f"got {self.side!r}")

    def holds(self, state: Any) -> bool:
        grip = getattr(state, "grip", None)
        if self.obj is None:
            return state.held is None and grip is None
        if grip is not None:
            return grip[0] == self.obj and (self.side is None or grip[1] == self.side)
        return state.held == self.obj and self.side is None

    def _contradicts(self, other: Fluent) -> bool:
        if isinstance(other, HandEmpty):
            return self.obj is not None
        if not isinstance(other, Holding):
            return False
        return other.obj != self.obj or (self.side is not None and other.side is not None and other.side != self.side)

    def objects(self) -> frozenset[str]:
        return frozenset() if self.obj is None else frozenset((self.obj,))

    def __repr__(self) -> str:
        return f"Holding({self.obj})" if self.side is None else f"Holding({self.obj}, {self.side})"


@fluent_class
class HandEmpty(Fluent):
    """The robot holds and grips nothing."""

    rivals: ClassVar[tuple[type, ...]] = ()  # set below

    def holds(self, state: Any) -> bool:
        return state.held is None and getattr(state, "grip", None) is None

    def _contradicts(self, other: Fluent) -> bool:
        return isinstance(other, Holding) and other.obj is not None

    def __repr__(self) -> str:
        return "HandEmpty()"


RobotAt.rivals = (RobotAt,)
Holding.rivals = (Holding, HandEmpty)
HandEmpty.rivals = (Holding,)
