"""The suite of drawn 2-D layouts: every witness reaches its goal; HPN solves the layouts it should.

Each layout of :mod:`hpn.problems.kitchen_2d_layouts` carries a hand-made
witness plan; executing it in the kinematic world is what makes the layout
feasible, so a failing witness is a bug in the suite. The witnesses' goals
are checked with :func:`~hpn.problems.kitchen_2d_layouts.unmet`, which checks
``In`` on a region that is not a box (an L, a table with a hole, a region in
two parts) with shapely directly: ``In.holds`` is wrong for such regions
today (``Area.covers_geom`` grows them with mitred joins), and this test must
stay right once that is fixed.

``KNOWN_UNSOLVED`` names the layouts HPN fails today (none), each asserted
to still fail: a layout that starts solving must be removed from the set, so
that the set only shrinks as fixes land. Solved layouts take exactly their
witness's number of primitives, but for the ones ``MORE_THAN_HAND`` lists.
"""

from __future__ import annotations

import json
from collections import Counter

import pytest
import shapely

from hpn import HPNConfig, hpn
from hpn.bench import layouts as bench_layouts
from hpn.bench import main as bench_main
from hpn.fluents.placement import In
from hpn.numbers import TOL
from hpn.problems import kitchen_2d_layouts as suite
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.state import Carry

LAYOUTS = suite.layouts()
NAMES = [x.name for x in LAYOUTS]

#: The layouts HPN does not solve in the kinematic world. When the suite was written, on the 0.2 m
#: lattice roadmap, 67 of 146 (doorways off the lattice, holed and two-part regions, storage with
#: little slack, alcoves, a box flush beside a doorway); on the exact free space, none.
KNOWN_UNSOLVED: frozenset[str] = frozenset()

#: Layouts solved with more primitives than their witness, with the count (exact: a change either way
#: must be deliberate). alcove_back: the abstract plan puts b in the alcove's free front slot before a
#: (the back one is blocked by clutter c), so b is moved out again to let a in (3 by hand; 7 before
#: PickPlace asked for its destination clear at level 0).
MORE_THAN_HAND = {"alcove_back_box0.4": 8, "alcove_back_box0.5": 8}

#: HPN's budget here: 40 PLAN calls (deterministic; the layouts solved today take at most 17), so that a
#: layout that replans without end (storage_l_slack5) fails in seconds instead of minutes.
CONFIG = HPNConfig(max_plan_calls=40)


def test_the_suite_is_deterministic_and_names_are_unique() -> None:
    again = suite.layouts()
    assert [x.name for x in again] == NAMES
    assert [x.witness for x in again] == [x.witness for x in LAYOUTS]
    assert [x.problem.goal for x in again] == [x.problem.goal for x in LAYOUTS]
    assert len(set(NAMES)) == len(NAMES)
    assert suite.by_name(NAMES[7]) is LAYOUTS[7]


def test_every_family_is_drawn_at_several_parameters() -> None:
    counts = Counter(x.family for x in LAYOUTS)
    assert set(counts) == set(suite.FAMILIES)
    assert all(n >= 4 for n in counts.values()), counts
    doors = [x for x in LAYOUTS if x.family == "doorway"]
    assert len(doors) == len(suite.DOOR_FACTORS) * len(suite.DOOR_OFFSETS)
    sizes = {x.problem.state["a"].w for x in doors}
    assert min(sizes) == 0.3 and max(sizes) == 0.8
    for f in suite.DOOR_FACTORS:  # every width sees every box size
        assert {x.problem.state["a"].w for x in doors if x.name.startswith(f"door_{f:g}x_")} == sizes
    # Non-box regions and obstacles are really drawn: an L, a hole, two parts, an L-shaped island.
    kinds = {r.geom.geom_type + ("+hole" if r.geom.geom_type == "Polygon" and r.geom.interiors else "")
             for x in LAYOUTS for r in x.problem.state.regions if not r.is_box}
    assert kinds == {"Polygon", "Polygon+hole", "MultiPolygon"}
    islands = [o for x in LAYOUTS if x.family == "island" for o in x.problem.state.plan.obstacles]
    assert islands and all(o.geom.convex_hull.area > o.geom.area + 0.1 for o in islands)


