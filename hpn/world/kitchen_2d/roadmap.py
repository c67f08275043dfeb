"""The 2-D kitchen's free space: exact configuration spaces, visibility-graph routes, placement sets.

A translating ``w`` × ``h`` box is a point in its configuration space. Its free
configuration space is the free floor (floor minus walls and fixed furniture)
*eroded* by the box, computed exactly for any valid polygon (non-convex, with
holes, in parts) by :func:`hpn.geometry.minkowski.erode_box`; a box at a pose
meets another box exactly when the pose lies in that box *dilated* by it.

**Routes** are shortest paths in a visibility graph, the paper's method: the
nodes are the vertices of the free configuration space (where shortest paths
bend), the corners of the other boxes dilated by the carried one, and the two
ends; two nodes are joined when the straight carry between them stays in the
free space. Guarantees (up to floating point, on any layout):

* **complete for passages**: if some route exists whose box keeps at least
  :data:`MARGIN` from every wall, a route is found, whatever the passage's
  offset; a doorway wider than the box plus ``2 * MARGIN`` (1 mm) is
  passable, so any passage wider than the box plus the contact tolerance is;
* **roomy first**: a route keeping :data:`ROOM` from walls is preferred when
  one exists (in the physics world a box grazing a corner is a collision
  risk); the tight space is searched only when no roomy route exists;
* **clear first**: the shortest route whose swept volume hits no movable box
  (keeping :data:`BOX_ROOM` from them) comes first; otherwise the route with
  the least ``length + HIT_PENALTY * boxes hit``, whose hit boxes become the
  ``ClearX`` precondition the planner achieves by moving them;
* the ends may lie anywhere the box may stand, touching walls or boxes within
  the contact tolerance: the segments joining them to the graph are checked
  against the space that tolerance allows (a box may always leave a contact).

The static part (spaces and their vertices, visibility among them) is built
once per floor plan and box size; per query only the edges at the boxes and
the ends are checked, lazily, as A* reaches them.

**Placement sets** (:meth:`Roadmap.placement_space`): the centres that put the
box inside a region and on the free floor (the region eroded by the box,
intersected with the free configuration space), optionally keeping a gap from
walls. The generators subtract the other boxes and choose among the set's
vertices: each vertex puts the box against an edge of the region, a wall, or
another box, which is how packings along edges are found.
"""

from __future__ import annotations

import heapq
import math
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString
from shapely.geometry.polygon import orient

from hpn.geometry.minkowski import erode_box
from hpn.geometry.plane import Area, Pose, Rect
from hpn.numbers import CLEAR, EPS, TOL, snap
from hpn.world.kitchen_2d.state import FloorPlan, State

__all__ = ["BOX_ROOM", "HIT_PENALTY", "MARGIN", "ROOM", "Roadmap", "roadmap"]

#: Least clearance (m) a route keeps from walls (well under half the contact tolerance).
MARGIN = 0.0005
#: Clearance (m) from walls a route keeps when the layout has room for it.
ROOM = 0.03
#: Clearance (m) from other boxes a clear route keeps.
BOX_ROOM = 0.01
#: Extra cost (m) of a route per movable box its sweep hits.
HIT_PENALTY = 4.0
#: Slack (m) of the point-in-space tests (vertices lie on the boundary).
_SLACK = 2e-6
#: Inset (m) that keeps a chosen pose inside its set after snapping to 1e-6.
_INSET = 2e-6


