"""The 2-D kitchen's roadmap: routes for a translating box over the free floor.

For each box size, a lattice of centre points over the free configuration space (the free floor
eroded by the box's half sizes), joined to its eight neighbours where the straight segment stays
in that space, searched with networkx. It is built against the static obstacles only, once per
floor plan and box size. A query joins its two ends to nearby lattice points. The generators ask
it for routes; the physics world asks it for the robot base's drive.
"""

from __future__ import annotations

import math
from typing import Any

import networkx as nx
import shapely
from shapely.geometry import LineString

from hpn.geometry.plane import Pose, Rect
from hpn.numbers import CLEAR, EPS, snap
from hpn.world.kitchen_2d.state import FloorPlan, State

#: Lattice spacing of the roadmap (m).
STEP = 0.2
#: Extra cost (m) of a route per movable box its sweep hits.
HIT_PENALTY = 4.0
def _erode(geom: Any, hw: float, hh: float) -> Any:
    """``geom`` eroded by a ``2hw`` × ``2hh`` box (scale to a unit square, mitred buffer, scale back)."""
    g = shapely.affinity.scale(geom, 1 / (2 * hw), 1 / (2 * hh), origin=(0, 0))
    g = g.buffer(-0.5, join_style="mitre")
    return shapely.affinity.scale(g, 2 * hw, 2 * hh, origin=(0, 0))


