"""The paper's robot for the 2-D kitchen: a base that is an obstacle, with a gripper that grasps a box from a side.

**The body.** A square base (half-side ``base``) translates in the plane; it
never turns (translation only, as in the ICRA 2011 paper). Its gripper is a
short rectangle (``reach`` long, ``finger`` wide) that reaches out of the
base on the side facing the box it grasps, and folds into the base when the
hand is empty: the robot alone is its base, and it cannot drive under or
through boxes.

**Grasps.** A box is grasped from one of its four sides (:data:`SIDES`):
``"left"`` means the robot stands to the box's left (lower x) and grips its
left face. A grasp fixes the robot's pose relative to the box
(:meth:`Arm.grasp_pose`), so the robot with its box is a footprint per grasp:
base, gripper and box (:meth:`Arm.parts`, three axis-aligned rectangles,
which is what the worlds check). Planning uses the footprint's bounding box
(:meth:`Arm.carry_box`), which is the union plus the two notches beside the
gripper (at most ``reach`` × the box's side): conservative, never claiming a
route the worlds refuse, and it lets routes come from the exact free space
per box size of :mod:`hpn.world.kitchen_2d.roadmap`. A box at least as wide
as the base (every box here) gives a carry footprint exactly as wide as the
box across the direction of its grasp: a doorway a box fits through is one
the robot can carry it through, grasped from behind.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import shapely

from hpn.checks import check_real
from hpn.errors import InvalidProblem
from hpn.geometry.plane import Area, Pose, Rect, sweep
from hpn.numbers import snap

__all__ = ["Arm", "SIDES", "ARM"]

#: The sides a box may be grasped from, in the order they are tried when nothing else decides.
SIDES = ("left", "right", "below", "above")
#: For each side, the direction from the robot to the box it grasps.
_TOWARD = {"left": (1.0, 0.0), "right": (-1.0, 0.0), "below": (0.0, 1.0), "above": (0.0, -1.0)}


@dataclass(frozen=True, slots=True)
class Arm:
    """The robot's body: a square base of half-side ``base`` (m), a gripper ``reach`` long and ``finger`` wide.

    >>> a = Arm()
    >>> a.grasp_pose((1.0, 1.0), 0.4, 0.4, "left")
    (0.62, 1.0)
    """

    base: float = 0.12
    reach: float = 0.06
    finger: float = 0.1

    def __post_init__(self) -> None:
        for k in ("base", "reach", "finger"):
            check_real(f"Arm.{k}", getattr(self, k), lo=1e-3, hi=10.0)
        if self.finger > 2 * self.base:
            raise InvalidProblem(f"Arm: the gripper ({self.finger:g} wide) must be no wider than the base "
                                 f"({2 * self.base:g})")

    @property
    def size(self) -> float:
        """The base's side (m): the robot alone is a ``size`` × ``size`` box centred on its pose."""
        return 2 * self.base

    def offset(self, w: float, h: float, side: str) -> tuple[float, float]:
        """The box's centre minus the robot's, for a ``w`` × ``h`` box grasped from ``side``."""
        dx, dy = _toward(side)
        return (dx * (self.base + self.reach + w / 2), dy * (self.base + self.reach + h / 2))

    def grasp_pose(self, pose: Pose, w: float, h: float, side: str) -> Pose:
        """Where the robot stands to grasp a ``w`` × ``h`` box at ``pose`` from ``side``."""
        ox, oy = self.offset(w, h, side)
        return (snap(pose[0] - ox), snap(pose[1] - oy))

    def box_pose(self, robot: Pose, w: float, h: float, side: str) -> Pose:
        """Where a box grasped from ``side`` is when the robot is at ``robot``."""
        ox, oy = self.offset(w, h, side)
        return (snap(robot[0] + ox), snap(robot[1] + oy))

    def parts(self, robot: Pose, w: float | None = None, h: float | None = None,
              side: str | None = None) -> tuple[Rect, ...]:
        """The rectangles the robot takes at ``robot``: the base; with a grasp, also the gripper and the box."""
        x, y, r = robot[0], robot[1], self.base
        out: list[Rect] = [(x - r, y - r, x + r, y + r)]
        if side is None or w is None or h is None:
            return tuple(out)
        dx, dy = _toward(side)
        f = self.finger / 2
        if dx:
            g0, g1 = sorted((x + dx * r, x + dx * (r + self.reach)))
            out.append((g0, y - f, g1, y + f))
        else:
            g0, g1 = sorted((y + dy * r, y + dy * (r + self.reach)))
            out.append((x - f, g0, x + f, g1))
        bx, by = self.box_pose(robot, w, h, side)
        out.append((bx - w / 2, by - h / 2, bx + w / 2, by + h / 2))
        return tuple(out)

    def sweeps(self, path: Sequence[Pose], w: float | None = None, h: float | None = None,
               side: str | None = None) -> tuple[Area, ...]:
        """The volumes the robot's parts sweep along ``path`` (its poses): the base's, then with a grasp
        the gripper's and the box's (each part is a rectangle that translates with the robot)."""
        out = []
        for x0, y0, x1, y1 in self.parts((0.0, 0.0), w, h, side):
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            out.append(sweep(x1 - x0, y1 - y0, [(p[0] + cx, p[1] + cy) for p in path]))
        return tuple(out)

    def swept(self, path: Sequence[Pose], w: float | None = None, h: float | None = None,
              side: str | None = None) -> Area:
        """The union of :meth:`sweeps`: the swept volume of a move (robot alone) or a carry (with the box)."""
        parts = self.sweeps(path, w, h, side)
        return parts[0] if len(parts) == 1 else Area(shapely.union_all([a.geom for a in parts]))

    def carry_box(self, w: float, h: float, side: str) -> tuple[float, float, float, float]:
        """The carry footprint's bounding box as ``(width, height, cx, cy)``: its size, and its centre
        minus the robot's (see the module docstring)."""
        x0, y0, x1, y1 = _bounds(self.parts((0.0, 0.0), w, h, side))
        return (x1 - x0, y1 - y0, (x0 + x1) / 2, (y0 + y1) / 2)


def _toward(side: str) -> tuple[float, float]:
    try:
        return _TOWARD[side]
    except (KeyError, TypeError):
        raise InvalidProblem(f"grasp side must be one of {', '.join(SIDES)}, got {side!r}") from None


def _bounds(rects: tuple[Rect, ...]) -> Rect:
    return (min(r[0] for r in rects), min(r[1] for r in rects), max(r[2] for r in rects), max(r[3] for r in rects))


#: The default body.
ARM = Arm()
