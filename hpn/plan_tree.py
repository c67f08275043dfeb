"""The record of every PLAN call an HPN run made, as data, a networkx graph and an outline."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from hpn.fluents.base import Goal
from hpn.memory import Failure

if TYPE_CHECKING:  # networkx is imported where a graph is built (it is slow to import)
    import networkx as nx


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
    #: Every failure HPN learned from (:class:`~hpn.memory.Failure`), in order.
    failures: list[Failure] = field(default_factory=list)

    def add(self, rec: PlanRecord) -> None:
        self.records.append(rec)

    def __len__(self) -> int:
        return len(self.records)

    def to_networkx(self) -> nx.DiGraph:
        """Return a graph: plan nodes ``("plan", id)`` → step nodes ``("step", id, i)`` → child plans."""
        import networkx as nx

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
        for i, fl in enumerate(self.failures):
            g.add_node(("failure", i), reason=fl.reason, learned=fl.learned, primitives=fl.primitives)
            g.add_edge(("step", fl.plan, fl.step), ("failure", i))
        return g

    def outline(self, max_goal_chars: int = 100) -> str:
        """Return an indented text outline: each PLAN call, then its steps."""
        lines = []
        failed: dict[tuple[int, int], list[Failure]] = {}
        for fl in self.failures:
            failed.setdefault((fl.plan, fl.step), []).append(fl)
        for r in self.records:
            pad = "  " * r.depth
            goal = repr(r.goal)
            if len(goal) > max_goal_chars:
                goal = goal[: max_goal_chars - 3] + "..."
            status = (f"{len(r.steps)} step{'' if len(r.steps) == 1 else 's'}, {r.expansions} expanded" if r.ok
                      else f"FAILED: {r.reason}")
            if r.ok and r.reason:
                status += f"; because {r.reason}"
            lines.append(f"{pad}[{r.id}] {r.kind} {goal} ({status})")
            for i, s in enumerate(r.steps):
                lines.append(f"{pad}    {i + 1}. {s}")
                for fl in failed.get((r.id, i), ()):
                    lines.append(f"{pad}       ! failed after primitive {fl.primitives}: {fl.reason} -> {fl.learned}")
        return "\n".join(lines)

    def draw(self, ax: Any = None, *, max_label: int = 38) -> Any:
        """Draw the tree with matplotlib (no graphviz): PLAN calls as boxes, their steps beneath.

        Plan calls are coloured by kind and outcome (green ok, orange replan,
        purple fallback, red failed); failed calls show the start of their
        reason. Returns the axes.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        g = self.to_networkx()
        if ax is None:  # a plain Figure on its own Agg canvas: no pyplot, the user's backend untouched
            fig = Figure(figsize=(max(8.0, 0.5 * len(self.records) + 4), 6))
            FigureCanvasAgg(fig)
            ax = fig.subplots()
        pos = _tree_layout(g)
        colours = {"plan": "#b8e186", "replan": "#fdb863", "fallback": "#c2a5cf"}
        for u, v in g.edges:
            (x0, y0), (x1, y1) = pos[u], pos[v]
            ax.plot([x0, x1], [y0, y1], color="#999999", lw=0.8, zorder=1)
        for n, (x, y) in pos.items():
            d = g.nodes[n]
            if n[0] == "plan":
                ok = d["ok"]
                text = f"#{n[1]} {d['kind']}" + ("" if ok else f"\nFAILED: {d['reason'][:max_label]}")
                fc = colours.get(d["kind"], "#dddddd") if ok else "#f4a582"
                ax.text(x, y, text, ha="center", va="center", fontsize=7, zorder=3,
                        bbox={"boxstyle": "round", "fc": fc, "ec": "#444444", "lw": 0.6})
            elif n[0] == "failure":
                text = f"! {d['reason']}"
                ax.text(x, y, text if len(text) <= max_label else text[: max_label - 3] + "...",
                        ha="center", va="center", fontsize=6, rotation=90, zorder=2, color="#b2182b",
                        bbox={"boxstyle": "square", "fc": "#fddbc7", "ec": "#b2182b", "lw": 0.4})
            else:
                label = f"{n[2] + 1}. {_short_step(d['label'])}"
                ax.text(x, y, label if len(label) <= max_label else label[: max_label - 3] + "...",
                        ha="center", va="center", fontsize=6, rotation=90, zorder=2,
                        bbox={"boxstyle": "square", "fc": "white", "ec": "#bbbbbb", "lw": 0.4})
        ax.set_axis_off()
        xs = [p[0] for p in pos.values()] or [0.0]
        ys = [p[1] for p in pos.values()] or [0.0]
        ax.set_xlim(min(xs) - 1, max(xs) + 1)
        ax.set_ylim(min(ys) - 1, max(ys) + 1)
        return ax


def _short_step(text: str) -> str:
    """``PickPlace(l_start=.., loc=8.4, obj=t0)@1`` -> ``PickPlace t0 @1``."""
    name = text.split("(", 1)[0]
    m = re.search(r"obj=([^,)]+)", text)
    lvl = re.search(r"@(\d+)$", text)
    return f"{name}{' ' + m.group(1) if m else ''}{' @' + lvl.group(1) if lvl else ''}"


def _tree_layout(g: nx.DiGraph) -> dict[Any, tuple[float, float]]:
    """Top-down layout of a forest: leaves left to right in call order, parents centred over children."""
    roots = [n for n in g.nodes if g.in_degree(n) == 0]
    pos: dict[Any, tuple[float, float]] = {}
    next_x = [0.0]

    def order(n: Any) -> list[Any]:
        kids = list(g.successors(n))
        return sorted(kids, key=lambda k: (k[0] != "step", k[1], k[2] if len(k) > 2 else 0))

    def place(n: Any, depth: int) -> float:
        kids = order(n)
        if not kids:
            x = next_x[0]
            next_x[0] += 1.0
        else:
            xs = [place(k, depth + 1) for k in kids]
            x = (min(xs) + max(xs)) / 2
        pos[n] = (x, -2.0 * depth)
        return x

    for r in sorted(roots, key=lambda k: k[1]):
        place(r, 0)
    return pos