class Roadmap:
    """The lattice roadmap of one floor plan for boxes of one size (see the module docstring)."""

    def __init__(self, plan: FloorPlan, w: float, h: float, step: float = STEP) -> None:
        self.plan, self.w, self.h, self.step = plan, w, h, step
        self.cfree = _erode(plan.free(), w / 2, h / 2)
        shapely.prepare(self.cfree)
        # Where a box may *start* from: a shove or a physical settle may leave it touching a wall
        # within the contact tolerance, which the world's own check allows too.
        self.cfree_start = _erode(plan.free(), w / 2 - CLEAR / 2, h / 2 - CLEAR / 2)
        shapely.prepare(self.cfree_start)
        g = nx.Graph()
        x0, y0, x1, y1 = plan.floor.bounds
        nx_, ny_ = int((x1 - x0) / step) + 1, int((y1 - y0) / step) + 1
        cells = [(i, j) for i in range(nx_) for j in range(ny_)]
        cand = [(snap(x0 + step / 2 + i * step), snap(y0 + step / 2 + j * step)) for i, j in cells]
        inside = shapely.covers(self.cfree, shapely.points(cand)) if cand else []
        pts: dict[tuple[int, int], Pose] = {c: p for c, p, ok in zip(cells, cand, inside) if ok}
        g.add_nodes_from(pts.values())
        pairs = [(p, q) for (i, j), p in pts.items()
                 for q in (pts.get((i + di, j + dj)) for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1))) if q is not None]
        if pairs:
            ok = shapely.covers(self.cfree, shapely.linestrings([[p, q] for p, q in pairs]))
            g.add_edges_from((p, q, {"length": math.dist(p, q)}) for (p, q), good in zip(pairs, ok) if good)
        self.graph = g
        self.points = pts
        self.lattice = frozenset(pts.values())
        self._avoid_memo: dict[tuple[Rect, ...], frozenset[tuple[Pose, Pose]]] = {}
        self._x0, self._y0 = x0, y0

    def free_segment(self, a: Pose, b: Pose) -> bool:
        """Whether a box carried straight from ``a`` to ``b`` stays clear of walls and furniture."""
        if a == b:
            return bool(self.cfree.covers(shapely.Point(a)))
        return bool(self.cfree.covers(LineString([a, b])))

    def reachable(self, p: Pose) -> bool:
        """Whether a box may be put with its centre at ``p`` (clear of walls)."""
        return bool(self.cfree.covers(shapely.Point(p)))

    def _free_from(self, a: Pose, b: Pose) -> bool:
        """A segment leaving a query point: it may start within the contact tolerance of a wall."""
        if self.free_segment(a, b):
            return True
        return bool(self.cfree_start.covers(LineString([a, b]) if a != b else shapely.Point(a)))

    def _anchors(self, p: Pose) -> list[Pose]:
        """Lattice points near ``p`` joined to it by a free segment, nearest first."""
        i = round((p[0] - self._x0 - self.step / 2) / self.step)
        j = round((p[1] - self._y0 - self.step / 2) / self.step)
        near = [self.points[(i + a, j + b)] for a in range(-2, 3) for b in range(-2, 3) if (i + a, j + b) in self.points]
        near.sort(key=lambda q: (math.dist(p, q), q))
        return [q for q in near if self._free_from(p, q)][:6]

    def routes(self, state: State, name: str, a: Pose, b: Pose,
               avoid: tuple[Rect, ...] = ()) -> list[tuple[Pose, ...]]:
        """Routes carrying ``name`` from ``a`` to ``b``: clear one first (if any), then fewest hits.

        ``avoid``: footprints no route may cross (where the goal wants other boxes to end up).
        """
        hw, hh = self.w / 2, self.h / 2
        blocked = self._crossing(avoid) if avoid else frozenset()

        def crosses(u: Pose, v: Pose) -> bool:
            if u in self.lattice and v in self.lattice and self.graph.has_edge(u, v):
                return ((u, v) if u <= v else (v, u)) in blocked
            return any(_sweep_hits_rect(hw, hh, u, v, r) for r in avoid)

        lattice = state.memo(f"edge-hits {self.w} {self.h}", self._edge_hits)
        others = [o for o in state.objects if o.name != name]
        extra: dict[tuple[Pose, Pose], frozenset[str]] = {}

        def hits(u: Pose, v: Pose) -> frozenset[str]:
            key = (u, v) if u <= v else (v, u)
            if u in self.lattice and v in self.lattice and self.graph.has_edge(u, v):
                on = lattice.get(key, _EMPTY)
                return on - {name} if name in on else on
            off = extra.get(key)
            if off is None:
                off = extra[key] = _segment_hits(others, self.w, self.h, u, v)
            return off

        out: list[tuple[Pose, ...]] = []
        if self._free_from(a, b) and not crosses(a, b):
            direct = (a, b)
            if not hits(a, b):
                return [direct]
            out.append(direct)
        g = self.graph
        added = [p for p in (a, b) if p not in g]
        try:
            for p in added:
                g.add_node(p)
                for q in self._anchors(p):
                    g.add_edge(p, q, length=math.dist(p, q))
            def search(weight: Any) -> tuple[Pose, ...] | None:
                try:
                    path = nx.astar_path(g, a, b, heuristic=lambda u, v: math.dist(u, v), weight=weight)
                except (nx.NetworkXNoPath, nx.NodeNotFound):
                    return None
                return self._shorten(path, hits, crosses if avoid else None)

            # A box standing at the destination is hit by every route: no clear one to look for.
            occupied = _segment_hits(others, self.w, self.h, b, b)
            clear = None if occupied else search(
                lambda u, v, d: None if hits(u, v) or (avoid and crosses(u, v)) else d["length"])
            if clear is not None:
                return [clear]  # a route that needs no clearing is preferred when one exists
            fewest = search(lambda u, v, d: None if avoid and crosses(u, v)
                            else d["length"] + HIT_PENALTY * len(hits(u, v)))
            if fewest is not None and fewest not in out:
                out.append(fewest)
        finally:
            for p in added:
                g.remove_node(p)
        return out

    def _crossing(self, avoid: tuple[Rect, ...]) -> frozenset[tuple[Pose, Pose]]:
        """The lattice edges whose sweep crosses one of the ``avoid`` footprints (memoised)."""
        hit = self._avoid_memo.get(avoid)
        if hit is None:
            if len(self._avoid_memo) > 4096:
                self._avoid_memo.clear()
            hit = self._avoid_memo[avoid] = frozenset(
                k for k, names in self._edges_near([("", r) for r in avoid]).items() if names)
        return hit

    def _edge_hits(self, state: State) -> dict[tuple[Pose, Pose], frozenset[str]]:
        """For every lattice edge, the boxes of ``state`` its sweep hits (computed once per state)."""
        return {k: frozenset(v) for k, v in self._edges_near([(o.name, o.rect) for o in state.objects]).items()}

    def _edges_near(self, rects: list[tuple[str, Rect]]) -> dict[tuple[Pose, Pose], set[str]]:
        """For each lattice edge whose sweep overlaps one of ``rects`` (beyond the contact tolerance),
        the names of those it overlaps; only the lattice points around each rect are visited."""
        near: dict[tuple[Pose, Pose], set[str]] = {}
        hw, hh, st = self.w / 2, self.h / 2, self.step
        for name, rect in rects:
            x0, y0, x1, y1 = rect
            i0 = math.floor((x0 - hw - self._x0) / st) - 1
            i1 = math.ceil((x1 + hw - self._x0) / st) + 1
            j0 = math.floor((y0 - hh - self._y0) / st) - 1
            j1 = math.ceil((y1 + hh - self._y0) / st) + 1
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    p = self.points.get((i, j))
                    if p is None:
                        continue
                    for q in self.graph.neighbors(p):
                        key = (p, q) if p <= q else (q, p)
                        if _sweep_hits_rect(hw, hh, key[0], key[1], rect):
                            near.setdefault(key, set()).add(name)
        return near

    def _shorten(self, path: list[Pose], hits: Any, crosses: Any = None) -> tuple[Pose, ...]:
        allowed = frozenset().union(*(hits(u, v) for u, v in zip(path, path[1:])))
        out = [path[0]]
        i = 0
        while i < len(path) - 1:
            j = len(path) - 1
            while j > i + 1 and not (self.free_segment(path[i], path[j]) and hits(path[i], path[j]) <= allowed
                                     and (crosses is None or not crosses(path[i], path[j]))):
                j -= 1
            out.append(path[j])
            i = j
        return tuple(out)


