"""The kitchens: one table that names, for each kitchen, the modules of its parts.

The core (planner, executive, fluents, operators' and worlds' contracts)
knows no kitchen. The command line, the benchmark, sweeps, problem files and
the run sequence find a kitchen's problems, domain, worlds, disturbances and
replay here, by name; adding a kitchen is one :class:`Kitchen` entry in
:data:`KITCHENS` plus its modules. Modules are named, not imported, so
``import hpn.kitchens`` loads no kitchen (nor pymunk, nor numpy).

>>> k = get("kitchen_1d")
>>> p = k.make_problem("wash", seed=0)
>>> type(k.make_world(p.state)).__name__
'KinematicWorld'
>>> sorted(KITCHENS)
['kitchen_1d', 'kitchen_2d']
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from hpn.errors import InvalidConfig, InvalidInput, InvalidProblem
from hpn.problems import Problem
from hpn.world.base import World

__all__ = ["KITCHENS", "MAX_PROBLEM_BYTES", "WORLDS", "Kitchen", "get", "load_problem", "of"]

#: The largest problem file :func:`load_problem` reads (1 MiB; a layout of 100 objects is a few KiB).
MAX_PROBLEM_BYTES = 2**20
#: How deeply a problem file's tables, lists and values may nest (the format itself needs 4).
MAX_PROBLEM_DEPTH = 32

#: The worlds every kitchen has: the exact kinematic twin and the pymunk simulation.
WORLDS = ("kinematic", "physics")


@dataclass(frozen=True, slots=True)
class Kitchen:
    """Where one kitchen's parts live (dotted module names), and how to build each.

    Each module has one shape in every kitchen:

    - ``problems``: ``PROBLEMS``, ``names()``, ``make(name, objects=, cook=, seed=)``,
      ``SIZED``, ``describe(state)``, a :class:`~hpn.problems.Problem` subclass; optionally
      ``lower_bound(problem)`` and ``PAPER`` (published figures);
    - ``kinematic`` and ``physics``: ``KinematicWorld(state, faults)`` with
      ``Faults``, ``PhysicsWorld(state, disturb=)`` with ``Disturbances``; each
      disturbance config has ``default(seed)``;
    - ``replay``: ``draw_frame(frame, state)``, ``render``, ``save_png``, ``save_movie(path, frames, state, ...)``,
      ``html_animation(frames, state, ...)`` (``state``: the state the run started in);
    - ``problem_file`` (optional): ``problem_from_dict(data, where, default_name)``;
    - ``peer`` (optional): ``solve(state, goal, budget)``, a classical planner beside HPN.
    """

    name: str
    summary: str
    problems: str
    kinematic: str
    physics: str
    replay: str
    problem_file: str | None = None
    #: A classical planner beside HPN on this kitchen (``solve(state, goal, budget)``), if any.
    peer: str | None = None
    #: The problem and sizes ``hpn demo`` runs when given none.
    demo: tuple[str, tuple[tuple[str, int], ...]] = ("cook", ())
    #: At most this many frames go into a movie (a longer run is sampled evenly).
    movie_frames: int = 240

    def module(self, part: str) -> ModuleType:
        """Import the module of one part (``"problems"``, ``"kinematic"``, ``"physics"``, ``"replay"`` ...)."""
        dotted = getattr(self, part)
        if dotted is None:
            raise InvalidInput(f"the {self.name} kitchen has no {part.replace('_', ' ')}")
        return importlib.import_module(dotted)

    def problem_names(self) -> list[str]:
        """The names of the kitchen's built-in problems."""
        return list(self.module("problems").names())

    def make_problem(self, name: str, *, objects: int | None = None, cook: int | None = None,
                     seed: int = 0, robot: str | None = None) -> Problem:
        """Build a named problem of this kitchen (InvalidProblem naming the kitchen if it has none such).

        ``robot`` names one of the kitchen's robots (its problems module's ``ROBOTS``; None: its default).
        """
        mod = self.module("problems")
        if not isinstance(name, str) or name not in mod.PROBLEMS:
            raise InvalidProblem(f"unknown {self.name} problem {name!r}; choose from {', '.join(mod.names())}")
        if robot is None:
            problem: Problem = mod.make(name, objects=objects, cook=cook, seed=seed)
            return problem
        robots = getattr(mod, "ROBOTS", ())
        if robot not in robots:
            raise InvalidProblem(f"the {self.name} kitchen has no robot {robot!r}"
                                 + (f" (robots: {', '.join(robots)})" if robots else " (it has one robot only)"))
        problem = mod.make(name, objects=objects, cook=cook, seed=seed, robot=robot)
        return problem

    def disturbance_config(self, world: str) -> type:
        """The class of ``world``'s disturbance config: the kinematic world's ``Faults``, the physics world's
        ``Disturbances`` (each kitchen has its own)."""
        mod = self.module(_check_world(world))
        config: type = mod.Faults if world == "kinematic" else mod.Disturbances
        return config

    def disturbances(self, world: str, seed: int, disturb: bool = True) -> Any:
        """The disturbance config of ``world``: its ``default(seed)`` if ``disturb``, else none at all."""
        if not isinstance(disturb, bool):
            raise InvalidConfig(f"disturb must be True or False, got {disturb!r}")
        config: Any = self.disturbance_config(world)
        return config.default(seed) if disturb else config()

    def make_world(self, state: Any, world: str = "kinematic", *, disturb: bool = False, seed: int = 0,
                   faults: Any = None) -> World:
        """The ``world`` (``"kinematic"`` or ``"physics"``) of this kitchen, starting in ``state``.

        Disturbances: ``faults`` if given, else the world's ``default(seed)`` if
        ``disturb``, else none. ``faults`` must be that world's own config
        (:meth:`disturbance_config`: this kitchen's ``Faults`` for the
        kinematic world, its ``Disturbances`` for the physics world); anything
        else is an :class:`~hpn.errors.InvalidConfig` naming the type expected.
        """
        mod = self.module(_check_world(world))
        expected = self.disturbance_config(world)
        if faults is not None and not isinstance(faults, expected):
            raise InvalidConfig(f"faults: the {self.name} {world} world takes a {_qualified(expected)} "
                                f"(or None), got {type(faults).__name__} {faults!r}")
        config = faults if faults is not None else self.disturbances(world, seed, disturb)
        if world == "kinematic":
            made: World = mod.KinematicWorld(state, config)
        else:
            made = mod.PhysicsWorld(state, disturb=config)
        return made

    def read_problem(self, data: Any, where: str, default_name: str) -> Problem:
        """A problem posed as plain data (a parsed TOML or JSON document) in this kitchen."""
        problem: Problem = self.module("problem_file").problem_from_dict(data, where, default_name)
        return problem

    def lower_bound(self, problem: Problem) -> int | None:
        """A proved lower bound on the primitive steps of ``problem``, or None where the kitchen has none."""
        bound = getattr(self.module("problems"), "lower_bound", None)
        return None if bound is None else int(bound(problem))

    def describe(self, state: Any) -> list[str]:
        """One line per object of an observed state: where it is and what is done to it."""
        lines: list[str] = self.module("problems").describe(state)
        return lines

    def paper(self, name: str) -> tuple[int, int, int] | None:
        """The ICRA 2011 paper's (plans, longest plan, primitive steps) for a problem of that name, if any."""
        paper: dict[str, tuple[int, int, int]] = getattr(self.module("problems"), "PAPER", {})
        return paper.get(name)

    def save_movie(self, path: str | Path, world: Any, problem: Problem, *, max_frames: int | None = None) -> Path:
        """Write the frames a physics ``world`` recorded solving ``problem`` as a GIF or an MP4."""
        saved: Path = self.module("replay").save_movie(path, world.frames, problem.state,
                                                       max_frames=max_frames or self.movie_frames)
        return saved