def test_touching_boxes_touch() -> None:
    """At the start, the touching family's boxes are flush (0 mm) against a wall or another box."""
    for x in (x for x in LAYOUTS if x.family == "touching"):
        s = x.problem.state
        walls = shapely.union_all([shapely.box(*s.plan.floor.bounds).exterior,
                                   *(o.geom for o in s.plan.obstacles)])
        for o in s.objects:
            fp = shapely.box(*o.rect)
            gaps = [fp.distance(walls)] + [fp.distance(shapely.box(*p.rect)) for p in s.objects if p is not o]
            assert min(gaps) <= 1e-9, (x.name, o.name, gaps)


@pytest.mark.parametrize("name", NAMES)
def test_witness_executes_to_the_goal(name: str) -> None:
    """Every carry of the witness is accepted by the kinematic world and the goal holds at the end."""
    x = suite.by_name(name)
    assert x.hand_count == len(x.witness) >= 1
    assert all(isinstance(c, Carry) for c in x.witness)
    r = suite.replay(x)
    assert len(r.outcomes) == x.hand_count
    assert all(o.ok for o in r.outcomes), r.message
    assert not r.unmet and r.ok, r.message
    for f in x.problem.goal:  # In on a non-box region: checked with shapely here, In.holds is not trusted
        if isinstance(f, In) and not f.region.is_box:
            x0, y0, x1, y1 = r.state[f.obj.name].rect
            assert f.region.geom.covers(shapely.box(x0 + TOL, y0 + TOL, x1 - TOL, y1 - TOL)), (name, f)
        else:
            assert f.holds(r.state), (name, f)


@pytest.mark.parametrize("name", NAMES)
def test_witness_needs_its_last_carry(name: str) -> None:
    """Without its last carry no witness reaches the goal: the goal check can fail."""
    x = suite.by_name(name)
    world = KinematicWorld(x.problem.state)
    assert all(world.execute(c).ok for c in x.witness[:-1])
    assert suite.unmet(x.problem.goal, world.observe())


def test_a_refused_carry_is_reported() -> None:
    """A witness whose carry hits a wall is not feasible, and says which carry and why."""
    x = suite.by_name("door_1.1x_at1.50_box0.7")
    (c,) = x.witness
    bad = suite.Layout(x.name, x.family, x.problem, (Carry(c.obj, (c.path[0], (4.8, c.path[0][1]))),))
    r = suite.replay(bad)
    assert not r.ok and r.message.startswith("carry 1 refused: collision")


def test_known_unsolved_names_layouts_of_the_suite() -> None:
    assert KNOWN_UNSOLVED <= set(NAMES), sorted(KNOWN_UNSOLVED - set(NAMES))


@pytest.mark.parametrize("name", NAMES)
def test_hpn_solves_the_layout(name: str) -> None:
    """HPN in the kinematic world: solved, executed with no refused primitive and the goal met there,
    or, for a layout in KNOWN_UNSOLVED, still not solved."""
    x = suite.by_name(name)
    p = x.problem
    world = KinematicWorld(p.state)
    try:
        r = hpn(world, p.goal, p.domain(), CONFIG)
        solved = r.solved and not suite.unmet(p.goal, world.observe())
        why = r.failure
    except Exception as e:  # noqa: BLE001 - a refused goal (InconsistentGoal ...) is a failure to solve
        solved, why = False, f"{type(e).__name__}: {e}"
    if name in KNOWN_UNSOLVED:
        assert not solved, f"{name} is solved now: remove it from KNOWN_UNSOLVED"
        return
    assert solved, why
    assert r.primitive_steps == len(world.trace) >= 1
    assert r.primitive_steps == MORE_THAN_HAND.get(name, x.hand_count), (r.primitive_steps, x.hand_count)
    assert all(e.outcome.ok for e in world.trace), [(e.command, e.outcome) for e in world.trace if not e.outcome.ok]


@pytest.mark.parametrize("name", NAMES)
def test_the_arm_robot_solves_the_layout(name: str) -> None:
    """The same layouts for the arm robot (the witnesses are the carrier's, so they prove the carrier's
    problem feasible; every one is feasible for the arm too, and solved): the goal met in the kinematic
    world, no primitive refused, every carry a pick and a place."""
    from hpn.problems.kitchen_2d import with_robot

    p = with_robot(suite.by_name(name).problem, "arm")
    world = KinematicWorld(p.state)
    r = hpn(world, p.goal, p.domain(), HPNConfig(max_plan_calls=120))
    assert r.solved and not suite.unmet(p.goal, world.observe()), r.failure
    assert all(e.outcome.ok for e in world.trace), [(e.command, e.outcome) for e in world.trace if not e.outcome.ok]
    kinds = [type(e.command).__name__ for e in world.trace]
    assert "Carry" not in kinds and kinds.count("Pick") == kinds.count("Place") >= 1


