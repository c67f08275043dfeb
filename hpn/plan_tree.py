"""The record of every PLAN call an HPN run made, as data, a networkx graph and an outline."""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from hpn.fluents.base import Goal


@dataclass(frozen=True, slots=True)
class PlanRecord:
    """One PLAN call: the goal it was given, how, and what came of it.

    ``kind`` is ``"plan"`` (first refinement of a step), ``"replan"`` (the
    state left the envelope, or a step failed), or ``"fallback"`` (the flat
    re-solve after an abstract refinement failed).
    """

    id: int
    parent: int | None
    parent_step: int | None
    depth: int
    kind: str
    goal: Goal
    levels: tuple[tuple[str, int], ...]
    steps: tuple[str, ...]
    expansions: int
    seconds: float
    ok: bool
    reason: str = ""


@dataclass
class PlanTree:
    """Every PLAN call of one HPN run, in call order."""

    records: list[PlanRecord] = field(default_factory=list)

    def add(self, rec: PlanRecord) -> None:
        self.records.append(rec)

    def __len__(self) -> int:
        return len(self.records)

    def to_networkx(self) -> nx.DiGraph:
        """Return a graph: plan nodes ``("plan", id)`` → step nodes ``("step", id, i)`` → child plans."""
        g = nx.DiGraph()
        for r in self.records:
            g.add_node(("plan", r.id), kind=r.kind, ok=r.ok, goal=repr(r.goal), depth=r.depth,
                       expansions=r.expansions, reason=r.reason)
            for i, s in enumerate(r.steps):
                g.add_node(("step", r.id, i), label=s)
                g.add_edge(("plan", r.id), ("step", r.id, i), order=i)
            if r.parent is not None:
                src = ("step", r.parent, r.parent_step) if r.parent_step is not None else ("plan", r.parent)
                g.add_edge(src, ("plan", r.id))
        return g

    def outline(self, max_goal_chars: int = 100) -> str:
        """Return an indented text outline: each PLAN call, then its steps."""
        lines = []
        for r in self.records:
            pad = "  " * r.depth
            goal = repr(r.goal)
            if len(goal) > max_goal_chars:
                goal = goal[: max_goal_chars - 3] + "..."
            status = f"{len(r.steps)} steps, {r.expansions} expanded" if r.ok else f"FAILED: {r.reason}"
            lines.append(f"{pad}[{r.id}] {r.kind} {goal} ({status})")
            for i, s in enumerate(r.steps):
                lines.append(f"{pad}    {i + 1}. {s}")
        return "\n".join(lines)
