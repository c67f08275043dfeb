"""Sweeps through an executor: the same rows, in the same order, whatever runs them; resumable; crash-proof."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import threading
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import pytest
from servers import tcp_server

from hpn import bench
from hpn.bench import episode, sweep
from hpn.errors import HPNError, InvalidConfig

#: Row fields that measure time (they differ between runs); every other field must be identical.
TIMING = {"plan_seconds", "sim_seconds", "real_time_factor"}


def _facts(rows: list) -> list[dict]:
    return [{k: v for k, v in (r if isinstance(r, dict) else asdict(r)).items() if k not in TIMING} for r in rows]


def _episodes(seeds: range, world: str = "kinematic", disturb: bool = False) -> list[sweep.Episode]:
    return [sweep.Episode("cook", n, n // 2, s, "hierarchical", world=world, disturb=disturb)
            for n in (4, 6) for s in seeds]


def test_one_and_two_workers_give_the_same_rows_in_the_same_order() -> None:
    eps = _episodes(range(4), world="physics", disturb=True)
    one = [r for _, r in sweep.in_order(sweep.run(eps, workers=1), len(eps))]
    two = [r for _, r in sweep.in_order(sweep.run(eps, workers=2), len(eps))]
    assert _facts(one) == _facts(two)
    assert [(r.objects, r.seed) for r in two] == [(e.objects, e.seed) for e in eps]
    assert all(r.solved for r in one) and sum(r.shoves + r.slips for r in one) > 0  # disturbed, and recovered


def test_a_local_dask_cluster_gives_the_same_rows() -> None:
    distributed = pytest.importorskip("distributed")
    eps = _episodes(range(3))
    here = [r for _, r in sweep.in_order(sweep.run(eps), len(eps))]
    # ":0": any free port for its HTTP routes (None still takes 8787, and two test runs on one machine collide)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        there = [r for _, r in sweep.in_order(sweep.run(eps, scheduler=client), len(eps))]
    assert _facts(here) == _facts(there)


def test_an_episode_that_raises_is_a_row_and_the_others_go_on(tmp_path: Path) -> None:
    eps = _episodes(range(2))
    bad = sweep.Episode("cook", None, None, 0, "hierarchical", problem_file=str(tmp_path / "missing.toml"))
    rows = [r for _, r in sweep.in_order(sweep.run([eps[0], bad, eps[1]], workers=2), 3)]
    assert rows[0].solved and rows[2].solved
    assert not rows[1].solved and rows[1].note.startswith("crashed: InvalidProblem") and "missing.toml" in rows[1].note


def test_in_order_releases_each_row_once_every_earlier_one_is_in() -> None:
    r = [sweep.crashed(e, "x") for e in _episodes(range(2))]
    assert [i for i, _ in sweep.in_order([(2, r[2]), (0, r[0]), (3, r[3]), (1, r[1])], 4)] == [0, 1, 2, 3]
    with pytest.raises(HPNError, match="returned 1 rows"):
        list(sweep.in_order([(1, r[1])], 2))


def test_bench_writes_rows_in_sweep_order_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "rows.jsonl"
    base = ["--problem", "cook", "--cook", "half", "--workers", "2"]
    assert bench.main([*base, "--objects", "4", "--seeds", "0-2", "--out", str(f)]) == 0
    first = [json.loads(line) for line in f.read_text().splitlines()]
    assert [(r["objects"], r["seed"]) for r in first] == [(4, 0), (4, 1), (4, 2)]
    assert bench.main([*base, "--objects", "4", "6", "--seeds", "0-2", "--resume", str(f)]) == 0
    rows = [json.loads(line) for line in f.read_text().splitlines()]
    assert [(r["objects"], r["seed"]) for r in rows] == [(4, 0), (4, 1), (4, 2), (6, 0), (6, 1), (6, 2)]
    assert _facts(rows[:3]) == _facts(first)
    assert bench.main([*base, "--objects", "4", "6", "--seeds", "0-2", "--resume", str(f)]) == 0  # nothing to do
    assert len(f.read_text().splitlines()) == 6
    out = capsys.readouterr().out
    assert "resumed: 3 rows" in out and "solved 6/6" in out


def test_bad_sweep_flags_are_refused_before_any_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    junk = tmp_path / "junk.jsonl"
    junk.write_text('{"problem": "cook"}\nnot json\n')
    assert bench.main(["--resume", str(junk)]) == 2
    assert bench.main(["--workers", "0"]) == 2
    assert bench.main(["--out", str(tmp_path / "nope" / "x.jsonl")]) == 2
    assert bench.main(["--out", str(tmp_path / "a.jsonl"), "--resume", str(tmp_path / "b.jsonl")]) == 2
    err = capsys.readouterr().err
    assert "junk.jsonl:1: not a benchmark row" in err and "--workers" in err and "does not exist" in err


def test_the_sweep_plot_has_success_rate_expansions_and_seconds(tmp_path: Path) -> None:
    from matplotlib.image import imread

    png = tmp_path / "sweep.png"
    assert bench.main(["--problem", "cook", "--objects", "4", "6", "--cook", "half", "--seeds", "0-1",
                       "--mode", "both", "--flat-nodes", "200", "--plot", str(png)]) == 0
    img = imread(png)
    assert img.shape[1] > 3 * img.shape[0]  # three panels side by side


def test_resume_reports_only_this_sweeps_rows_and_refuses_non_rows(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "mixed.jsonl"
    assert bench.main(["--problem", "cook", "--objects", "4", "--cook", "2", "--seeds", "0-1", "--workers", "1",
                       "--out", str(f)]) == 0
    capsys.readouterr()
    assert bench.main(["--problem", "cook", "--objects", "4", "--cook", "1", "--seeds", "0", "--workers", "1",
                       "--resume", str(f)]) == 0
    out = capsys.readouterr().out
    assert "2 rows of other sweeps left as they are" in out and "solved 1/1" in out
    assert len(f.read_text().splitlines()) == 3
    for junk in ("[1, 2]", "null", '{"problem": "cook", "objects": "x", "cook": 1, "seed": 0, "mode": "h", '
                 '"solved": true, "plans": 1, "longest_plan": 1, "primitive_steps": 1, "expansions": 1, '
                 '"plan_seconds": 0.1}'):
        bad = tmp_path / "bad.jsonl"
        bad.write_text(junk + "\n")
        assert bench.main(["--resume", str(bad)]) == 2
    assert capsys.readouterr().err.count("bad.jsonl:1: not a benchmark row") == 3


def test_an_unreachable_scheduler_is_refused_before_any_run(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed")
    assert bench.main(["--scheduler", "not-an-address", "--objects", "4", "--cook", "2"]) == 2
    err = capsys.readouterr()
    assert "not a scheduler address" in err.err and "problem" not in err.out


@pytest.mark.parametrize(("answer", "says"), [
    (None, "no Dask scheduler answered within 1 s"),
    (b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello" * 10, "does not speak Dask's protocol"),
    (b"\x01\x00\x00\x00\x00\x00\x00\x00" + b"\xff" * 64, "does not speak Dask's protocol"),
])
def test_a_scheduler_that_is_not_dask_is_one_invalid_config_within_the_timeout(answer: bytes | None,
                                                                               says: str) -> None:
    pytest.importorskip("distributed")
    with tcp_server(answer) as address:
        start = time.monotonic()
        error = _within(10.0, lambda: sweep.connect(address, timeout=1.0))
        took = time.monotonic() - start
    assert isinstance(error, InvalidConfig), repr(error)
    message = str(error)
    assert says in message and address in message and "\n" not in message, message
    assert took < 5.0, took  # Dask's handshake alone would wait for ever on the silent one


def _within(seconds: float, call: Callable[[], object]) -> BaseException | None:
    """Run ``call`` in a thread; the exception it raised (None if none); fail if it is still running after
    ``seconds`` (a hang must fail the test, not stall the suite)."""
    raised: list[BaseException] = []

    def attempt() -> None:
        try:
            call()
        except BaseException as e:  # noqa: BLE001 - handed to the test to judge
            raised.append(e)

    worker = threading.Thread(target=attempt, daemon=True)
    worker.start()
    worker.join(seconds)
    assert not worker.is_alive(), f"still running after {seconds:g} s"
    return raised[0] if raised else None


def test_bench_with_a_silent_scheduler_is_one_line_and_exit_2(monkeypatch: pytest.MonkeyPatch,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed")
    real = sweep.connect
    monkeypatch.setattr(sweep, "connect", lambda address: real(address, timeout=1.0))
    monkeypatch.setattr(episode, "run_one", lambda *a, **k: pytest.fail("ran"))
    status: list[int] = []
    with tcp_server(None) as address:
        assert _within(10.0, lambda: status.append(
            bench.main(["--scheduler", address, "--objects", "4", "--cook", "2"]))) is None
    assert status == [2]
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--scheduler" in err and "no Dask scheduler answered" in err, err


GOOD_ROW = {"problem": "cook", "objects": 4, "cook": 2, "seed": 0, "mode": "hierarchical", "solved": True,
            "plans": 3, "longest_plan": 4, "primitive_steps": 9, "expansions": 40, "plan_seconds": 0.1,
            "note": "", "run": "hierarchical"}


@pytest.mark.parametrize(("field", "value"), [
    ("plan_seconds", "x"), ("plan_seconds", None), ("plan_seconds", True), ("plan_seconds", 10**400),
    ("note", 3), ("note", None), ("seed", True), ("seed", 1.0), ("seed", "0"), ("objects", False),
    ("solved", 1), ("solved", None), ("disturb", 0), ("shoves", 1.5), ("domain", None), ("sim_seconds", []),
    ("real_time_factor", {"x": 1}), ("cook", "half"), ("problem", None), ("mode", 3),
])
def test_read_rows_checks_every_field_against_the_row_type(tmp_path: Path, field: str, value: object) -> None:
    f = tmp_path / "rows.jsonl"
    f.write_text(json.dumps(GOOD_ROW) + "\n" + json.dumps({**GOOD_ROW, field: value}) + "\n")
    with pytest.raises(InvalidConfig, match=rf"rows.jsonl:2: not a benchmark row \(field '{field}': expected"):
        sweep.read_rows(f)


def test_read_rows_keeps_the_types_a_results_file_holds(tmp_path: Path) -> None:
    f = tmp_path / "rows.jsonl"
    f.write_text(json.dumps({**GOOD_ROW, "plan_seconds": 2, "objects": None, "cook": None}) + "\n\n")
    (row,) = sweep.read_rows(f)
    assert row.plan_seconds == 2.0 and isinstance(row.plan_seconds, float) and row.objects is None
    assert bench.format_table([row])  # the table that crashed on a string or null time


@pytest.mark.parametrize(("content", "says"), [
    (b"\xff\xfe{}", "UTF-16"),
    ('{"problem": "caf\u00e9"}'.encode("latin-1"), "not UTF-8"),
    (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
    (json.dumps(GOOD_ROW)[:-1].encode() + b', "seed": 1}', "duplicate key 'seed'"),
    (b'{"seed": ' + b"1" * 5000 + b"}", "digits"),
    (json.dumps({k: v for k, v in GOOD_ROW.items() if k != "plan_seconds"}).encode(), "'plan_seconds' is missing"),
])
def test_read_rows_refuses_files_that_are_not_results(tmp_path: Path, content: bytes, says: str) -> None:
    f = tmp_path / "rows.jsonl"
    f.write_bytes(content)
    with pytest.raises(InvalidConfig, match=re.escape(says)):
        sweep.read_rows(f)


@pytest.mark.skipif(not hasattr(os, "mkfifo") or not Path("/dev/zero").exists(), reason="POSIX FIFOs, /dev/zero")
def test_resume_reads_regular_files_only(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fifo, zero = tmp_path / "fifo.jsonl", tmp_path / "zero.jsonl"
    os.mkfifo(fifo)
    zero.symlink_to("/dev/zero")
    with pytest.raises(InvalidConfig, match="not a regular file"):
        sweep.read_rows(fifo)  # no writer: it would block for ever
    with pytest.raises(InvalidConfig, match="not a regular file"):
        sweep.read_rows(zero)  # it never ends
    assert bench.main(["--resume", str(zero), "--objects", "3", "--cook", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--resume" in err and "not a regular file" in err, err


def test_a_results_file_over_the_cap_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sweep, "MAX_RESULTS_BYTES", 1000)
    f = tmp_path / "rows.jsonl"
    f.write_text((json.dumps(GOOD_ROW) + "\n") * 10)
    with pytest.raises(InvalidConfig, match="larger than 1000 bytes"):
        sweep.read_rows(f)


def test_repeats_run_in_rounds_and_keep_the_fastest(monkeypatch: pytest.MonkeyPatch) -> None:
    """``--repeat``: every job runs once per round; a row comes when its last round is in."""
    calls: list[tuple[int, int]] = []
    real = episode.run_one

    def counted(*args, **kw):  # type: ignore[no-untyped-def]
        row = real(*args, **kw)
        calls.append((args[1], args[3]))
        return row

    monkeypatch.setattr(episode, "run_one", counted)
    eps = [sweep.Episode("cook", n, n // 2, seed, "hierarchical", repeat=3) for n in (4, 6) for seed in (0, 1)]
    rounds_done: list[int] = []
    got = list(sweep.rounds(eps, done=rounds_done.append))
    assert calls == [(4, 0), (4, 1), (6, 0), (6, 1)] * 3  # round-major, not each job three times in a row
    assert rounds_done == [1, 2, 3]
    assert sorted(i for i, _ in got) == [0, 1, 2, 3] and [i for i, _ in got] == [0, 1, 2, 3]
    single = [r for _, r in sweep.run([sweep.Episode("cook", n, n // 2, seed, "hierarchical")
                                      for n in (4, 6) for seed in (0, 1)])]
    for (_, r), s in zip(got, single):
        assert (r.primitive_steps, r.expansions, r.solved, r.note) == (s.primitive_steps, s.expansions, True, "")


def test_bench_repeat_says_each_round(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["cook", "--objects", "4", "--cook", "2", "--seeds", "0-1", "--repeat", "2",
                       "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "(round 1 of 2 done: 2 runs; rows follow with the last round)" in out
    assert out.index("round 1 of 2") < out.index("   cook  4  2     0")


def test_repeats_in_rounds_keep_each_jobs_fastest_time(monkeypatch: pytest.MonkeyPatch) -> None:
    """A row of ``rounds`` has the smallest planning time of its job's runs (not the first, last or slowest)."""
    times = iter([3.0, 5.0, 1.0, 4.0, 2.0, 6.0])  # round-major: job 0, job 1, job 0, job 1, job 0, job 1
    monkeypatch.setattr(sweep, "run_episode",
                        lambda ep: dataclasses.replace(sweep.crashed(ep, "x"), plan_seconds=next(times)))
    eps = [sweep.Episode("cook", n, 1, 0, "hierarchical", repeat=3) for n in (4, 6)]
    got = dict(sweep.rounds(eps))
    assert (got[0].plan_seconds, got[1].plan_seconds) == (1.0, 4.0)
    assert got[0].note == got[1].note == "crashed: x"  # the runs agreed: no NOT DETERMINISTIC note
