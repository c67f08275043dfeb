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

Every predicate is exact on any valid polygon (convex or not, with holes, in
several parts) up to :data:`~hpn.numbers.EPS`: ``covers`` asks shapely whether
the area covers the box shrunk by EPS, ``meets`` whether the interiors
intersect, and the placements of a box in a region are the region eroded
exactly (:func:`hpn.geometry.minkowski.erode_box`) by the box shrunk by the pose
tolerance. Inference (see :mod:`hpn.fluents.placement`) uses those sets and
their bounding boxes, always in the direction that may miss a consequence but
never claims a false one.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, ClassVar

import numpy as np
import shapely
import shapely.errors
from shapely.geometry import box as _shapely_box
from shapely.geometry.base import BaseGeometry

from hpn.errors import InvalidProblem
from hpn.geometry.minkowski import dilate_box, erode_box
from hpn.numbers import EPS, TOL, is_real, number_error, snap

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
        # an area covering every centre (within EPS, less than the shrunk box's half size) meets
        # every shrunk box.
        if more_than >= min(obj.w, obj.h) / 2 - EPS:
            return False
        return span.covers(p.rect) if p.geom is None else span.covers_geom(p.geom)

    def never_overlaps(self, obj: Any, p: Placements, span: Area, more_than: float) -> bool:
        # Every shrunk box centred in the placements lies inside their dilation by its half sizes.
        hw, hh = obj.w / 2 - more_than, obj.h / 2 - more_than
        if hw <= 0 or hh <= 0:
            return True
        x0, y0, x1, y1 = p.rect
        if not span.meets((x0 - hw, y0 - hh, x1 + hw, y1 + hh)):
            return True
        return p.geom is not None and not span.meets_geom(_dilated(p.geom, hw, hh))

    def can_avoid(self, obj: Any, p: Placements, fp: Rect, more_than: float) -> bool:
        # Centres putting the box more than `more_than` into fp form an open box around fp's centre;
        # a set lies inside a box exactly when its bounding box does.
        fx, fy = (fp[0] + fp[2]) / 2, (fp[1] + fp[3]) / 2
        ax = (obj.w + fp[2] - fp[0]) / 2 - more_than
        ay = (obj.h + fp[3] - fp[1]) / 2 - more_than
        x0, y0, x1, y1 = p.rect
        trapped = x0 > fx - ax + EPS and x1 < fx + ax - EPS and y0 > fy - ay + EPS and y1 < fy + ay - EPS
        return not trapped

    def can_coexist(self, a: Any, pa: Placements, b: Any, pb: Placements, more_than: float) -> bool:
        # The largest separation along an axis of two centres, one from each set, is that of
        # their bounding boxes (a compact set reaches its bounding box on every side).
        ax0, ay0, ax1, ay1 = pa.rect
        bx0, by0, bx1, by1 = pb.rect
        dx = max(ax1 - bx0, bx1 - ax0)
        dy = max(ay1 - by0, by1 - ay0)
        return dx >= (a.w + b.w) / 2 - more_than - EPS or dy >= (a.h + b.h) / 2 - more_than - EPS

    def placements_gap(self, pa: Placements, pb: Placements) -> float:
        # The sets are the exact placements grown by at least the pose tolerance (TOL + EPS): two
        # grown sets g apart (in pose distance) come from exact sets at least g + 2 (TOL + EPS)
        # apart. Bounding boxes g apart hold sets at least g apart; sets a euclidean distance d
        # apart are at least d / sqrt(2) apart in pose distance.
        ax0, ay0, ax1, ay1 = pa.rect
        bx0, by0, bx1, by1 = pb.rect
        gap = max(ax0 - bx1, bx0 - ax1, ay0 - by1, by0 - ay1)
        if gap <= 0 and (pa.geom is not None or pb.geom is not None):
            gap = max(gap, float(shapely.distance(pa.shape, pb.shape)) / 2 ** 0.5 - EPS)
        return gap + 2 * (TOL + EPS)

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

    Any valid polygon or multi-polygon serves (convex or not, with holes, in
    several parts); anything else is refused with an
    :class:`~hpn.errors.InvalidProblem` naming the area. Its vertices are
    rounded to a grid of ``EPS / 2`` (which moves none by more than EPS and
    removes float residue, so that one area computed along two paths is one
    fluent argument; slivers thinner than the grid, such as a polygon
    operation leaves where a box fits exactly, vanish), then normalised.
    Equal when the names and the
    geometries are; the geometry is prepared for repeated predicates.
    ``Area.rect`` makes a box.

    >>> Area.rect(0, 0, 2, 1, "table")
    table
    >>> Area.rect(0, 0, 2, 1) == Area(shapely.box(0, 0, 2, 1))
    True
    >>> L = Area(shapely.Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]))
    >>> L.covers((0.1, 0.1, 0.5, 0.5)), L.covers((0.9, 0.9, 1.1, 1.1))
    (True, False)
    """

    __slots__ = ("geom", "name", "bounds", "is_box", "_key", "_hash")
    space: ClassVar[Plane] = PLANE

    def __init__(self, geom: BaseGeometry, name: str = "") -> None:
        if not isinstance(name, str):
            raise InvalidProblem(f"area name must be a string, got {name!r}")
        if not isinstance(geom, BaseGeometry) or geom.is_empty or geom.geom_type not in ("Polygon", "MultiPolygon"):
            raise InvalidProblem(f"area {name!r}: expected a non-empty shapely Polygon or MultiPolygon, got {geom!r}")
        if not np.isfinite(shapely.get_coordinates(geom)).all():
            raise InvalidProblem(f"area {name!r}: every coordinate must be a finite number: {geom.wkt[:80]}")
        if not geom.is_valid:
            raise InvalidProblem(f"area {name!r} is not a valid polygon ({shapely.is_valid_reason(geom)}): "
                                 f"{geom.wkt[:80]}")
        try:
            # transform also drops the grid set_precision leaves on the geometry: with it, every later
            # operation snaps to that grid (a 1e-6 grid made an EPS buffer of an L empty).
            g = shapely.normalize(shapely.transform(shapely.set_precision(geom, _GRID), _no_negative_zero))
        except shapely.errors.GEOSException as e:
            raise InvalidProblem(f"area {name!r}: {e}") from None
        if g.is_empty or not g.is_valid or g.area <= 0 or g.geom_type not in ("Polygon", "MultiPolygon"):
            raise InvalidProblem(f"area {name!r} has no area (or is not a valid polygon): {geom.wkt[:80]}")
        if g.geom_type == "MultiPolygon" and len(g.geoms) == 1:
            g = g.geoms[0]  # one part left: one area, however it was spelled
        if float(shapely.hausdorff_distance(g, geom)) > EPS and not _thin(shapely.symmetric_difference(g, geom)):
            raise InvalidProblem(f"area {name!r}: rounding its vertices to a {_GRID:g} m grid moves it by more "
                                 f"than {EPS:g} m: {geom.wkt[:80]}")
        shapely.prepare(g)
        self.geom = g
        self.name = name
        b = tuple(float(v) + 0.0 for v in g.bounds)
        self.bounds: Rect = b  # type: ignore[assignment]
        self.is_box = _is_box(g, b)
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
        """Whether the interiors of this area and the box ``r`` intersect (False for an empty box)."""
        x0, y0, x1, y1 = self.bounds
        if r[0] >= x1 or r[2] <= x0 or r[1] >= y1 or r[3] <= y0 or r[0] >= r[2] or r[1] >= r[3]:
            return False
        if self.is_box:
            return True
        return self.meets_geom(_shapely_box(*r))

    def meets_geom(self, g: BaseGeometry) -> bool:
        """Whether the interiors of this area and the polygonal geometry ``g`` intersect."""
        return bool(self.geom.intersects(g)) and not bool(self.geom.touches(g))

    def covers(self, r: Rect) -> bool:
        """Whether the box ``r`` lies inside this area within EPS (whether the area covers ``r`` shrunk by EPS).

        A box thinner than ``2 EPS`` shrinks to its middle line (or point).
        """
        s = _shrink(r, EPS)
        x0, y0, x1, y1 = self.bounds
        if s[0] < x0 or s[2] > x1 or s[1] < y0 or s[3] > y1:
            return False
        return self.is_box or bool(self.geom.covers(_shape(s)))

    def covers_geom(self, g: BaseGeometry) -> bool:
        """Whether geometry ``g`` lies inside this area within EPS (inside the area dilated by an EPS box)."""
        if self.is_box:
            x0, y0, x1, y1 = self.bounds
            a0, b0, a1, b1 = g.bounds
            return a0 >= x0 - EPS and a1 <= x1 + EPS and b0 >= y0 - EPS and b1 <= y1 + EPS
        return bool(_grown(self).covers(g))


#: The grid area vertices are rounded to: it moves a vertex by at most EPS / 2 along each axis.
_GRID = EPS / 2


def _thin(g: BaseGeometry) -> bool:
    """Whether every point of ``g`` lies within EPS of its boundary (nothing but slivers thinner than 2 EPS)."""
    return bool(g.is_empty or g.buffer(-EPS, quad_segs=2).is_empty)


def _no_negative_zero(xy: np.ndarray) -> np.ndarray:
    return xy + 0.0  # -0.0 (a rounded -1e-17) becomes 0.0, so that equal areas have equal keys


def _is_box(g: BaseGeometry, b: Rect) -> bool:
    """Whether ``g`` is the box ``b``: one ring, every edge axis-aligned, every vertex on the box's sides."""
    if g.geom_type != "Polygon" or len(g.interiors) or g.area < (b[2] - b[0]) * (b[3] - b[1]) * (1 - 1e-9):
        return False
    xy = np.asarray(g.exterior.coords)
    x, y = xy[:, 0], xy[:, 1]
    on_side = (x == b[0]) | (x == b[2]) | (y == b[1]) | (y == b[3])
    aligned = (x[1:] == x[:-1]) | (y[1:] == y[:-1])
    return bool(on_side.all() and aligned.all())


