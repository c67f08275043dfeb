"""The 2-D kitchen's fluents: the shared placement fluents, ``Clean`` and ``Cooked``, and the robot's.

The placement fluents are :mod:`hpn.fluents.placement`'s, on the plane
(:mod:`hpn.geometry.plane`); ``Clean`` and ``Cooked`` are the 1-D kitchen's. Two more
describe the robot: where its base is (``RobotAt``) and what it holds
(``Holding``). In this kitchen a primitive carries a box from start to end, so
between primitives the robot holds nothing; ``Holding`` is there for goals
and for worlds that stop mid-carry.
"""

from __future__ import annotations

from typing import Any, ClassVar

from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, fluent_class
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.geometry.plane import PLANE, snap_pose
from hpn.numbers import EPS, TOL

__all__ = ["ObjLoc", "In", "Overlaps", "ClearX", "Clean", "Cooked", "RobotAt", "Holding"]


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
    """The robot holds the box named ``obj`` (``None``: nothing)."""

    obj: str | None = None
    rivals: ClassVar[tuple[type, ...]] = ()  # set below

    def __post_init__(self) -> None:
        if self.obj is not None and not isinstance(self.obj, str) and isinstance(getattr(self.obj, "name", None), str):
            object.__setattr__(self, "obj", self.obj.name)  # Holding(problem.obj("d0")) names it
        if self.obj is not None and (not isinstance(self.obj, str) or not self.obj):
            raise InvalidProblem(f"Holding: expected an object, its name or None, got {self.obj!r}")

    def holds(self, state: Any) -> bool:
        return state.held == self.obj

    def _contradicts(self, other: Fluent) -> bool:
        return isinstance(other, Holding) and other.obj != self.obj

    def objects(self) -> frozenset[str]:
        return frozenset() if self.obj is None else frozenset((self.obj,))

    def __repr__(self) -> str:
        return f"Holding({self.obj})"


RobotAt.rivals = (RobotAt,)
Holding.rivals = (Holding,)
