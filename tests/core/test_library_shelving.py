"""The library-shelving example: a user's geometric domain on a line of its own, by the guide alone."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from hpn import Goal, In, InconsistentGoal, hpn, plan
from hpn.geometry.line import Line

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "library_shelving"))
import shelving

sys.path.pop(0)


@pytest.mark.parametrize(("n", "ordered"), [(5, False), (8, True)], ids=["stacks", "call-number order"])
def test_shelving_plans_and_executes_at_the_minimum(n: int, ordered: bool) -> None:
    """Each book: to the desk, label (which also dusts it), to the stacks; nothing passes anything."""
    problem = shelving.Shelving(n)
    goal, domain = problem.goal(ordered), problem.domain()
    top = plan(problem.start, goal, domain)
    assert [s.op.name for s in top.steps] == ["Label", "In"] * n  # no Dust: labelling dusts
    assert top.expansions == 2 * n
    world = problem.world()
    result = hpn(world, goal, domain)
    assert result.solved and goal.holds(world.observe())
    assert result.primitive_steps == 3 * n
    assert [c[0] for c, _ in world.trace] == ["slide", "label", "slide"] * n
    assert all(outcome.ok for _, outcome in world.trace)
    xs = [world.observe()[b.name].x for b in problem.books]
    assert xs == sorted(xs)  # the books kept their order on the shelf
    if ordered:
        for b, section in zip(problem.books, problem.sections):
            assert In(b, section).holds(world.observe())


def test_shelving_uses_the_library_as_it_is() -> None:
    """No adapter, no subclass: a Line of its own, the state a plain dataclass without ``held``."""
    assert type(shelving.SHELF) is Line and (shelving.SHELF.tol, shelving.SHELF.clear) == (0.1, 0.4)
    problem = shelving.Shelving(3)
    assert not hasattr(problem.start, "held") and not hasattr(problem.start, "layout")
    assert problem.domain().spaces == (shelving.SHELF,)


def test_a_call_number_order_the_books_cannot_reach_is_refused() -> None:
    """Sections in reverse order: every pair is fine, but the books would have to pass each other."""
    problem = shelving.Shelving(3)
    goal = Goal(frozenset(In(b, s) for b, s in zip(problem.books, reversed(problem.sections))))
    with pytest.raises(InconsistentGoal, match="never pass each other along the shelf") as e:
        plan(problem.start, goal, problem.domain())
    assert "counter" not in str(e.value)