class _Space:
    """One configuration space: its polygon (prepared, with a hair of slack) and its reflex vertices."""

    def __init__(self, geom: Any, *, every_vertex: bool = False) -> None:
        self.geom = geom
        self.test = shapely.buffer(geom, _SLACK, quad_segs=1) if not geom.is_empty else geom
        shapely.prepare(self.test)
        # Shortest paths inside a polygon bend at its reflex vertices only; a space that the route's
        # ends may lie outside of (boxes' pockets) needs its convex vertices too, to be entered.
        self.vertices: list[Pose] = vertices(geom) if every_vertex else sorted(set(_reflex_vertices(geom)))
        self._vis: dict[int, np.ndarray] = {}
        self._pts = np.array(self.vertices, dtype=float).reshape(-1, 2)

    def parts(self) -> Any:
        """An STRtree of the space's connected parts (polygons), built once; None for an empty space."""
        if not hasattr(self, "_parts"):
            g = self.geom
            self._parts = None if g.is_empty else shapely.STRtree(list(getattr(g, "geoms", [g])))
        return self._parts

    def covers_point(self, p: Pose) -> bool:
        return not self.geom.is_empty and bool(self.test.covers(shapely.Point(p)))

    def covers_segment(self, a: Pose, b: Pose) -> bool:
        if self.geom.is_empty:
            return False
        if a == b:
            return self.covers_point(a)
        return bool(self.test.covers(LineString([a, b])))

    def visible_from(self, p: Pose, targets: np.ndarray) -> np.ndarray:
        """Which of ``targets`` (k × 2) the straight carry from ``p`` reaches inside this space."""
        if len(targets) == 0 or self.geom.is_empty:
            return np.zeros(len(targets), dtype=bool)
        segs = shapely.linestrings(np.stack([np.broadcast_to(np.asarray(p, dtype=float), targets.shape), targets],
                                            axis=1))
        ok = shapely.covers(self.test, segs)
        same = np.all(targets == np.asarray(p, dtype=float), axis=1)
        if same.any():
            ok = ok | (same & self.covers_point(p))
        return np.asarray(ok, dtype=bool)

    def static_row(self, i: int) -> np.ndarray:
        """Visibility of vertex ``i`` to every vertex (computed once)."""
        row = self._vis.get(i)
        if row is None:
            row = self._vis[i] = self.visible_from(self.vertices[i], self._pts)
        return row


