"""Planar geometry for the shared placement fluents: boxes on a floor plan, shapely areas.

The plane is the second :class:`~hpn.fluents.placement.Space` (the first is
the counter, :class:`hpn.geometry.line.Line`). Objects are axis-aligned boxes
(:class:`Box`, no rotation) whose pose is their centre ``(x, y)``; regions and
swept volumes are :class:`Area` values wrapping a shapely 2.x polygon, hashed
by their snapped coordinates so that one area computed twice is one fluent
argument.

Overlap is measured as penetration depth (a length, like on the line, so
:data:`~hpn.numbers.CLEAR` means the same in both): a box overlaps an
area by more than ``t`` when the area meets the box shrunk by ``t`` on every
side; two boxes overlap by more than ``t`` when their intersection is wider
and taller than ``t``. Moving a box by ``d`` in each coordinate changes either
by at most ``d``; pose distance is the largest coordinate difference.

Inference on polygons that are not boxes is conservative (see
:mod:`hpn.fluents.placement`): placement sets are bounded by their bounding
boxes, which may miss a consequence but never claims a false one.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, ClassVar

import shapely
import shapely.errors
from shapely.geometry import box as _shapely_box
from shapely.geometry.base import BaseGeometry

from hpn.errors import InvalidProblem
from hpn.numbers import EPS, SNAP_DIGITS, TOL, is_real, number_error, snap

__all__ = ["Box", "Area", "Plane", "PLANE", "Placements", "sweep"]

Rect = tuple[float, float, float, float]  # (x0, y0, x1, y1)
Pose = tuple[float, float]


def snap_pose(pose: Any, what: str = "pose") -> Pose:
    """Return ``pose`` as a snapped ``(x, y)`` tuple (InvalidProblem naming ``what`` otherwise)."""
    if isinstance(pose, (str, bytes)) or not hasattr(pose, "__len__") or len(pose) != 2:
        raise InvalidProblem(f"{what}: expected an (x, y) pair, got {pose!r}")
    x, y = pose
    if not is_real(x) or not is_real(y):
        raise InvalidProblem(number_error(what, pose))
    return (snap(x), snap(y))


class Plane:
    """The floor plan as a :class:`~hpn.fluents.placement.Space` (see the module docstring)."""

    __slots__ = ()
    name = "plane"
    reachieve_poses = True

    def snap_pose(self, pose: Any) -> Pose:
        return snap_pose(pose, "ObjLoc pose")

    def pose(self, state: Any, name: str) -> Pose:
        o = state[name]
        return (o.x, o.y)

    def footprint(self, obj: Any, pose: Pose) -> Rect:
        hw, hh = obj.w / 2, obj.h / 2
        return (pose[0] - hw, pose[1] - hh, pose[0] + hw, pose[1] + hh)

    def observed(self, state: Any, name: str) -> Rect:
        return state[name].rect

    def pose_gap(self, p: Pose, q: Pose) -> float:
        return max(abs(p[0] - q[0]), abs(p[1] - q[1]))

    def overlaps(self, span: Area, fp: Rect, more_than: float) -> bool:
        t = more_than
        r = (fp[0] + t, fp[1] + t, fp[2] - t, fp[3] - t)
        if r[0] >= r[2] or r[1] >= r[3]:
            return False
        return span.meets(r)

    def footprints_overlap(self, a: Rect, b: Rect, more_than: float) -> bool:
        return (min(a[2], b[2]) - max(a[0], b[0]) > more_than
                and min(a[3], b[3]) - max(a[1], b[1]) > more_than)

    def inside(self, region: Area, fp: Rect, tol: float) -> bool:
        return region.covers((fp[0] + tol, fp[1] + tol, fp[2] - tol, fp[3] - tol))

    def placements(self, obj: Any, region: Area) -> Placements | None:
        return _placements(obj.w, obj.h, region)

    def always_overlaps(self, obj: Any, p: Placements, span: Area, more_than: float) -> bool:
        # At every placement the box's centre lies in the shrunk box (if that is not empty):
        # an area covering every centre meets every shrunk box.
        if more_than >= min(obj.w, obj.h) / 2 - EPS:
            return False
        return span.covers(p.rect) if p.geom is None else span.covers_geom(p.geom)

    def never_overlaps(self, obj: Any, p: Placements, span: Area, more_than: float) -> bool:
        hw, hh = obj.w / 2 - more_than, obj.h / 2 - more_than
        if hw <= 0 or hh <= 0:
            return True
        x0, y0, x1, y1 = p.rect
        return not span.meets((x0 - hw, y0 - hh, x1 + hw, y1 + hh))

    def can_avoid(self, obj: Any, p: Placements, fp: Rect, more_than: float) -> bool:
        # Centres putting the box more than `more_than` into fp form an open box around fp's centre.
        fx, fy = (fp[0] + fp[2]) / 2, (fp[1] + fp[3]) / 2
        ax = (obj.w + fp[2] - fp[0]) / 2 - more_than
        ay = (obj.h + fp[3] - fp[1]) / 2 - more_than
        x0, y0, x1, y1 = p.rect
        trapped = x0 > fx - ax + EPS and x1 < fx + ax - EPS and y0 > fy - ay + EPS and y1 < fy + ay - EPS
        return not trapped

    def can_coexist(self, a: Any, pa: Placements, b: Any, pb: Placements, more_than: float) -> bool:
        ax0, ay0, ax1, ay1 = pa.rect
        bx0, by0, bx1, by1 = pb.rect
        dx = max(ax1 - bx0, bx1 - ax0)
        dy = max(ay1 - by0, by1 - ay0)
        return dx >= (a.w + b.w) / 2 - more_than - EPS or dy >= (a.h + b.h) / 2 - more_than - EPS

    def placements_gap(self, pa: Placements, pb: Placements) -> float:
        # The sets are the exact placements grown by the pose tolerance (TOL + EPS): two grown sets
        # whose bounding boxes lie g apart come from exact sets at least g + 2 (TOL + EPS) apart.
        ax0, ay0, ax1, ay1 = pa.rect
        bx0, by0, bx1, by1 = pb.rect
        return max(ax0 - bx1, bx0 - ax1, ay0 - by1, by0 - ay1) + 2 * (TOL + EPS)

    def within(self, inner: Area, outer: Area) -> bool:
        return _within(inner, outer)

    def offenders(self, state: Any, span: Area, more_than: float) -> list[str]:
        out = []
        sx0, sy0, sx1, sy1 = span.bounds
        for o in state.objects:
            r = o.rect
            if r[0] >= sx1 or r[2] <= sx0 or r[1] >= sy1 or r[3] <= sy0:
                continue
            if self.overlaps(span, r, more_than):
                out.append(o.name)
        return out


#: The plane (shared by every :class:`Box` and :class:`Area`).
PLANE = Plane()


@dataclass(frozen=True, slots=True)
class Box:
    """An object as fluents name it on the plane: its name and its size (``w`` along x, ``h`` along y)."""

    name: str
    w: float
    h: float
    _hash: int = field(init=False, repr=False, compare=False, default=0)
    space: ClassVar[Plane] = PLANE

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidProblem(f"object name must be a non-empty string, got {self.name!r}")
        for side in ("w", "h"):
            v = getattr(self, side)
            if not is_real(v):
                raise InvalidProblem(number_error(f"object {self.name!r} {side}", v))
            if v <= 0:
                raise InvalidProblem(f"object {self.name!r}: {side} must be positive, got {v}")
            object.__setattr__(self, side, snap(v))
        object.__setattr__(self, "_hash", hash((self.name, self.w, self.h)))

    def __hash__(self) -> int:
        return self._hash

    def __repr__(self) -> str:
        return self.name


class Area:
    """A region or swept volume on the plane: a shapely polygon, optionally named.

    Equal when the names and the (snapped, normalised) geometries are; the
    geometry is prepared for repeated predicates. ``Area.rect`` makes a box.

    >>> Area.rect(0, 0, 2, 1, "table")
    table
    >>> Area.rect(0, 0, 2, 1) == Area(shapely.box(0, 0, 2, 1))
    True
    """

    __slots__ = ("geom", "name", "bounds", "is_box", "_key", "_hash")
    space: ClassVar[Plane] = PLANE

    def __init__(self, geom: BaseGeometry, name: str = "") -> None:
        if not isinstance(name, str):
            raise InvalidProblem(f"area name must be a string, got {name!r}")
        if not isinstance(geom, BaseGeometry) or geom.is_empty or geom.geom_type not in ("Polygon", "MultiPolygon"):
            raise InvalidProblem(f"area {name!r}: expected a non-empty shapely Polygon or MultiPolygon, got {geom!r}")
        if not geom.is_valid:
            raise InvalidProblem(f"area {name!r} is not a valid polygon ({shapely.is_valid_reason(geom)}): "
                                 f"{geom.wkt[:80]}")
        try:
            g = shapely.normalize(shapely.set_precision(geom, 10 ** -SNAP_DIGITS))
            # set_precision attaches its grid to the geometry, and every later operation (a buffer by
            # EPS, the free floor's difference) would run on it and collapse: keep the coordinates only.
            g = shapely.from_wkb(shapely.to_wkb(g))
        except shapely.errors.GEOSException as e:
            raise InvalidProblem(f"area {name!r}: {e}") from None
        if g.is_empty or not g.is_valid or g.area <= 0:
            raise InvalidProblem(f"area {name!r} has no area (or is not a valid polygon): {geom.wkt[:80]}")
        shapely.prepare(g)
        self.geom = g
        self.name = name
        b = tuple(snap(v) for v in g.bounds)
        self.bounds: Rect = b  # type: ignore[assignment]
        self.is_box = g.geom_type == "Polygon" and abs(g.area - (b[2] - b[0]) * (b[3] - b[1])) <= 1e-12
        self._key = (name, shapely.to_wkb(g))
        self._hash = hash(self._key)

    @classmethod
    def rect(cls, x0: float, y0: float, x1: float, y1: float, name: str = "") -> Area:
        """An axis-aligned box ``[x0, x1] × [y0, y1]``."""
        for v in (x0, y0, x1, y1):
            if not is_real(v):
                raise InvalidProblem(number_error(f"area {name!r} corner", v))
        if x1 <= x0 or y1 <= y0:
            raise InvalidProblem(f"area {name!r}: [{x0:g}, {x1:g}] × [{y0:g}, {y1:g}] has no area")
        return cls(_shapely_box(x0, y0, x1, y1), name)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Area) and self._hash == other._hash and self._key == other._key

    def __hash__(self) -> int:
        return self._hash

    def __reduce__(self) -> tuple[Any, ...]:
        return (Area, (self.geom, self.name))

    def __repr__(self) -> str:
        if self.name:
            return self.name
        x0, y0, x1, y1 = self.bounds
        return f"sweep[{x0:g}..{x1:g} × {y0:g}..{y1:g}]"

    @property
    def area(self) -> float:
        return float(self.geom.area)

    def meets(self, r: Rect) -> bool:
        """Whether the interiors of this area and the box ``r`` intersect."""
        x0, y0, x1, y1 = self.bounds
        if r[0] >= x1 or r[2] <= x0 or r[1] >= y1 or r[3] <= y0:
            return False
        if self.is_box:
            return True
        g = _shapely_box(*r)
        return bool(self.geom.intersects(g)) and not bool(self.geom.touches(g))

    def covers(self, r: Rect) -> bool:
        """Whether the box ``r`` lies inside this area (within EPS)."""
        x0, y0, x1, y1 = self.bounds
        if r[0] < x0 - EPS or r[2] > x1 + EPS or r[1] < y0 - EPS or r[3] > y1 + EPS:
            return False
        if self.is_box:
            return True
        return self.covers_geom(_shapely_box(*r))

    def covers_geom(self, g: BaseGeometry) -> bool:
        """Whether geometry ``g`` lies inside this area (within EPS)."""
        if self.is_box:
            x0, y0, x1, y1 = self.bounds
            a0, b0, a1, b1 = g.bounds
            return a0 >= x0 - EPS and a1 <= x1 + EPS and b0 >= y0 - EPS and b1 <= y1 + EPS
        return bool(_grown(self).covers(g))


@lru_cache(maxsize=4096)
def _grown(a: Area) -> BaseGeometry:
    g = a.geom.buffer(EPS, join_style="mitre")
    shapely.prepare(g)
    return g


@lru_cache(maxsize=65536)
def _within(inner: Area, outer: Area) -> bool:
    return outer.covers_geom(inner.geom)


@dataclass(frozen=True, slots=True)
class Placements:
    """Where a box's centre may be for the box to count as inside a region.

    ``rect`` bounds the set; ``geom`` is the set itself when the region is not
    a box (None when ``rect`` is exact). The set is the region eroded by the
    box's half sizes *less* the pose tolerance: a superset of every centre at
    which ``In`` can hold on an observed state, which keeps inference sound.
    """

    rect: Rect
    geom: BaseGeometry | None = None


@lru_cache(maxsize=16384)
def _placements(w: float, h: float, region: Area) -> Placements | None:
    hw, hh = w / 2 - TOL - EPS, h / 2 - TOL - EPS
    x0, y0, x1, y1 = region.bounds
    if region.is_box:
        if x1 - x0 < 2 * hw or y1 - y0 < 2 * hh:
            return None
        return Placements((x0 + hw, y0 + hh, x1 - hw, y1 - hh))
    # Erode by a box: scale so the box is a unit square, erode with mitred corners, scale back.
    g = shapely.affinity.scale(region.geom, 1 / (2 * hw), 1 / (2 * hh), origin=(0, 0))
    g = g.buffer(-0.5, join_style="mitre")
    if g.is_empty:
        # Exactly fitting regions erode to a line or a point: keep what erosion lost to rounding.
        g = shapely.affinity.scale(region.geom, 1 / (2 * hw), 1 / (2 * hh), origin=(0, 0)).buffer(
            -0.5 + 1e-9, join_style="mitre")
        if g.is_empty:
            return None
    g = shapely.affinity.scale(g, 2 * hw, 2 * hh, origin=(0, 0))
    b = g.bounds
    return Placements((float(b[0]), float(b[1]), float(b[2]), float(b[3])), g)


def box_at(obj: Any, pose: Pose) -> Rect:
    """The footprint of box ``obj`` (anything with ``w`` and ``h``) centred at ``pose``."""
    return PLANE.footprint(obj, pose)


def sweep(w: float, h: float, path: Sequence[Pose]) -> Area:
    """The area swept by a ``w`` × ``h`` box whose centre follows the polyline ``path`` (no rotation).

    A translating convex shape sweeps the convex hull of its two end positions
    along a straight segment, so the sweep is the union of one hull per segment.
    Computed once per (size, path).

    >>> sweep(1, 1, [(0, 0), (2, 0)]).bounds
    (-0.5, -0.5, 2.5, 0.5)
    """
    try:
        key = tuple(snap_pose(p, "path point") for p in path)
    except TypeError:
        raise InvalidProblem(f"sweep: the path must be a sequence of (x, y) points, got {path!r}") from None
    return _sweep(snap(w), snap(h), key)


@lru_cache(maxsize=65536)
def _sweep(w: float, h: float, path: tuple[Pose, ...]) -> Area:
    pts = list(path)
    if not pts:
        raise InvalidProblem("sweep: the path has no points")
    hw, hh = w / 2, h / 2
    parts = []
    if len(pts) == 1:
        pts = pts * 2
    for (ax, ay), (bx, by) in zip(pts, pts[1:]):
        corners = [(ax - hw, ay - hh), (ax + hw, ay - hh), (ax + hw, ay + hh), (ax - hw, ay + hh),
                   (bx - hw, by - hh), (bx + hw, by - hh), (bx + hw, by + hh), (bx - hw, by + hh)]
        parts.append(shapely.MultiPoint(corners).convex_hull)
    return Area(shapely.union_all(parts) if len(parts) > 1 else parts[0])


def union(areas: Iterable[Area], name: str = "") -> Area:
    """One area covering all of ``areas``."""
    return Area(shapely.union_all([a.geom for a in areas]), name)
