"""What every kitchen's problem files share: checking a file's values field by field, and reading its goal.

Each kitchen's problem-file module (:mod:`hpn.problems.kitchen_1d_file`,
:mod:`hpn.problems.kitchen_2d_file`) reads its own layout and uses
:class:`Fields` for every value, so that each mistake is an
:class:`~hpn.errors.InvalidProblem` naming the file and the field in the same
words; :func:`read_goal` reads the ``[goal]`` table (the same keys in every
kitchen; only what ``at`` gives, a pose, differs) and :func:`check_goal`
refuses, naming the field, a goal the kitchen can never satisfy.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NoReturn

from hpn.errors import InconsistentGoal, InvalidProblem
from hpn.files import show_value
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen import Clean, ClearX, Cooked, In, ObjLoc, Overlaps

__all__ = ["GOAL_KEYS", "Fields", "check_goal", "goal_field", "read_goal"]

#: The keys of a problem file's ``[goal]`` table, in every kitchen.
GOAL_KEYS = {"clean", "cooked", "in", "at", "clear", "out_of"}


class Fields:
    """Checks of one file's values; every failure names the file and the field."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, field: str, what: str, value: Any) -> NoReturn:
        """Raise InvalidProblem: ``FILE: FIELD: WHAT, got VALUE``."""
        # A field path holds the file's own keys: a key that cannot be printed is shown escaped.
        shown = "".join(c if c.isprintable() else repr(c)[1:-1] for c in field)
        raise InvalidProblem(f"{self.where}: {shown or 'the file'}: {what}, got {show_value(value, width=80)}")

    def mapping(self, value: Any, field: str, allowed: set[str] | None = None,
                required: frozenset[str] | set[str] = frozenset()) -> None:
        """Refuse ``value`` unless it is a table with only ``allowed`` keys (if given) and every ``required`` one."""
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
        """``value`` as a float if it is a finite number (not a bool), and > 0 if ``positive``."""
        from hpn.numbers import is_finite

        if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value):
            self.fail(field, "expected a finite number", value)
        if positive and value <= 0:
            self.fail(field, "expected a number > 0", value)
        return float(value)

    def numbers(self, value: Any, field: str, n: int, shape: str) -> list[float]:
        """A list of exactly ``n`` finite numbers (``shape`` says which, e.g. ``[x, y]``)."""
        if not isinstance(value, list) or len(value) != n:
            self.fail(field, f"expected {shape}", value)
        return [self.number(v, f"{field}[{i}]") for i, v in enumerate(value)]

    def flag(self, value: Any, field: str) -> bool:
        """``value`` if it is true or false."""
        if not isinstance(value, bool):
            self.fail(field, "expected true or false", value)
        return value

    def items(self, value: Any, field: str, what: str) -> list[Any]:
        """A non-empty list (``what`` says of what)."""
        if not isinstance(value, list) or not value:
            self.fail(field, f"expected a non-empty list of {what}", value)
        return value

    def prefixed(self, make: Callable[[], Any]) -> Any:
        """``make()``, its InvalidProblem (a layout the kitchen refuses) prefixed by the file."""
        try:
            return make()
        except InvalidProblem as e:
            raise InvalidProblem(f"{self.where}: {e}") from None


def read_goal(raw: Any, state: Any, ctx: Fields, pose: Callable[[Any, str], Any]) -> Goal:
    """The ``[goal]`` table of a problem file, in ``state`` (``pose(value, field)`` reads an ``at`` value)."""
    ctx.mapping(raw, "goal", GOAL_KEYS)
    fl: list[Fluent] = []

    def obj(name: Any, at: str) -> Any:
        if not isinstance(name, str) or name not in state:
            ctx.fail(at, f"expected an object name (one of {', '.join(state.names)})", name)
        return state[name].obj

    def region(name: Any, at: str) -> Any:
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
                fl.append(ObjLoc(o, pose(value, at)))
    clear = raw.get("clear", [])
    if not isinstance(clear, list):
        ctx.fail("goal.clear", "expected a list of region names", clear)
    fl += [ClearX(region(r, f"goal.clear[{i}]"), frozenset()) for i, r in enumerate(clear)]
    if not fl:
        ctx.fail("goal", "is empty: give at least one of " + ", ".join(sorted(GOAL_KEYS)), raw)
    return Goal(frozenset(fl))


def goal_field(f: Fluent) -> str:
    """Where in a problem file a goal fluent comes from."""
    obj = getattr(f, "obj", None)
    key = {Clean: "clean", Cooked: "cooked", In: "in", ObjLoc: "at", ClearX: "clear"}.get(type(f), "out_of")
    return f"goal.{key}" + (f".{obj.name}" if key in ("in", "at", "out_of") and obj is not None else "")


def check_goal(goal: Goal, where: str, validate: Callable[[Goal], None]) -> None:
    """Refuse, naming the fields, a goal that contradicts itself or that ``validate`` refuses."""
    pair = goal.contradiction()
    if pair is not None:
        raise InconsistentGoal(f"{where}: {goal_field(pair[0])} and {goal_field(pair[1])}: "
                               f"{pair[0]} contradicts {pair[1]}", pair)
    try:
        validate(goal)
    except InconsistentGoal as e:
        at = goal_field(e.fluents[0]) if e.fluents else "goal"
        raise InconsistentGoal(f"{where}: {at}: {e}", e.fluents) from None