class Roadmap:
    """The free space of one floor plan for boxes of one size (see the module docstring)."""

    def __init__(self, plan: FloorPlan, w: float, h: float) -> None:
        self.plan, self.w, self.h = plan, w, h
        hw, hh = w / 2, h / 2
        free = plan.free()
        #: Where the box's centre may be, touching walls allowed (the closed free configuration space).
        self.cfree = erode_box(free, hw, hh)
        self._exact = _Space(self.cfree)
        # Where a box may start or end a carry: within the contact tolerance of a wall, which the
        # worlds' own collision rule allows too.
        self._loose = _Space(erode_box(free, max(hw - CLEAR / 2, 0.0), max(hh - CLEAR / 2, 0.0)))
        self._tight = _Space(erode_box(free, hw + MARGIN, hh + MARGIN))
        self._roomy = _Space(erode_box(free, hw + ROOM, hh + ROOM))
        self._placements: dict[tuple[Area, float], Any] = {}

    # ------------------------------------------------------------------ points and segments
    def reachable(self, p: Pose) -> bool:
        """Whether the box may stand with its centre at ``p`` (touching walls allowed)."""
        return self._exact.covers_point(p)

    def space(self, gap: float = 0.0) -> Any:
        """The free configuration space keeping ``gap`` from walls (shapely geometry, cached for 0 and
        the route clearances)."""
        if gap <= 0:
            return self.cfree
        if gap == MARGIN:
            return self._tight.geom
        if gap == ROOM:
            return self._roomy.geom
        return erode_box(self.plan.free(), self.w / 2 + gap, self.h / 2 + gap)

    def placement_space(self, region: Area, gap: float = 0.0) -> Any:
        """Centres putting the box inside ``region`` and on the free floor, ``gap`` from walls
        (shapely geometry, possibly empty; cached per region and gap)."""
        key = (region, gap)
        hit = self._placements.get(key)
        if hit is None:
            inside = erode_box(region.geom, self.w / 2 + _INSET, self.h / 2 + _INSET)
            if inside.is_empty:  # a region the box fits exactly: its set is a segment or a point
                inside = erode_box(region.geom, self.w / 2 - EPS * 100, self.h / 2 - EPS * 100)
            hit = shapely.intersection(inside, self.space(gap)) if not inside.is_empty else inside
            if len(self._placements) > 4096:
                self._placements.clear()
            self._placements[key] = hit
        return hit

    def _end_space(self, p: Pose) -> _Space | None:
        """Where a carry may run from (or to) ``p``: the loose space, or, for a box a shove left pressed
        into a wall deeper than that allows, the free floor eroded by the box less that depth (so the
        carry may leave the wall without pressing in deeper); None beyond 2 cm."""
        if self._loose.covers_point(p):
            return self._loose
        lo, hi = CLEAR / 2, 0.02
        if not self._eroded(hi).covers_point(p):
            return None
        for _ in range(12):  # bisect the least depth that covers p, to 0.01 mm
            mid = snap((lo + hi) / 2)
            if self._eroded(mid).covers_point(p):
                hi = mid
            else:
                lo = mid
        return self._eroded(snap(hi + TOL / 2))

    def _eroded(self, depth: float) -> _Space:
        key = ("pressed", depth)
        hit = self._placements.get(key)
        if hit is None:
            hit = self._placements[key] = _Space(
                erode_box(self.plan.free(), max(self.w / 2 - depth, 0.0), max(self.h / 2 - depth, 0.0)))
        return hit

    # ------------------------------------------------------------------ routes
    def routes(self, state: State, name: str, a: Pose, b: Pose,
               avoid: tuple[Rect, ...] = ()) -> list[tuple[Pose, ...]]:
        """Routes carrying ``name`` from ``a`` to ``b``: a clear one first (if any), then the one hitting
        the fewest boxes (see the module docstring).

        ``avoid``: footprints no route may cross (where the goal wants other boxes to end up).
        """
        a, b = (snap(a[0]), snap(a[1])), (snap(b[0]), snap(b[1]))
        others = np.array([o.rect for o in state.objects if o.name != name], dtype=float).reshape(-1, 4)
        names = [o.name for o in state.objects if o.name != name]
        walls = np.array(avoid, dtype=float).reshape(-1, 4)
        q = _Query(self, a, b, others, names, walls)
        if q.ends_space[0] is None or q.ends_space[1] is None:
            return []  # an end pressed into a wall beyond 2 cm: no carry leaves (or reaches) it
        out: list[tuple[Pose, ...]] = []
        # Straight there, never into a wall (touching allowed); only the graph's end segments may
        # start in a contact within the tolerance.
        if self._exact.covers_segment(a, b) and not q.blocked(a, np.array([b]))[0]:
            direct = (a, b)
            if not q.pushes(a, np.array([b]), a)[0] and not q.pushes(a, np.array([b]), b)[0]:
                return [direct]
            out.append(direct)
        # A box standing at the destination is hit by every route: no clear one to look for.
        occupied = bool(q.hit_matrix(b, np.array([b]), CLEAR + EPS)[0].any()) if len(others) else False
        if not occupied:
            # First routes that leave (and end in) a contact without pressing into it any deeper, then
            # ones that use the contact tolerance (the worlds' rule, which in physics nudges the box
            # touched), before any that hit a box.
            for strict in (True, False):
                for space, gap in ((self._roomy, BOX_ROOM), (self._tight, MARGIN)):
                    clear = q.search(self._clear_space(state, name, space, gap, avoid), clear=True, strict=strict)
                    if clear is not None:
                        return [clear]
            if out and not q.hits(a, b):
                return out
        for space in (self._roomy, self._tight):
            fewest = q.search(space, clear=False)
            if fewest is not None:
                if fewest not in out:
                    out.append(fewest)
                return out
        return out


    def clear_connected(self, state: State, name: str, a: Pose, b: Pose, avoid: tuple[Rect, ...] = ()) -> bool:
        """Whether ``a`` and ``b`` lie in one connected part of the space a carry of ``name`` may run in
        without hitting another box (either end within the contact tolerance of it): the cheap test of
        whether :meth:`routes` has a clear route, for ordering candidates (a route found by search may
        still differ at the ends, where a box may leave a contact)."""
        tree = self._clear_space(state, name, self._tight, MARGIN, avoid).parts()
        if tree is None:
            return False
        near = CLEAR + MARGIN + EPS
        pa = tree.query(shapely.Point(a), predicate="dwithin", distance=near)
        return len(pa) > 0 and bool(set(pa.tolist()) & set(tree.query(shapely.Point(b), predicate="dwithin",
                                                                        distance=near).tolist()))

    def _clear_space(self, state: State, name: str, space: _Space, gap: float, avoid: tuple[Rect, ...]) -> _Space:
        """``space`` minus every other box and ``avoid`` footprint dilated by the box plus ``gap``: where a
        clear route may run (its vertices include where the boxes' and the walls' spaces cross)."""
        memo = state.memo(f"clear-spaces {self.w} {self.h}", new_memo)
        key = (name, gap, avoid)
        hit = memo.get(key)
        if hit is None:
            hw, hh = self.w / 2 + gap, self.h / 2 + gap
            rects = [o.rect for o in state.objects if o.name != name] + list(avoid)
            geom = space.geom
            if rects:
                geom = shapely.difference(geom, shapely.union_all(
                    [shapely.box(r[0] - hw, r[1] - hh, r[2] + hw, r[3] + hh) for r in rects]))
            hit = memo[key] = _Space(geom, every_vertex=True)
        return hit


