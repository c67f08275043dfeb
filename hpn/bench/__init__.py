"""Benchmark HPN: hierarchical vs flat planning on the named kitchen problems.

Prints a table with the columns of the ICRA 2011 results table (solved, plans
made, longest plan, primitive steps) plus node expansions and planning
seconds, one row as each run finishes; ``--json`` prints one JSON object per
run instead (also as each run finishes).

    python -m hpn.bench --problem cook --objects 4 6 8 --cook half --mode both --seeds 0-2
    python -m hpn.bench --domain kitchen_2d --problem clean_and_tidy
    python -m hpn.bench --domain kitchen_2d --problem layouts   # the drawn layouts (hpn.bench.layouts)
    python -m hpn.bench --problem cook --objects 4 8 12 --cook half --heuristic h_add

``--domain kitchen_2d`` runs the 2-D kitchen (:mod:`hpn.problems.kitchen_2d`), in its
kinematic world or (``--world physics``) the top-down pymunk one, and prints
its rows beside the ICRA 2011 paper's figures where the paper has them.

Sweeps run their episodes in local worker processes (``--workers N``, default
every core), or on an existing Dask cluster (``--scheduler ADDRESS``, see
:mod:`hpn.bench.sweep`). Rows come out in the sweep's order whatever runs them;
``--out FILE.jsonl`` writes them as they become available and ``--resume
FILE.jsonl`` skips the episodes already there. Use ``--workers 1`` when the
planning seconds matter: runs sharing a core slow each other down.

Flat runs get a node budget (``--flat-nodes``) and a time budget per PLAN call
(``--budget``) and report "not solved within budget" rather than hang.

Baselines without monitoring (for ``--world physics --disturb``):

``--open-loop``
    HPN is run once in the *undisturbed kinematic twin* of the problem (with
    all of its PLAN calls there), and the primitive commands it executed there
    are replayed, in order and without observing, in the chosen world. This is
    not a single plan: it is the whole primitive sequence of an undisturbed
    run. Replay is not fully blind either: a transfer whose object lies within
    ``PhysicsConfig.start_tol`` (5 cm) of the commanded start is grasped where
    the box actually is, so small placement errors do not matter; a box further
    off is refused as "not where expected".
``--open-loop --retry-grasp``
    The same replay, except that a transfer refused with fault
    ``"grasp slipped"`` is re-executed, up to ``GRASP_RETRIES`` more times.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import signal
import statistics
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

from tqdm import tqdm

from hpn import kitchens
from hpn.arguments import add_kitchen_argument, add_problem_arguments, settle_problem, unwritable
from hpn.bench import layouts
from hpn.bench.episode import GRASP_RETRIES, Row
from hpn.errors import InvalidConfig, InvalidInput
from hpn.files import show_value
from hpn.heuristic import HEURISTICS
from hpn.kitchens import load_problem


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are raised (as InvalidConfig), not printed with the usage."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InvalidConfig(message)


#: The most seeds one sweep runs (``--seeds``): 10 000 (a larger range is a typo, and its job list alone
#: would fill the memory).
MAX_SEEDS = 10_000
#: The most runs of each job (``--repeat``): 100.
MAX_REPEAT = 100


def _seeds(spec: str) -> list[int]:
    """Parse ``0-4`` or ``0,3,7`` (or a mix) as a list of seeds >= 0, at most :data:`MAX_SEEDS` of them."""
    out: list[int] = []
    for part in spec.split(","):
        a, dash, b = part.strip().partition("-")
        try:
            lo = int(a)
            hi = int(b) if dash else lo
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{show_value(spec)}: want seeds >= 0 as a range or a list, e.g. 0-4 or 0,3,7") from None
        if hi < lo:
            raise argparse.ArgumentTypeError(f"{show_value(spec)}: range {lo}-{hi} is empty (its end is below its start)")
        if len(out) + (hi - lo + 1) > MAX_SEEDS:  # counted before the range is built: 0-10**12 is not
            raise argparse.ArgumentTypeError(f"{show_value(spec)}: more than {MAX_SEEDS} seeds (at most {MAX_SEEDS} "
                                             "per sweep; split a longer one and --resume)")
        out.extend(range(lo, hi + 1))
    return out


def _count(text: str) -> int:
    """A positive int (object counts, node budgets)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be at least 1")
    return n