def _shrink(r: Rect, t: float) -> Rect:
    """The box ``r`` shrunk by ``t`` on every side; a box thinner than ``2 t`` shrinks to its middle line."""
    x0, y0, x1, y1 = r[0] + t, r[1] + t, r[2] - t, r[3] - t
    if x0 > x1:
        x0 = x1 = (r[0] + r[2]) / 2
    if y0 > y1:
        y0 = y1 = (r[1] + r[3]) / 2
    return (x0, y0, x1, y1)


def _shape(r: Rect) -> BaseGeometry:
    """The box ``r`` as a shapely geometry: a polygon, or a segment or a point if it is that thin."""
    x0, y0, x1, y1 = r
    if x0 < x1 and y0 < y1:
        return _shapely_box(x0, y0, x1, y1)
    if x0 == x1 and y0 == y1:
        return shapely.Point(x0, y0)
    return shapely.LineString([(x0, y0), (x1, y1)])


@lru_cache(maxsize=4096)
def _grown(a: Area) -> BaseGeometry:
    g = dilate_box(a.geom, EPS, EPS)
    shapely.prepare(g)
    return g


@lru_cache(maxsize=16384)
def _dilated(g: BaseGeometry, hw: float, hh: float) -> BaseGeometry:
    d = dilate_box(g, hw, hh)
    shapely.prepare(d)
    return d


