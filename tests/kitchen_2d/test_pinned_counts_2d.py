"""Pinned effort of HPN on the named 2-D problems: exact, deterministic counts, and the goals themselves.

Like ``tests/core/test_pinned_counts.py`` for the 1-D kitchen: primitive
steps, node expansions, PLAN calls and the longest plan of every named 2-D
problem (default sizes, seed 0, and cook(16, 8)) are pinned *exactly*, in the
kinematic world for the arm robot (the default) and for the carrier, in the
physics world without disturbances, and for one
problem with the physics world's default disturbances (where the shoves are
counted too, so a run that was never disturbed cannot pass for one). Each
problem's goal is pinned as its set of fluents, written as strings, so a
named problem that loses (or gains) a goal fluent is caught.

A CHANGE OF ANY NUMBER HERE MUST BE DELIBERATE: when the routes, places, a
generator or an operator change on purpose, print the current tables with

    PYTHONPATH=. python -m tests.kitchen_2d.test_pinned_counts_2d

check that the new counts are what the change is meant to do (and say so in
the commit message), then paste them over the tables below.
"""

from __future__ import annotations

import pytest

from hpn import hpn, kitchens
from hpn.problems import kitchen_2d as problems

Key = tuple[str, tuple[tuple[str, int], ...]]

#: Every named problem at its default size, and cook(16, 8); seed 0.
CASES: tuple[Key, ...] = (*((name, ()) for name in problems.names()), ("cook", (("objects", 16), ("cook", 8))))

#: (problem, parameters) -> (primitive steps, expansions, PLAN calls, longest plan), kinematic world,
#: the arm robot (separate Move, Pick and Place primitives: about three per carry).
KINEMATIC: dict[Key, tuple[int, int, int, int]] = {
    ("swap", ()): (9, 33, 12, 4),
    ("wash", ()): (12, 47, 19, 3),
    ("wash_all", ()): (18, 69, 27, 6),
    ("clean_house", ()): (28, 104, 42, 5),
    ("clean_and_tidy", ()): (39, 159, 57, 13),
    ("cook", ()): (50, 190, 70, 12),
    ("mirror", ()): (18, 75, 23, 8),
    ("pass", ()): (9, 34, 12, 6),
    ("obstructed_grasp", ()): (6, 22, 10, 3),
    ("doorway_grasp", ()): (3, 11, 5, 3),
    ("corner_grasp", ()): (3, 9, 5, 3),
    ("cook", (("objects", 16), ("cook", 8))): (100, 376, 139, 24),
}

#: The same for the carrier (one primitive per carry). Measured on the exact free space
#: (visibility-graph routes, placement-set vertices, PickPlace's level-0 "destination clear"); on the
#: 0.2 m lattice before it: swap (3, 10, 6, 2), clean_and_tidy (22, 88, 44, 13), cook(16, 8) (57, 275, 115, 24).
CARRIER: dict[Key, tuple[int, int, int, int]] = {
    ("swap", ()): (3, 12, 6, 4),
    ("wash", ()): (5, 23, 12, 3),
    ("wash_all", ()): (9, 38, 18, 6),
    ("clean_house", ()): (14, 58, 28, 5),
    ("clean_and_tidy", ()): (18, 81, 36, 13),
    ("cook", ()): (22, 90, 42, 12),
    ("mirror", ()): (6, 28, 11, 8),
    ("pass", ()): (5, 22, 8, 6),
    ("obstructed_grasp", ()): (2, 10, 6, 2),
    ("doorway_grasp", ()): (1, 4, 3, 2),
    ("corner_grasp", ()): (1, 4, 3, 2),
    ("cook", (("objects", 16), ("cook", 8))): (44, 180, 83, 24),
}

