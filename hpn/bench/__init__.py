"""Benchmark HPN: hierarchical vs flat planning on the named kitchen problems.

Prints a table with the columns of the ICRA 2011 results table (solved, plans
made, longest plan, primitive steps) plus node expansions and planning
seconds, one row as each run finishes; ``--json`` prints one JSON object per
run instead (also as each run finishes).

    python -m hpn.bench --problem cook --objects 4 6 8 --cook half --mode both --seeds 0-2
    python -m hpn.bench --domain kitchen_2d --problem clean_and_tidy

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
import math
import os
import signal
import statistics
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from tqdm import tqdm

from hpn.arguments import add_problem_arguments, settle_problem
from hpn.errors import HPNError, InvalidConfig, InvalidInput
from hpn.executive import HPNConfig, HPNResult, hpn
from hpn.numbers import CLEAR
from hpn.planner import PlannerConfig
from hpn.problems import kitchen_1d as problems
from hpn.problems.kitchen_1d_file import load_problem
from hpn.world.base import World
from hpn.world.kitchen_1d.kinematic import Faults, KinematicWorld


@dataclass(frozen=True)
class Row:
    """One benchmark run."""

    problem: str
    objects: int | None
    cook: int | None
    seed: int
    mode: str
    solved: bool
    plans: int
    longest_plan: int
    primitive_steps: int
    expansions: int
    plan_seconds: float
    world: str = "kinematic"
    disturb: bool = False
    open_loop: bool = False
    retry_grasp: bool = False
    replans: int = 0
    sim_seconds: float = 0.0
    real_time_factor: float = 0.0
    shoves: int = 0
    slips: int = 0
    bound: int = 0
    np_bound: int = 0
    note: str = ""
    domain: str = "kitchen_1d"

    @property
    def run_kind(self) -> str:
        """The mode, and how execution was monitored (``hierarchical``, ``... open-loop +retry``)."""
        return self.mode + (" open-loop" if self.open_loop else "") + (" +retry" if self.retry_grasp else "")


#: How many more times ``--retry-grasp`` re-executes a transfer whose grasp slipped.
GRASP_RETRIES = 3


def lower_bound(p: problems.Problem) -> int:
    """A simple lower bound on the primitive steps of a ``cook`` problem (0 for other problems).

    Each object to cook that is neither cooked nor clean needs at least five
    primitives (to the sink, wash, to the stove, cook, back to storage), and
    each clutter object lying between the storage and the stove's far end
    (on the path, in the sink, on the stove) at least one move. This is the
    bound the scale targets are stated against. It ignores that objects never
    pass each other; :func:`no_passing_bound` does not.
    """
    if p.name != "cook":
        return 0
    s = p.state
    targets = {f.obj.name for f in p.goal if isinstance(f, problems.Cooked)}
    stove, lo = s.region("stove"), min(s[n].x for n in targets)
    bound = sum(5 if not s[n].clean else 3 for n in targets if not s[n].cooked)
    return bound + sum(1 for o in s.objects if o.name not in targets and lo < o.hi and o.x < stove.hi)


def no_passing_bound(p: problems.Problem) -> int:
    """:func:`lower_bound` plus the moves that the no-passing rule forces (0 for other problems).

    In the ``cook`` layout the storage and the sink lie left of the stove.
    Let ``u`` be the leftmost target still to cook. While ``u`` is cooked,
    every other target still to cook lies right of it, so on the stove beside
    ``u`` or beyond the stove's right end. A target beyond the stove got there
    by a move that is none of its five counted primitives (those end in the
    sink, on the stove and in storage), so each target but ``u`` and the few
    that fit on the stove beside it makes at least one move more. The bound
    lets the stove hold as many of the narrowest targets as fit with ``u``,
    even overlapping by the contact tolerance, so it stays a lower bound.
    """
    bound = lower_bound(p)
    if not bound:
        return 0
    s = p.state
    stove, sink, store = s.region("stove"), s.region("sink"), s.region("warehouse")
    todo = sorted((s[f.obj.name] for f in p.goal if isinstance(f, problems.Cooked) and not s[f.obj.name].cooked),
                  key=lambda o: o.x)
    if len(todo) < 2 or max(sink.hi, store.hi) > stove.lo:
        return bound  # the argument needs storage and sink left of the stove
    # Only a target that starts left of the stove needs a move to get beyond it.
    movers = [o for o in todo[1:] if o.hi <= stove.lo]
    room = stove.length - todo[0].width
    beside = 0
    for w in sorted(o.width for o in movers):
        room -= w - CLEAR
        if room < 0:
            break
        beside += 1
    return bound + len(movers) - beside


#: The kitchens the benchmark knows.
DOMAINS = ("kitchen_1d", "kitchen_2d")


def make_problem(domain: str, name: str, objects: int | None, cook: int | None, seed: int) -> Any:
    """Build the named problem of ``domain`` (a 1-D :class:`~hpn.problems.kitchen_1d.Problem` or a 2-D one)."""
    if domain == "kitchen_2d":
        from hpn.problems import kitchen_2d as problems_2d

        return problems_2d.make(name, objects=objects, cook=cook, seed=seed)
    return problems.make(name, objects=objects, cook=cook, seed=seed)


def make_world(state: Any, world: str, disturb: bool, seed: int) -> World:
    """The world a benchmark run acts in: the kinematic twin or the pymunk kitchen."""
    from hpn.world.kitchen_2d import kinematic as kinematic_2d
    from hpn.world.kitchen_2d.state import State as State2D

    if isinstance(state, State2D):
        if world == "kinematic":
            return kinematic_2d.KinematicWorld(state, kinematic_2d.Faults.default(seed) if disturb
                                               else kinematic_2d.Faults())
        from hpn.world.kitchen_2d import physics as physics_2d

        return physics_2d.PhysicsWorld(state, disturb=physics_2d.Disturbances.default(seed) if disturb
                                       else physics_2d.Disturbances())
    if world == "kinematic":
        faults = Faults.default(seed) if disturb else Faults()
        return KinematicWorld(state, faults)
    from hpn.world.kitchen_1d.physics import Disturbances, PhysicsWorld

    return PhysicsWorld(state, disturb=Disturbances.default(seed) if disturb else Disturbances())


def run_one(name: str, objects: int | None, cook: int | None, seed: int, mode: str,
            budget: float, flat_nodes: int, world: str = "kinematic", disturb: bool = False,
            open_loop: bool = False, retry_grasp: bool = False, problem: problems.Problem | None = None,
            domain: str = "kitchen_1d") -> Row:
    """Run HPN once (or replay an undisturbed run's primitives open loop) and return its row.

    ``problem``, if given (from a problem file), is run instead of the named one (``name`` is its name).
    """
    if retry_grasp and not open_loop:
        raise InvalidConfig("--retry-grasp is a variant of --open-loop (HPN itself retries a slipped grasp)")
    p = problem if problem is not None else make_problem(domain, name, objects, cook, seed)
    if mode == "flat":
        cfg = HPNConfig(planner=PlannerConfig(max_expansions=flat_nodes, max_seconds=budget), flat=True)
    else:
        cfg = HPNConfig(planner=PlannerConfig(max_seconds=budget))
    w = make_world(p.state, world, disturb, seed)
    t0 = time.perf_counter()
    flat_1d = isinstance(p, problems.Problem)
    base = dict(world=world, disturb=disturb, open_loop=open_loop, retry_grasp=retry_grasp,
                bound=lower_bound(p) if flat_1d else 0, np_bound=no_passing_bound(p) if flat_1d else 0,
                domain=domain)
    try:
        if open_loop:
            r, ok, steps = _open_loop(p, w, cfg, GRASP_RETRIES if retry_grasp else 0)
        else:
            r = hpn(w, p.goal, p.domain(), cfg)
            ok = r.solved and p.goal.holds(w.observe())
            steps = r.primitive_steps
    except HPNError as e:
        return Row(name, objects, cook, seed, mode, False, 0, 0, 0, 0, time.perf_counter() - t0,
                   note=f"refused: {e}", **base)  # type: ignore[arg-type]
    sim = float(getattr(w, "sim_seconds", 0.0))
    wall = float(getattr(w, "wall_seconds", 0.0))
    trace = getattr(w, "trace", [])
    shoves = sum(len(e.disturbed) for e in trace)
    slips = sum(1 for e in trace if not e.outcome.ok and e.outcome.fault == "grasp slipped")
    note = "" if ok else ("not solved: " + (r.failure or "the goal does not hold at the end"))
    return Row(name, objects, cook, seed, mode, ok, r.plan_calls, r.longest_plan, steps, r.expansions,
               r.plan_seconds, replans=r.replans, sim_seconds=sim,
               real_time_factor=sim / wall if wall > 0 else 0.0, shoves=shoves, slips=slips, note=note,
               **base)  # type: ignore[arg-type]


def _open_loop(p: Any, world: World, cfg: HPNConfig, retries: int = 0) -> tuple[HPNResult, bool, int]:
    """Replay, unobserved, the primitives of an undisturbed kinematic HPN run in ``world``.

    HPN runs (and plans, as often as it likes) in the undisturbed kinematic
    twin; its executed commands are then sent to ``world`` in order, with no
    observation in between. With ``retries > 0`` a transfer that fails with
    fault ``"grasp slipped"`` is re-executed up to ``retries`` more times.
    Returns the twin's result, whether the goal holds in ``world`` at the end,
    and the number of commands sent.
    """
    twin = make_world(p.state, "kinematic", False, 0)
    r = hpn(twin, p.goal, p.domain(), cfg)
    sent = 0
    for entry in getattr(twin, "trace", []):  # both kinematic twins record one
        for _ in range(1 + retries):
            out = world.execute(entry.command)
            sent += 1
            if out.fault != "grasp slipped":
                break
    return r, r.solved and p.goal.holds(world.observe()), sent


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are raised (as InvalidConfig), not printed with the usage."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InvalidConfig(message)


def _seeds(spec: str) -> list[int]:
    """``0-4`` or ``0,3,7`` (or a mix) as a list of seeds >= 0."""
    out: list[int] = []
    for part in spec.split(","):
        a, dash, b = part.strip().partition("-")
        try:
            lo = int(a)
            hi = int(b) if dash else lo
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{spec!r}: want seeds >= 0 as a range or a list, e.g. 0-4 or 0,3,7") from None
        if hi < lo:
            raise argparse.ArgumentTypeError(f"{spec!r}: range {lo}-{hi} is empty (its end is below its start)")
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


def _count_or(text: str, what: str) -> int:
    try:
        return _count(text)
    except argparse.ArgumentTypeError as e:
        raise argparse.ArgumentTypeError(f"{e} (want {what})") from None


def _plot_path(text: str) -> str:
    """A .png/.pdf/.svg path in an existing, writable folder (checked before any run)."""
    path = Path(text)
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise argparse.ArgumentTypeError(f"{text!r}: use a .png, .pdf or .svg file name")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir() or not os.access(folder, os.W_OK):
        raise argparse.ArgumentTypeError(f"{text!r}: folder {str(folder)!r} does not exist or is not writable")
    return text


def _stop(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def _results_path(text: str) -> str:
    folder = Path(text).parent
    if Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a folder; give a file name")
    if not folder.is_dir():
        raise argparse.ArgumentTypeError(f"the folder {str(folder)!r} does not exist")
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


def fastest(row: Row, again: Row) -> Row:
    """Of two runs of one job, ``row`` with the smaller planning time (``--repeat``).

    The runs must agree on everything but time (the planner is deterministic);
    if they do not, the row says so in its note.
    """
    same = (row.solved, row.plans, row.longest_plan, row.primitive_steps, row.expansions) == (
        again.solved, again.plans, again.longest_plan, again.primitive_steps, again.expansions)
    note = row.note if same else (row.note + "; " if row.note else "") + (
        f"NOT DETERMINISTIC: a repeat gave {again.primitive_steps} steps, {again.expansions} expansions")
    return replace(row, plan_seconds=min(row.plan_seconds, again.plan_seconds), note=note)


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


def _main(argv: Sequence[str] | None) -> int:
    try:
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
        bad = settle_problem(a)
        if bad is not None:
            raise InvalidConfig(bad)
        if a.domain == "kitchen_2d" and (a.peer or a.problem_file is not None):
            raise InvalidConfig("--domain kitchen_2d takes no --peer or --problem-file (the classical peer and "
                                "problem files pose 1-D problems only)")
        custom = load_problem(a.problem_file) if a.problem_file is not None else None
        if custom is not None:
            a.problem = custom.name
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
            make_problem(a.domain, a.problem, n, k, a.seeds[0])
            jobs += [(n, k, seed, mode) for seed in a.seeds for mode in modes]
    except InvalidInput as e:
        print(f"python -m hpn.bench: error: {e}", file=sys.stderr)
        return 2
    from hpn.bench import sweep

    episodes = [sweep.Episode(a.problem, n, k, seed, mode, a.budget, a.flat_nodes, a.world, a.disturb, a.open_loop,
                              a.retry_grasp, a.repeat, a.problem_file, a.domain) for n, k, seed, mode in jobs]
    rows: list[Row] = []
    results_file = a.resume or a.out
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
    suffix = (" open-loop" if a.open_loop else "") + (" +retry" if a.retry_grasp else "")
    widths = stream_widths(a.problem, jobs, suffix)
    sink = None
    try:
        if results_file is not None:
            sink = open(results_file, "a" if a.resume is not None else "w", encoding="utf-8")  # noqa: SIM115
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
                sink.write(sweep.to_json(row) + "\n")
                sink.flush()
            if a.json:
                print(sweep.to_json(row), flush=True)
            else:
                out(format_row(row, widths))
                sys.stdout.flush()
    except InvalidInput as e:
        print(f"python -m hpn.bench: error: {e}", file=sys.stderr)
        return 2
    finally:
        if progress is not None:
            progress.close()
        if sink is not None:
            sink.close()
        if scheduler is not None and scheduler is not a.scheduler:
            scheduler.close()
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
    if a.domain == "kitchen_2d":
        table = paper_table(rows)
        if table:
            print(table, file=sys.stderr if a.json else sys.stdout)
    if a.plot is not None:
        if any(r.objects is not None for r in rows):
            plot(rows, a.plot)
            print(f"wrote {a.plot}", file=sys.stderr if a.json else sys.stdout)
        else:
            print(f"--plot {a.plot}: not written: the plot is against the number of objects, and this "
                  "sweep has none (give --objects)", file=sys.stderr)
    return 0


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="python -m hpn.bench", description=__doc__.split("\n")[0],
                 epilog="--open-loop replays the primitive commands of an undisturbed kinematic HPN run "
                        "(not a single plan) without observing; see the module docstring.")
    add_problem_arguments(ap)
    ap.add_argument("--domain", default="kitchen_1d", choices=DOMAINS,
                    help="the 1-D kitchen (a counter, the paper's illustrative example; default) or the 2-D "
                         "kitchen (a floor plan seen from above, the paper's experimental world)")
    ap.add_argument("--objects", type=_count, nargs="*", default=None, help="object counts (several allowed)")
    ap.add_argument("--cook", type=_cook, default=None, help="objects to cook: an int, or 'half' (n//2)")
    ap.add_argument("--mode", default="hierarchical", choices=("hierarchical", "flat", "both"),
                    help="HPN with its abstraction levels, flat planning (every precondition at once), or both")
    ap.add_argument("--seeds", type=_seeds, default=[0], help="e.g. 0-4 or 0,3,7")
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
    ap.add_argument("--repeat", type=_count, default=1, metavar="N",
                    help="run each job N times and report the fastest planning time (the runs must agree on "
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

    The paper's primitives are separate pick, place and move actions; ours carry
    one box per primitive (drive under it, lift, carry, set down), and wash and
    cook are primitives in both. Its layouts are not published: ours differ.
    """
    from hpn.problems.kitchen_2d import PAPER

    groups: dict[tuple[str, str], list[int]] = {}
    for r in rows:
        if r.problem not in PAPER or r.mode != "hierarchical":
            continue
        ours = f"{r.plans} / {r.longest_plan} / {r.primitive_steps}" if r.solved else "not solved"
        groups.setdefault((r.problem, ours), []).append(r.seed)
    lines: list[str] = []
    for (problem, ours), seeds in groups.items():
        if not lines:
            lines.append("against the ICRA 2011 paper (plans / longest plan / primitive steps; the paper's "
                         "primitives are pick, place and move, ours carry a box in one):")
        paper = PAPER[problem]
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
        out.append(line)
    return "\n".join(out)


def _progress(total: int) -> tqdm:
    return tqdm(total=total, file=sys.stderr, unit="run")


if __name__ == "__main__":
    sys.exit(main())
