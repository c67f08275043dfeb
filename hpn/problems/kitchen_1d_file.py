"""Problem files: a kitchen layout and a goal in TOML (or JSON), posed without Python.

::

    name = "breakfast"                       # optional (default: the file's stem)
    description = "wash the cup, put it back"

    counter = [0.0, 6.0]                     # [lo, hi] in metres

    [regions]                                # name = [lo, hi]; sink and stove are optional
    warehouse = [0.0, 1.5]
    sink = [3.0, 3.8]

    [[objects]]                              # left edge x, width; clean / cooked default to false
    name = "cup"
    x = 0.2
    width = 0.4

    [[objects]]
    name = "plate"
    x = 3.1
    width = 0.5

    [goal]                                   # every key is optional, but the goal is not empty
    clean = ["cup"]                          # Clean(o)
    cooked = []                              # Cooked(o)
    in = { cup = "warehouse" }               # In(o, region)
    at = { plate = 5.0 }                     # ObjLoc(o, x): left edge at x
    clear = ["sink"]                         # ClearX(region, no exceptions)
    out_of = { plate = "sink" }              # ¬Overlaps(o, region)

Run it with ``hpn demo --problem-file breakfast.toml`` or
``python -m hpn.bench --problem-file breakfast.toml``. Every mistake is an
:class:`~hpn.errors.InvalidProblem` naming the file and the field
(``breakfast.toml: objects[1].width: expected a number > 0, got -0.5``).
"""

from __future__ import annotations

from typing import Any

from hpn.errors import InconsistentGoal
from hpn.fluents.base import Goal
from hpn.geometry.line import Interval
from hpn.problems.kitchen_file import Fields, check_goal, read_goal
from hpn.problems.kitchen_1d import Problem
from hpn.world.kitchen_1d.kinematic import check_layout
from hpn.world.kitchen_1d.state import ObjectState, State

TOP_KEYS = {"name", "description", "counter", "regions", "objects", "goal"}
OBJECT_KEYS = {"name", "x", "width", "clean", "cooked"}


def problem_from_dict(data: Any, where: str = "problem", default_name: str = "custom") -> Problem:
    """Build a problem from the parsed contents of a problem file (see the module docstring)."""
    ctx = Fields(where)
    ctx.mapping(data, "", TOP_KEYS, required={"counter", "objects", "goal"})
    name = ctx.text(data.get("name", default_name), "name")
    description = ctx.text(data.get("description", ""), "description", empty=True, lines=True)
    counter = _span(ctx, data["counter"], "counter")
    regions = []
    raw_regions = data.get("regions", {})
    ctx.mapping(raw_regions, "regions")
    for rname, value in raw_regions.items():
        ctx.text(rname, "regions (a name)")
        span = _span(ctx, value, f"regions.{rname}")
        regions.append(Interval(span.lo, span.hi, rname))
    objs = []
    raw_objects = ctx.items(data["objects"], "objects", "tables ([[objects]] in TOML)")
    seen: set[str] = set()
    for i, o in enumerate(raw_objects):
        at = f"objects[{i}]"
        ctx.mapping(o, at, OBJECT_KEYS, required={"name", "x", "width"})
        oname = ctx.text(o["name"], f"{at}.name")
        if oname in seen:
            ctx.fail(f"{at}.name", "names another object already", oname)
        seen.add(oname)
        objs.append(ObjectState(oname, ctx.number(o["x"], f"{at}.x"), ctx.number(o["width"], f"{at}.width", positive=True),
                                ctx.flag(o.get("clean", False), f"{at}.clean"),
                                ctx.flag(o.get("cooked", False), f"{at}.cooked")))
    state = State(counter, tuple(regions), tuple(objs))
    ctx.prefixed(lambda: check_layout(state))
    goal = read_goal(data["goal"], state, ctx, ctx.number)
    _check_goal(goal, state, where)
    return Problem(name, state, goal, description)


def _check_goal(goal: Goal, state: State, where: str) -> None:
    """Refuse, at load time and naming the field, a goal this kitchen can never satisfy."""
    from hpn.fluents.kitchen_1d import OrderingChecker
    from hpn.operators.kitchen_1d import validate_kitchen_goal

    check_goal(goal, where, lambda g: validate_kitchen_goal(g, state))
    reason = OrderingChecker.for_state(state)(goal)
    if reason is not None:
        raise InconsistentGoal(f"{where}: goal: cannot hold in this kitchen: {reason}", tuple(goal))


def _span(ctx: Fields, value: Any, field: str) -> Interval:
    """``[lo, hi]`` with lo < hi."""
    lo, hi = ctx.numbers(value, field, 2, "[lo, hi]")
    if hi <= lo:
        ctx.fail(field, "expected lo < hi", value)
    return Interval(lo, hi)