#: The same in the physics world without disturbances, for PHYSICS_ROBOT (the arm): the kinematic world's
#: counts on every problem but cook(16, 8), which expands 4 nodes more for the same primitives (routes leave
#: a contact without pressing into it, so no box is nudged out of its place).
PHYSICS: dict[Key, tuple[int, int, int, int]] = {
    ("swap", ()): (9, 33, 12, 4),
    ("wash", ()): (12, 47, 19, 3),
    ("wash_all", ()): (18, 69, 27, 6),
    ("clean_house", ()): (28, 104, 42, 5),
    ("clean_and_tidy", ()): (39, 159, 57, 13),
    ("cook", ()): (50, 190, 70, 12),
    ("mirror", ()): (18, 75, 23, 8),
    ("pass", ()): (9, 34, 12, 6),
    ("obstructed_grasp", ()): (6, 22, 10, 3),
    ("doorway_grasp", ()): (3, 11, 5, 3),
    ("corner_grasp", ()): (3, 9, 5, 3),
    ("cook", (("objects", 16), ("cook", 8))): (100, 377, 139, 24),
}

#: Physics with ``Disturbances.default(0)``: (steps, expansions, PLAN calls, longest plan, shoves).
DISTURBED: dict[Key, tuple[int, int, int, int, int]] = {
    ("clean_and_tidy", ()): (42, 178, 68, 13, 6),
}

#: Each problem's goal, its fluents as strings (sorted).
GOALS: dict[Key, tuple[str, ...]] = {
    ("swap", ()): (
        "ObjLoc(a, 6.5375, 0.625)", "ObjLoc(b, 5.7125, 0.625)",
    ),
    ("wash", ()): (
        "Clean(a)", "In(a, pantry)",
    ),
    ("wash_all", ()): (
        "Clean(d0)", "Clean(d1)", "Clean(d2)", "In(d0, pantry)", "In(d1, pantry)", "In(d2, pantry)",
    ),
    ("clean_house", ()): (
        "Clean(d0)", "Clean(d1)", "Clean(d2)", "Clean(d3)", "Clean(d4)",
    ),
    ("clean_and_tidy", ()): (
        "Clean(d0)", "Clean(d1)", "Clean(d2)", "Clean(d3)", "Clean(d4)", "Clean(d5)", "ClearX(table, {})",
        "In(d0, pantry)", "In(d1, pantry)", "In(d2, pantry)", "In(d3, pantry)", "In(d4, pantry)",
        "In(d5, pantry)",
    ),
    ("cook", ()): (
        "Cooked(t0)", "Cooked(t1)", "Cooked(t2)", "Cooked(t3)", "In(t0, pantry)", "In(t1, pantry)",
        "In(t2, pantry)", "In(t3, pantry)",
    ),
    ("mirror", ()): (
        "ObjLoc(m0, 3.35, 0.4)", "ObjLoc(m1, 2.85, 0.4)", "ObjLoc(m2, 2.35, 0.4)", "ObjLoc(m3, 1.85, 0.4)",
    ),
    ("pass", ()): (
        "Cooked(a)", "ObjLoc(a, 2.1, 4.125)", "ObjLoc(b, 2.6, 4.125)",
    ),
    ("obstructed_grasp", ()): (
        "In(b1, counter)",
    ),
    ("doorway_grasp", ()): (
        "In(box, shelf)",
    ),
    ("corner_grasp", ()): (
        "In(box, table)",
    ),
    ("cook", (("objects", 16), ("cook", 8))): (
        "Cooked(t0)", "Cooked(t1)", "Cooked(t2)", "Cooked(t3)", "Cooked(t4)", "Cooked(t5)", "Cooked(t6)",
        "Cooked(t7)", "In(t0, pantry)", "In(t1, pantry)", "In(t2, pantry)", "In(t3, pantry)",
        "In(t4, pantry)", "In(t5, pantry)", "In(t6, pantry)", "In(t7, pantry)",
    ),
}


def _id(key: Key) -> str:
    name, params = key
    return f"{name}({', '.join(f'{k}={v}' for k, v in params)})"


#: The robot each physics table is measured with.
PHYSICS_ROBOT = "arm"


def measure(key: Key, world: str = "kinematic", disturb: bool = False,
            robot: str = "arm") -> tuple[tuple[int, int, int, int], int]:
    """Run HPN on the problem in ``world``; check it solved and the goal holds there; return counts and shoves."""
    name, params = key
    p = problems.make(name, **dict(params), robot=robot)
    w = kitchens.get("kitchen_2d").make_world(p.state, world, disturb=disturb, seed=0)
    r = hpn(w, p.goal, p.domain())
    assert r.solved, f"{_id(key)} in {world}{' disturbed' if disturb else ''}: {r.failure}"
    assert p.goal.holds(w.observe())
    shoves = sum(len(e.disturbed) for e in getattr(w, "trace", []))
    return (r.primitive_steps, r.expansions, r.plan_calls, r.longest_plan), shoves