def new_memo(state: State) -> dict[Any, Any]:
    """An empty memo table for ``State.memo`` (one per state and key)."""
    return {}


class _Query:
    """One route query: the static graph of a space plus the boxes' corners and the two ends."""

    def __init__(self, rm: Roadmap, a: Pose, b: Pose, others: np.ndarray, names: list[str],
                 walls: np.ndarray) -> None:
        self.rm, self.a, self.b = rm, a, b
        self.others, self.names, self.walls = others, names, walls
        self.hw, self.hh = rm.w / 2, rm.h / 2
        #: Where the carry may run at each end (the loose space, or deeper for a box pressed into a wall).
        self.ends_space = (rm._end_space(a), rm._end_space(b))

    # Sweep tests against many boxes at once: a box carried from u to v overlaps a rect by more
    # than t exactly when the segment meets the rect grown by the box's half sizes less t.
    def hit_matrix(self, u: Pose, vs: np.ndarray, t: float, rects: np.ndarray | None = None) -> np.ndarray:
        r = self.others if rects is None else rects
        if len(r) == 0 or len(vs) == 0:
            return np.zeros((len(vs), len(r)), dtype=bool)
        return _segments_hit(np.asarray(u, dtype=float), vs, r, self.hw - t, self.hh - t)

    def pushes(self, u: Pose, vs: np.ndarray, end: Pose) -> np.ndarray:
        """Which carries ``u → vs[k]`` press into a box deeper than the box at ``end`` already does."""
        if len(self.others) == 0 or len(vs) == 0:
            return np.zeros(len(vs), dtype=bool)
        x0, y0 = end[0] - self.hw, end[1] - self.hh
        x1, y1 = end[0] + self.hw, end[1] + self.hh
        r = self.others
        depth = np.maximum(np.minimum(np.minimum(x1, r[:, 2]) - np.maximum(x0, r[:, 0]),
                                      np.minimum(y1, r[:, 3]) - np.maximum(y0, r[:, 1])), 0.0) + 1e-9
        # Overlap by more than depth_i: the rect shrunk by depth_i, grown by the half sizes.
        shrunk = r + np.stack([depth, depth, -depth, -depth], axis=1)
        return _segments_hit(np.asarray(u, dtype=float), vs, shrunk, self.hw, self.hh).any(axis=1)

    def blocked(self, u: Pose, vs: np.ndarray) -> np.ndarray:
        if len(self.walls) == 0:
            return np.zeros(len(vs), dtype=bool)
        return self.hit_matrix(u, vs, CLEAR + EPS, self.walls).any(axis=1)

    def hits(self, u: Pose, v: Pose) -> frozenset[str]:
        row = self.hit_matrix(u, np.array([v], dtype=float), CLEAR + EPS)[0]
        return frozenset(n for n, h in zip(self.names, row) if h)

    def search(self, space: _Space, *, clear: bool, strict: bool = False) -> tuple[Pose, ...] | None:
        """A* over the visibility graph of ``space`` (see :meth:`Roadmap.routes`)."""
        rm = self.rm
        gap = BOX_ROOM if space is rm._roomy else MARGIN
        nodes: list[Pose] = list(space.vertices)
        n_static = len(nodes)
        if len(self.others) and not clear:
            grown = self.others + np.array([-self.hw - gap, -self.hh - gap, self.hw + gap, self.hh + gap])
            corners = np.concatenate([grown[:, [0, 1]], grown[:, [2, 1]], grown[:, [2, 3]], grown[:, [0, 3]]])
            corners = np.round(corners, 6)
            keep = shapely.covers(space.test, shapely.points(corners))
            seen = set(nodes)
            for c in map(tuple, corners[keep]):
                p = (float(c[0]), float(c[1]))
                if p not in seen:
                    seen.add(p)
                    nodes.append(p)
        ia, ib = len(nodes), len(nodes) + 1
        nodes += [self.a, self.b]
        pts = np.array(nodes, dtype=float)
        goal = np.array(self.b, dtype=float)
        ends = (ia, ib)

        def neighbours(i: int) -> tuple[np.ndarray, np.ndarray]:
            u = nodes[i]
            if i in ends:
                # An end may touch walls within the contact tolerance: join it through the loose space.
                vis = self.ends_space[ends.index(i)].visible_from(u, pts)
            elif i < n_static:
                vis = np.concatenate([space.static_row(i), space.visible_from(u, pts[n_static:])])
            else:
                vis = space.visible_from(u, pts)
            # Segments to an end must leave from / arrive at it through the loose space as well.
            for k, e in enumerate(ends):
                if e != i:
                    vis[e] = self.ends_space[k].covers_segment(u, nodes[e])
            vis[i] = False
            js = np.flatnonzero(vis)
            if len(js) == 0:
                return js, np.zeros(0)
            vs = pts[js]
            if len(self.walls):
                ok = ~self.hit_matrix(u, vs, CLEAR + EPS, self.walls).any(axis=1)
                js, vs = js[ok], vs[ok]
            length = np.hypot(vs[:, 0] - u[0], vs[:, 1] - u[1])
            if not len(self.others):
                return js, length
            if not clear:
                return js, length + HIT_PENALTY * self.hit_matrix(u, vs, CLEAR + EPS).sum(axis=1)
            # The clear space keeps the route off every box; the segments at the ends, which run
            # outside it, must not hit one beyond the contact tolerance (a box may leave a contact).
            at_end = np.isin(js, ends) | (i in ends)
            if at_end.any():
                bad = np.zeros(len(js), dtype=bool)
                if strict:  # no deeper into a box than the end already is
                    for e in ends:
                        sel = at_end & ((js == e) | (i == e))
                        if sel.any():
                            bad[sel] |= self.pushes(u, vs[sel], nodes[e])
                else:
                    bad[at_end] = self.hit_matrix(u, vs[at_end], CLEAR + EPS).any(axis=1)
                js, length = js[~bad], length[~bad]
            return js, length

        dist = {ia: 0.0}
        prev: dict[int, int] = {}
        heap = [(math.dist(self.a, self.b), 0.0, ia)]
        done: set[int] = set()
        while heap:
            _, g, i = heapq.heappop(heap)
            if i in done:
                continue
            if i == ib:
                path = [ib]
                while path[-1] != ia:
                    path.append(prev[path[-1]])
                return tuple(nodes[k] for k in reversed(path))
            done.add(i)
            js, cost = neighbours(i)
            for j, c in zip(js.tolist(), cost.tolist()):
                if j in done:
                    continue
                nd = g + c
                if nd < dist.get(j, math.inf) - 1e-12:
                    dist[j] = nd
                    prev[j] = i
                    heapq.heappush(heap, (nd + float(np.hypot(*(pts[j] - goal))), nd, j))
        return None


