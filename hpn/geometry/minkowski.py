"""Exact Minkowski sum and difference of a polygon with an axis-aligned box.

These are the configuration-space operations of a translating box: the
centres at which a ``2hw`` × ``2hh`` box fits inside a polygon are the polygon
*eroded* by the box (:func:`erode_box`), and the centres at which it meets an
obstacle are the obstacle *dilated* by it (:func:`dilate_box`). Both are exact
(up to floating point) for any valid polygon or multi-polygon, convex or not,
with holes: a buffer with mitred joins is exact only when every edge is axis
aligned, so neither uses one.

The construction: a box centred at ``c`` meets the boundary of ``P`` exactly
when ``c`` lies in the Minkowski sum of some boundary edge with the box, which
is the convex hull of the box at the edge's two ends. So

* ``dilate_box(P) = P ∪ ⋃ hull(box at a, box at b)`` over boundary edges ``ab``;
* ``erode_box(P) = P ∖ ⋃ hull(box at a, box at b)`` (closed: a box touching
  the boundary from inside still fits).

>>> import shapely
>>> L = shapely.Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
>>> round(erode_box(L, 0.25, 0.25).area, 6)   # an L of arms 0.5 wide: 1.5 x 0.5 + 0.5 x 1.0
1.25
>>> dilate_box(shapely.box(0, 0, 1, 1), 0.5, 0.5).bounds
(-0.5, -0.5, 1.5, 1.5)
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

__all__ = ["dilate_box", "erode_box", "edge_sweeps", "RESIDUE"]

#: Width (m) under which a part of an erosion is float residue, not a place (twice its area over
#: its perimeter is its width when it is a sliver).
RESIDUE = 1e-12


def edge_sweeps(geom: BaseGeometry, hw: float, hh: float) -> BaseGeometry:
    """The union of the sums of every boundary edge of ``geom`` with a ``2hw`` × ``2hh`` box."""
    rings = _rings(geom)
    if not rings:
        return shapely.Polygon()
    a = np.concatenate([r[:-1] for r in rings])
    b = np.concatenate([r[1:] for r in rings])
    # For a segment ab and a box, the sum is the hull of the eight corners of the box at a and at b.
    offs = np.array([(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)])
    corners = np.concatenate([a[:, None, :] + offs[None], b[:, None, :] + offs[None]], axis=1)
    hulls = shapely.convex_hull(shapely.multipoints(corners))
    return shapely.union_all(hulls)


def dilate_box(geom: BaseGeometry, hw: float, hh: float) -> BaseGeometry:
    """``geom`` ⊕ the box ``[-hw, hw] × [-hh, hh]`` (every point within the box of ``geom``)."""
    if hw <= 0 and hh <= 0:
        return geom
    _check(hw, hh)
    return shapely.union(geom, edge_sweeps(geom, hw, hh))


def erode_box(geom: BaseGeometry, hw: float, hh: float) -> BaseGeometry:
    """``geom`` ⊖ the box ``[-hw, hw] × [-hh, hh]``: the centres at which the box lies inside ``geom``.

    Empty when the box fits nowhere; a box that fits exactly erodes a region to
    a line or a point, which polygon arithmetic drops (ask with a box a hair
    smaller): so do the slivers of float residue it may leave there instead
    (parts thinner than :data:`RESIDUE`).
    """
    if hw <= 0 and hh <= 0:
        return geom
    _check(hw, hh)
    out = _polygonal(shapely.difference(geom, edge_sweeps(geom, hw, hh)))
    parts = list(getattr(out, "geoms", [out]))
    kept = [p for p in parts if not p.is_empty and 2 * p.area > RESIDUE * p.length]
    return out if len(kept) == len(parts) else shapely.union_all(kept) if kept else shapely.Polygon()


def _check(hw: float, hh: float) -> None:
    if hw < 0 or hh < 0:
        raise ValueError(f"box half sizes must not be negative, got {hw}, {hh}")


def _polygonal(g: BaseGeometry) -> BaseGeometry:
    """The polygonal part of ``g`` (a difference may leave slivers of lines or points)."""
    if g.is_empty or g.geom_type in ("Polygon", "MultiPolygon"):
        return g
    parts = [p for p in getattr(g, "geoms", [g]) if p.geom_type in ("Polygon", "MultiPolygon") and not p.is_empty]
    return shapely.union_all(parts) if parts else shapely.Polygon()


def _rings(geom: Any) -> list[np.ndarray]:
    out = []
    for p in getattr(geom, "geoms", [geom]):
        if p.is_empty or p.geom_type != "Polygon":
            continue
        out.append(np.asarray(p.exterior.coords))
        out.extend(np.asarray(i.coords) for i in p.interiors)
    return out