def _walled_off() -> suite.Layout:
    """A closet with no doorway: its goal can never be reached, and its witness (through the wall) fails."""
    from hpn.fluents.base import Goal
    from hpn.geometry.plane import Area
    from hpn.problems.kitchen_2d import Problem
    from hpn.world.kitchen_2d.state import FloorPlan, State, Thing

    walls = (Area.rect(4.4, 0.0, 4.5, 1.6, "side"), Area.rect(4.5, 1.5, 6.0, 1.6, "top"))
    closet = Area.rect(4.5, 0.0, 6.0, 1.5, "closet")
    s = State(FloorPlan(Area.rect(0, 0, 6, 4, "floor"), walls, (closet,)), (Thing("a", 1.0, 1.0, 0.4, 0.4),),
              robot=(2.0, 2.0), arm=None)
    p = Problem("walled_off", s, Goal([In(s["a"].obj, closet)]), "a closet with no doorway")
    return suite.Layout("walled_off", "region", p, (Carry("a", ((1.0, 1.0), (5.2, 0.7))),))


def test_bench_runs_the_suite(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """``--problem layouts``: a header, one row per layout, the notes, one summary line per family."""
    few = [suite.by_name("closet_swap_box0.4_door1.1x"), _walled_off()]
    monkeypatch.setattr(suite, "layouts", lambda: list(few))
    monkeypatch.setattr(suite, "_all", lambda: tuple(few))
    assert bench_main(["--domain", "kitchen_2d", "--problem", "layouts", "--workers", "1"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:5] == ["layout", "family", "seed", "solved", "feasible"]
    assert out[1].split()[:7] == ["closet_swap_box0.4_door1.1x", "closet", "0", "yes", "yes", "3", "3"]
    assert out[2].split()[:5] == ["walled_off", "region", "0", "NO", "NO"]
    assert out[3].startswith("note: walled_off seed=0: ")
    assert out[-1] == ("layouts solved / feasible: region 0/0, closet 1/1, overall 1/1; "
                       "1 witnesses FAILED (bugs in the suite): walled_off")
    assert bench_main(["--domain", "kitchen_2d", "layouts", "--json", "--workers", "1", "--seeds", "0,1"]) == 0
    got = capsys.readouterr()
    rows = [json.loads(line) for line in got.out.splitlines()]
    assert [(r["layout"], r["seed"], r["solved"], r["feasible"]) for r in rows] == [
        ("closet_swap_box0.4_door1.1x", 0, True, True), ("closet_swap_box0.4_door1.1x", 1, True, True),
        ("walled_off", 0, False, False), ("walled_off", 1, False, False)]
    assert rows[0]["hand_count"] == 3 and rows[0]["plans"] >= 1
    assert got.err.strip().endswith("walled_off")


def test_summary_counts_failed_witnesses_and_shoves() -> None:
    row = bench_layouts.LayoutRow("x", "storage", 0, "physics", True, True, False, 4, 3, 10, 5, 0.1, shoves=2,
                                  witness_note="carry 1 refused: collision")
    ok = bench_layouts.LayoutRow("y", "storage", 0, "physics", True, False, True, 0, 3, 10, 5, 0.1, shoves=1)
    line = bench_layouts.summary([row, ok])
    assert line == ("layouts solved / feasible: storage 0/1, overall 0/1; 1 witnesses FAILED (bugs in the suite): x; "
                    "3 shoves")


@pytest.mark.parametrize(("argv", "says"), [
    (["--problem", "layouts"], "give --domain kitchen_2d"),
    (["--domain", "kitchen_2d", "--problem", "layouts", "--objects", "3"], "not --objects"),
    (["--domain", "kitchen_2d", "--problem", "layouts", "--mode", "flat", "--open-loop"], "not --mode, --open-loop"),
    (["--domain", "kitchen_2d", "layouts", "--problem", "swap"], "the problem is given twice"),
])
def test_bench_refuses_flags_the_suite_does_not_take(argv: list[str], says: str,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    assert bench_main(argv) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1, err