_EMPTY: frozenset[str] = frozenset()


def _route_hits(route: tuple[Pose, ...], hits: Any) -> frozenset[str]:
    return frozenset().union(*(hits(u, v) for u, v in zip(route, route[1:])))


def _sweep_hits_rect(hw: float, hh: float, u: Pose, v: Pose, rect: Rect, t: float = CLEAR + EPS) -> bool:
    """Whether a ``2hw`` × ``2hh`` box carried from ``u`` to ``v`` overlaps ``rect`` by more than ``t``.

    The sweep meets ``rect`` shrunk by ``t`` exactly when the segment meets that box grown by the
    carried box's half sizes (a Minkowski sum), which a segment-box clip decides.
    """
    x0, y0, x1, y1 = rect[0] + t - hw, rect[1] + t - hh, rect[2] - t + hw, rect[3] - t + hh
    if x0 >= x1 or y0 >= y1:
        return False
    lo, hi = 0.0, 1.0
    for p, d, a, b in ((u[0], v[0] - u[0], x0, x1), (u[1], v[1] - u[1], y0, y1)):
        if abs(d) < 1e-15:
            if not a < p < b:
                return False
            continue
        ta, tb = (a - p) / d, (b - p) / d
        if ta > tb:
            ta, tb = tb, ta
        lo, hi = max(lo, ta), min(hi, tb)
        if lo >= hi:
            return False
    return True


def _segment_hits(others: list[Any], w: float, h: float, u: Pose, v: Pose) -> frozenset[str]:
    """Boxes overlapped (beyond the contact tolerance) by a ``w`` × ``h`` box swept from ``u`` to ``v``."""
    return frozenset(o.name for o in others if _sweep_hits_rect(w / 2, h / 2, u, v, o.rect))


_ROADMAPS: dict[tuple[int, float, float], tuple[FloorPlan, Roadmap]] = {}


def roadmap(plan: FloorPlan, w: float, h: float) -> Roadmap:
    """The roadmap of ``plan`` for ``w`` × ``h`` boxes (built once per plan and size)."""
    key = (id(plan), w, h)
    hit = _ROADMAPS.get(key)
    if hit is not None and hit[0] is plan:
        return hit[1]
    if len(_ROADMAPS) > 64:
        _ROADMAPS.clear()
    rm = Roadmap(plan, w, h)
    _ROADMAPS[key] = (plan, rm)
    return rm
