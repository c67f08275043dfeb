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
    #: Why a failed call stopped (its :class:`~hpn.errors.PlanningFailure`'s ``reason``: ``"node budget"``,
    #: ``"time budget"``, ``"exhausted"``, ...); empty for a plan.
    stop: str = ""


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

    def draw(self, ax: Any = None, *, max_label: int = 38, compact: bool | None = None) -> Any:
        """Draw the tree with matplotlib (no graphviz): PLAN calls as boxes, their steps beneath.

        Plan calls are coloured by kind and outcome (green ok, orange replan,
        purple fallback, red failed); failed calls show the start of their
        reason. Returns the axes. Trees of more than 30 calls (or with
        ``compact=True``) are drawn as layers instead, one row per call and
        one column per depth, each call abbreviated to one line (its kind,
        steps, expansions and the start of its goal), with a legend: legible
        at any size, as the outline is.
        """
        if compact or (compact is None and len(self.records) > 30):
            return self._draw_layers(ax, max_label=max(max_label, 60))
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


    def _draw_layers(self, ax: Any = None, *, max_label: int = 60) -> Any:
        """One row per PLAN call in call order, indented by depth: the layered view of a large tree."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import Patch

        recs = self.records
        depth = max((r.depth for r in recs), default=0)
        col = 0.9  # inches per depth level
        if ax is None:
            fig = Figure(figsize=(col * depth + 6.5, 0.22 * len(recs) + 1.2))
            FigureCanvasAgg(fig)
            ax = fig.subplots()
            fig.subplots_adjust(left=0.01, right=0.99, top=1 - 0.3 / fig.get_size_inches()[1], bottom=0.005)
        colours = {"plan": "#b8e186", "replan": "#fdb863", "fallback": "#c2a5cf"}
        row = {r.id: i for i, r in enumerate(recs)}
        for i, r in enumerate(recs):
            y = -i
            if r.parent is not None and r.parent in row:
                py = -row[r.parent]
                ax.plot([r.depth - 1 + 0.05, r.depth - 1 + 0.05, r.depth - 0.02], [py - 0.3, y, y],
                        color="#999999", lw=0.6, zorder=1)
            goal = repr(r.goal)
            text = (f"#{r.id} {r.kind}: {len(r.steps)} steps, {r.expansions} exp  " if r.ok
                    else f"#{r.id} {r.kind} FAILED  ") + goal
            if len(text) > max_label:
                text = text[: max_label - 3] + "..."
            fc = colours.get(r.kind, "#dddddd") if r.ok else "#f4a582"
            ax.text(r.depth, y, text, ha="left", va="center", fontsize=7, zorder=3, family="monospace",
                    bbox={"boxstyle": "round,pad=0.2", "fc": fc, "ec": "#444444", "lw": 0.5})
        ax.legend(handles=[Patch(fc=c, ec="#444444", label=k) for k, c in colours.items()]
                  + [Patch(fc="#f4a582", ec="#444444", label="failed")],
                  loc="upper right", fontsize=7, frameon=False, ncols=4)
        ax.set_axis_off()
        ax.set_xlim(-0.2, depth + 6.5 / col)
        ax.set_ylim(-len(recs), 1.2)
        return ax

    def to_html(self, max_goal_chars: int = 160, *, frame_ranges: dict[int, tuple[int, int]] | None = None,
                jump: str = "") -> str:
        """The tree as collapsible HTML (``<details>`` per PLAN call; no script needed): each call shows
        its kind, outcome, expansions and seconds, and opens on its goal, levels, steps (with the calls
        refining them nested under them) and failures. For notebooks: ``IPython.display.HTML(...)``."""
        import html

        kids: dict[tuple[int, int | None], list[PlanRecord]] = {}
        for r in self.records:
            if r.parent is not None:
                kids.setdefault((r.parent, r.parent_step), []).append(r)
        failed: dict[tuple[int, int], list[Failure]] = {}
        for fl in self.failures:
            failed.setdefault((fl.plan, fl.step), []).append(fl)

        def node(r: PlanRecord) -> str:
            goal = repr(r.goal)
            short = goal if len(goal) <= max_goal_chars else goal[: max_goal_chars - 3] + "..."
            head = (f"#{r.id} {r.kind}: {len(r.steps)} steps, {r.expansions} expanded, {r.seconds:.3f} s"
                    if r.ok else f"#{r.id} {r.kind} FAILED ({r.expansions} expanded): {r.reason}")
            colour = "#2d7d2d" if r.ok else "#b2182b"
            link = ""
            if frame_ranges and jump and r.id in frame_ranges:
                a, b = frame_ranges[r.id]
                link = (f' <a href="#" onclick="{jump}({a}); return false;">frames {a}-{b}</a>')
            parts = [f'<details{" open" if r.depth == 0 else ""} style="margin-left:1em">',
                     f'<summary style="color:{colour}">{html.escape(head)}{link}</summary>',
                     f"<div><b>goal</b> {html.escape(short)}</div>"]
            if r.levels:
                parts.append("<div><b>levels</b> " + html.escape(", ".join(f"{k}@{v}" for k, v in r.levels[:12]))
                             + (" ..." if len(r.levels) > 12 else "") + "</div>")
            if r.ok and r.reason:
                parts.append(f"<div><b>because</b> {html.escape(r.reason)}</div>")
            parts.append("<ol>")
            for i, step in enumerate(r.steps):
                parts.append(f"<li>{html.escape(step)}")
                for fl in failed.get((r.id, i), ()):
                    parts.append(f'<div style="color:#b2182b">! after primitive {fl.primitives}: '
                                 f"{html.escape(fl.reason)} -> {html.escape(str(fl.learned))}</div>")
                parts.extend(node(k) for k in kids.get((r.id, i), ()))
                parts.append("</li>")
            parts.append("</ol>")
            parts.extend(node(k) for k in kids.get((r.id, None), ()))
            parts.append("</details>")
            return "".join(parts)

        roots = [r for r in self.records if r.parent is None]
        return '<div class="hpn-plan-tree" style="font-family:monospace;font-size:12px">' + \
            "".join(node(r) for r in roots) + "</div>"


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