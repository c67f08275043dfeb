"""Abstraction levels per ground target fluent, and NEXTLEVEL.

As in the ICRA 2011 paper, the abstraction level of an operator instance is
kept per *ground target fluent*: an instance achieving ``f`` is planned at
level ``levels[f]`` (0 when unset), considering only preconditions labelled at
or below it. Refining a plan step raises the level of its target.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hpn.fluents.base import Fluent
from hpn.operators.base import Operator, OperatorInstance


@dataclass(frozen=True, slots=True)
class Levels:
    """An immutable map from ground fluents to abstraction levels.

    ``flat=True`` puts every operator at its most concrete level (no hierarchy).
    """

    table: frozenset[tuple[Fluent, int]] = frozenset()
    flat: bool = False
    _d: dict[Fluent, int] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_d", dict(self.table))

    def level(self, f: Fluent, op: Operator) -> int:
        """Return the level at which ``op`` is planned when achieving ``f``."""
        if self.flat:
            return op.max_level
        return min(self._d.get(f, 0), op.max_level)

    def with_level(self, f: Fluent, level: int) -> Levels:
        """Return a copy in which ``f`` is planned at ``level``."""
        d = dict(self._d)
        d[f] = level
        return Levels(frozenset(d.items()), self.flat)

    def __len__(self) -> int:
        return len(self._d)


def next_level(levels: Levels, step: OperatorInstance) -> Levels:
    """NEXTLEVEL(α, ω): raise the level of ω's target one above ω's level."""
    return levels.with_level(step.target, step.level + 1)
