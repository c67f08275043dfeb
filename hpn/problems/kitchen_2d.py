"""Named, parametric, seeded problems in the 2-D kitchen (a floor plan seen from above).

The kitchen: a pantry of shelves along the left wall (storage), a counter
along the top wall with the sink and the stove in it, a table at the bottom
right, a fixed island in the middle (an obstacle), and open floor between
them. The robot is a low base that carries one box at a time (see
:mod:`hpn.world.kitchen_2d.state`). The kitchen grows to the right with the number
of objects.

The ICRA 2011 problems are defined from the paper's descriptions; the paper
does not publish its layouts, so these are ours (the README says where they
differ). The paper's table figures are in :data:`PAPER`.

==============  ==============================================================
name            what it asks
==============  ==============================================================
swap            two boxes on the table exchange places (each ends exactly
                where the other was): one must be put aside
wash            box ``a`` at the back of the pantry must end clean in the
                pantry; boxes in front of, above and below it and one in the
                sink are in the way
wash_all        every box in the pantry must be washed and put back in it
clean_house     every dish scattered around the kitchen (table, counter,
                floor) must be washed; where it ends does not matter
clean_and_tidy  every dish washed and put away in the pantry, and the table
                left clear
cook            ``cook(n, k)``: k of n boxes are in the pantry and must be
                cooked (washed first) and put back; the rest is clutter on the
                stove, in the sink and across the floor
mirror          ``mirror(n)``: n boxes in a row on the counter must end in the
                reverse order (on a line this needs passing; here boxes go round)
pass            a box must pass its neighbour on the counter to reach the stove,
                be cooked, and come back to where it was
==============  ==============================================================
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np

from hpn import problems
from hpn.domain import Domain
from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc
from hpn.geometry.plane import Area, Box
from hpn.numbers import snap
from hpn.operators.kitchen_2d import domain as kitchen_2d_domain
from hpn.problems import check_count, check_seed
from hpn.problems.kitchen_2d_bound import lower_bound
from hpn.world.kitchen_2d.arm import ARM
from hpn.world.kitchen_2d.state import FloorPlan, State, Thing, check_layout

__all__ = ["Problem", "PROBLEMS", "SIZED", "make", "names", "PAPER", "kitchen_plan", "describe", "lower_bound"]

#: The ICRA 2011 paper's figures per problem: (plans, longest plan, primitive steps). Its
#: primitives are separate move, pick and place actions, as the arm robot's (the carrier's carry a box in one).
PAPER: dict[str, tuple[int, int, int]] = {
    "swap": (22, 4, 8),
    "wash": (14, 4, 13),
    "wash_all": (26, 6, 22),
    "clean_house": (89, 4, 36),
    "clean_and_tidy": (169, 7, 65),
}


@dataclass(frozen=True)
class Problem(problems.Problem):
    """A 2-D kitchen problem: a name, the initial :class:`~hpn.world.kitchen_2d.state.State` and the goal."""

    state: State
    #: Boxes the kinematic world hides from the robot's sensors until it bumps into one
    #: (:attr:`hpn.world.kitchen_2d.kinematic.KinematicWorld.hidden`); pass them to the world.
    hidden: tuple[str, ...] = ()
    kitchen: ClassVar[str] = "kitchen_2d"

    def domain(self) -> Domain:
        """Return the 2-D kitchen domain for this problem's floor plan."""
        return kitchen_2d_domain(self.state)

    def obj(self, name: str) -> Box:
        """Return the :class:`~hpn.geometry.plane.Box` called ``name`` (InvalidProblem if unknown)."""
        box: Box = super().obj(name)
        return box


