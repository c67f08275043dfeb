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

from typing import Any, NoReturn

from hpn.errors import InconsistentGoal, InvalidProblem
from hpn.files import show_value
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen import Clean, ClearX, Cooked, In, ObjLoc, Overlaps
from hpn.geometry.line import Interval
from hpn.numbers import is_finite
from hpn.problems.kitchen_1d import Problem
from hpn.world.kitchen_1d.kinematic import check_layout
from hpn.world.kitchen_1d.state import ObjectState, State

TOP_KEYS = {"name", "description", "counter", "regions", "objects", "goal"}
OBJECT_KEYS = {"name", "x", "width", "clean", "cooked"}
GOAL_KEYS = {"clean", "cooked", "in", "at", "clear", "out_of"}


def problem_from_dict(data: Any, where: str = "problem", default_name: str = "custom") -> Problem:
    """Build a problem from the parsed contents of a problem file (see the module docstring)."""
    ctx = _Context(where)
    ctx.mapping(data, "", TOP_KEYS, required={"counter", "objects", "goal"})
    name = ctx.text(data.get("name", default_name), "name")
    description = ctx.text(data.get("description", ""), "description", empty=True, lines=True)
    counter = ctx.span(data["counter"], "counter")
    regions = []
    raw_regions = data.get("regions", {})
    ctx.mapping(raw_regions, "regions")
    for rname, value in raw_regions.items():
        ctx.text(rname, "regions (a name)")
        span = ctx.span(value, f"regions.{rname}")
        regions.append(Interval(span.lo, span.hi, rname))
    objs = []
    raw_objects = data["objects"]
    if not isinstance(raw_objects, list) or not raw_objects:
        ctx.fail("objects", "expected a non-empty list of tables ([[objects]] in TOML)", raw_objects)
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
    try:
        check_layout(state)
    except InvalidProblem as e:
        raise InvalidProblem(f"{where}: {e}") from None
    goal = _goal(data["goal"], state, ctx)
    _check_goal(goal, state, where)
    return Problem(name, state, goal, description)


def _field(f: Fluent) -> str:
    """Where in a problem file a goal fluent comes from."""
    obj = getattr(f, "obj", None)
    key = {Clean: "clean", Cooked: "cooked", In: "in", ObjLoc: "at", ClearX: "clear"}.get(type(f), "out_of")
    return f"goal.{key}" + (f".{obj.name}" if key in ("in", "at", "out_of") and obj is not None else "")


def _check_goal(goal: Goal, state: State, where: str) -> None:
    """Refuse, at load time and naming the field, a goal this kitchen can never satisfy."""
    from hpn.fluents.kitchen_1d import OrderingChecker
    from hpn.operators.kitchen_1d import validate_kitchen_goal

    pair = goal.contradiction()
    if pair is not None:
        raise InconsistentGoal(f"{where}: {_field(pair[0])} and {_field(pair[1])}: {pair[0]} contradicts {pair[1]}",
                               pair)
    try:
        validate_kitchen_goal(goal, state)
    except InconsistentGoal as e:
        at = _field(e.fluents[0]) if e.fluents else "goal"
        raise InconsistentGoal(f"{where}: {at}: {e}", e.fluents) from None
    reason = OrderingChecker.for_state(state)(goal)
    if reason is not None:
        raise InconsistentGoal(f"{where}: goal: cannot hold in this kitchen: {reason}", tuple(goal))


