"""Problems: an initial state and a goal, named and seeded; what every kitchen's problems share.

Each kitchen has its own module of named problems (:mod:`hpn.problems.kitchen_1d`,
:mod:`hpn.problems.kitchen_2d`), of one shape: ``PROBLEMS`` (name → maker),
``names()``, ``make(name, objects=, cook=, seed=)``, ``SIZED`` (the problems
that take a size), a :class:`Problem` subclass whose ``domain()`` builds that
kitchen's domain, and ``lower_bound`` (a proved bound on primitive steps, or
None where the kitchen has none). :mod:`hpn.kitchens` names the module of
each kitchen.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from hpn.domain import Domain
from hpn.errors import InvalidProblem
from hpn.fluents.base import Goal

__all__ = ["Problem", "MAX_OBJECTS", "check_count", "check_seed"]

#: The most objects a named problem may have (the layout grows linearly with it; far beyond what HPN solves).
MAX_OBJECTS = 10_000


@dataclass(frozen=True)
class Problem:
    """A problem: a name, the initial state and the goal (each kitchen subclasses it for its ``domain()``)."""

    name: str
    state: Any
    goal: Goal
    description: str = ""
    params: tuple[tuple[str, int], ...] = ()
    #: The name of the kitchen in :mod:`hpn.kitchens` (set by each kitchen's subclass).
    kitchen: ClassVar[str] = ""

    def domain(self) -> Domain:
        """Return the domain that solves this problem (its kitchen's, for its layout)."""
        raise NotImplementedError(f"{type(self).__name__} must say which domain solves it")

    def obj(self, name: str) -> Any:
        """Return the object called ``name`` (InvalidProblem if unknown)."""
        if name not in self.state:
            raise InvalidProblem(f"problem {self.name!r} has no object {name!r} (has {', '.join(self.state.names)})")
        return self.state[name].obj

    def region(self, name: str) -> Any:
        """Return the region called ``name`` (InvalidProblem if unknown)."""
        if name not in self.state.region_names:
            raise InvalidProblem(f"problem {self.name!r} has no region {name!r} "
                                 f"(has {', '.join(self.state.region_names)})")
        return self.state.region(name)


def check_count(problem: str, param: str, value: Any, lo: int = 1, hi: int = MAX_OBJECTS) -> int:
    """Refuse a count that is not an int (bools and floats included) in ``[lo, hi]``."""
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise InvalidProblem(f"problem {problem!r}: {param} must be an int, got {value!r}")
    if not lo <= value <= hi:
        want = f"be {lo}" if lo == hi else f"be in [{lo}, {hi}]"
        raise InvalidProblem(f"problem {problem!r}: {param} must {want}, got {value!r}")
    return int(value)


def check_seed(problem: str, value: Any) -> int:
    """Refuse a seed that is not a non-negative int."""
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise InvalidProblem(f"problem {problem!r}: seed must be an int, got {value!r}")
    if value < 0:
        raise InvalidProblem(f"problem {problem!r}: seed must be >= 0, got {value!r}")
    return int(value)