def _segments_hit(u: np.ndarray, vs: np.ndarray, rects: np.ndarray, gx: float, gy: float) -> np.ndarray:
    """``out[k, m]``: whether segment ``u → vs[k]`` meets the open box ``rects[m]`` grown by (gx, gy)."""
    x0 = rects[:, 0] - gx
    y0 = rects[:, 1] - gy
    x1 = rects[:, 2] + gx
    y1 = rects[:, 3] + gy
    valid = (x0 < x1) & (y0 < y1)
    dx = (vs[:, 0] - u[0])[:, None]
    dy = (vs[:, 1] - u[1])[:, None]
    lo = np.zeros((len(vs), len(rects)))
    hi = np.ones((len(vs), len(rects)))
    out = np.broadcast_to(valid, lo.shape).copy()
    for d, p, a, b in ((dx, u[0], x0, x1), (dy, u[1], y0, y1)):
        flat = np.abs(d) < 1e-15
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (a[None, :] - p) / d
            tb = (b[None, :] - p) / d
        t0 = np.minimum(ta, tb)
        t1 = np.maximum(ta, tb)
        inside = (a[None, :] < p) & (p < b[None, :])
        lo = np.where(flat, lo, np.maximum(lo, t0))
        hi = np.where(flat, hi, np.minimum(hi, t1))
        out &= np.where(flat, inside, True)
    return out & (lo < hi)