def _goal(raw: Any, state: State, ctx: _Context) -> Goal:
    ctx.mapping(raw, "goal", GOAL_KEYS)
    fl: list[Fluent] = []

    def obj(name: Any, at: str) -> Any:
        if not isinstance(name, str) or name not in state:
            ctx.fail(at, f"expected an object name (one of {', '.join(state.names)})", name)
        return state[name].obj

    def region(name: Any, at: str) -> Interval:
        if not isinstance(name, str) or name not in state.region_names:
            ctx.fail(at, f"expected a region name (one of {', '.join(state.region_names) or 'none'})", name)
        return state.region(name)

    for key, make in (("clean", Clean), ("cooked", Cooked)):
        names = raw.get(key, [])
        if not isinstance(names, list):
            ctx.fail(f"goal.{key}", "expected a list of object names", names)
        fl += [make(obj(n, f"goal.{key}[{i}]")) for i, n in enumerate(names)]
    for key in ("in", "at", "out_of"):
        pairs = raw.get(key, {})
        ctx.mapping(pairs, f"goal.{key}")
        for oname, value in pairs.items():
            at = f"goal.{key}.{oname}"
            o = obj(oname, at)
            if key == "in":
                fl.append(In(o, region(value, at)))
            elif key == "out_of":
                fl.append(Overlaps(o, region(value, at), False))
            else:
                fl.append(ObjLoc(o, ctx.number(value, at)))
    clear = raw.get("clear", [])
    if not isinstance(clear, list):
        ctx.fail("goal.clear", "expected a list of region names", clear)
    fl += [ClearX(region(r, f"goal.clear[{i}]"), frozenset()) for i, r in enumerate(clear)]
    if not fl:
        ctx.fail("goal", "is empty: give at least one of " + ", ".join(sorted(GOAL_KEYS)), raw)
    return Goal(frozenset(fl))


class _Context:
    """Checks of one file's values; every failure names the file and the field."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, field: str, what: str, value: Any) -> NoReturn:
        # A field path holds the file's own keys: a key that cannot be printed is shown escaped.
        shown = "".join(c if c.isprintable() else repr(c)[1:-1] for c in field)
        raise InvalidProblem(f"{self.where}: {shown or 'the file'}: {what}, got {show_value(value, width=80)}")

    def mapping(self, value: Any, field: str, allowed: set[str] | None = None,
                required: frozenset[str] | set[str] = frozenset()) -> None:
        if not isinstance(value, dict):
            self.fail(field, "expected a table (key = value pairs)", value)
        if allowed is not None:
            unknown = sorted(set(value) - allowed)
            if unknown:
                self.fail(f"{field + '.' if field else ''}{unknown[0]}",
                          f"unknown key (allowed: {', '.join(sorted(allowed))})", value[unknown[0]])
        for key in sorted(required - set(value)):
            raise InvalidProblem(f"{self.where}: {field + '.' if field else ''}{key}: missing")

    def text(self, value: Any, field: str, empty: bool = False, lines: bool = False) -> str:
        """``value`` if it is a string (non-empty unless ``empty``) of printable characters.

        Control characters and lone surrogates (``"\\ud800"`` in JSON) are refused: the
        name is printed later (a lone surrogate cannot be). ``lines`` allows newlines and tabs.
        """
        if not isinstance(value, str) or (not empty and not value.strip()):
            self.fail(field, "expected a non-empty string" if not empty else "expected a string", value)
        bad = next((c for c in value if not (c.isprintable() or (lines and c in "\n\t"))), None)
        if bad is not None:
            self.fail(field, f"expected printable text, but character {value.index(bad)} is "
                             f"U+{ord(bad):04X}, which cannot be printed", value)
        return value

    def number(self, value: Any, field: str, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value):
            self.fail(field, "expected a finite number", value)
        if positive and value <= 0:
            self.fail(field, "expected a number > 0", value)
        return float(value)

    def flag(self, value: Any, field: str) -> bool:
        if not isinstance(value, bool):
            self.fail(field, "expected true or false", value)
        return value

    def span(self, value: Any, field: str) -> Interval:
        if not isinstance(value, list) or len(value) != 2:
            self.fail(field, "expected [lo, hi]", value)
        lo, hi = self.number(value[0], f"{field}[0]"), self.number(value[1], f"{field}[1]")
        if hi <= lo:
            self.fail(field, "expected lo < hi", value)
        return Interval(lo, hi)