def _cook(text: str) -> str | int:
    """``half`` or a positive int."""
    return "half" if text == "half" else _count_or(text, "an integer or 'half'")


def _repeat(text: str) -> int:
    """A count of runs per job in [1, MAX_REPEAT]."""
    n = _count(text)
    if n > MAX_REPEAT:
        raise argparse.ArgumentTypeError(f"{text!r}: at most {MAX_REPEAT} runs per job")
    return n


def _count_or(text: str, what: str) -> int:
    try:
        return _count(text)
    except argparse.ArgumentTypeError as e:
        raise argparse.ArgumentTypeError(f"{e} (want {what})") from None


def _plot_path(text: str) -> str:
    """A .png/.pdf/.svg path that can be written (tried before any run: see :func:`unwritable`)."""
    if Path(text).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise argparse.ArgumentTypeError(f"{text!r}: use a .png, .pdf or .svg file name")
    bad = unwritable(text)
    if bad is not None:
        raise argparse.ArgumentTypeError(bad)
    return text


def _stop(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def _results_path(text: str) -> str:
    """A results file that can be written (tried before any run: see :func:`unwritable`)."""
    bad = unwritable(text)
    if bad is not None:
        raise argparse.ArgumentTypeError(bad)
    return text


def _seconds(text: str) -> float:
    """A finite number of seconds > 0."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(x) or x <= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number of seconds > 0")
    return x


HEAD = ("problem", "n", "k", "seed", "mode", "solved", "plans", "longest", "prims", "bound", "np bound", "expanded",
        "plan s", "replans", "shoves", "slips", "sim s", "x real")


def _cells(r: Row) -> tuple[str, ...]:
    return (r.problem, "-" if r.objects is None else str(r.objects), "-" if r.cook is None else str(r.cook),
            str(r.seed), r.run_kind, "yes" if r.solved else "NO", str(r.plans),
            str(r.longest_plan), str(r.primitive_steps), str(r.bound) if r.bound else "-",
            str(r.np_bound) if r.np_bound else "-", str(r.expansions),
            f"{r.plan_seconds:.2f}",
            str(r.replans), str(r.shoves), str(r.slips), f"{r.sim_seconds:.0f}" if r.sim_seconds else "-",
            f"{r.real_time_factor:.0f}" if r.real_time_factor else "-")


def stream_widths(problem: str, jobs: Sequence[tuple[int | None, int | None, int, str]], suffix: str) -> list[int]:
    """Column widths for rows printed one by one: known cells sized from the jobs, numbers given room."""
    w = [len(h) for h in HEAD]
    w[0] = max(w[0], len(problem))
    w[1] = max([w[1], *(len("-" if n is None else str(n)) for n, _, _, _ in jobs)])
    w[2] = max([w[2], *(len("-" if k is None else str(k)) for _, k, _, _ in jobs)])
    w[3] = max([w[3], *(len(str(s)) for _, _, s, _ in jobs)])
    w[4] = max([w[4], *(len(m + suffix) for _, _, _, m in jobs)])
    return w


def format_row(r: Row, widths: Sequence[int]) -> str:
    """One table row, aligned with :func:`format_header` (printed as soon as its run finishes)."""
    return "  ".join(c.rjust(w) for c, w in zip(_cells(r), widths))


def format_header(widths: Sequence[int]) -> str:
    return "  ".join(h.rjust(w) for h, w in zip(HEAD, widths))


def format_table(rows: Sequence[Row]) -> str:
    """Return the rows as an aligned text table (columns as wide as their widest cell)."""
    body = [_cells(r) for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h) for i, h in enumerate(HEAD)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(HEAD, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(b, widths)) for b in body]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; malformed flags are one line on standard error and exit status 2.

    SIGTERM stops a sweep as Ctrl-C does (the queued episodes are dropped and
    the workers shut down); the previous handler is restored afterwards.
    """
    if threading.current_thread() is not threading.main_thread():
        return _main(argv)
    previous = signal.signal(signal.SIGTERM, _stop)
    try:
        return _main(argv)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _jobs(argv: Sequence[str] | None) -> tuple[argparse.Namespace, list[tuple[int | None, int | None, int, str]]]:
    """Parse and check the flags; the jobs (size, number to cook, seed, mode) of the sweep they ask for.

    Every problem is built once here, so a size that cannot be built is refused before any run.
    """
    a = _parser().parse_args(argv)
    if a.out is not None and a.resume is not None and a.out != a.resume:
        raise InvalidConfig("--resume FILE appends to FILE: give --out only without --resume, or the same file")
    if a.scheduler is not None and a.workers != (os.cpu_count() or 1):
        raise InvalidConfig("--workers is for local processes; a --scheduler cluster has its own workers")
    if a.retry_grasp and not a.open_loop:
        raise InvalidConfig("argument --retry-grasp: only with --open-loop (HPN itself retries a slipped grasp)")
    modes = (("hierarchical", "flat") if a.mode == "both" else (a.mode,)) + ((a.peer,) if a.peer else ())
    if a.peer and (a.world != "kinematic" or a.open_loop):
        raise InvalidConfig("--peer plans on the discretised kitchen: it is compared in planning only "
                            "(no --world physics, no --open-loop)")
    if layouts.asked(a):  # the suite of drawn 2-D layouts (hpn.bench.layouts), not one named problem
        layouts.check_flags(a)
        return a, []
    bad = settle_problem(a)
    if bad is not None:
        raise InvalidConfig(bad)
    custom = load_problem(a.problem_file) if a.problem_file is not None else None
    if custom is not None:
        a.problem, a.domain = custom.name, kitchens.of(custom).name  # the file names its kitchen
    if a.peer and kitchens.get(a.domain).peer is None:
        raise InvalidConfig(f"--domain {a.domain} takes no --peer (no classical planner beside HPN there yet)")
    sizes: list[int | None] = list(a.objects) if a.objects else [None]
    jobs: list[tuple[int | None, int | None, int, str]] = []
    if custom is not None:
        jobs = [(None, None, seed, mode) for seed in a.seeds for mode in modes]
        sizes = []
    for n in sizes:
        k: int | None = None
        if a.cook is not None:
            k = max(1, (n or 0) // 2) if a.cook == "half" else int(a.cook)
        # Every problem is built once before any run: a size that cannot be built is refused now.
        kitchens.get(a.domain).make_problem(a.problem, objects=n, cook=k, seed=a.seeds[0], robot=a.robot)
        jobs += [(n, k, seed, mode) for seed in a.seeds for mode in modes]
    return a, jobs


def _main(argv: Sequence[str] | None) -> int:
    try:
        a, jobs = _jobs(argv)
    except InvalidInput as e:
        print(f"python -m hpn.bench: error: {e}", file=sys.stderr)
        return 2
    if a.problem == layouts.SUITE:
        return layouts.main(a)
    from hpn.bench import sweep

    episodes = [sweep.Episode(a.problem, n, k, seed, mode, a.budget, a.flat_nodes, a.world, a.disturb, a.open_loop,
                              a.retry_grasp, a.repeat, a.problem_file, a.domain, a.heuristic, a.robot)
                for n, k, seed, mode in jobs]
    rows: list[Row] = []
    results_file = a.resume or a.out
    flag = "--resume" if a.resume is not None else "--out"
    others = 0
    try:
        if a.resume is not None and Path(a.resume).exists():
            # Rows of this sweep's episodes done before are kept and skipped; rows of other sweeps
            # stay in the file but are not reported here.
            wanted = {ep.key() for ep in episodes}
            before = sweep.read_rows(a.resume)
            rows = [r for r in before if sweep.row_key(r.__dict__) in wanted]
            others = len(before) - len(rows)
        done = {sweep.row_key(r.__dict__) for r in rows}
        todo = [ep for ep in episodes if ep.key() not in done]
    except (InvalidConfig, OSError) as e:
        print(f"python -m hpn.bench: error: --resume {a.resume}: {e}", file=sys.stderr)
        return 2
    scheduler = a.scheduler
    if scheduler is not None:
        try:
            scheduler = sweep.connect(a.scheduler)  # before anything is printed: an unreachable one is refused
        except InvalidConfig as e:
            print(f"python -m hpn.bench: error: {e}", file=sys.stderr)
            return 2
    progress = _progress(len(todo)) if a.progress else None
    out = progress.write if progress is not None and not a.json else print
    suffix = ((f" {a.heuristic}" if a.heuristic else "") + (f" {a.robot}" if a.robot else "")
              + (" open-loop" if a.open_loop else "") + (" +retry" if a.retry_grasp else ""))  # what Row.run_kind adds to the mode
    widths = stream_widths(a.problem, jobs, suffix)
    sink = None
    try:
        if results_file is not None:
            try:
                sink = open(results_file, "a" if a.resume is not None else "w", encoding="utf-8")  # noqa: SIM115
            except OSError as e:  # it could be written when the flags were read: something changed since
                raise _WriteFailed(flag, results_file, e) from None
        if not a.json:
            out(format_header(widths))
            for row in rows:
                out(format_row(row, widths))
        if rows or others:
            out(f"(resumed: {len(rows)} rows of this sweep from {a.resume}"
                + (f", {others} rows of other sweeps left as they are" if others else "")
                + f"; {len(todo)} episodes to run)")
        # Rows are released in the sweep's order as soon as every earlier one is in: the file and
        # the table are the same whatever the executor and however the episodes interleave.
        # Repeats spread over rounds (each round runs every job once): a slow spell of the
        # machine then costs one run of many jobs, not every run of a few.
        def said(r: int) -> None:
            if r < a.repeat:
                print(f"(round {r} of {a.repeat} done: {len(todo)} runs; rows follow with the last round)",
                      file=sys.stderr if a.json else sys.stdout, flush=True)

        for _, row in sweep.in_order(sweep.rounds(todo, a.workers, scheduler, said), len(todo)):
            rows.append(row)
            if progress is not None:
                progress.update(1)
            if sink is not None:
                try:
                    sink.write(sweep.to_json(row) + "\n")
                    sink.flush()
                except OSError as e:  # a full disk, a file system gone read-only: the sweep stops here
                    raise _WriteFailed(flag, results_file, e) from None
            if a.json:
                print(sweep.to_json(row), flush=True)
            else:
                out(format_row(row, widths))
                sys.stdout.flush()
    except (InvalidInput, _WriteFailed) as e:
        print(f"python -m hpn.bench: error: {e}", file=sys.stderr)
        return 2
    finally:
        if progress is not None:
            progress.close()
        if sink is not None:
            with contextlib.suppress(OSError):  # every row was flushed (or its failure reported) already
                sink.close()
        if scheduler is not None and scheduler is not a.scheduler:
            scheduler.close()
    try:
        _print_tables(a, rows)
    except _WriteFailed as e:
        print(f"python -m hpn.bench: error: {e}", file=sys.stderr)
        return 2
    return 0


class _WriteFailed(Exception):
    """A file the run writes (the --out or --resume rows, the --plot) could not be written: one line, exit 2."""

    def __init__(self, flag: str, path: str, error: OSError) -> None:
        super().__init__(f"{flag} {path}: cannot write it ({error.strerror or error})")


def _print_tables(a: argparse.Namespace, rows: Sequence[Row]) -> None:
    """After the rows: their notes, the success rate, the scaling, peer and paper tables, the plot."""
    if not a.json:
        for r in rows:
            if r.note:
                print(f"note: {r.problem} n={r.objects} k={r.cook} seed={r.seed} {r.run_kind}: {r.note[:300]}")
    print(summary(rows), file=sys.stderr if a.json else sys.stdout)
    table = scaling(rows)
    if table:
        print(table, file=sys.stderr if a.json else sys.stdout)
    if a.peer:
        print(peer_table(rows, a.peer), file=sys.stderr if a.json else sys.stdout)
    if any(kitchens.get(a.domain).paper(r.problem) for r in rows):
        table = paper_table(rows)
        if table:
            print(table, file=sys.stderr if a.json else sys.stdout)
    if a.plot is not None:
        if any(r.objects is not None for r in rows):
            try:
                plot(rows, a.plot)
            except OSError as e:  # e.g. a full disk: the flag was checked before the sweep
                raise _WriteFailed("--plot", a.plot, e) from None
            print(f"wrote {a.plot}", file=sys.stderr if a.json else sys.stdout)
        else:
            print(f"--plot {a.plot}: not written: the plot is against the number of objects, and this "
                  "sweep has none (give --objects)", file=sys.stderr)


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="python -m hpn.bench", description=__doc__.split("\n")[0],
                 epilog="--open-loop replays the primitive commands of an undisturbed kinematic HPN run "
                        "(not a single plan) without observing; see the module docstring.")
    add_problem_arguments(ap)
    add_kitchen_argument(ap)
    ap.add_argument("--objects", type=_count, nargs="*", default=None, help="object counts (several allowed)")
    ap.add_argument("--cook", type=_cook, default=None, help="objects to cook: an int, or 'half' (n//2)")
    ap.add_argument("--mode", default="hierarchical", choices=("hierarchical", "flat", "both"),
                    help="HPN with its abstraction levels, flat planning (every precondition at once), or both")
    ap.add_argument("--seeds", type=_seeds, default=[0], help=f"e.g. 0-4 or 0,3,7 (at most {MAX_SEEDS})")
    ap.add_argument("--robot", choices=("arm", "carrier"), default=None,
                    help="the 2-D kitchen's robot: arm (the paper's, the default) or carrier (a base that drives "
                         "under boxes)")
    ap.add_argument("--heuristic", choices=tuple(HEURISTICS), default=None,
                    help="the heuristic of every PLAN call, by name (default: regression; count_false in flat "
                         "mode); see hpn.heuristic")
    ap.add_argument("--budget", type=_seconds, default=30.0, help="seconds per PLAN call")
    ap.add_argument("--flat-nodes", type=_count, default=20000, help="node budget per PLAN call in flat mode")
    ap.add_argument("--world", default="kinematic", choices=("kinematic", "physics"),
                    help="the exact kinematic kitchen (default) or the pymunk one")
    ap.add_argument("--disturb", action="store_true",
                    help="turn disturbances on (physics: Disturbances.default(seed); kinematic: random nudges)")
    ap.add_argument("--open-loop", action="store_true",
                    help="no monitoring: run HPN in the undisturbed kinematic twin, then replay the primitive "
                         "commands it executed there, in order and unobserved, in the chosen world (a transfer "
                         "grasps its box where it actually is if that is within 5 cm of the commanded start)")
    ap.add_argument("--retry-grasp", action="store_true",
                    help=f"with --open-loop: re-execute a transfer whose grasp slipped (up to {GRASP_RETRIES} "
                         "more times)")
    ap.add_argument("--plot", type=_plot_path, default=None, metavar="FILE.png",
                    help="draw the success rate, nodes expanded and planning seconds against n, per mode "
                         "(matplotlib, headless)")
    ap.add_argument("--repeat", type=_repeat, default=1, metavar="N",
                    help=f"run each job N times (at most {MAX_REPEAT}) and report the fastest planning time "
                         "(the runs must agree on "
                         "everything else: a row whose repeats differ says so); damps timing noise. The runs "
                         "go in rounds (every job once per round), so rows print with the last round")
    ap.add_argument("--peer", choices=("fast-downward",), default=None,
                    help="also solve each problem with a classical planner on the kitchen discretised into slots "
                         "(Fast Downward through unified-planning; pip install -e '.[peer]'), same time budget")
    ap.add_argument("--workers", type=_count, default=os.cpu_count() or 1, metavar="N",
                    help="run the episodes in N local worker processes (default: every core; use 1 when the "
                         "planning seconds matter, so that runs do not share a core)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="run the episodes on an existing Dask cluster (e.g. tcp://10.0.0.5:8786; needs "
                         "pip install -e '.[cluster]') instead of local processes")
    ap.add_argument("--out", type=_results_path, default=None, metavar="FILE.jsonl",
                    help="write every row to FILE as a JSON line, in the sweep's order, as it becomes available")
    ap.add_argument("--resume", type=_results_path, default=None, metavar="FILE.jsonl",
                    help="skip the episodes whose rows FILE already holds, and append the others to it")
    ap.add_argument("--progress", action="store_true", help="show a progress bar on standard error")
    ap.add_argument("--json", action="store_true", help="print one JSON row per run (as each run finishes)")
    return ap


def paper_table(rows: Sequence[Row]) -> str:
    """Rows of problems the ICRA 2011 paper reports, beside its figures (plans / longest plan / primitives).

    The paper's primitives are separate move, pick and place actions, and so are
    the arm robot's (the default); the carrier (``--robot carrier``) carries one
    box per primitive. Wash and cook are primitives in both. Its layouts are not
    published: ours differ.
    """
    groups: dict[tuple[str, str], list[int]] = {}
    papers: dict[str, tuple[int, int, int]] = {}
    for r in rows:
        paper = kitchens.get(r.domain).paper(r.problem)
        if paper is None or r.mode != "hierarchical":
            continue
        papers[r.problem] = paper
        ours = f"{r.plans} / {r.longest_plan} / {r.primitive_steps}" if r.solved else "not solved"
        groups.setdefault((r.problem, ours + ("" if r.robot != "carrier" else " (carrier)")), []).append(r.seed)
    lines: list[str] = []
    for (problem, ours), seeds in groups.items():
        if not lines:
            lines.append("against the ICRA 2011 paper (plans / longest plan / primitive steps; the paper's "
                         "primitives are move, pick and place, as the arm robot's; the carrier's carry a box in one):")
        paper = papers[problem]
        which = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {', '.join(map(str, seeds))}"
        lines.append(f"  {problem:<15} ours {ours:<14} paper {paper[0]} / {paper[1]} / {paper[2]}   ({which})")
    return "\n".join(lines)


def scaling(rows: Sequence[Row]) -> str:
    """Per kind of run and size: medians of planning seconds, expansions per primitive, steps over the bound.

    The last column compares the median planning time at each size with the
    smallest size's, measured in the same run.
    """
    out = []
    for kind in dict.fromkeys(r.run_kind for r in rows):
        sizes = sorted({r.objects for r in rows if r.run_kind == kind and r.objects is not None and r.solved})
        if len(sizes) < 2:
            continue
        out.append(f"{kind}: n  plan s (median)  expanded/prim  prims/bound  prims/np bound"
                   f"  plan time vs n={sizes[0]}")
        base = None
        for n in sizes:
            mine = [r for r in rows if r.run_kind == kind and r.objects == n and r.solved]
            secs = statistics.median(r.plan_seconds for r in mine)
            base = secs if base is None else base
            per = (f"{statistics.median(r.expansions / max(r.primitive_steps, 1) for r in mine):.2f}"
                   if any(r.expansions for r in mine) else "-")  # the peer reports no expansions
            over, tight = (
                f"{statistics.median(r.primitive_steps / b(r) for r in mine):.3f}" if all(b(r) for r in mine) else "-"
                for b in (lambda r: r.bound, lambda r: r.np_bound))
            out.append(f"  {n:>4}  {secs:>8.3f}  {per:>13}  {over:>11}  {tight:>14}"
                       f"  {secs / base if base else 0:>8.1f}x")
    return "\n".join(out)


def peer_table(rows: Sequence[Row], peer: str) -> str:
    """Per size: HPN (hierarchical) and the peer side by side, measured in the same run.

    Solved seeds, median primitive steps and median planning seconds of each
    (medians over the solved seeds), and the peer's steps and seconds as
    multiples of HPN's.
    """
    out = [f"HPN vs {peer}: n  HPN solved  steps  plan s  |  {peer} solved  steps  plan s  |  steps x  seconds x"]
    for n in sorted({r.objects for r in rows}, key=lambda x: (x is None, x or 0)):
        cells = []
        for mode in ("hierarchical", peer):
            mine = [r for r in rows if r.objects == n and r.mode == mode and not r.open_loop]
            ok = [r for r in mine if r.solved]
            steps = statistics.median(r.primitive_steps for r in ok) if ok else math.nan
            secs = statistics.median(r.plan_seconds for r in ok) if ok else math.nan
            cells.append((f"{len(ok)}/{len(mine)}", steps, secs))
        (hs, hst, hsec), (ps, pst, psec) = cells

        def num(x: float, fmt: str) -> str:
            return "-" if math.isnan(x) else format(x, fmt)

        out.append(f"  {'-' if n is None else n:>4}  {hs:>10}  {num(hst, '.0f'):>5}  {num(hsec, '.2f'):>6}  |  {ps:>{len(peer) + 7}}  "
                   f"{num(pst, '.0f'):>5}  {num(psec, '.2f'):>6}  |  {num(pst / hst, '.2f'):>7}  "
                   f"{num(psec / hsec, '.1f'):>9}")
    return "\n".join(out)


def plot(rows: Sequence[Row], path: str) -> None:
    """Draw the sweep against the number of objects, one line per kind of run.

    Three panels: the success rate, nodes expanded and planning seconds (the
    medians over seeds). Unsolved runs are crosses in the last two (they
    stopped at a budget, so their values are limits, not measurements). Draws on a :class:`matplotlib.figure.Figure` (Agg
    canvas): no window and no global backend change.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 3.6), layout="constrained")
    FigureCanvasAgg(fig)
    rate_ax, *axes = fig.subplots(1, 3)
    for kind in dict.fromkeys(r.run_kind for r in rows):
        mine = [r for r in rows if r.run_kind == kind and r.objects is not None]
        xs = sorted({r.objects for r in mine if r.objects is not None})
        line, = rate_ax.plot(xs, [100.0 * statistics.mean(r.solved for r in mine if r.objects == n) for n in xs],
                             marker="o", label=kind)
        for ax, value in zip(axes, (lambda r: r.expansions, lambda r: r.plan_seconds)):
            med = [statistics.median(value(r) for r in mine if r.objects == n) for n in xs]
            ax.plot(xs, med, marker="o", label=kind, color=line.get_color())
            bad = [(r.objects, value(r)) for r in mine if not r.solved]
            if bad:  # where a run stopped at its budget: a cross, not a measurement
                ax.scatter(*zip(*bad), marker="x", color=line.get_color(), s=70, zorder=3,
                           label=f"{kind}: unsolved (stopped at a budget)")
    xlabel = "objects n (cook n, n/2)" if rows and rows[0].problem == "cook" else "objects n"
    rate_ax.set(xlabel=xlabel, ylabel="solved (% of seeds)", ylim=(-5, 105))
    rate_ax.grid(True, alpha=0.3)
    for ax, label in zip(axes, ("nodes expanded (whole run)", "planning seconds (whole run)")):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(label)
        ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
    rate_ax.legend(fontsize=8)
    if any(not r.solved for r in rows):
        axes[0].legend(fontsize=7)
    fig.savefig(path, dpi=110)


def summary(rows: Sequence[Row]) -> str:
    """One line per kind of run: success rate (and disturbances and real-time factor in physics)."""
    out = []
    for kind in dict.fromkeys(r.run_kind for r in rows):
        mine = [r for r in rows if r.run_kind == kind]
        ok = sum(r.solved for r in mine)
        line = f"{kind}: solved {ok}/{len(mine)} ({100.0 * ok / len(mine):.0f}%)"
        if any(r.disturb for r in mine):
            line += f"; {sum(r.shoves for r in mine)} shoves, {sum(r.slips for r in mine)} grasp slips"
        rtf = [r.real_time_factor for r in mine if r.real_time_factor > 0]
        if rtf:
            line += f"; simulation {min(rtf):.0f}x-{max(rtf):.0f}x real time"
        cut = [r for r in mine if r.timed_out]
        if cut:  # these runs' outcomes depend on this machine's speed
            line += (f"; {sum(r.timed_out for r in cut)} PLAN calls cut by their time budget in {len(cut)} "
                     f"run{'s' if len(cut) > 1 else ''} "
                     f"({', '.join(_run_name(r) for r in cut)}): those runs depend on the machine's speed")
        out.append(line)
    return "\n".join(out)


def _run_name(r: Row) -> str:
    return f"seed {r.seed}" if r.objects is None else f"n = {r.objects} seed {r.seed}"


def _progress(total: int) -> tqdm:
    return tqdm(total=total, file=sys.stderr, unit="run")


if __name__ == "__main__":
    sys.exit(main())
