"""The plan tree is readable: a layered drawing for large trees, collapsible HTML for notebooks."""

from __future__ import annotations

import re

from hpn import hpn
from hpn.problems import kitchen_1d as problems
from hpn.world.kitchen_1d.kinematic import KinematicWorld


def _big_tree():  # noqa: ANN202
    p = problems.make("cook", objects=20, cook=10)
    r = hpn(KinematicWorld(p.state), p.goal, p.domain())
    assert r.solved and len(r.tree.records) > 100
    return r.tree


def test_a_tree_of_over_100_calls_is_drawn_legibly() -> None:
    """Every label horizontal, at least 6 pt, and no two labels overlapping on the rendered page."""
    tree = _big_tree()
    ax = tree.draw()
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = [t for t in ax.texts if t.get_text()]
    assert len(texts) == len(tree.records)  # one label per PLAN call
    assert all(t.get_fontsize() >= 6 and t.get_rotation() == 0 for t in texts)
    boxes = sorted((t.get_window_extent(renderer) for t in texts), key=lambda b: b.y0)
    for a, b in zip(boxes, boxes[1:]):
        assert not a.overlaps(b), (a, b)
    assert ax.get_legend() is not None


def test_small_trees_keep_the_boxes_and_steps_drawing() -> None:
    p = problems.make("wash")
    r = hpn(KinematicWorld(p.state), p.goal, p.domain())
    ax = r.tree.draw()
    assert any(t.get_rotation() == 90 for t in ax.texts)  # the step labels under each call


def test_the_html_tree_nests_every_call_under_its_step() -> None:
    tree = _big_tree()
    html = tree.to_html()
    assert html.count("<details") == len(tree.records) == html.count("</details>")
    assert html.count("<summary") == len(tree.records)
    first = tree.records[0]
    assert f"#{first.id} {first.kind}: {len(first.steps)} steps" in html
    # a child call sits inside its parent's step list
    child = next(r for r in tree.records if r.parent == 0)
    m = re.search(rf"#0 plan.*?<ol>.*?#{child.id} ", html, re.S)
    assert m is not None