def _sweep_hits_rect(hw: float, hh: float, u: Pose, v: Pose, rect: Rect, t: float = CLEAR + EPS) -> bool:
    """Whether a ``2hw`` × ``2hh`` box carried from ``u`` to ``v`` overlaps ``rect`` by more than ``t``.

    The sweep meets ``rect`` shrunk by ``t`` exactly when the segment meets that box grown by the
    carried box's half sizes (a Minkowski sum), which a segment-box clip decides.
    """
    r = np.array([rect], dtype=float)
    return bool(_segments_hit(np.asarray(u, dtype=float), np.array([v], dtype=float), r, hw - t, hh - t)[0, 0])


def _reflex_vertices(geom: Any) -> list[Pose]:
    """The vertices of ``geom``'s boundary where the space turns inward (where shortest paths bend),
    plus every vertex of a very small part (so that a tiny pocket is still a node)."""
    out: list[Pose] = []
    for p in getattr(geom, "geoms", [geom]):
        if p.is_empty or p.geom_type != "Polygon":
            continue
        p = orient(p, 1.0)  # exterior counter-clockwise, holes clockwise: the space is on the left
        for ring in (p.exterior, *p.interiors):
            c = np.asarray(ring.coords)[:-1]
            if len(c) < 3:
                continue
            prv, nxt = np.roll(c, 1, axis=0), np.roll(c, -1, axis=0)
            cross = (c[:, 0] - prv[:, 0]) * (nxt[:, 1] - c[:, 1]) - (c[:, 1] - prv[:, 1]) * (nxt[:, 0] - c[:, 0])
            pick = cross < -1e-12
            if p.area < 1e-4:
                pick[:] = True
            out.extend((snap(float(x)), snap(float(y))) for x, y in c[pick])
    return out


def vertices(geom: Any) -> list[Pose]:
    """Every vertex of ``geom``'s polygonal boundary (snapped, sorted, without repeats)."""
    out: set[Pose] = set()
    for p in getattr(geom, "geoms", [geom]):
        if p.is_empty or p.geom_type != "Polygon":
            continue
        for ring in (p.exterior, *p.interiors):
            out.update((snap(float(x)), snap(float(y))) for x, y in np.asarray(ring.coords)[:-1])
    return sorted(out)


_ROADMAPS: dict[tuple[int, float, float], tuple[FloorPlan, Roadmap]] = {}


def roadmap(plan: FloorPlan, w: float, h: float) -> Roadmap:
    """The free space of ``plan`` for ``w`` × ``h`` boxes (built once per plan and size)."""
    key = (id(plan), w, h)
    hit = _ROADMAPS.get(key)
    if hit is not None and hit[0] is plan:
        return hit[1]
    if len(_ROADMAPS) > 64:
        _ROADMAPS.clear()
    rm = Roadmap(plan, w, h)
    _ROADMAPS[key] = (plan, rm)
    return rm