def _qualified(t: type) -> str:
    """``module.Name``: every world calls its config ``Faults`` or ``Disturbances``."""
    return f"{t.__module__}.{t.__qualname__}"


def _check_world(world: str) -> str:
    if world not in WORLDS:
        raise InvalidInput(f"unknown world {world!r}; choose from {', '.join(WORLDS)}")
    return world


#: Every kitchen, by name.
KITCHENS: dict[str, Kitchen] = {
    "kitchen_1d": Kitchen(
        name="kitchen_1d",
        summary="a counter seen from the side; boxes are carried along it and never pass each other",
        problems="hpn.problems.kitchen_1d",
        kinematic="hpn.world.kitchen_1d.kinematic",
        physics="hpn.world.kitchen_1d.physics",
        replay="hpn.replay.kitchen_1d",
        problem_file="hpn.problems.kitchen_1d_file",
        peer="hpn.bench.peer_kitchen_1d",
        demo=("cook", (("objects", 6), ("cook", 3))),
    ),
    "kitchen_2d": Kitchen(
        name="kitchen_2d",
        summary="a floor plan seen from above, the ICRA 2011 paper's world",
        problems="hpn.problems.kitchen_2d",
        kinematic="hpn.world.kitchen_2d.kinematic",
        physics="hpn.world.kitchen_2d.physics",
        replay="hpn.replay.kitchen_2d",
        problem_file="hpn.problems.kitchen_2d_file",
        demo=("cook", (("objects", 8), ("cook", 4))),
        movie_frames=160,
    ),
}


