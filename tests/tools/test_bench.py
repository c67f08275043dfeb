"""The benchmark command: flags refused before any work, rows streamed, the open-loop baselines as documented."""

from __future__ import annotations

import argparse
import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hpn import HPNConfig, Outcome, bench
from hpn.bench import episode
from hpn.problems import kitchen_1d as problems
from hpn.world.commands import Transfer
from hpn.world.kitchen_1d.kinematic import KinematicWorld


@pytest.mark.parametrize(
    ("args", "flag"),
    [
        (["--seeds", "-1"], "--seeds"),
        (["--seeds", "5-2"], "--seeds"),
        (["--seeds", "1-x"], "--seeds"),
        (["--budget", "0"], "--budget"),
        (["--budget", "nan"], "--budget"),
        (["--budget", "inf"], "--budget"),
        (["--cook", "abc"], "--cook"),
        (["--cook", "0"], "--cook"),
        (["--objects", "0"], "--objects"),
        (["--objects", "4", "-2"], "--objects"),
        (["--flat-nodes", "0"], "--flat-nodes"),
        (["--retry-grasp"], "--retry-grasp"),
        (["--problem", "nope"], "--problem"),
        (["--repeat", "0"], "--repeat"),
        (["--repeat", "1000000"], "--repeat"),
        (["--seeds", "0-100000000"], "--seeds"),
        (["--seeds", "0-9999,20000"], "--seeds"),
        (["--seeds", "1" * 5000], "--seeds"),
        (["--out", "/proc/hpn-bench.jsonl"], "--out"),
        (["--plot", "/proc/hpn-bench.png"], "--plot"),
        (["--out", "."], "--out"),
        (["--domain", "kitchen_3d"], "--domain"),
        (["--domain", "kitchen_2d", "--problem", "pack"], "pack"),
        (["--domain", "kitchen_2d", "--peer", "fast-downward"], "kitchen_2d"),
    ],
)
def test_bad_flags_are_one_line_naming_the_flag(args: list[str], flag: str, monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    def no_work(*a: object, **k: object) -> None:
        raise AssertionError("a run started before the flags were checked")

    monkeypatch.setattr(episode, "run_one", no_work)
    assert bench.main(args) == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and "Traceback" not in err, err


def test_help_names_the_caps_of_seeds_and_repeat(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        bench.main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"at most {bench.MAX_SEEDS}" in text and f"at most {bench.MAX_REPEAT}" in text


def test_the_seed_cap_is_counted_before_the_range_is_built() -> None:
    assert bench._seeds(f"0-{bench.MAX_SEEDS - 1}") == list(range(bench.MAX_SEEDS))
    with pytest.raises(argparse.ArgumentTypeError, match="more than"):
        bench._seeds("0-" + "9" * 30)  # building this range first would not end


def test_an_unwritable_out_or_plot_file_is_refused_before_any_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(episode, "run_one", lambda *a, **k: pytest.fail("ran"))
    locked = tmp_path / "locked.jsonl"
    locked.write_text("")
    locked.chmod(0o444)
    bad = [] if os.access(locked, os.W_OK) else [str(locked)]  # root may write it anyway
    for path in ["/proc/hpn.jsonl", *bad]:
        assert bench.main(["--out", path, "--objects", "3", "--cook", "1"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--out" in err and "cannot write it" in err, err
    assert bench.main(["--plot", "/proc/hpn.png", "--objects", "3", "--cook", "1"]) == 2
    assert "--plot" in capsys.readouterr().err
    fresh = tmp_path / "fresh.jsonl"
    assert bench._results_path(str(fresh)) == str(fresh) and not fresh.exists()  # the probe leaves no file


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a device that is always full)")
def test_a_write_failure_during_the_sweep_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--out", "/dev/full", "--objects", "3", "--cook", "1", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out /dev/full: cannot write it (No space left on device)" in err, err


def test_a_plot_that_fails_to_write_is_one_line_and_exit_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    def full(rows: object, path: str) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(bench, "plot", full)
    assert bench.main(["--plot", str(tmp_path / "p.png"), "--objects", "3", "--cook", "1", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"python -m hpn.bench: error: --plot {tmp_path / 'p.png'}: cannot write it " \
                          "(No space left on device)", err


@pytest.mark.parametrize("args", [["--cook", "5", "--objects", "3"], ["--problem", "wash", "--cook", "2"]])
def test_problems_that_cannot_be_built_are_refused_before_any_run(args: list[str], monkeypatch: pytest.MonkeyPatch,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(episode, "run_one", lambda *a, **k: pytest.fail("ran"))
    assert bench.main(args) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "cook" in err


def test_bad_flags_exit_2_from_the_command_line() -> None:
    r = subprocess.run([sys.executable, "-m", "hpn.bench", "--seeds", "5-2"], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and "--seeds" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("json_rows", [False, True])
def test_each_row_is_printed_as_its_run_finishes(json_rows: bool, monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    real = episode.run_one
    printed: list[str] = []
    rows_before: list[int] = []

    def rows(text: str) -> list[str]:
        return [line for line in text.splitlines() if line.lstrip().startswith(("cook ", "{"))]

    def watched(*a: object, **k: object) -> episode.Row:
        printed.append(capsys.readouterr().out)  # everything printed since the last look
        rows_before.append(len(rows("".join(printed))))
        return real(*a, **k)  # type: ignore[arg-type]

    monkeypatch.setattr(episode, "run_one", watched)
    argv = ["--problem", "cook", "--objects", "4", "--cook", "1", "--seeds", "0-2", "--workers", "1"] + (
        ["--json"] if json_rows else [])
    assert bench.main(argv) == 0
    printed.append(capsys.readouterr().out)
    assert rows_before == [0, 1, 2], rows_before  # run k starts only after the row of run k-1 is out
    out = "".join(printed)
    assert len(rows(out)) == 3
    if json_rows:
        assert [json.loads(line)["seed"] for line in rows(out)] == [0, 1, 2]
    else:
        assert out.splitlines()[0].split()[:2] == ["problem", "n"] and "solved 3/3" in out


class _Slippery:
    """A kinematic kitchen whose first grasp of every transfer slips (nothing moves)."""

    def __init__(self, state: object) -> None:
        self.inner = KinematicWorld(state)  # type: ignore[arg-type]
        self.tries: dict[Transfer, int] = {}
        self.commands: list[object] = []

    def observe(self):  # type: ignore[no-untyped-def]
        return self.inner.observe()

    def execute(self, command: object) -> Outcome:
        self.commands.append(command)
        if isinstance(command, Transfer):
            self.tries[command] = self.tries.get(command, 0) + 1
            if self.tries[command] == 1:
                return Outcome(False, "grasp slipped", "slipped")
        return self.inner.execute(command)  # type: ignore[arg-type]


def test_open_loop_replays_the_undisturbed_kinematic_run_and_retry_redoes_slipped_grasps() -> None:
    p = problems.make("wash", seed=0)
    twin = KinematicWorld(p.state)
    from hpn import hpn

    hpn(twin, p.goal, p.domain())
    commands = [e.command for e in twin.trace]
    n_transfers = sum(isinstance(c, Transfer) for c in commands)

    blind = _Slippery(p.state)
    _, ok, sent = episode._open_loop(p, blind, HPNConfig(), retries=0)
    assert blind.commands == commands and sent == len(commands)  # the same commands, once each, unobserved
    assert not ok

    retry = _Slippery(p.state)
    _, ok, sent = episode._open_loop(p, retry, HPNConfig(), retries=episode.GRASP_RETRIES)
    assert ok and sent == len(commands) + n_transfers
    assert [c for c in retry.commands if not isinstance(c, Transfer)] == [c for c in commands
                                                                          if not isinstance(c, Transfer)]


def test_rows_count_shoves_and_slips_in_physics() -> None:
    row = episode.run_one("cook", 6, 3, 0, "hierarchical", 30.0, 1000, "physics", True)
    assert row.solved and row.shoves >= 1 and row.slips >= 1, row
    quiet = episode.run_one("cook", 6, 3, 0, "hierarchical", 30.0, 1000, "physics", False)
    assert quiet.shoves == 0 and quiet.slips == 0


@pytest.mark.parametrize(("n", "k", "seed"), [(2, 2, 0), (4, 2, 1), (6, 3, 2), (7, 4, 3), (8, 6, 4), (10, 5, 0)])
def test_no_passing_bound_is_a_lower_bound_hpn_nearly_meets(n: int, k: int, seed: int) -> None:
    """The tighter bound sits between the simple one and HPN's executed plans (within one step of it)."""
    p = problems.cook(n, k, seed=seed)
    row = episode.run_one("cook", n, k, seed, "hierarchical", 30.0, 5000)
    assert row.solved
    assert row.bound <= row.np_bound <= row.primitive_steps <= row.np_bound + 1
    assert row.np_bound == problems.no_passing_bound(p) and row.np_bound - row.bound <= k - 1


def _cook_variant(width: float, stove_length: float) -> problems.Problem:
    """cook(6, 3), seed 0, with every target ``width`` wide and a stove ``stove_length`` long."""
    from hpn.world.kitchen_1d.state import ObjectState, State

    p = problems.cook(6, 3, seed=0)
    s = p.state
    stove = s.region("stove")
    objs = tuple(ObjectState(o.name, o.x, width) if o.name.startswith("t") else o for o in s.objects)
    regions = tuple(type(stove)(stove.lo, stove.lo + stove_length, "stove") if r.name == "stove" else r
                    for r in s.regions)
    new = State(s.counter, regions, objs)
    wh = new.region("warehouse")
    return problems.Problem("cook", new, problems.Goal(frozenset(
        type(f)(new[f.obj.name].obj, *([wh] if isinstance(f, problems.In) else [])) for f in p.goal)))


@pytest.mark.parametrize(("stove", "beside"), [(1.25, 2), (1.198, 2), (0.85, 1), (0.5, 0)])
def test_no_passing_bound_counts_targets_that_fit_on_the_stove_beside_the_first(stove: float, beside: int) -> None:
    """Three 0.4 m targets: the others wait on the stove beside the first if they fit (overlapping by
    the contact tolerance at most), and each that does not fit makes one more move."""
    q = _cook_variant(0.4, stove)
    assert problems.no_passing_bound(q) == problems.lower_bound(q) + 2 - beside


def test_repeat_keeps_the_fastest_time_and_flags_runs_that_differ() -> None:
    a = episode.run_one("cook", 4, 2, 0, "hierarchical", 30.0, 5000)
    b = episode.run_one("cook", 4, 2, 0, "hierarchical", 30.0, 5000)
    best = episode.fastest(a, b)
    assert best.plan_seconds == min(a.plan_seconds, b.plan_seconds) and not best.note  # deterministic: agree
    from dataclasses import replace

    odd = episode.fastest(a, replace(b, expansions=b.expansions + 1))
    assert "NOT DETERMINISTIC" in odd.note


def test_no_passing_bound_counts_only_targets_that_must_get_past_the_stove() -> None:
    """A target already right of the stove need not move to get beyond it."""
    from dataclasses import replace as rep

    from hpn.world.kitchen_1d.state import ObjectState, State

    q = _cook_variant(0.4, 0.5)  # nothing fits beside the first: two extra moves
    s = q.state
    far = s.counter.hi - 0.45
    moved = State(s.counter, s.regions, tuple(ObjectState("t2", far, 0.4) if o.name == "t2" else o
                                               for o in s.objects))
    r = rep(q, state=moved)
    assert problems.no_passing_bound(q) - problems.lower_bound(q) == 2
    assert problems.no_passing_bound(r) - problems.lower_bound(r) == 1


def test_the_2d_kitchen_is_benchmarked_with_the_same_columns_and_the_papers_figures(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--domain", "kitchen_2d", "--problem", "swap", "--seeds", "0", "--workers", "1",
                       "--json"]) == 0
    out, err = capsys.readouterr()
    row = json.loads(out.strip().splitlines()[0])
    # The arm robot: move, pick and place per carry, as the paper's primitives (3 carries: 9 steps).
    assert row["domain"] == "kitchen_2d" and row["solved"] and row["primitive_steps"] == 9
    assert set(row) >= {"plans", "longest_plan", "expansions", "plan_seconds"}
    assert "paper 22 / 4 / 8" in err  # the paper's swap figures, beside ours
    assert bench.main(["--domain", "kitchen_2d", "--problem", "swap", "--seeds", "0", "--workers", "1",
                       "--robot", "carrier", "--json"]) == 0
    row = json.loads(capsys.readouterr()[0].strip().splitlines()[0])
    assert row["robot"] == "carrier" and row["solved"] and row["primitive_steps"] == 3  # one carry per primitive
