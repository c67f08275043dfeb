"""The kitchen registry: one table, the same shape for every kitchen, clear refusals, and the run sequence on it."""

from __future__ import annotations

import io
from dataclasses import replace
from pathlib import Path

import pytest

from hpn import InvalidInput, InvalidProblem, kitchens
from hpn.problems import Problem
from hpn.run import report, run

NAMES = sorted(kitchens.KITCHENS)


def test_every_kitchen_is_named_by_its_entry_and_its_problems_say_which_kitchen() -> None:
    assert NAMES == ["kitchen_1d", "kitchen_2d"]
    for name in NAMES:
        k = kitchens.get(name)
        assert k.name == name
        mod = k.module("problems")
        assert set(mod.SIZED) <= set(mod.PROBLEMS) and k.problem_names() == list(mod.names())
        for problem in k.problem_names():
            p = k.make_problem(problem)
            assert isinstance(p, Problem) and p.kitchen == name and kitchens.of(p) is k
            assert p.domain().name == name
        assert k.demo[0] in k.problem_names()


@pytest.mark.parametrize("name", NAMES)
def test_worlds_and_their_disturbances_come_from_the_table(name: str) -> None:
    k = kitchens.get(name)
    p = k.make_problem("wash" if name == "kitchen_1d" else "swap")
    for world in kitchens.WORLDS:
        quiet, loud = k.disturbances(world, 3, False), k.disturbances(world, 3, True)
        assert quiet == type(quiet)() and loud == type(loud).default(3) and loud != quiet
        w = k.make_world(p.state, world, disturb=True, seed=3)
        assert w.observe().names == p.state.names
    with pytest.raises(InvalidInput, match="unknown world 'wormhole'; choose from kinematic, physics"):
        k.make_world(p.state, "wormhole")


def test_unknown_kitchens_and_problems_are_refused_naming_the_choices() -> None:
    with pytest.raises(InvalidInput, match="unknown kitchen 'kitchen_3d'; choose from kitchen_1d, kitchen_2d"):
        kitchens.get("kitchen_3d")
    with pytest.raises(InvalidProblem, match="unknown kitchen_2d problem 'pack'; choose from swap"):
        kitchens.get("kitchen_2d").make_problem("pack")
    with pytest.raises(InvalidInput, match="the kitchen_2d kitchen has no peer"):
        kitchens.get("kitchen_2d").module("peer")


def test_bounds_where_a_kitchen_proves_them_and_none_where_it_does_not() -> None:
    one, two = kitchens.get("kitchen_1d"), kitchens.get("kitchen_2d")
    # 5 primitives per target to cook (3 targets), 1 per clutter object in the way
    assert one.lower_bound(one.make_problem("cook", objects=6, cook=3)) == 18
    # the arm: 3 carries per target (sink, stove, pantry) and 1 per clutter box in the sink and on the stove,
    # a pick before each, one move, 3 washes and 3 cooks (hpn.problems.kitchen_2d_bound)
    assert two.lower_bound(two.make_problem("cook", objects=6, cook=3)) == 29
    no_bound = replace(two, problems="hpn.problems.kitchen_2d_layouts")  # a problems module without lower_bound
    assert no_bound.lower_bound(two.make_problem("cook", objects=6, cook=3)) is None
    assert two.paper("wash") == (14, 4, 13) and one.paper("wash") is None


def test_a_problem_file_names_its_kitchen(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    f = tmp_path / "p.toml"
    f.write_text('kitchen = "kitchen_2d"\n', encoding="utf-8")
    with pytest.raises(InvalidProblem, match="^p.toml: floor: missing"):  # read by the 2-D format
        kitchens.load_problem(f)
    monkeypatch.setitem(kitchens.KITCHENS, "kitchen_2d", replace(kitchens.get("kitchen_2d"), problem_file=None))
    with pytest.raises(InvalidProblem, match="kitchen_2d kitchen has no problem files"):
        kitchens.load_problem(f)
    f.write_text('kitchen = "attic"\n', encoding="utf-8")
    with pytest.raises(InvalidProblem, match="unknown kitchen 'attic'"):
        kitchens.load_problem(f)


@pytest.mark.parametrize("name", NAMES)
def test_the_run_sequence_serves_every_kitchen(name: str) -> None:
    k = kitchens.get(name)
    p = k.make_problem("wash" if name == "kitchen_1d" else "swap")
    r = run(p, world="kinematic")
    assert r.result.solved and r.goal_holds and r.kitchen is k
    out = io.StringIO()
    report(r, out=out)
    text = out.getvalue()
    assert f"problem: {p.name} ({name}" in text and "\nsolved:" in text and "FAIL" not in text
    assert ("ICRA 2011 paper:" in text) == (k.paper(p.name) is not None)


@pytest.mark.parametrize("kitchen", ["kitchen_1d", "kitchen_2d"])
@pytest.mark.parametrize("world", ["kinematic", "physics"])
def test_a_command_the_world_does_not_run_is_refused_naming_what_it_runs(kitchen: str, world: str) -> None:
    k = kitchens.get(kitchen)
    w = k.make_world(k.make_problem("wash" if kitchen == "kitchen_1d" else "swap").state, world)
    with pytest.raises(InvalidInput, match="world runs .*RunWash and RunCook, not 'stir'"):
        w.execute("stir")
