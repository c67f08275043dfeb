"""2-D problem files: a floor plan, the boxes on it and a goal in TOML (or JSON), posed without Python.

::

    kitchen = "kitchen_2d"
    name = "corner"                          # optional (default: the file's stem)
    description = "put the crate on the L-shaped table"

    floor = { rect = [0.0, 0.0, 5.0, 3.0] }  # a polygon [[x, y], ...] or a box { rect = [x0, y0, x1, y1] }
    floor_holes = []                         # optional: polygons cut out of the floor

    [[obstacles]]                            # walls, fixed furniture: a rect or a polygon
    name = "pillar"
    rect = [2.4, 1.2, 2.6, 1.8]

    [regions]                                # name = polygon or { rect = [...] }; sink, stove give Wash, Cook
    ell = [[3.2, 0.2], [4.8, 0.2], [4.8, 2.8], [4.0, 2.8], [4.0, 1.0], [3.2, 1.0]]
    sink = { rect = [0.1, 2.2, 0.9, 2.9] }

    [[objects]]                              # centre x, y and size w × h; clean / cooked default to false
    name = "crate"
    x = 1.0
    y = 1.0
    w = 0.4
    h = 0.4

    [goal]                                   # every key is optional, but the goal is not empty
    clean = ["crate"]                        # Clean(o)
    in = { crate = "ell" }                   # In(o, region)

The goal's other keys are those of the 1-D format: ``cooked = [...]``,
``at = { crate = [4.4, 2.4] }`` (ObjLoc: the centre at that pose),
``clear = ["sink"]`` (ClearX) and ``out_of = { crate = "sink" }``
(¬Overlaps). ``robot = [x, y]`` sets where the robot starts (left out: a
spot on the free floor, clear of the boxes); ``body = "arm"`` (the default:
the paper's robot, with a gripper) or ``"carrier"`` (a base that drives under
boxes) chooses the robot. Run it with ``hpn demo --problem-file corner.toml``
or ``python -m hpn.bench --problem-file corner.toml``. Every mistake is an
:class:`~hpn.errors.InvalidProblem` naming the file and the field
(``corner.toml: objects[0].w: expected a number > 0, got -0.5``); a layout the
kitchen refuses (a box in a wall, two boxes overlapping) with the message of
:func:`~hpn.world.kitchen_2d.state.check_layout`, prefixed by the file.
"""

from __future__ import annotations

from typing import Any

import shapely

from hpn.errors import InvalidProblem
from hpn.fluents.base import Goal
from hpn.geometry.plane import Area
from hpn.problems.kitchen_file import Fields, check_goal, read_goal
from hpn.problems.kitchen_2d import Problem
from hpn.world.kitchen_2d.arm import ARM
from hpn.world.kitchen_2d.state import FloorPlan, State, Thing, check_layout

TOP_KEYS = {"name", "description", "floor", "floor_holes", "obstacles", "regions", "robot", "body", "objects", "goal"}
OBJECT_KEYS = {"name", "x", "y", "w", "h", "clean", "cooked"}
SHAPE_KEYS = {"rect", "polygon"}
OBSTACLE_KEYS = {"name"} | SHAPE_KEYS


def problem_from_dict(data: Any, where: str = "problem", default_name: str = "custom") -> Problem:
    """Build a problem from the parsed contents of a 2-D problem file (see the module docstring)."""
    ctx = Fields(where)
    ctx.mapping(data, "", TOP_KEYS, required={"floor", "objects", "goal"})
    name = ctx.text(data.get("name", default_name), "name")
    description = ctx.text(data.get("description", ""), "description", empty=True, lines=True)
    floor = _floor(ctx, data["floor"], data.get("floor_holes", []))
    obstacles = []
    raw_obstacles = data.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        ctx.fail("obstacles", "expected a list of tables ([[obstacles]] in TOML)", raw_obstacles)
    for i, ob in enumerate(raw_obstacles):
        at = f"obstacles[{i}]"
        ctx.mapping(ob, at, OBSTACLE_KEYS)
        oname = ctx.text(ob["name"], f"{at}.name") if "name" in ob else ""
        obstacles.append(_area(ctx, _shape_of(ctx, ob, at), at, oname))
    regions = []
    raw_regions = data.get("regions", {})
    ctx.mapping(raw_regions, "regions")
    for rname, value in raw_regions.items():
        ctx.text(rname, "regions (a name)")
        regions.append(_area(ctx, _shape(ctx, value, f"regions.{rname}"), f"regions.{rname}", rname))
    robot: tuple[float, float] | None = None
    if "robot" in data:
        x, y = ctx.numbers(data["robot"], "robot", 2, "[x, y]")
        robot = (x, y)
    body = ctx.text(data.get("body", "arm"), "body")
    if body not in ("arm", "carrier"):
        ctx.fail("body", 'expected "arm" or "carrier"', body)
    things = []
    seen: set[str] = set()
    for i, o in enumerate(ctx.items(data["objects"], "objects", "tables ([[objects]] in TOML)")):
        at = f"objects[{i}]"
        ctx.mapping(o, at, OBJECT_KEYS, required={"name", "x", "y", "w", "h"})
        oname = ctx.text(o["name"], f"{at}.name")
        if oname in seen:
            ctx.fail(f"{at}.name", "names another object already", oname)
        seen.add(oname)
        things.append(Thing(oname, ctx.number(o["x"], f"{at}.x"), ctx.number(o["y"], f"{at}.y"),
                            ctx.number(o["w"], f"{at}.w", positive=True), ctx.number(o["h"], f"{at}.h", positive=True),
                            ctx.flag(o.get("clean", False), f"{at}.clean"),
                            ctx.flag(o.get("cooked", False), f"{at}.cooked")))
    plan = FloorPlan(floor, tuple(obstacles), tuple(regions))
    # robot None: State picks a free spot (refused if there is none)
    arm = ARM if body == "arm" else None
    state: State = ctx.prefixed(lambda: State(plan, tuple(things), robot, arm=arm))  # type: ignore[arg-type]
    ctx.prefixed(lambda: check_layout(state))
    goal = read_goal(data["goal"], state, ctx, lambda value, at: tuple(ctx.numbers(value, at, 2, "[x, y]")))
    _check_goal(goal, state, ctx)
    return Problem(name, state, goal, description)


