"""``python -m hpn.bench --domain kitchen_2d --problem layouts``: HPN on every drawn layout of the suite.

The suite is :mod:`hpn.problems.kitchen_2d_layouts`: floor plans in families
(doorways, non-box regions, storage, closets, alcoves, islands, touching
boxes), each with a hand-made witness plan. One row per layout (and seed):
whether HPN solved it in the chosen world, whether its witness executes to
the goal in the kinematic world (``feasible``: a layout whose witness fails is
a bug in the suite), HPN's primitive steps beside the witness's, node
expansions, PLAN calls and planning seconds. Then the failure messages, and
one summary line: solved of feasible per family and overall.

    python -m hpn.bench --domain kitchen_2d --problem layouts
    python -m hpn.bench --domain kitchen_2d --problem layouts --world physics --disturb --seeds 0-2 --json
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass

from hpn.bench import episode
from hpn.errors import InvalidConfig

__all__ = ["SUITE", "LayoutRow", "asked", "check_flags", "format_rows", "main", "run_all", "run_layout", "summary"]

#: The problem name that runs the suite (``--problem layouts``).
SUITE = "layouts"
#: The only kitchen the suite is drawn in.
DOMAIN = "kitchen_2d"


@dataclass(frozen=True)
class LayoutRow:
    """One run of HPN on one layout, beside its witness."""

    layout: str
    family: str
    seed: int
    world: str
    disturb: bool
    solved: bool
    feasible: bool
    primitive_steps: int
    hand_count: int
    expansions: int
    plans: int
    plan_seconds: float
    longest_plan: int = 0
    shoves: int = 0
    note: str = ""
    witness_note: str = ""


def asked(a: argparse.Namespace) -> bool:
    """Whether the flags ask for the suite (``--problem layouts`` or the positional); sets ``a.problem``."""
    name = a.problem if a.problem is not None else a.problem_arg
    if name != SUITE:
        return False
    if a.problem_arg is not None and a.problem is not None and a.problem_arg != a.problem:
        raise InvalidConfig(f"the problem is given twice: {a.problem_arg!r} and --problem {a.problem}")
    a.problem = SUITE
    return True


def check_flags(a: argparse.Namespace) -> None:
    """Refuse the flags the suite does not take (one InvalidConfig line naming them)."""
    if a.domain != DOMAIN:
        raise InvalidConfig(f"--problem {SUITE} is a suite of {DOMAIN} floor plans: give --domain {DOMAIN}")
    unused = [flag for flag, given in (
        ("--objects", a.objects), ("--cook", a.cook is not None), ("--problem-file", a.problem_file is not None),
        ("--mode", a.mode != "hierarchical"), ("--open-loop", a.open_loop), ("--retry-grasp", a.retry_grasp),
        ("--peer", a.peer is not None), ("--scheduler", a.scheduler is not None), ("--out", a.out is not None),
        ("--resume", a.resume is not None), ("--plot", a.plot is not None), ("--repeat", a.repeat != 1)) if given]
    if unused:
        raise InvalidConfig(f"--problem {SUITE} takes --world, --disturb, --seeds, --budget, --heuristic, --robot, "
                            "--workers, "
                            f"--progress and --json, not {', '.join(unused)}")


def run_layout(name: str, seed: int = 0, world: str = "kinematic", disturb: bool = False,
               budget: float = 30.0, heuristic: str | None = None, robot: str | None = None) -> LayoutRow:
    """Replay the witness of layout ``name`` (kinematic world) and run HPN on it in ``world``.

    The witnesses are the carrier's carries, so the layouts are posed for the carrier; ``robot="arm"``
    runs the arm robot on them instead (its witness then proves only the carrier's problem feasible).
    """
    from hpn.problems import kitchen_2d as problems_2d
    from hpn.problems import kitchen_2d_layouts as suite

    x = suite.by_name(name)
    witness = suite.replay(x)
    try:
        problem = x.problem if robot in (None, "carrier") else problems_2d.with_robot(x.problem, robot)
        r = episode.run_one(name, None, None, seed, "hierarchical", budget, 20000, world, disturb,
                            problem=problem, domain=DOMAIN, heuristic=heuristic)
    except Exception as e:  # noqa: BLE001 - a suite records the failure and goes on
        r = episode.Row(name, None, None, seed, "hierarchical", False, 0, 0, 0, 0, 0.0, world=world,
                        disturb=disturb, note=f"crashed: {type(e).__name__}: {e}", domain=DOMAIN)
    return LayoutRow(name, x.family, seed, world, disturb, r.solved, witness.ok, r.primitive_steps, x.hand_count,
                     r.expansions, r.plans, r.plan_seconds, r.longest_plan, r.shoves, r.note, witness.message)


def _run(job: tuple[str, int, str, bool, float, str | None, str | None]) -> LayoutRow:
    return run_layout(*job)


def run_all(seeds: Sequence[int] = (0,), world: str = "kinematic", disturb: bool = False, budget: float = 30.0,
            workers: int = 1, names: Sequence[str] | None = None, heuristic: str | None = None,
            robot: str | None = None) -> Iterator[LayoutRow]:
    """Yield one row per layout (all, or ``names``) and seed, in the suite's order, as each is in."""
    from hpn.problems import kitchen_2d_layouts as suite

    chosen = [x.name for x in suite.layouts()] if names is None else list(names)
    jobs = [(n, seed, world, disturb, budget, heuristic, robot) for n in chosen for seed in seeds]
    if workers <= 1 or len(jobs) <= 1:
        yield from map(_run, jobs)
        return
    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)))
    try:
        yield from pool.map(_run, jobs)
    finally:  # also on Ctrl-C: the queued layouts are dropped
        pool.shutdown(wait=True, cancel_futures=True)