def kitchen_plan(width: float = 7.0, height: float = 4.5, pantry_cols: int = 2) -> FloorPlan:
    """The kitchen's floor plan, ``width`` × ``height`` m, the pantry ``pantry_cols`` boxes deep."""
    w, h = width, height
    pantry_x1 = 0.05 + 0.6 * pantry_cols
    mid = max(w / 2, pantry_x1 + 2.4)
    return FloorPlan(
        floor=Area.rect(0.0, 0.0, w, h, "floor"),
        obstacles=(Area.rect(mid - 0.5, 1.7, mid + 0.5, 2.4, "island"),),
        regions=(
            Area.rect(0.05, 0.3, pantry_x1, h - 0.3, "pantry"),
            Area.rect(pantry_x1 + 0.6, h - 0.7, mid - 0.75, h - 0.05, "counter"),
            Area.rect(mid - 0.7, h - 0.7, mid - 0.05, h - 0.05, "sink"),
            Area.rect(mid + 0.05, h - 0.7, mid + 0.7, h - 0.05, "stove"),
            Area.rect(mid + 0.75, h - 0.7, w - 0.05, h - 0.05, "counter_right"),
            Area.rect(w - 1.7, 0.05, w - 0.05, 1.2, "table"),
        ),
    )


def _sizes(rng: np.random.Generator, n: int) -> list[tuple[float, float]]:
    return [(snap(float(a)), snap(float(b))) for a, b in rng.uniform(0.34, 0.48, size=(n, 2)).round(2)]


def _state(plan: FloorPlan, things: list[Thing], robot: tuple[float, float] | None = None) -> State:
    """The carrier's start (:func:`make` gives each problem its robot with :func:`with_robot`)."""
    x0, y0, x1, y1 = plan.floor.bounds
    s = State(plan, tuple(things), robot or (snap((x0 + x1) / 2), 0.9), arm=None)
    check_layout(s)
    return s


def _pantry_slots(plan: FloorPlan, n: int) -> list[tuple[float, float]]:
    """Slot centres in the pantry, front column (nearest the floor) last: 0.6 m apart."""
    x0, y0, x1, y1 = next(r for r in plan.regions if r.name == "pantry").bounds
    cols = int((x1 - x0) / 0.6)
    rows = int((y1 - y0) / 0.6)
    slots = [(snap(x0 + 0.3 + c * 0.6), snap(y1 - 0.3 - r * 0.6)) for r in range(rows) for c in range(cols)]
    if n > len(slots):
        raise InvalidProblem(f"the pantry holds {len(slots)} boxes, not {n}")
    return slots


def _in_region(plan: FloorPlan, name: str, k: int, i: int) -> tuple[float, float]:
    """The centre of slot ``i`` of ``k`` spread evenly along region ``name``'s long side."""
    x0, y0, x1, y1 = next(r for r in plan.regions if r.name == name).bounds
    if x1 - x0 >= y1 - y0:
        return (snap(x0 + (x1 - x0) * (i + 0.5) / k), snap((y0 + y1) / 2))
    return (snap((x0 + x1) / 2), snap(y0 + (y1 - y0) * (i + 0.5) / k))


def _swap(seed: int) -> Problem:
    plan = kitchen_plan()
    p1, p2 = _in_region(plan, "table", 2, 0), _in_region(plan, "table", 2, 1)
    things = [Thing("a", *p1, 0.4, 0.4), Thing("b", *p2, 0.4, 0.4)]
    s = _state(plan, things)
    a, b = s["a"].obj, s["b"].obj
    return Problem("swap", s, Goal.of(ObjLoc(a, p2), ObjLoc(b, p1)), "a and b exchange places on the table")


