"""Draw random 2-D kitchen floor plans as a user would, prove each problem feasible, and run HPN on it.

Not collected by pytest (no ``test_`` prefix). Run from the worktree::

    PYTHONPATH=. python tests/kitchen_2d/fuzz_layouts.py --n 200 --seed 0

Each case draws a start state (odd floors, doorways 1.02-1.3x the box, little slack, boxes flush
against walls and each other, odd sinks and stoves), then a *witness*: Carry / RunWash / RunCook
commands made by hand-made logic (straight segments through door centres and around islands, with
axis-aligned elbows), executed in the kinematic world. The goal is read off the witness's end
state (In the region a box ended in, ObjLoc where it ended, Clean, Cooked, not-Overlaps a region
it left, ClearX of a region it emptied), so only problems whose witness executes are counted:
each is feasible by construction. HPN then runs (kinematic world, ``HPNConfig(max_seconds=30)``)
and the goal is checked on the final observed state. ``--malformed`` tries input a user might
get wrong and checks each gets a clear hpn.errors error quickly.

Only the public API is used: Area, FloorPlan, State, Thing, Carry, KinematicWorld, domain, the
placement and kitchen fluents, hpn, HPNConfig (and shapely to draw polygons).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import statistics
import sys
import time
import traceback
from dataclasses import dataclass
from multiprocessing import Pool
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry import box as sbox

from hpn import HPNConfig, HPNError, hpn
from hpn.fluents.base import Goal
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.geometry.plane import PLANE, Area
from hpn.operators.kitchen_2d import domain
from hpn.world.commands import RunCook, RunWash
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.state import Carry, FloorPlan, Thing, check_layout
from hpn.world.kitchen_2d.state import State as _State

TOL_IN = 1e-3 + 1e-9  # the pose tolerance In / ObjLoc are judged with


def State(*args: Any, **kw: Any) -> _State:
    """The fuzz draws carrier states (its witnesses are the carrier's carries); ``--robot arm`` converts."""
    kw.setdefault("arm", None)
    return _State(*args, **kw)


def r2(v: float) -> float:
    return round(float(v), 3)


# ---------------------------------------------------------------------------------------------
# The drawing: a family of layouts each, returning the start state, the witness's moves and hints.


@dataclass
class Case:
    family: str
    state: State
    #: The witness as moves: ("carry", name, target, waypoint-chains) | ("wash", name) | ("cook", name)
    moves: list[tuple]
    notes: str = ""


def _sizes(rng: np.random.Generator, n: int, lo: float = 0.3, hi: float = 0.6) -> list[tuple[float, float]]:
    # Even millimetres, so that half a size is exact and a box drawn flush against a wall is flush
    # (a 0.417 m box at y = 0.208 pokes 0.5 mm into the wall: see fuzz_cases.md, mechanism F).
    return [(r2(2 * round(rng.uniform(lo, hi) * 500) / 1000), r2(2 * round(rng.uniform(lo, hi) * 500) / 1000))
            for _ in range(n)]


def _scatter(rng: np.random.Generator, free: Any, sizes: list[tuple[float, float]], names: list[str],
             taken: list[Any], flush: float = 0.3) -> list[Thing] | None:
    """Drop boxes at random free places of ``free`` (some flush against its boundary)."""
    out = []
    x0, y0, x1, y1 = free.bounds
    for (w, h), n in zip(sizes, names):
        if x1 - x0 < w or y1 - y0 < h:
            return None
        for _ in range(400):
            x, y = r2(rng.uniform(x0 + w / 2, x1 - w / 2)), r2(rng.uniform(y0 + h / 2, y1 - h / 2))
            if rng.random() < flush:  # slide flush against the floor's bounding edges
                if rng.random() < 0.5:
                    x = r2(x0 + w / 2) if rng.random() < 0.5 else r2(x1 - w / 2)
                else:
                    y = r2(y0 + h / 2) if rng.random() < 0.5 else r2(y1 - h / 2)
            b = sbox(x - w / 2, y - h / 2, x + w / 2, y + h / 2)
            if free.covers(b) and not any(b.buffer(-0.002).intersects(t) for t in taken):
                taken.append(b)
                out.append(Thing(n, x, y, w, h))
                break
        else:
            return None
    return out


def _spots(geom: Any, w: float, h: float, taken: list[Any], step: float = 0.01) -> list[tuple[float, float]]:
    """Every centre on a ``step`` grid putting a w x h box inside ``geom`` and off ``taken``."""
    x0, y0, x1, y1 = geom.bounds
    xs = np.arange(math.ceil((x0 + w / 2) / step) * step, x1 - w / 2 + 1e-9, step)
    ys = np.arange(math.ceil((y0 + h / 2) / step) * step, y1 - h / 2 + 1e-9, step)
    if not len(xs) or not len(ys):
        return []
    gx, gy = np.meshgrid(xs, ys)
    gx, gy = gx.ravel(), gy.ravel()
    boxes = shapely.box(gx - w / 2, gy - h / 2, gx + w / 2, gy + h / 2)
    ok = shapely.covers(geom, boxes)
    for t in taken:
        ok &= ~shapely.intersects(t.buffer(-0.002), boxes)
    return [(r2(x), r2(y)) for x, y in zip(gx[ok], gy[ok])]


def _plan(floor: Any, obstacles: list[tuple[Any, str]], regions: list[tuple[Any, str]]) -> FloorPlan:
    return FloorPlan(Area(floor, "floor"), tuple(Area(g, n) for g, n in obstacles),
                     tuple(Area(g, n) for g, n in regions))


def _robot(plan: FloorPlan, rng: np.random.Generator) -> tuple[float, float]:
    free = plan.free()
    x0, y0, x1, y1 = free.bounds
    for _ in range(1000):
        p = (r2(rng.uniform(x0, x1)), r2(rng.uniform(y0, y1)))
        if free.covers(shapely.Point(p).buffer(0.13)):
            return p
    raise RuntimeError("no place for the robot")


def fam_doorway(rng: np.random.Generator) -> Case | None:
    """Two rooms, a wall with a doorway 1.02-1.3x the boxes; boxes go to a shelf in the far room."""
    W, H = r2(rng.uniform(4.5, 6.5)), r2(rng.uniform(3.0, 4.5))
    n = int(rng.integers(1, 4))
    sizes = _sizes(rng, n)
    hmax = max(h for _, h in sizes)
    f = rng.uniform(1.02, 1.3)
    door = r2(f * hmax)
    xw, t = r2(rng.uniform(1.8, W - 2.4)), r2(rng.uniform(0.05, 0.25))
    dc = r2(door / 2) if rng.random() < 0.2 else r2(rng.uniform(door / 2 + 0.05, H - door / 2 - 0.05))
    slant = rng.random() < 0.3
    walls = []
    lo, hi = dc - door / 2, dc + door / 2
    sk = r2(rng.uniform(0.1, 0.4)) if slant else 0.0  # a slanted wall: its top shifts right by sk
    if lo > 1e-6:
        walls.append((Polygon([(xw, 0), (xw + t, 0), (xw + t + sk * lo / H, lo), (xw + sk * lo / H, lo)]), "wall_lo"))
    if hi < H - 1e-6:
        walls.append((Polygon([(xw + sk * hi / H, hi), (xw + t + sk * hi / H, hi), (xw + t + sk, H), (xw + sk, H)]),
                      "wall_hi"))
    # The shelf against the right wall holds the boxes in a column, 1-10% slack.
    s = rng.uniform(0.01, 0.1)
    sw = r2(max(w for w, _ in sizes) * (1 + s))
    sh = r2(sum(h for _, h in sizes) * (1 + s))
    if sh > H - 0.1:
        return None
    sy = r2(rng.uniform(0, H - sh))
    shelf = sbox(W - sw, sy, W, sy + sh)
    if rng.random() < 0.3:  # an L-shaped shelf: an extra arm along the bottom
        shelf = shelf.union(sbox(W - sw - 0.6, sy, W, sy + min(0.3, sh)))
    plan = _plan(sbox(0, 0, W, H), walls, [(shelf, "shelf")])
    left = sbox(0, 0, xw, H)
    things = _scatter(rng, left, sizes, [f"b{i}" for i in range(n)], [])
    if things is None:
        return None
    state = State(plan, tuple(things), _robot(plan, rng))
    moves = []
    y = sy
    xd = xw + sk * dc / H
    for o in sorted(things, key=lambda o: -o.x):
        target = (r2(W - o.w / 2), r2(y + o.h / 2))
        y += o.h
        chain = [(r2(xd - o.w / 2 - 0.01), dc), (r2(xd + t + o.w / 2 + 0.01), dc)]
        moves.append(("carry", o.name, target, [chain]))
    return Case("doorway" + ("_slanted" if slant else ""), state, moves,
                f"door {door:g} ({f:.3f}x), wall x={xw:g}, slack {s:.3f}")


def fam_lroom(rng: np.random.Generator) -> Case | None:
    """An L- or U-shaped floor with narrow arms; a box goes from one arm's end to a region at another's."""
    o_w, o_h = _sizes(rng, 1)[0]
    big = max(o_w, o_h)
    a = r2(big * rng.uniform(1.05, 2.0))  # corridor widths
    b = r2(big * rng.uniform(1.05, 2.0))
    W, H = r2(rng.uniform(3.0, 5.0)), r2(rng.uniform(3.0, 4.5))
    u = rng.random() < 0.4
    floor = sbox(0, 0, W, a).union(sbox(0, 0, b, H))
    if u:
        floor = floor.union(sbox(W - b, 0, W, H))
    s = rng.uniform(0.01, 0.1)
    rw, rh = r2(o_w * (1 + s)), r2(o_h * (1 + s))
    if rw > b:
        return None
    rx = r2(rng.uniform(0, b - rw))
    region = sbox(rx, H - rh, rx + rw, H)
    if rng.random() < 0.3:  # a triangle region in the corner instead, twice as big
        region = Polygon([(0, H), (0, H - 2.2 * o_h), (min(b, 2.2 * o_w), H)])
    plan = _plan(floor, [], [(region, "corner")])
    start_x = r2(W - b / 2) if u else r2(W - o_w / 2)
    start_y = r2(H - o_h / 2) if u else r2(a / 2)
    if rng.random() < 0.5:
        start_y = r2(o_h / 2)  # flush against the bottom wall
    thing = Thing("box", start_x, start_y, o_w, o_h)
    others = []
    if rng.random() < 0.5:  # a second box standing in the corridor near the corner: clutter
        c_w, c_h = _sizes(rng, 1, 0.3, 0.5)[0]
        if b > c_w and c_h < a:
            others = [Thing("clutter", r2(b + c_w / 2 + 0.3), r2(c_h / 2), c_w, c_h)]
    state = State(plan, (thing, *others), _robot(plan, rng))
    spots = _spots(region, o_w, o_h, [])
    if not spots:
        return None
    target = spots[int(rng.integers(len(spots)))]
    chains = [[(r2(b / 2), r2(a / 2))], [(r2(W - b / 2), r2(a / 2)), (r2(b / 2), r2(a / 2))]]
    moves = []
    if others:  # the witness first puts the clutter at the far end of the bottom corridor
        c = others[0]
        moves.append(("carry", c.name, (r2((W - b - c.w / 2 - 0.02) if u else (W - c.w / 2)), r2(c.h / 2)), []))
    moves.append(("carry", "box", target, chains))
    return Case("u_room" if u else "l_room", state, moves, f"arms {a:g}/{b:g} for a {o_w:g}x{o_h:g} box")


def _nonconvex_island(rng: np.random.Generator, cx: float, cy: float, size: float) -> Any:
    kind = rng.integers(4)
    s = size
    if kind == 0:  # L
        return sbox(cx - s, cy - s, cx + s, cy - s / 3).union(sbox(cx - s, cy - s, cx - s / 3, cy + s))
    if kind == 1:  # U
        return (sbox(cx - s, cy - s, cx + s, cy - s / 2).union(sbox(cx - s, cy - s, cx - s / 2, cy + s))
                .union(sbox(cx + s / 2, cy - s, cx + s, cy + s)))
    if kind == 2:  # triangle (slanted walls)
        return Polygon([(cx - s, cy - s), (cx + s, cy - s), (cx, cy + s)])
    return Polygon([(cx - s, cy), (cx, cy - s * 0.7), (cx + s, cy), (cx + s * 0.3, cy + s), (cx - s * 0.4, cy + s * 0.8)])


def fam_island(rng: np.random.Generator) -> Case | None:
    """A room with a non-convex island (obstacle or a hole in the floor); boxes cross to a table."""
    W, H = r2(rng.uniform(4.0, 6.0)), r2(rng.uniform(3.0, 4.5))
    cx, cy, size = r2(W / 2), r2(H / 2), r2(rng.uniform(0.5, min(1.0, H / 2 - 0.8)))
    island = _nonconvex_island(rng, cx, cy, size)
    hole = rng.random() < 0.4
    floor = sbox(0, 0, W, H)
    obstacles = []
    if hole:
        floor = floor.difference(island)
    else:
        obstacles = [(island, "island")]
    n = int(rng.integers(1, 4))
    sizes = _sizes(rng, n, 0.3, 0.5)
    s = rng.uniform(0.01, 0.1)
    tw = r2(sum(w for w, _ in sizes) * (1 + s))
    th = r2(max(h for _, h in sizes) * (1 + s))
    if tw > W / 2 - 0.1:
        return None
    table = sbox(W - tw, 0, W, th) if rng.random() < 0.5 else sbox(W - tw, H - th, W, H)
    plan = _plan(floor, obstacles, [(table, "table")])
    things = _scatter(rng, sbox(0, 0, cx - size - 0.05, H), sizes, [f"b{i}" for i in range(n)], [])
    if things is None:
        return None
    clutter = []
    if rng.random() < 0.4:  # a box on the far side the goal never mentions
        c = _scatter(rng, sbox(cx + size + 0.05, th + 0.05, W - tw - 0.05, H - th - 0.05), _sizes(rng, 1, 0.3, 0.45),
                     ["clutter"], [sbox(*t.rect) for t in things])
        clutter = c or []
    state = State(plan, tuple(things + clutter), _robot(plan, rng))
    ib = island.bounds
    corners = [(ib[0] - 0.35, ib[1] - 0.35), (ib[2] + 0.35, ib[1] - 0.35), (ib[0] - 0.35, ib[3] + 0.35),
               (ib[2] + 0.35, ib[3] + 0.35)]
    corners = [(r2(x), r2(y)) for x, y in corners]
    chains = [[corners[0], corners[1]], [corners[2], corners[3]], [corners[0]], [corners[2]], [corners[1]], [corners[3]]]
    moves = []
    x = W
    tb = table.bounds
    for o in sorted(things, key=lambda o: o.y):
        target = (r2(x - o.w / 2), r2(tb[1] + o.h / 2) if tb[1] == 0 else r2(tb[3] - o.h / 2))
        x -= o.w
        moves.append(("carry", o.name, target, chains))
    return Case("island_hole" if hole else "island", state, moves, f"island size {size:g}, table slack {s:.3f}")


def fam_alcove(rng: np.random.Generator) -> Case | None:
    """A closet / alcove in the top wall, its region 1-10% larger than the boxes; put in or take out."""
    W, H = r2(rng.uniform(4.0, 6.0)), r2(rng.uniform(3.0, 4.0))
    n = int(rng.integers(1, 4))
    sizes = _sizes(rng, n)
    s = rng.uniform(0.01, 0.1)
    column = rng.random() < 0.5  # a closet: boxes one behind another; else an alcove: side by side
    if column:
        aw, ad = r2(max(w for w, _ in sizes) * (1 + s)), r2(sum(h for _, h in sizes) * (1 + s))
    else:
        aw, ad = r2(sum(w for w, _ in sizes) * (1 + s)), r2(max(h for _, h in sizes) * (1 + s))
    if aw > W - 1.0:
        return None
    ax = r2(rng.uniform(0.3, W - aw - 0.3))
    floor = sbox(0, 0, W, H).union(sbox(ax, H, ax + aw, H + ad))  # the alcove sticks out of the room
    alcove = sbox(ax, H, ax + aw, H + ad)
    table = sbox(0, 0, r2(sum(w for w, _ in sizes) * 1.3), r2(max(h for _, h in sizes) * 1.3))
    plan = _plan(floor, [], [(alcove, "closet"), (table, "table")])
    out = rng.random() < 0.5
    packed, x, y = [], ax, H + ad
    for i, (w, h) in enumerate(sizes):  # packed from the back, flush against the walls and each other
        if column:
            packed.append(Thing(f"b{i}", r2(ax + w / 2), r2(y - h / 2), w, h))
            y -= h
        else:
            packed.append(Thing(f"b{i}", r2(x + w / 2), r2(H + ad - h / 2), w, h))
            x += w
    moves = []
    if out:
        state = State(plan, tuple(packed), _robot(plan, rng))
        tx = 0.0
        for o in sorted(packed, key=lambda o: o.y):  # the front one first
            target = (r2(tx + o.w / 2), r2(o.h / 2))
            tx += o.w
            moves.append(("carry", o.name, target, [[(o.x, r2(H - o.h / 2 - 0.05)), (r2(target[0]), r2(H - o.h / 2 - 0.05))]]))
    else:
        things = _scatter(rng, sbox(0, 0, W, H), sizes, [f"b{i}" for i in range(n)], [])
        if things is None:
            return None
        state = State(plan, tuple(things), _robot(plan, rng))
        for o, p in zip(things, packed):  # the back one first
            moves.append(("carry", o.name, p.pose, [[(p.x, r2(H - o.h / 2 - 0.05))]]))
    return Case(("closet" if column else "alcove") + ("_out" if out else "_in"), state, moves,
                f"{aw:g} x {ad:g} for {n} boxes, slack {s:.3f}")


def fam_touching(rng: np.random.Generator) -> Case | None:
    """Boxes of one size flush in a corner of a table, against walls and each other; they trade places."""
    W, H = r2(rng.uniform(3.5, 5.5)), r2(rng.uniform(3.0, 4.5))
    w, h = _sizes(rng, 1, 0.35, 0.55)[0]
    n = int(rng.integers(2, 4))
    table = sbox(0, 0, r2(n * w * rng.uniform(1.01, 1.1)), r2(h * rng.uniform(1.01, 1.1)))
    obst = []
    if rng.random() < 0.5:  # fixed furniture flush against the table's right end
        tb = table.bounds
        obst = [(sbox(tb[2], 0, tb[2] + 0.3, r2(tb[3] + 0.2)), "cupboard")]
    plan = _plan(sbox(0, 0, W, H), obst, [(table, "table")])
    things = [Thing(f"b{i}", r2(w / 2 + i * w), r2(h / 2), w, h) for i in range(n)]
    state = State(plan, tuple(things), _robot(plan, rng))
    # Rotate the places: b0 -> b1's place, ..., last -> b0's; the witness parks the last one first.
    park = (r2(W - w / 2 - 0.3), r2(H - h / 2 - 0.3))

    def up(p: tuple[float, float]) -> tuple[float, float]:
        return (p[0], r2(p[1] + h + 0.1))

    moves = [("carry", things[-1].name, park, [[up(things[-1].pose)]])]
    for i in range(n - 2, -1, -1):
        nxt = things[i + 1].pose
        moves.append(("carry", things[i].name, nxt, [[up(things[i].pose), up(nxt)]]))
    moves.append(("carry", things[-1].name, things[0].pose, [[up(things[0].pose)]]))
    return Case("touching_rotate", state, moves, f"{n} boxes {w:g}x{h:g}")


def _odd_region(rng: np.random.Generator, cx: float, cy: float, w: float, h: float) -> Any:
    """A sink / stove of an odd shape with room for a w x h box (1-30% slack)."""
    k = rng.integers(4)
    s = rng.uniform(1.01, 1.3)
    W, H = w * s, h * s
    if k == 0:  # triangle, the box in its right-angle corner
        return Polygon([(cx - W / 2, cy - H / 2), (cx - W / 2 + 2.05 * W, cy - H / 2), (cx - W / 2, cy - H / 2 + 2.05 * H)])
    if k == 1:  # L
        return sbox(cx - W / 2, cy - H / 2, cx + W / 2, cy + H / 2).union(sbox(cx - W / 2, cy - H / 2, cx + W, cy))
    if k == 2:  # a diamond big enough
        d = (W + H) * 0.52 * s
        return Polygon([(cx - d, cy), (cx, cy - d), (cx + d, cy), (cx, cy + d)])
    return Polygon([(cx - W / 2, cy - H / 2), (cx + W / 2, cy - H / 2), (cx + W / 2 + 0.2, cy + H / 2),
                    (cx - W / 2, cy + H / 2)])  # a trapezoid with a slanted side


def fam_kitchen(rng: np.random.Generator) -> Case | None:
    """Odd-shaped sink and stove; boxes must be washed (and cooked), maybe put back; clutter in the sink."""
    W, H = r2(rng.uniform(4.5, 6.5)), r2(rng.uniform(3.5, 4.5))
    n = int(rng.integers(1, 3))
    sizes = _sizes(rng, n, 0.3, 0.5)
    bw, bh = max(w for w, _ in sizes), max(h for _, h in sizes)
    sink = _odd_region(rng, r2(W * 0.4), r2(H - bh), bw, bh)
    stove = _odd_region(rng, r2(W * 0.75), r2(H - bh), bw, bh)
    if not sbox(0, 0, W, H).covers(sink) or not sbox(0, 0, W, H).covers(stove) or sink.intersects(stove):
        return None
    s = rng.uniform(0.01, 0.1)
    pantry = sbox(0, 0, r2(bw * (1 + s)), r2(sum(h for _, h in sizes) * (1 + s)))
    plan = _plan(sbox(0, 0, W, H), [], [(sink, "sink"), (stove, "stove"), (pantry, "pantry")])
    things, y = [], 0.0
    for i, (w, h) in enumerate(sizes):  # packed in the pantry, flush against the walls
        things.append(Thing(f"b{i}", r2(w / 2), r2(y + h / 2), w, h))
        y += h
    taken = [sbox(*t.rect) for t in things]
    moves = []
    if rng.random() < 0.5:  # clutter in the sink, moved away first
        c = _scatter(rng, sink, _sizes(rng, 1, 0.3, 0.4), ["clutter"], taken, flush=0.0)
        if c:
            things += c
            moves.append(("carry", "clutter", (r2(W - c[0].w / 2), r2(c[0].h / 2)), []))
    state = State(plan, tuple(things), _robot(plan, rng))
    cook = rng.random() < 0.5
    for o in sorted((t for t in things if t.name != "clutter"), key=lambda o: -o.y):
        sp = _spots(sink, o.w, o.h, [])
        if not sp:
            return None
        mid = (r2(o.w / 2 + 0.6), o.y)
        p = sp[len(sp) // 2]
        moves.append(("carry", o.name, p, [[mid]]))
        moves.append(("wash", o.name))
        if cook:
            sp2 = _spots(stove, o.w, o.h, [])
            if not sp2:
                return None
            moves.append(("carry", o.name, sp2[len(sp2) // 2], [[]]))
            moves.append(("cook", o.name))
        moves.append(("carry", o.name, o.pose, [[mid]]))
    return Case("kitchen_cook" if cook else "kitchen_wash", state, moves, f"{n} boxes, pantry slack {s:.3f}")


FAMILIES = [fam_doorway, fam_lroom, fam_island, fam_alcove, fam_touching, fam_kitchen]


# ---------------------------------------------------------------------------------------------
# The witness: each move's path tried straight, through its chains, with axis-aligned elbows.


def _candidate_paths(p: tuple, q: tuple, chains: list[list[tuple]]) -> list[list[tuple]]:
    out = [[p, q], [p, (p[0], q[1]), q], [p, (q[0], p[1]), q]]
    for ch in chains:
        for c in (ch, ch[::-1]):
            if not c:
                continue
            f, l = c[0], c[-1]
            for pre in ([], [(p[0], f[1])], [(f[0], p[1])]):
                for post in ([], [(l[0], q[1])], [(q[0], l[1])]):
                    out.append([p, *pre, *c, *post, q])
    seen, uniq = set(), []
    for path in out:
        path = [path[0]] + [b for a, b in itertools.pairwise(path) if a != b]
        k = tuple(path)
        if len(path) >= 2 and k not in seen:
            seen.add(k)
            uniq.append(path)
    return uniq


def run_witness(case: Case) -> tuple[list[Any], State] | None:
    """Execute the witness in a kinematic world; the commands and end state, or None if it fails."""
    world = KinematicWorld(case.state)
    cmds = []
    for mv in case.moves:
        s = world.observe()
        if mv[0] == "carry":
            _, name, target, chains = mv
            for path in _candidate_paths(s[name].pose, target, chains):
                if KinematicWorld(s).execute(Carry(name, tuple(path))).ok:
                    cmd = Carry(name, tuple(path))
                    break
            else:
                return None
        else:
            cmd = RunWash(mv[1]) if mv[0] == "wash" else RunCook(mv[1])
        if not world.execute(cmd).ok:
            return None
        cmds.append(cmd)
    return cmds, world.observe()


def make_goal(rng: np.random.Generator, start: State, end: State) -> Goal | None:
    """A goal true in the witness's end state and false at the start, mixing every fluent kind."""
    fl = []
    regions = start.plan.regions
    for o in end.objects:
        s0 = start[o.name]
        moved = PLANE.pose_gap(o.pose, s0.pose) > 0.01
        inside = [r for r in regions if PLANE.inside(r, o.rect, TOL_IN)]
        if o.cooked and not s0.cooked:
            fl.append(Cooked(o.obj))
        elif o.clean and not s0.clean:
            fl.append(Clean(o.obj))
        if moved:
            roll = rng.random()
            if inside and roll < 0.55:
                fl.append(In(o.obj, inside[int(rng.integers(len(inside)))]))
            elif roll < 0.85:
                fl.append(ObjLoc(o.obj, o.pose))
            else:
                left = [r for r in regions if PLANE.overlaps(r, s0.rect, 0.01) and not PLANE.overlaps(r, o.rect, 0.0)]
                if left:
                    fl.append(Overlaps(o.obj, left[0], False))
                elif inside:
                    fl.append(In(o.obj, inside[0]))
        elif o.name != "clutter" and rng.random() < 0.2:
            fl.append(ObjLoc(o.obj, o.pose))  # stays where it is (it may have to move and come back)
    for r in regions:
        had = [o.name for o in start.objects if PLANE.overlaps(r, o.rect, 0.01)]
        has = [o.name for o in end.objects if PLANE.overlaps(r, o.rect, 0.004 + 1e-9)]
        if had and not has and rng.random() < 0.5:
            fl.append(ClearX(r, frozenset()))
    if not fl:
        return None
    goal = Goal.of(*fl)
    if goal.holds(start) or not goal.holds(end):
        return None
    return goal


# ---------------------------------------------------------------------------------------------
# One case end to end.


def build(seed: int, i: int) -> tuple[Case, list[Any], Goal] | tuple[str, str]:
    rng = np.random.default_rng([seed, i])
    fam = FAMILIES[i % len(FAMILIES)]
    for attempt in range(30):
        try:
            case = fam(rng)
        except HPNError as e:  # a layout the library refuses: the drawing's fault unless malformed-checked
            return ("refused_layout", f"{fam.__name__}: {type(e).__name__}: {e}")
        if case is None:
            continue
        w = run_witness(case)
        if w is None:
            continue
        cmds, end = w
        goal = make_goal(rng, case.state, end)
        if goal is None:
            continue
        return case, cmds, goal
    return ("no_witness", fam.__name__)


def as_arm(state: State) -> State:
    """The same start for the arm robot (its base moved to a free spot if it stands on a box); the witness
    proves the carrier's problem feasible, not the arm's: an arm case unsolved needs a look."""
    from dataclasses import replace

    from hpn.geometry.plane import PLANE
    from hpn.world.kitchen_2d.arm import ARM

    on_box = any(PLANE.footprints_overlap(ARM.parts(state.robot)[0], o.rect, -0.02) for o in state.objects)
    if on_box:
        return _State(state.plan, state.objects, None, arm=ARM)
    try:
        s = replace(state, arm=ARM)
        check_layout(s)
        return s
    except HPNError:  # the base in a wall, or on a box within the margin: a free spot instead
        return _State(state.plan, state.objects, None, arm=ARM)


def run_case(args: tuple[int, int, float, str]) -> dict[str, Any]:
    seed, i, budget, robot = args
    b = build(seed, i)
    if isinstance(b[0], str):
        return {"i": i, "kind": b[0], "detail": b[1]}
    case, cmds, goal = b
    if robot == "arm":
        try:
            case = Case(case.family, as_arm(case.state), case.moves, case.notes)
        except HPNError as e:
            return {"i": i, "kind": "skipped", "detail": f"no room for the arm's base: {e}"}
    rec: dict[str, Any] = {"i": i, "family": case.family, "notes": case.notes, "witness": len(cmds),
                           "goal": repr(goal), "state": repr(case.state)}
    t0 = time.perf_counter()
    try:
        r = hpn(KinematicWorld(case.state), goal, domain(case.state), HPNConfig(max_seconds=budget))
    except HPNError as e:
        rec.update(kind="error", detail=f"{type(e).__name__}: {e}")
    except Exception as e:
        rec.update(kind="crash", detail=f"{type(e).__name__}: {e}", tb=traceback.format_exc()[-1500:])
    else:
        ok = goal.holds(r.state)
        rec.update(steps=r.primitive_steps, plan_calls=r.plan_calls)
        if r.solved and ok:
            rec["kind"] = "solved"
        elif r.solved:
            rec.update(kind="false_success", detail=f"unachieved: {[f for f in goal if not f.holds(r.state)]}")
        else:
            rec.update(kind="unsolved", detail=r.failure[:400], unachieved=repr(r.unachieved)[:300])
    rec["seconds"] = round(time.perf_counter() - t0, 2)
    return rec


HEADER = [
    "import shapely",
    "from hpn import HPNConfig, hpn",
    "from hpn.fluents.base import Goal",
    "from hpn.fluents.kitchen import Clean, Cooked",
    "from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps",
    "from hpn.geometry.plane import Area",
    "from hpn.operators.kitchen_2d import domain",
    "from hpn.world.commands import RunCook, RunWash",
    "from hpn.world.kitchen_2d.kinematic import KinematicWorld",
    "from hpn.world.kitchen_2d.state import Carry, FloorPlan, State, Thing",
]


def case_code(seed: int, i: int, header: bool = True) -> str:
    """Python code (public API only) building case ``i``'s start state, witness and goal, and running HPN."""
    b = build(seed, i)
    if isinstance(b[0], str):
        return f"# case {i}: {b[0]} ({b[1]})"
    case, cmds, goal = b
    s = case.state

    def area(a: Area) -> str:
        if a.is_box:
            return f"Area.rect({', '.join(f'{v:g}' for v in a.bounds)}, {a.name!r})"
        return f"Area(shapely.from_wkt({shapely.to_wkt(a.geom, rounding_precision=6)!r}), {a.name!r})"

    def fluent(f: Any) -> str:
        if isinstance(f, ObjLoc):
            return f"ObjLoc(s[{f.obj.name!r}].obj, ({f.loc[0]:g}, {f.loc[1]:g}))"
        if isinstance(f, In):
            return f"In(s[{f.obj.name!r}].obj, s.region({f.region.name!r}))"
        if isinstance(f, Overlaps):
            return f"Overlaps(s[{f.obj.name!r}].obj, s.region({f.span.name!r}), False)"
        if isinstance(f, ClearX):
            return f"ClearX(s.region({f.span.name!r}), frozenset({sorted(f.excluded)!r}))"
        return f"{type(f).__name__}(s[{f.obj.name!r}].obj)"

    def cmd(c: Any) -> str:
        if isinstance(c, Carry):
            return f"Carry({c.obj!r}, {tuple((float(x), float(y)) for x, y in c.path)!r})"
        return f"{type(c).__name__}({c.obj!r})"

    lines = [
        f"# case {i} (seed {seed}): {case.family}, {case.notes}",
        *(HEADER if header else []),
    ]
    lines += [
        f"plan = FloorPlan({area(s.plan.floor)},",
        f"                 ({''.join(area(a) + ', ' for a in s.plan.obstacles)}),",
        f"                 ({''.join(area(a) + ', ' for a in s.plan.regions)}))",
        "s = State(plan, (" + "".join(f"Thing({o.name!r}, {o.x:g}, {o.y:g}, {o.w:g}, {o.h:g}), " for o in s.objects)
        + f"), {s.robot!r}, arm=None)  # the carrier: the witness is its carries",
        "w = KinematicWorld(s)  # the witness",
        *(f"assert w.execute({cmd(c)}).ok" for c in cmds),
        "goal = Goal.of(" + ", ".join(fluent(f) for f in goal) + ")",
        "assert goal.holds(w.observe()) and not goal.holds(s)",
        "r = hpn(KinematicWorld(s), goal, domain(s), HPNConfig(max_seconds=30))",
        "print(r.solved, goal.holds(r.state), r.primitive_steps, r.failure[:300])",
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Malformed input a user might write.


def malformed() -> list[dict[str, Any]]:
    room = sbox(0, 0, 4, 3)
    ok_region = Area.rect(3.0, 2.0, 3.9, 2.9, "sink")
    a = Thing("a", 1.0, 1.0, 0.4, 0.4)

    def world_and_goal(plan: FloorPlan, things: tuple, goal_of: Any) -> Any:
        s = State(plan, things, (0.5, 2.5))
        return hpn(KinematicWorld(s), goal_of(s), domain(s), HPNConfig(max_seconds=30))

    def bowtie() -> Any:
        return FloorPlan(Area(room, "floor"), (), (Area(Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]), "bow"),))

    def outside() -> Any:
        plan = FloorPlan(Area(room, "floor"), (), (Area.rect(3.5, 2.5, 5.0, 3.5, "shelf"),))
        return world_and_goal(plan, (a,), lambda s: Goal.of(In(a.obj, s.region("shelf"))))

    def outside_plan_only() -> Any:
        plan = FloorPlan(Area(room, "floor"), (), (Area.rect(5.0, 5.0, 6.0, 6.0, "shelf"),))
        s = State(plan, (a,), (0.5, 2.5))
        return domain(s)

    def too_big() -> Any:
        big = Thing("big", 2.0, 1.5, 1.2, 1.2)
        plan = FloorPlan(Area(room, "floor"), (), (ok_region,))
        return world_and_goal(plan, (big,), lambda s: Goal.of(In(big.obj, ok_region)))

    def zero_door() -> Any:  # a wall split in two pieces that touch: the doorway has no width
        walls = (Area.rect(2.0, 0.0, 2.1, 1.5, "wall_lo"), Area.rect(2.0, 1.5, 2.1, 3.0, "wall_hi"))
        plan = FloorPlan(Area(room, "floor"), walls, (ok_region,))
        return world_and_goal(plan, (a,), lambda s: Goal.of(In(a.obj, ok_region)))

    def zero_door_rect() -> Any:
        return Area.rect(2.0, 1.4, 2.1, 1.4, "door")

    def narrow_door() -> Any:  # a doorway narrower than the box
        walls = (Area.rect(2.0, 0.0, 2.1, 1.3, "wall_lo"), Area.rect(2.0, 1.6, 2.1, 3.0, "wall_hi"))
        plan = FloorPlan(Area(room, "floor"), walls, (ok_region,))
        return world_and_goal(plan, (a,), lambda s: Goal.of(In(a.obj, ok_region)))

    def cannot_fit() -> Any:
        plan = FloorPlan(Area(room, "floor"), (), (Area.rect(3.0, 2.0, 3.35, 2.9, "slot"),))
        return world_and_goal(plan, (a,), lambda s: Goal.of(In(a.obj, s.region("slot"))))

    def region_under_wall() -> Any:  # the region is on the floor but fixed furniture covers it
        plan = FloorPlan(Area(room, "floor"), (Area.rect(2.9, 1.9, 4.0, 3.0, "cupboard"),), (ok_region,))
        return world_and_goal(plan, (a,), lambda s: Goal.of(In(a.obj, ok_region)))

    def objloc_in_wall() -> Any:
        plan = FloorPlan(Area(room, "floor"), (Area.rect(2.0, 0.0, 2.1, 3.0, "wall"),), (ok_region,))
        return world_and_goal(plan, (a,), lambda s: Goal.of(ObjLoc(a.obj, (2.05, 1.0))))

    def objloc_off_floor() -> Any:
        plan = FloorPlan(Area(room, "floor"), (), (ok_region,))
        return world_and_goal(plan, (a,), lambda s: Goal.of(ObjLoc(a.obj, (9.0, 9.0))))

    def two_in_one_slot() -> Any:
        b = Thing("b", 2.0, 1.0, 0.4, 0.4)
        plan = FloorPlan(Area(room, "floor"), (), (Area.rect(3.0, 2.0, 3.5, 2.5, "slot"),))
        return world_and_goal(plan, (a, b), lambda s: Goal.of(In(a.obj, s.region("slot")), In(b.obj, s.region("slot"))))

    def box_in_wall() -> Any:
        plan = FloorPlan(Area(room, "floor"), (Area.rect(0.9, 0.0, 1.1, 3.0, "wall"),), (ok_region,))
        return KinematicWorld(State(plan, (a,), (0.5, 2.5)))

    def overlapping_boxes_in_hpn() -> Any:  # plan() / hpn() given a state the world would refuse
        b = Thing("b", 1.1, 1.0, 0.4, 0.4)
        plan = FloorPlan(Area(room, "floor"), (), (ok_region,))
        s = State(plan, (a, b), (0.5, 2.5))
        from hpn import FunctionWorld  # noqa: F401 - only to make sure the public API has it
        return hpn(_Passive(s), Goal.of(In(a.obj, ok_region)), domain(s), HPNConfig(max_seconds=30))

    def island_separates() -> Any:  # the floor is two pieces: the region is unreachable
        floor = sbox(0, 0, 2, 3).union(sbox(2.5, 0, 4, 3))
        plan = FloorPlan(Area(floor, "floor"), (), (ok_region,))
        return world_and_goal(plan, (a,), lambda s: Goal.of(In(a.obj, ok_region)))

    def wash_no_sink() -> Any:
        plan = FloorPlan(Area(room, "floor"), (), (Area.rect(3.0, 2.0, 3.9, 2.9, "table"),))
        return world_and_goal(plan, (a,), lambda s: Goal.of(Clean(a.obj)))

    tries = [("self-intersecting region polygon", bowtie), ("region partly outside the floor", outside),
             ("region wholly outside the floor (domain only)", outside_plan_only),
             ("box bigger than every region", too_big), ("zero-width doorway (touching walls)", zero_door),
             ("zero-width doorway as a rect", zero_door_rect), ("doorway narrower than the box", narrow_door),
             ("In(box, region) the box cannot fit", cannot_fit), ("region covered by furniture", region_under_wall),
             ("ObjLoc inside a wall", objloc_in_wall), ("ObjLoc off the floor", objloc_off_floor),
             ("two boxes In a one-box slot", two_in_one_slot), ("box inside a wall", box_in_wall),
             ("overlapping boxes given to hpn()", overlapping_boxes_in_hpn),
             ("floor in two pieces, region in the other", island_separates), ("Clean without a sink", wash_no_sink)]
    out = []
    for what, make in tries:
        t0 = time.perf_counter()
        try:
            r = make()
        except HPNError as e:
            res = {"kind": "error", "detail": f"{type(e).__name__}: {e}"}
        except Exception as e:
            res = {"kind": "crash", "detail": f"{type(e).__name__}: {e}"}
        else:
            if hasattr(r, "solved"):
                res = {"kind": "solved" if r.solved else "unsolved", "detail": r.failure[:300],
                       "steps": r.primitive_steps}
            else:
                res = {"kind": "accepted", "detail": repr(r)[:120]}
        res.update(what=what, seconds=round(time.perf_counter() - t0, 2))
        out.append(res)
    return out


class _Passive:
    """A world that reports ``state`` and accepts nothing: to see what hpn() does with a bad state."""

    def __init__(self, state: State) -> None:
        self.state = state

    def observe(self) -> State:
        return self.state

    def execute(self, command: Any) -> Any:
        from hpn.world.commands import Outcome
        return Outcome(False, "refused", "passive world")


# ---------------------------------------------------------------------------------------------


def summary(recs: list[dict[str, Any]]) -> dict[str, Any]:
    feas = [r for r in recs if r["kind"] in ("solved", "unsolved", "error", "crash", "false_success")]
    solved = [r for r in feas if r["kind"] == "solved"]
    ratios = sorted(r["steps"] / r["witness"] for r in solved)
    by_fam: dict[str, list[int]] = {}
    for r in feas:
        c = by_fam.setdefault(r["family"], [0, 0])
        c[0] += 1
        c[1] += r["kind"] == "solved"
    return {
        "drawn": len(recs), "feasible": len(feas), "solved": len(solved),
        "unsolved": sum(r["kind"] == "unsolved" for r in feas), "errors": sum(r["kind"] == "error" for r in feas),
        "crashes": sum(r["kind"] == "crash" for r in feas),
        "false_successes": sum(r["kind"] == "false_success" for r in feas),
        "no_witness": sum(r["kind"] == "no_witness" for r in recs),
        "refused_layouts": sum(r["kind"] == "refused_layout" for r in recs),
        "median_ratio": round(statistics.median(ratios), 2) if ratios else None,
        "worst_ratio": round(ratios[-1], 2) if ratios else None,
        "worst_seconds": max((r["seconds"] for r in feas), default=None),
        "by_family (feasible, solved)": by_fam,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--budget", type=float, default=30.0, help="HPNConfig.max_seconds")
    ap.add_argument("--robot", choices=("carrier", "arm"), default="carrier",
                    help="the robot HPN runs with (the witness is the carrier's: an arm case unsolved may be "
                         "infeasible for the arm; look at it)")
    ap.add_argument("--only", type=int, nargs="*", help="run only these case numbers")
    ap.add_argument("--json", help="write every record here")
    ap.add_argument("--malformed", action="store_true", help="also try malformed input")
    ap.add_argument("--code", type=int, nargs="+", help="print the code reproducing these cases and stop")
    a = ap.parse_args()
    if a.code is not None:
        for k, i in enumerate(a.code):
            print(case_code(a.seed, i, header=k == 0), end="\n\n")
        return
    idx = a.only if a.only else list(range(a.n))
    jobs = [(a.seed, i, a.budget, a.robot) for i in idx]
    recs = []
    with Pool(a.jobs) as pool:
        for rec in pool.imap(run_case, jobs):
            recs.append(rec)
            line = {k: rec.get(k) for k in ("i", "family", "kind", "witness", "steps", "seconds")}
            print(json.dumps(line), "|", rec.get("detail", "")[:200], flush=True)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(recs, fh, indent=1, default=str)
    print(json.dumps(summary(recs), indent=1))
    if a.malformed:
        for m in malformed():
            print(json.dumps(m))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