@lru_cache(maxsize=65536)
def _within(inner: Area, outer: Area) -> bool:
    return outer.covers_geom(inner.geom)


@dataclass(frozen=True, slots=True)
class Placements:
    """Where a box's centre may be for the box to count as inside a region.

    ``rect`` bounds the set; ``geom`` is the set itself when the region is not
    a box (None when ``rect`` is exact). The set is the region eroded exactly
    by the box's half sizes *less* the pose tolerance (and a few EPS): a
    superset of every centre at which ``In`` can hold on an observed state,
    which keeps inference sound.
    """

    rect: Rect
    geom: BaseGeometry | None = None

    @property
    def shape(self) -> BaseGeometry:
        """The set as a shapely geometry (a polygon, or a segment or a point where it is that thin)."""
        return _shape(self.rect) if self.geom is None else self.geom


#: How much less than its half sizes a box's placements are eroded by: ``In`` holds on an observed
#: state when the footprint shrunk by ``TOL + EPS`` is covered (within EPS, see :meth:`Area.covers`),
#: and one EPS more absorbs the rounding of the erosion.
_GROW = TOL + 3 * EPS


@lru_cache(maxsize=16384)
def _placements(w: float, h: float, region: Area) -> Placements | None:
    hw, hh = max(w / 2 - _GROW, 0.0), max(h / 2 - _GROW, 0.0)
    x0, y0, x1, y1 = region.bounds
    if x1 - x0 < 2 * hw or y1 - y0 < 2 * hh:
        return None
    if region.is_box:
        return Placements((x0 + hw, y0 + hh, x1 - hw, y1 - hh))
    g = erode_box(region.geom, hw, hh)
    if g.is_empty:
        return None
    shapely.prepare(g)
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
