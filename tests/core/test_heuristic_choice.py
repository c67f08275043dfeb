"""Choosing a heuristic by name: through the bench (``--heuristic``) and the ``hpn bench`` command, and
the node budget at its edge whichever heuristic runs (a plan that took E expansions is found with
``max_expansions=E``, not with E - 1)."""

from __future__ import annotations

import json

import pytest

from hpn import Levels, PlannerConfig, bench, cli, plan
from hpn.bench import sweep
from hpn.errors import PlanningFailure
from hpn.heuristic import HEURISTICS
from hpn.problems import kitchen_1d as problems


def _rows(out: str) -> list[dict]:
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def test_bench_heuristic_flag_runs_the_named_heuristic(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["--problem", "cook", "--objects", "8", "--cook", "4", "--workers", "1", "--json"]
    got = {}
    for name in HEURISTICS:
        assert bench.main([*args, "--heuristic", name]) == 0
        (row,) = _rows(capsys.readouterr().out)
        assert row["heuristic"] == name and row["solved"]
        got[name] = row["expansions"]
    assert bench.main(args) == 0
    (default,) = _rows(capsys.readouterr().out)
    assert default["heuristic"] is None and default["expansions"] == got["regression"] == 109  # the pinned count
    assert got["count_false"] > got["h_add"] > got["regression"]  # measured: 235, 129, 109


def test_bench_table_names_the_heuristic_in_the_mode_column(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--problem", "wash", "--workers", "1", "--heuristic", "h_add"]) == 0
    out = capsys.readouterr().out
    assert "hierarchical h_add" in out and "hierarchical h_add: solved 1/1" in out
    header, row = out.splitlines()[:2]
    # The mode cell ends where its column's title ends (cells are right-aligned): the widths allow for it.
    assert len(header) == len(row) and header.index(" mode") + len(" mode") == row.index(" h_add") + len(" h_add")


def test_an_unknown_heuristic_is_refused_before_any_run(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--problem", "wash", "--heuristic", "hadd"]) == 2
    err = capsys.readouterr().err
    assert "--heuristic" in err and "'regression', 'count_false', 'h_add'" in err
    assert len(err.strip().splitlines()) == 1


def test_hpn_bench_passes_the_flag_on(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["bench", "--problem", "wash", "--workers", "1", "--heuristic", "count_false", "--json"]) == 0
    (row,) = _rows(capsys.readouterr().out)
    assert row["heuristic"] == "count_false" and row["solved"]


def test_a_resumed_sweep_keeps_rows_of_other_heuristics_apart() -> None:
    ep = sweep.Episode("cook", 4, 2, 0, "hierarchical", heuristic="h_add")
    row = sweep.run_episode(ep)
    assert sweep.row_key(row.__dict__) == ep.key() != sweep.Episode("cook", 4, 2, 0, "hierarchical").key()
    old = {k: v for k, v in row.__dict__.items() if k != "heuristic"}  # a row written before the field
    assert sweep.row_key(old) == sweep.Episode("cook", 4, 2, 0, "hierarchical").key()


@pytest.mark.parametrize("heuristic", [None, *HEURISTICS])
@pytest.mark.parametrize(("name", "params", "flat"), [
    ("cook", {"objects": 6, "cook": 3, "seed": 0}, False),
    ("wash", {"seed": 0}, True),
])
def test_a_plan_of_e_expansions_is_found_with_max_expansions_e(heuristic: str | None, name: str,
                                                               params: dict[str, int], flat: bool) -> None:
    p = problems.make(name, **params)
    levels = Levels(flat=flat)
    found = plan(p.state, p.goal, p.domain(), levels, PlannerConfig(max_expansions=20000, heuristic=heuristic))
    e = found.expansions
    assert e >= 2
    again = plan(p.state, p.goal, p.domain(), levels, PlannerConfig(max_expansions=e, heuristic=heuristic))
    assert (again.expansions, again.steps) == (e, found.steps)
    with pytest.raises(PlanningFailure) as info:
        plan(p.state, p.goal, p.domain(), levels, PlannerConfig(max_expansions=e - 1, heuristic=heuristic))
    assert (info.value.reason, info.value.expansions) == ("node budget", e - 1)
