"""Pinned effort of HPN in the kinematic world: exact, deterministic counts.

Primitive steps, node expansions and PLAN calls of an undisturbed kinematic
run do not depend on timing or hashing, so they are pinned *exactly*: a loose
bound (say "<= 150 steps") lets a regression in plan quality pass unseen
(without the ``disturbs`` check on abstract Wash/Cook, cook(8, 4) takes 41
steps instead of 27 and every bound in the suite still holds).

A CHANGE OF ANY NUMBER IN ``PINNED`` OR ``FLAT`` MUST BE DELIBERATE: when the planner,
the heuristic, a generator or an operator changes on purpose, re-run
``python -m pytest tests/core/test_pinned_counts.py``, check that the new counts
are what the change is meant to do (and say so in the commit message), then
update the table (and the README's measurements if they move).
"""

from __future__ import annotations

import pytest

from hpn import HPNConfig, PlannerConfig, hpn
from hpn.problems import kitchen_1d as problems
from hpn.world.kitchen_1d.kinematic import KinematicWorld

#: (problem, parameters) -> (primitive steps, expansions, PLAN calls, longest plan).
PINNED: dict[tuple[str, tuple[tuple[str, int], ...]], tuple[int, int, int, int]] = {
    # Measured at 44bb715; the cook rows again when exact places became re-achievable on the line
    # (one or two more expansions: a true ObjLoc is tried for re-achievement once; same plans).
    ("cook", (("objects", 4), ("cook", 2))): (13, 55, 27, 6),
    ("cook", (("objects", 6), ("cook", 3))): (20, 82, 40, 9),
    ("cook", (("objects", 8), ("cook", 4))): (27, 109, 53, 12),
    ("cook", (("objects", 20), ("cook", 10), ("seed", 0))): (69, 273, 131, 30),
    ("wash", ()): (6, 24, 13, 4),
    ("wash", (("objects", 5), ("seed", 3))): (7, 28, 15, 5),
    ("wash_all", ()): (11, 46, 23, 6),
    ("pack", (("objects", 4), ("seed", 1))): (4, 21, 10, 4),
}

#: The same for flat mode (``HPNConfig(flat=True)``: one PLAN call, every precondition at once, the
#: CountFalse heuristic flat mode defaults to), under the node budget of ``FLAT_CONFIG``. Measured at
#: the commit that made CountFalse flat mode's heuristic (the default heuristic took 73756 expansions
#: on cook(4, 1) seed 0, 292 on wash, 21 on pack(seed=0); the first release's flat planner 2120 on
#: cook(4, 1)). Pinned so that the baseline the README compares HPN against cannot weaken unseen.
FLAT: dict[tuple[str, tuple[tuple[str, int], ...]], tuple[int, int, int, int]] = {
    ("cook", (("objects", 4), ("cook", 1), ("seed", 0))): (8, 14471, 1, 15),
    ("cook", (("objects", 4), ("cook", 1), ("seed", 1))): (8, 14384, 1, 15),
    ("wash", ()): (6, 345, 1, 14),
    ("wash", (("objects", 5), ("seed", 3))): (7, 561, 1, 17),
    ("pack", (("objects", 4), ("seed", 1))): (4, 80, 1, 11),
    ("pack", (("seed", 0),)): (3, 36, 1, 8),
}

#: The bench's flat budget (``--flat-nodes 20000``); the time budget is generous so that the node
#: budget, which is deterministic, is the one that binds.
FLAT_CONFIG = HPNConfig(flat=True, planner=PlannerConfig(max_expansions=20000, max_seconds=300.0))


def _id(key: tuple) -> str:
    name, params = key
    return f"{name}({', '.join(f'{k}={v}' for k, v in params)})"


@pytest.mark.parametrize(("key", "expected"), list(PINNED.items()), ids=[_id(k) for k in PINNED])
def test_pinned_counts_of_undisturbed_kinematic_runs(key: tuple, expected: tuple[int, int, int, int]) -> None:
    name, params = key
    p = problems.make(name, **dict(params))
    world = KinematicWorld(p.state)
    r = hpn(world, p.goal, p.domain())
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())
    got = (r.primitive_steps, r.expansions, r.plan_calls, r.longest_plan)
    assert got == expected, (
        f"{name}{dict(params)}: (steps, expansions, plan calls, longest plan) = {got}, pinned {expected}; "
        "if the change is deliberate, update PINNED (see the module docstring)"
    )


@pytest.mark.parametrize(("key", "expected"), list(FLAT.items()), ids=[_id(k) for k in FLAT])
def test_pinned_counts_of_flat_runs(key: tuple, expected: tuple[int, int, int, int]) -> None:
    """Flat mode's plan is executed in the kinematic world and its goal checked there, not only found."""
    name, params = key
    p = problems.make(name, **dict(params))
    world = KinematicWorld(p.state)
    r = hpn(world, p.goal, p.domain(), FLAT_CONFIG)
    assert r.solved, r.failure
    assert p.goal.holds(world.observe())
    got = (r.primitive_steps, r.expansions, r.plan_calls, r.longest_plan)
    assert got == expected, (
        f"flat {name}{dict(params)}: (steps, expansions, plan calls, longest plan) = {got}, pinned {expected}; "
        "if the change is deliberate, update FLAT (see the module docstring)"
    )


def test_flat_mode_defaults_to_count_false_and_leaves_a_chosen_heuristic_alone() -> None:
    """Only a flat run's PLAN calls switch heuristic, and only when none is named."""
    from hpn.heuristic import CountFalse, GoalRegressionHeuristic

    assert FLAT_CONFIG.search.heuristic is CountFalse
    assert HPNConfig().search == HPNConfig().planner
    chosen = HPNConfig(flat=True, planner=PlannerConfig(heuristic=GoalRegressionHeuristic))
    assert chosen.search.heuristic is GoalRegressionHeuristic


def test_counts_do_not_depend_on_string_hashing() -> None:
    """Same problem, different ``PYTHONHASHSEED``: same plan tree. pack(seed=0) used to take 16 or 21
    expansions by hash seed (the kitchen's rank remembers the parking direction of the first fluent it
    is asked about, and the planner asked in set order)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("from hpn import hpn\nfrom hpn.problems import kitchen_1d as problems\n"
            "from hpn.world.kitchen_1d.kinematic import KinematicWorld\n"
            "p = problems.make('pack', seed=0); r = hpn(KinematicWorld(p.state), p.goal, p.domain())\n"
            "print(r.expansions, r.primitive_steps, [x.steps for x in r.tree.records])")
    root = str(Path(__file__).resolve().parents[2])
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                           env={**os.environ, "PYTHONHASHSEED": str(h), "PYTHONPATH": root}).stdout
            for h in (0, 1, 2, 3)}
    assert len(outs) == 1, outs