def _check_goal(goal: Goal, state: State, ctx: Fields) -> None:
    """Refuse, at load time and naming the field, a goal this floor plan can never satisfy."""
    from hpn.operators.kitchen_2d import validate_kitchen_2d_goal

    check_goal(goal, ctx.where, lambda g: validate_kitchen_2d_goal(g, state))


def _floor(ctx: Fields, value: Any, holes: Any) -> Area:
    """The floor: its outline less its holes, each hole inside it."""
    outline = _shape(ctx, value, "floor")
    if not isinstance(holes, list):
        ctx.fail("floor_holes", "expected a list of polygons ([[x, y], ...] or { rect = [...] })", holes)
    cut = [_shape(ctx, h, f"floor_holes[{i}]") for i, h in enumerate(holes)]
    for i, h in enumerate(cut):
        if not outline.contains(h):
            ctx.fail(f"floor_holes[{i}]", "expected a hole inside the floor", holes[i])
    geom = outline.difference(shapely.union_all(cut)) if cut else outline
    if geom.is_empty:
        ctx.fail("floor_holes", "cover the whole floor", holes)
    return _area(ctx, geom, "floor", "floor")


def _shape_of(ctx: Fields, table: dict[str, Any], field: str) -> Any:
    """The one shape a table gives, as ``rect = [x0, y0, x1, y1]`` or ``polygon = [[x, y], ...]``."""
    given = sorted(SHAPE_KEYS & set(table))
    if len(given) != 1:
        ctx.fail(field, "expected exactly one of rect = [x0, y0, x1, y1] or polygon = [[x, y], ...]", table)
    if given[0] == "rect":
        return _rect(ctx, table["rect"], f"{field}.rect")
    return _shape(ctx, table["polygon"], f"{field}.polygon")


def _shape(ctx: Fields, value: Any, field: str) -> Any:
    """A valid shapely polygon from ``[[x, y], ...]`` or a table ``{ rect = [...] }`` / ``{ polygon = [...] }``."""
    if isinstance(value, dict):
        ctx.mapping(value, field, SHAPE_KEYS)
        return _shape_of(ctx, value, field)
    if not isinstance(value, list) or len(value) < 3:
        ctx.fail(field, "expected a polygon: a list of at least 3 [x, y] points (or { rect = [x0, y0, x1, y1] })",
                 value)
    geom = shapely.Polygon([ctx.numbers(p, f"{field}[{i}]", 2, "[x, y]") for i, p in enumerate(value)])
    if not geom.is_valid:
        ctx.fail(field, f"not a valid polygon ({shapely.is_valid_reason(geom)})", value)
    return geom


def _rect(ctx: Fields, value: Any, field: str) -> Any:
    x0, y0, x1, y1 = ctx.numbers(value, field, 4, "[x0, y0, x1, y1]")
    if x1 <= x0 or y1 <= y0:
        ctx.fail(field, "expected x0 < x1 and y0 < y1", value)
    return shapely.box(x0, y0, x1, y1)


def _area(ctx: Fields, geom: Any, field: str, name: str) -> Area:
    """An :class:`~hpn.geometry.plane.Area` of ``geom``; what Area refuses (no area, rounding) names ``field``."""
    try:
        return Area(geom, name)
    except InvalidProblem as e:
        raise InvalidProblem(f"{ctx.where}: {field}: {e}") from None