def _wash(seed: int) -> Problem:
    rng = np.random.default_rng(seed)
    plan = kitchen_plan()
    x0, y0, x1, y1 = next(r for r in plan.regions if r.name == "pantry").bounds
    back, front = snap(x0 + 0.3), snap(x0 + 0.9)
    ya = snap(y1 - 0.3 - 3 * 0.6)
    sizes = _sizes(rng, 5)
    sink = next(r for r in plan.regions if r.name == "sink").bounds
    things = [
        Thing("a", back, ya, *sizes[0]),                 # at the back of the pantry, boxed in:
        Thing("b", front, ya, *sizes[1]),                # in front of it,
        Thing("c", back, snap(ya + 0.6), *sizes[2]),     # above it,
        Thing("d", back, snap(ya - 0.6), *sizes[3]),     # below it,
        Thing("e", snap((sink[0] + sink[2]) / 2), snap((sink[1] + sink[3]) / 2), *sizes[4]),  # and in the sink
    ]
    s = _state(plan, things)
    a = s["a"].obj
    return Problem("wash", s, Goal.of(Clean(a), In(a, s.region("pantry"))),
                     "a must end clean in the pantry; it is boxed in by b, c and d, and e is in the sink")


def _wash_all(seed: int, n: int = 3) -> Problem:
    rng = np.random.default_rng(seed)
    plan = kitchen_plan()
    slots = _pantry_slots(plan, n)
    things = [Thing(f"d{i}", *slots[i], *wh) for i, wh in enumerate(_sizes(rng, n))]
    s = _state(plan, things)
    pantry = s.region("pantry")
    goal: list[Fluent] = []
    for t in things:
        goal += [Clean(s[t.name].obj), In(s[t.name].obj, pantry)]
    return Problem("wash_all", s, Goal.of(*goal), f"all {n} boxes in the pantry washed and put back",
                     (("objects", n),))


def _scattered(plan: FloorPlan, rng: np.random.Generator, n: int) -> list[Thing]:
    """n dishes spread over the table, the counters and the open floor."""
    spots = [_in_region(plan, "table", 3, i) for i in range(3)]
    spots += [_in_region(plan, "counter", 2, i) for i in range(2)]
    spots += [_in_region(plan, "counter_right", 2, i) for i in range(2)]
    x0, y0, x1, y1 = plan.floor.bounds
    spots += [(snap(x1 / 2 - 0.9), 0.6), (snap(x1 / 2 + 0.9), 3.0), (snap(x1 / 2 - 0.9), 3.0)]
    if n > len(spots):
        raise InvalidProblem(f"this kitchen has room for {len(spots)} scattered dishes, not {n}")
    return [Thing(f"d{i}", *spots[i], *wh) for i, wh in enumerate(_sizes(rng, n))]


def _clean_house(seed: int, n: int = 5) -> Problem:
    rng = np.random.default_rng(seed)
    plan = kitchen_plan()
    s = _state(plan, _scattered(plan, rng, n))
    goal = Goal.of(*(Clean(o.obj) for o in s.objects))
    return Problem("clean_house", s, goal, f"all {n} dishes scattered around the kitchen washed",
                     (("objects", n),))


#: The most dishes the default kitchen has room for scattered (:func:`_scattered`).
SCATTERED = 10