HEAD = ("layout", "family", "seed", "solved", "feasible", "prims", "hand", "expanded", "plans", "plan s")


def _cells(r: LayoutRow) -> tuple[str, ...]:
    return (r.layout, r.family, str(r.seed), "yes" if r.solved else "NO", "yes" if r.feasible else "NO",
            str(r.primitive_steps), str(r.hand_count), str(r.expansions), str(r.plans), f"{r.plan_seconds:.2f}")


def _widths(names: Sequence[str]) -> list[int]:
    w = [len(h) for h in HEAD]
    w[0] = max([w[0], *map(len, names)])
    w[1] = max(w[1], len("touching"))
    return w


def _line(cells: Sequence[str], widths: Sequence[int]) -> str:
    """One aligned line: the names left-aligned, the numbers right-aligned."""
    return "  ".join(c.ljust(n) if i < 2 else c.rjust(n) for i, (c, n) in enumerate(zip(cells, widths)))


def format_rows(rows: Sequence[LayoutRow]) -> str:
    """The rows as an aligned table, header first."""
    w = _widths([r.layout for r in rows])
    return "\n".join(_line(cells, w) for cells in [HEAD, *map(_cells, rows)])


def summary(rows: Sequence[LayoutRow]) -> str:
    """One line: solved of feasible per family and overall (and the shoves, with disturbances)."""
    from hpn.problems.kitchen_2d_layouts import FAMILIES

    parts = []
    for fam in [*(f for f in FAMILIES if any(r.family == f for r in rows)), None]:
        mine = [r for r in rows if fam is None or r.family == fam]
        feasible = [r for r in mine if r.feasible]
        parts.append(f"{fam or 'overall'} {sum(r.solved for r in feasible)}/{len(feasible)}")
    line = "layouts solved / feasible: " + ", ".join(parts)
    bad = [r.layout for r in rows if not r.feasible]
    if bad:
        line += f"; {len(bad)} witnesses FAILED (bugs in the suite): {', '.join(sorted(set(bad))[:5])}"
    if any(r.disturb for r in rows):
        line += f"; {sum(r.shoves for r in rows)} shoves"
    return line


def main(a: argparse.Namespace) -> int:
    """Run the suite with the bench's parsed flags; print the rows, the failure notes and the summary."""
    from hpn.problems import kitchen_2d_layouts as suite

    names = [x.name for x in suite.layouts()]
    total = len(names) * len(a.seeds)
    progress = None
    if a.progress:
        from tqdm import tqdm

        progress = tqdm(total=total, file=sys.stderr, unit="layout")
    w = _widths(names)
    out = progress.write if progress is not None and not a.json else print
    if not a.json:
        out(_line(HEAD, w))
    rows: list[LayoutRow] = []
    try:
        for row in run_all(a.seeds, a.world, a.disturb, a.budget, a.workers, heuristic=a.heuristic, robot=a.robot):
            rows.append(row)
            if progress is not None:
                progress.update(1)
            if a.json:
                print(json.dumps(asdict(row)), flush=True)
            else:
                out(_line(_cells(row), w))
                sys.stdout.flush()
    finally:
        if progress is not None:
            progress.close()
    text = sys.stderr if a.json else sys.stdout
    if not a.json:
        for r in rows:
            if r.note or r.witness_note:
                why = "; ".join(x for x in (r.note, r.witness_note and f"witness: {r.witness_note}") if x)
                print(f"note: {r.layout} seed={r.seed}: {why[:300]}")
    print(summary(rows), file=text)
    return 0
