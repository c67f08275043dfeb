"""Draw a 2-D kitchen state from above with matplotlib (on a plain Figure: no backend is switched).

>>> from hpn.problems import kitchen_2d as problems_2d
>>> ax = draw_state(problems_2d.make("swap").state)
>>> ax.get_title()
''
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from hpn.geometry.plane import Area
from hpn.world.kitchen_2d.state import ROBOT_RADIUS, State

__all__ = ["draw_state", "REGION_COLOURS", "STATE_COLOURS"]

#: Fill colours of the regions by name (others: light grey).
REGION_COLOURS = {"pantry": "#d9c7a7", "sink": "#a9cce3", "stove": "#f5b7b1", "table": "#d5dbdb",
                  "counter": "#e8e1d3", "counter_right": "#e8e1d3"}
#: Box colours: dirty, clean, cooked.
STATE_COLOURS = {"dirty": "#8d6e63", "clean": "#5dade2", "cooked": "#e67e22"}


def _patch(area: Area, **kw: Any) -> list[Any]:
    from matplotlib.patches import Polygon as MplPolygon

    geoms = getattr(area.geom, "geoms", [area.geom])
    return [MplPolygon(list(g.exterior.coords), closed=True, **kw) for g in geoms]


def draw_state(state: State, ax: Any = None, *, sweeps: Sequence[Area] = (),
                    path: Sequence[tuple[float, float]] = (), title: str = "") -> Any:
    """Draw ``state`` on ``ax`` (a new Agg figure if None) and return the axes.

    Regions are filled and named, walls and fixed furniture dark grey, boxes
    coloured dirty / clean / cooked and named, the held one outlined in red,
    the robot a dark disc; ``sweeps`` are shaded and ``path`` drawn as a line.
    """
    if ax is None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        x0, y0, x1, y1 = state.plan.floor.bounds
        fig = Figure(figsize=(max(4.0, 1.1 * (x1 - x0)), max(3.0, 1.1 * (y1 - y0))))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
    for p in _patch(state.plan.floor, facecolor="white", edgecolor="black", lw=2):
        ax.add_patch(p)
    for r in state.plan.regions:
        for p in _patch(r, facecolor=REGION_COLOURS.get(r.name, "#eeeeee"), edgecolor="#777777", lw=0.8):
            ax.add_patch(p)
        rx0, ry0, rx1, ry1 = r.bounds
        ax.text((rx0 + rx1) / 2, ry1 - 0.04, r.name, ha="center", va="top", fontsize=7, color="#555555")
    for o in state.plan.obstacles:
        for p in _patch(o, facecolor="#555555", edgecolor="black"):
            ax.add_patch(p)
    for s in sweeps:
        for p in _patch(s, facecolor="#f1c40f", alpha=0.3, edgecolor="#b7950b", lw=0.8):
            ax.add_patch(p)
    if path:
        ax.plot([q[0] for q in path], [q[1] for q in path], "-", color="#b7950b", lw=1.2)
    from matplotlib.patches import Circle, Rectangle

    for t in state.objects:
        kind = "cooked" if t.cooked else ("clean" if t.clean else "dirty")
        held = state.held == t.name
        ax.add_patch(Rectangle((t.x - t.w / 2, t.y - t.h / 2), t.w, t.h, facecolor=STATE_COLOURS[kind],
                               edgecolor="red" if held else "black", lw=2 if held else 0.8))
        ax.text(t.x, t.y, t.name, ha="center", va="center", fontsize=7, color="white")
    ax.add_patch(Circle(state.robot, ROBOT_RADIUS, facecolor="#2c3e50", alpha=0.8))
    x0, y0, x1, y1 = state.plan.floor.bounds
    ax.set_xlim(x0 - 0.1, x1 + 0.1)
    ax.set_ylim(y0 - 0.1, y1 + 0.1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return ax