def load_problem(path: str | Path) -> Problem:
    """Read a problem file (``.toml`` or ``.json``) and pose it in its kitchen.

    The file's top-level ``kitchen`` names the kitchen (default ``kitchen_1d``);
    the rest is that kitchen's problem-file format (:mod:`hpn.problems.kitchen_1d_file`,
    :mod:`hpn.problems.kitchen_2d_file`). Every mistake is an
    :class:`~hpn.errors.InvalidProblem` naming the file: also a file that is
    not a regular file (a FIFO, a device, a folder; symbolic links are
    followed), is larger than :data:`MAX_PROBLEM_BYTES` (1 MiB), is not UTF-8
    (a UTF-8 byte-order mark is allowed), is nested too deeply, or gives a JSON
    key twice.
    """
    import json
    import tomllib

    from hpn.files import read_text_file, unique_keys

    if not isinstance(path, (str, Path)):
        raise InvalidProblem(f"a problem file is a file path, got {type(path).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise InvalidProblem(f"{path}: a problem file ends in .toml or .json")
    text = read_text_file(path, limit=MAX_PROBLEM_BYTES, what="problem file", error=InvalidProblem)
    if not text.strip():
        raise InvalidProblem(f"{path}: the file is empty")
    try:
        data = json.loads(text, object_pairs_hook=unique_keys) if suffix == ".json" else tomllib.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as e:
        hint = ""
        if suffix == ".json" and text.lstrip()[:1] not in ("{", "[", ""):
            hint = " (is it TOML? a TOML file's name ends in .toml)"
        elif suffix == ".toml" and text.lstrip()[:1] == "{":
            hint = " (is it JSON? a JSON file's name ends in .json)"
        raise InvalidProblem(f"{path}: not valid {suffix[1:].upper()}: {e}{hint}") from None
    except RecursionError:
        raise InvalidProblem(f"{path}: nested too deeply to be a problem file") from None
    except InvalidInput as e:  # a JSON key given twice
        raise InvalidProblem(f"{path}: {e}") from None
    except ValueError as e:  # an integer of more than 4300 digits (both parsers refuse to convert it)
        raise InvalidProblem(f"{path}: not valid {suffix[1:].upper()}: {str(e).split(':')[0]}") from None
    # A parser's own stack allows ~1000 levels; walking that deep later (repr in a message) would not.
    depth, stack = 0, [(data, 1)]
    while stack:
        value, level = stack.pop()
        depth = max(depth, level)
        if depth > MAX_PROBLEM_DEPTH:
            raise InvalidProblem(f"{path}: nested more than {MAX_PROBLEM_DEPTH} levels deep (a problem file "
                                 "needs 4: the file, goal, goal.in, a name)")
        if isinstance(value, dict):
            stack.extend((v, level + 1) for v in value.values())
        elif isinstance(value, list):
            stack.extend((v, level + 1) for v in value)
    name = data.pop("kitchen", "kitchen_1d") if isinstance(data, dict) else "kitchen_1d"
    try:
        kitchen = get(name)
    except InvalidInput as e:
        raise InvalidProblem(f"{path.name}: kitchen: {e}") from None
    if kitchen.problem_file is None:
        raise InvalidProblem(f"{path.name}: the {kitchen.name} kitchen has no problem files yet; pose its "
                             "problems in Python (hpn.problems." + kitchen.name + ")")
    return kitchen.read_problem(data, path.name, default_name=path.stem)


def get(name: str) -> Kitchen:
    """The kitchen called ``name`` (InvalidInput listing the kitchens if there is none)."""
    kitchen = KITCHENS.get(name) if isinstance(name, str) else None
    if kitchen is None:
        raise InvalidInput(f"unknown kitchen {name!r}; choose from {', '.join(KITCHENS)}")
    return kitchen


def of(problem: Problem) -> Kitchen:
    """The kitchen a problem belongs to (by its class's ``kitchen``)."""
    return get(getattr(problem, "kitchen", ""))