def goal_strings(key: Key) -> tuple[str, ...]:
    name, params = key
    return tuple(sorted(str(f) for f in problems.make(name, **dict(params)).goal))


def test_every_named_problem_is_pinned() -> None:
    for table in (KINEMATIC, CARRIER, PHYSICS, GOALS):
        assert set(table) == set(CASES), sorted(map(_id, set(CASES) ^ set(table)))


@pytest.mark.parametrize("key", CASES, ids=[_id(k) for k in CASES])
def test_pinned_goal(key: Key) -> None:
    got = goal_strings(key)
    assert got == GOALS[key], f"{_id(key)}: goal {got}, pinned {GOALS[key]}"


@pytest.mark.parametrize("key", CASES, ids=[_id(k) for k in CASES])
def test_pinned_counts_kinematic(key: Key) -> None:
    got, shoves = measure(key)
    assert shoves == 0
    assert got == KINEMATIC[key], (f"{_id(key)} kinematic: (steps, expansions, plan calls, longest plan) = {got}, "
                                   f"pinned {KINEMATIC[key]}; if deliberate, re-pin (see the module docstring)")


@pytest.mark.parametrize("key", CASES, ids=[_id(k) for k in CASES])
def test_pinned_counts_carrier(key: Key) -> None:
    got, shoves = measure(key, robot="carrier")
    assert shoves == 0
    assert got == CARRIER[key], (f"{_id(key)} carrier: (steps, expansions, plan calls, longest plan) = {got}, "
                                 f"pinned {CARRIER[key]}; if deliberate, re-pin (see the module docstring)")


@pytest.mark.parametrize("key", CASES, ids=[_id(k) for k in CASES])
def test_pinned_counts_physics(key: Key) -> None:
    got, shoves = measure(key, "physics", robot=PHYSICS_ROBOT)
    assert shoves == 0
    assert got == PHYSICS[key], (f"{_id(key)} physics: (steps, expansions, plan calls, longest plan) = {got}, "
                                 f"pinned {PHYSICS[key]}; if deliberate, re-pin (see the module docstring)")


@pytest.mark.parametrize("key", list(DISTURBED), ids=[_id(k) for k in DISTURBED])
def test_pinned_counts_physics_disturbed(key: Key) -> None:
    got, shoves = measure(key, "physics", disturb=True, robot=PHYSICS_ROBOT)
    assert shoves > 0, "the default disturbances shoved nothing"
    assert (*got, shoves) == DISTURBED[key], (
        f"{_id(key)} physics disturbed: (steps, expansions, plan calls, longest plan, shoves) = {(*got, shoves)}, "
        f"pinned {DISTURBED[key]}; if deliberate, re-pin (see the module docstring)")


def tables() -> str:
    """The current tables as Python source, to paste over the pinned ones."""
    lines = []
    for title, world, robot in (("KINEMATIC", "kinematic", "arm"), ("CARRIER", "kinematic", "carrier"),
                                ("PHYSICS", "physics", PHYSICS_ROBOT)):
        lines.append(f"{title}: dict[Key, tuple[int, int, int, int]] = {{")
        lines += [f"    {key!r}: {measure(key, world, robot=robot)[0]!r}," for key in CASES]
        lines.append("}")
    lines.append("DISTURBED: dict[Key, tuple[int, int, int, int, int]] = {")
    for key in DISTURBED:
        got, shoves = measure(key, "physics", disturb=True, robot=PHYSICS_ROBOT)
        lines.append(f"    {key!r}: {(*got, shoves)!r},")
    lines.append("}")
    lines.append("GOALS: dict[Key, tuple[str, ...]] = {")
    for key in CASES:
        lines.append(f"    {key!r}: (")
        row = "       "
        for f in goal_strings(key):
            if len(row) + len(f) + 4 > 110:
                lines.append(row)
                row = "       "
            row += f" {f!r},"
        lines += [row, "    ),"]
    lines.append("}")
    return "\n".join(lines).replace("'", '"')


if __name__ == "__main__":
    print(tables())
