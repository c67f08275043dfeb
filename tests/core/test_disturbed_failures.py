"""Failure memory and disturbances: a failure a disturbance caused is not learned, one that repeats is.

The domain is the boxes-on-a-shelf example (``examples/replay_custom.py``):
three boxes, each slid to its place, in a :class:`~hpn.FunctionWorld` whose
disturbance hook is scripted here. HPN is told of a disturbance by the world
(``FunctionWorld.disturbances``; the kitchens' trace entries carry
``disturbed``), and then neither counts the failure of the primitive just run
nor keeps the counts of earlier ones.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

from hpn import FunctionWorld, hpn
from hpn.memory import Memory
from hpn.operators.base import Bindings, OperatorInstance

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
sys.path.insert(0, str(EXAMPLES))
import replay_custom as boxes

del sys.path[0]


def shove_after(steps: dict[int, tuple[str, float]]):
    """A disturbance hook: after primitive ``k`` in ``steps``, put the named box at the given x."""

    def hook(state: dict, step: int, rng: random.Random) -> dict | None:
        if step not in steps:
            return None
        box, x = steps[step]
        state[box] = x
        return state

    return hook


def stuck(box: str):
    """A slide that reports success but never moves ``box`` (every other box slides)."""

    def slide(state: dict, b: str, x: float) -> str | None:
        return None if b == box else boxes.slide(state, b, x)

    return slide


def learned(result) -> list[str]:
    return [f.learned.split(" ")[0] for f in result.failures]


def test_a_slide_a_shove_undoes_twice_is_done_again_not_excluded() -> None:
    # The plan slides c first; right after each of its first two slides c is shoved back to its start.
    start = boxes.START["c"]
    w = FunctionWorld(dict(boxes.START), {"slide": boxes.slide}, disturb=shove_after({1: ("c", start),
                                                                                         2: ("c", start)}))
    r = hpn(w, boxes.goal(), boxes.domain())
    assert r.solved, r.failure
    assert w.disturbances == [1, 2]
    assert r.primitive_steps == 5  # c three times, then b and a
    assert [cmd[1] for cmd, _ in w.trace] == ["c", "c", "c", "b", "a"]
    assert learned(r) == ["not", "not"]
    assert all("not counted: disturbed" in f.learned for f in r.failures)


def test_a_slide_that_never_works_undisturbed_is_excluded() -> None:
    w = FunctionWorld(dict(boxes.START), {"slide": stuck("c")})
    r = hpn(w, boxes.goal(), boxes.domain())
    assert not r.solved
    assert [cmd[1] for cmd, _ in w.trace] == ["c", "c"]
    assert learned(r)[:2] == ["retry", "excluded"]


def test_a_shove_after_a_failure_is_not_counted_but_the_repeats_after_it_are() -> None:
    # c never moves; after the first slide an unrelated box (a) is shoved: that failure is not counted,
    # the next two (undisturbed) are, and exclude the slide.
    w = FunctionWorld(dict(boxes.START), {"slide": stuck("c")}, disturb=shove_after({1: ("a", 0.35)}))
    r = hpn(w, boxes.goal(), boxes.domain())
    assert not r.solved
    assert w.disturbances == [1]
    assert [cmd[1] for cmd, _ in w.trace] == ["c", "c", "c"]
    assert learned(r)[:3] == ["not", "retry", "excluded"]
    assert "disturbed (the world)" in r.failures[0].learned


def test_a_step_started_again_after_a_shove_elsewhere_makes_progress() -> None:
    """The example's ``--seed 7``: c is nudged off its place after the slides of other boxes, twice.
    Before, the third start of c's slide in one plan was "no progress" and excluded it: unsolved."""
    r = boxes.main(["--seed", "7"])
    assert r.solved and r.primitive_steps == 5
    assert not any(f.kind == "no progress" for f in r.failures)


def _slide(box: str, x: float) -> OperatorInstance:
    (op,) = boxes.domain().operators
    return OperatorInstance(op, boxes.At(box, x), Bindings.of(box=box, x=x), 0)


def test_memory_forgets_counts_when_the_world_changed_and_keeps_exclusions() -> None:
    m = Memory(tol=0.01)
    c, a = _slide("c", 3.7), _slide("a", 2.4)
    assert m.primitive_failed(c, 2, (), "no effect")[0].startswith("retry (failure 1 of 2)")
    assert m.primitive_failed(a, 2, (), "no effect")[0].startswith("retry")
    assert m.primitive_failed(a, 2, (), "no effect")[0].startswith("excluded")
    m.world_changed()
    assert m.blocks(a)  # an exclusion stays
    assert m.primitive_failed(c, 2, (), "no effect") == ("retry (failure 1 of 2)", False)  # the count did not
    # A disturbed failure is not counted, and forgets the counts before it.
    assert m.primitive_failed(c, 2, (), "no effect", ("b",)) == ("not counted: disturbed (b) right after it", False)
    assert m.primitive_failed(c, 2, (), "no effect")[0] == "retry (failure 1 of 2)"
    assert not m.blocks(c)
