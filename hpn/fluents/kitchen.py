"""The kitchens' fluents: where objects are, what is clear, what is clean or cooked.

The placement fluents (``ObjLoc``, ``In``, ``Overlaps``, ``ClearX``) are the
shared ones of :mod:`hpn.fluents.placement`, here on the 1-D counter: their
arguments carry their geometry (an :class:`~hpn.world.kitchen_1d.state.Obj` knows its width, an
:class:`~hpn.geometry.line.Interval` its bounds), so ``entails`` and
``contradicts`` need no state. ``Clean`` and ``Cooked`` read an object's
attributes and serve both kitchens (any state whose ``state[name]`` has
``clean`` and ``cooked``).
"""

from __future__ import annotations

from typing import Any, ClassVar

from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, fluent_class
from hpn.fluents.placement import PLACEMENTS, ClearX, In, ObjLoc, Overlaps

__all__ = ["ObjLoc", "In", "Overlaps", "ClearX", "Clean", "Cooked", "PLACEMENTS"]


def _check(obj: object, who: str) -> None:
    if getattr(obj, "space", None) is None or not isinstance(getattr(obj, "name", None), str):
        raise InvalidProblem(f"{who}: expected an object (e.g. problem.obj('t0')), got {obj!r}")


@fluent_class
class Clean(Fluent):
    """``obj`` has been washed."""

    obj: Any
    reachievable: ClassVar[bool] = False

    def __post_init__(self) -> None:
        _check(self.obj, "Clean")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: Any) -> bool:
        return state[self.obj.name].clean

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"Clean({self.obj})"


@fluent_class
class Cooked(Fluent):
    """``obj`` has been cooked."""

    obj: Any
    reachievable: ClassVar[bool] = False

    def __post_init__(self) -> None:
        _check(self.obj, "Cooked")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: Any) -> bool:
        return state[self.obj.name].cooked

    def violations(self, state: Any) -> int:
        # Only clean objects cook: a dirty one needs washing first.
        o = state[self.obj.name]
        return 0 if o.cooked else (1 if o.clean else 2)

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"Cooked({self.obj})"