def _clean_and_tidy(seed: int, n: int = 6) -> Problem:
    rng = np.random.default_rng(seed)
    if n <= SCATTERED:
        plan = kitchen_plan()
        things = _scattered(plan, rng, n)
    else:
        # More dishes than the kitchen has room for: a longer kitchen (as cook's), a pantry deep enough for
        # them all, and the dishes on the table and counters, then in the aisles, in a seeded order.
        plan = kitchen_plan(width=snap(max(7.0, 4.5 + 0.6 * -(-n // 6) + 0.35 * n)), pantry_cols=max(2, -(-n // 6)))
        spots = [_in_region(plan, "table", 3, i) for i in range(3)]
        spots += [_in_region(plan, "counter", 2, i) for i in range(2)]
        spots += [_in_region(plan, "counter_right", 2, i) for i in range(2)]
        floor = _floor_spots(plan)
        spots += [floor[int(i)] for i in rng.permutation(len(floor))]
        if n > len(spots):
            raise InvalidProblem(f"problem 'clean_and_tidy': this kitchen has room for {len(spots)} dishes, not {n}")
        things = [Thing(f"d{i}", *spots[i], *wh) for i, wh in enumerate(_sizes(rng, n))]
    s = _state(plan, things)
    pantry = s.region("pantry")
    goal: list[Fluent] = []
    for t in s.objects:
        goal += [Clean(t.obj), In(t.obj, pantry)]
    goal.append(ClearX(s.region("table")))
    return Problem("clean_and_tidy", s, Goal.of(*goal),
                     f"all {n} dishes washed and put away in the pantry, the table left clear", (("objects", n),))


def _cook(seed: int, n: int = 8, k: int | None = None) -> Problem:
    k = max(1, n // 2) if k is None else k
    rng = np.random.default_rng(seed)
    cols = max(2, -(-k // 6))
    width = max(7.0, 4.5 + 0.6 * cols + 0.35 * (n - k))
    plan = kitchen_plan(width=snap(width), pantry_cols=cols)
    slots = _pantry_slots(plan, k)
    sizes = _sizes(rng, n)
    things = [Thing(f"t{i}", *slots[i], *sizes[i]) for i in range(k)]
    # Clutter: on the stove, in the sink, then across the floor (in the aisles), then on the table.
    spots = [_in_region(plan, "stove", 1, 0), _in_region(plan, "sink", 1, 0)]
    spots += _floor_spots(plan)
    if n - k > len(spots):
        raise InvalidProblem(f"problem 'cook': this kitchen has room for {len(spots)} clutter boxes, not {n - k}")
    order = [0, 1, *(2 + int(i) for i in rng.permutation(len(spots) - 2))]
    for j in range(n - k):
        things.append(Thing(f"c{j}", *spots[order[j]], *sizes[k + j]))
    s = _state(plan, things)
    pantry = s.region("pantry")
    goal: list[Fluent] = []
    for i in range(k):
        o = s[f"t{i}"].obj
        goal += [Cooked(o), In(o, pantry)]
    return Problem("cook", s, Goal.of(*goal), f"cook {k} of {n} boxes and put them back in the pantry",
                     (("objects", n), ("cook", k)))


def _floor_spots(plan: FloorPlan) -> list[tuple[float, float]]:
    """Places in the aisles (three rows across the floor, 0.55 m apart), away from the island and the table."""
    x0, y0, x1, y1 = plan.floor.bounds
    px1 = next(r for r in plan.regions if r.name == "pantry").bounds[2]
    row_y = (0.5, 2.05, 3.3)
    xs = [snap(px1 + 0.5 + 0.55 * i) for i in range(int((x1 - px1 - 2.2) / 0.55))]
    island = plan.obstacles[0].bounds
    table = next(r for r in plan.regions if r.name == "table").bounds
    return [p for p in ((x, y) for y in row_y for x in xs)
            if not (island[0] - 0.35 < p[0] < island[2] + 0.35 and island[1] - 0.35 < p[1] < island[3] + 0.35)
            and not (p[0] > table[0] - 0.35 and p[1] < table[3] + 0.35)]


def _mirror(seed: int, n: int = 4) -> Problem:
    width = max(7.0, 3.2 + 0.55 * n + 2.0)
    plan = kitchen_plan(width=snap(width))
    x0, y0, x1, y1 = plan.floor.bounds
    px1 = next(r for r in plan.regions if r.name == "pantry").bounds[2]
    row = [(snap(px1 + 0.6 + 0.5 * i), 0.4) for i in range(n)]
    things = [Thing(f"m{i}", *row[i], 0.4, 0.4) for i in range(n)]
    s = _state(plan, things)
    goal = Goal.of(*(ObjLoc(s[f"m{i}"].obj, row[n - 1 - i]) for i in range(n) if i != n - 1 - i))
    return Problem("mirror", s, goal, f"{n} boxes in a row end in reverse order", (("objects", n),))


def _pass(seed: int) -> Problem:
    plan = kitchen_plan()
    cx0, cy0, cx1, cy1 = next(r for r in plan.regions if r.name == "counter").bounds
    y = snap((cy0 + cy1) / 2)
    pa, pb = (snap(cx0 + 0.25), y), (snap(cx0 + 0.75), y)
    s = _state(plan, [Thing("a", *pa, 0.4, 0.4), Thing("b", *pb, 0.4, 0.4, clean=True)])
    b = s["b"].obj
    a = s["a"].obj
    # a (behind b, away from the stove) must be cooked and come back; b must stay where it is.
    return Problem("pass", s, Goal.of(Cooked(a), ObjLoc(a, pa), ObjLoc(b, pb)),
                     "a must pass b to reach the stove, be cooked and come back")


def _obstructed_grasp(seed: int) -> Problem:
    base = kitchen_plan()
    x0, y0, x1, y1 = next(r for r in base.regions if r.name == "table").bounds
    b1 = Thing("b1", snap(x1 - 0.25), snap(y0 + 0.3), 0.4, 0.4)
    # b1 stands in the table's corner (walls right and below) beside a fridge (left): it can be grasped
    # from above only. b2 stands where the robot must be for that grasp, and the robot's sensors miss it
    # (``hidden``): the move there is refused, and what it learns makes it move b2 first.
    fridge = Area.rect(snap(b1.x - 0.2 - 0.01 - 0.6), 0.0, snap(b1.x - 0.21), 0.75, "fridge")
    plan = FloorPlan(base.floor, (*base.obstacles, fridge), base.regions)
    b2 = Thing("b2", b1.x, snap(b1.y + 0.2 + ARM.reach + 0.22), 0.4, 0.4)
    s = _state(plan, [b1, b2])
    return Problem("obstructed_grasp", s, Goal.of(In(s["b1"].obj, s.region("counter"))),
                   "b1 must go to the counter; b2, which the robot does not see, stands where it must grasp b1",
                   hidden=("b2",))


def wall_with_door(width: float, height: float, x: float, door: tuple[float, float],
                   regions: tuple[Area, ...]) -> FloorPlan:
    """A ``width`` × ``height`` room split by a wall 0.1 m thick at ``x``, with a doorway ``door`` (y0, y1)."""
    y0, y1 = door
    return FloorPlan(Area.rect(0.0, 0.0, width, height, "floor"),
                     (Area.rect(x - 0.05, 0.0, x + 0.05, y0, "wall"), Area.rect(x - 0.05, y1, x + 0.05, height, "wall")),
                     regions)


def _doorway_grasp(seed: int) -> Problem:
    # The doorway (0.46 m) passes the box carried grasped from its left or right (0.4 m across), not from
    # below or above (robot, gripper and box: 0.7 m across).
    plan = wall_with_door(4.0, 2.4, 2.0, (0.97, 1.43), (Area.rect(3.1, 0.9, 3.9, 1.5, "shelf"),))
    s = _state(plan, [Thing("box", 1.0, 1.2, 0.4, 0.4)], robot=(0.4, 0.4))
    return Problem("doorway_grasp", s, Goal.of(In(s["box"].obj, s.region("shelf"))),
                   "the box must go through a doorway that only a grasp from its left or right side passes")


def _corner_grasp(seed: int) -> Problem:
    # A nook 0.5 m wide and deep in the left wall: the box in it can be grasped from its right side only.
    plan = FloorPlan(Area.rect(0.0, 0.0, 3.5, 2.4, "floor"),
                     (Area.rect(0.0, 0.0, 0.55, 0.95, "wall"), Area.rect(0.0, 1.45, 0.55, 2.4, "wall")),
                     (Area.rect(2.7, 0.1, 3.4, 0.8, "table"),))
    s = _state(plan, [Thing("box", 0.3, 1.2, 0.4, 0.4)], robot=(2.0, 1.8))
    return Problem("corner_grasp", s, Goal.of(In(s["box"].obj, s.region("table"))),
                   "the box stands in a nook; the only side the robot can grasp it from is its right")


PROBLEMS: dict[str, Callable[..., Problem]] = {
    "swap": _swap, "wash": _wash, "wash_all": _wash_all, "clean_house": _clean_house,
    "clean_and_tidy": _clean_and_tidy, "cook": _cook, "mirror": _mirror, "pass": _pass,
    "obstructed_grasp": _obstructed_grasp, "doorway_grasp": _doorway_grasp, "corner_grasp": _corner_grasp,
}
#: Problems that take a size (``objects``), and ``cook`` also ``cook``.
SIZED = ("wash_all", "clean_house", "clean_and_tidy", "cook", "mirror")


def names() -> list[str]:
    """Return the names of the built-in 2-D problems, in the order the paper's table lists them."""
    return list(PROBLEMS)


#: The robots a 2-D problem can be posed for: the paper's (an obstacle with a gripper that grasps from a side,
#: :mod:`hpn.world.kitchen_2d.arm`), and the carrier (a low base that drives under boxes and carries them).
ROBOTS = ("arm", "carrier")
#: The robot of :func:`make` when none is named.
DEFAULT_ROBOT = "arm"


def with_robot(problem: Problem, robot: str) -> Problem:
    """The same problem for ``robot`` (one of :data:`ROBOTS`): the arm starts where the carrier would if its
    base stands there (on the free floor, off the boxes), else at the layout's free spot for it."""
    if robot not in ROBOTS:
        raise InvalidProblem(f"unknown robot {robot!r} (known: {', '.join(ROBOTS)})")
    s = problem.state
    arm = ARM if robot == "arm" else None
    if s.arm == arm:
        return problem
    state = replace(s, arm=arm, grip=None)
    try:
        check_layout(state)
    except InvalidProblem:
        if arm is None:
            raise
        # The carrier's start is on a box or too near a wall for the arm's base: the layout's free spot.
        state = State(s.plan, s.objects, None, held=s.held, faults=s.faults, arm=arm)
        check_layout(state)
    return replace(problem, state=state)


#: The most objects a sized 2-D problem takes (its floor grows with them: cook(128, 64) is 30 m long).
MAX_OBJECTS = 128


def make(name: str, *, objects: int | None = None, cook: int | None = None, seed: int = 0,
         robot: str = DEFAULT_ROBOT) -> Problem:
    """Build the named 2-D problem (sizes where the problem takes them; seeded clutter sizes) for ``robot``.

    >>> p = make("cook", objects=6, cook=2)
    >>> len(p.state.objects), len(p.goal)
    (6, 4)
    """
    if name not in PROBLEMS:
        raise InvalidProblem(f"unknown 2-D problem {name!r} (known: {', '.join(names())})")
    seed = check_seed(name, seed)
    kw: dict[str, Any] = {}
    if objects is not None:
        if name not in SIZED:
            raise InvalidProblem(f"problem {name!r} takes no size (sized problems: {', '.join(SIZED)})")
        kw["n"] = check_count(name, "objects", objects, lo=2 if name in ("mirror", "cook") else 1, hi=MAX_OBJECTS)
    if cook is not None:
        if name != "cook":
            raise InvalidProblem(f"only 'cook' takes a number to cook, not {name!r}")
        n = kw.get("n", 8)
        kw["k"] = check_count(name, "cook", cook, lo=1, hi=n)
    if robot not in ROBOTS:
        raise InvalidProblem(f"unknown robot {robot!r} (known: {', '.join(ROBOTS)})")
    return with_robot(PROBLEMS[name](seed, **kw), robot)


def describe(state: State) -> list[str]:
    """One line per box of ``state``: its centre, the region it is in, clean / cooked."""
    lines = []
    for o in state.objects:
        where = next((rg.name for rg in state.regions if rg.covers(o.rect)), "floor")
        flags = ", ".join(x for x, on in (("clean", o.clean), ("cooked", o.cooked)) if on)
        lines.append(f"{o.name:>4} at ({o.x:6.3f}, {o.y:6.3f})  {where:<14} {flags}".rstrip())
    return lines
