"""Benchmark HPN: hierarchical vs flat planning on the named kitchen problems.

Prints a table with the columns of the ICRA 2011 results table (solved, plans
made, longest plan, primitive steps) plus node expansions and planning
seconds; ``--json`` prints one JSON object per run instead.

    python -m hpn.bench --problem cook --objects 4 6 8 --cook half --mode both --seeds 0-2

Flat runs get a node budget (``--flat-nodes``) and a time budget per PLAN call
(``--budget``) and report "not solved within budget" rather than hang.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

from tqdm import tqdm

from hpn import problems
from hpn.errors import HPNError, InvalidProblem
from hpn.executive import HPNConfig, HPNResult, hpn
from hpn.planner import PlannerConfig
from hpn.state import State
from hpn.world.base import World
from hpn.world.kinematic import Faults, KinematicKitchen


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
    replans: int = 0
    sim_seconds: float = 0.0
    real_time_factor: float = 0.0
    note: str = ""


def make_world(state: State, world: str, disturb: bool, seed: int) -> World:
    """The world a benchmark run acts in: the kinematic twin or the pymunk kitchen."""
    if world == "kinematic":
        faults = Faults(nudge_rate=0.15, nudge_scale=0.3, seed=seed) if disturb else Faults()
        return KinematicKitchen(state, faults)
    from hpn.world.physics import Disturbances, PhysicsKitchen

    return PhysicsKitchen(state, disturb=Disturbances.default(seed) if disturb else Disturbances())


def run_one(name: str, objects: int | None, cook: int | None, seed: int, mode: str,
            budget: float, flat_nodes: int, world: str = "kinematic", disturb: bool = False,
            open_loop: bool = False) -> Row:
    """Run HPN once (or its first full plan open-loop) and return its row."""
    p = problems.make(name, objects=objects, cook=cook, seed=seed)
    if mode == "flat":
        cfg = HPNConfig(planner=PlannerConfig(max_expansions=flat_nodes, max_seconds=budget), flat=True)
    else:
        cfg = HPNConfig(planner=PlannerConfig(max_seconds=budget))
    w = make_world(p.state, world, disturb, seed)
    t0 = time.perf_counter()
    base = dict(world=world, disturb=disturb, open_loop=open_loop)
    try:
        if open_loop:
            r, ok, steps = _open_loop(p, w, cfg)
        else:
            r = hpn(w, p.goal, p.domain(), cfg)
            ok = r.solved and p.goal.holds(w.observe())
            steps = r.primitive_steps
    except HPNError as e:
        return Row(name, objects, cook, seed, mode, False, 0, 0, 0, 0, time.perf_counter() - t0,
                   note=f"refused: {e}", **base)  # type: ignore[arg-type]
    sim = float(getattr(w, "sim_seconds", 0.0))
    wall = float(getattr(w, "wall_seconds", 0.0))
    note = "" if ok else ("not solved: " + (r.failure or "the goal does not hold at the end"))
    return Row(name, objects, cook, seed, mode, ok, r.plan_calls, r.longest_plan, steps, r.expansions,
               r.plan_seconds, replans=r.replans, sim_seconds=sim,
               real_time_factor=sim / wall if wall > 0 else 0.0, note=note, **base)  # type: ignore[arg-type]


def _open_loop(p: problems.Problem, world: World, cfg: HPNConfig) -> tuple[HPNResult, bool, int]:
    """The first full plan, executed blind: HPN's primitives in the undisturbed kinematic twin, replayed."""
    twin = KinematicKitchen(p.state)
    r = hpn(twin, p.goal, p.domain(), cfg)
    for entry in twin.trace:
        world.execute(entry.command)
    return r, r.solved and p.goal.holds(world.observe()), len(twin.trace)


def _seeds(spec: str) -> list[int]:
    out: list[int] = []
    for part in spec.split(","):
        if "-" in part:
            a, b = part.split("-")
            out.extend(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def format_table(rows: Sequence[Row]) -> str:
    """Return the rows as an aligned text table."""
    head = ("problem", "n", "k", "seed", "mode", "solved", "plans", "longest", "prims", "expanded", "plan s",
            "replans", "sim s", "x real")
    body = [
        (r.problem, "-" if r.objects is None else str(r.objects), "-" if r.cook is None else str(r.cook),
         str(r.seed), r.mode + (" open-loop" if r.open_loop else ""), "yes" if r.solved else "NO", str(r.plans),
         str(r.longest_plan), str(r.primitive_steps), str(r.expansions), f"{r.plan_seconds:.2f}",
         str(r.replans), f"{r.sim_seconds:.0f}" if r.sim_seconds else "-",
         f"{r.real_time_factor:.0f}" if r.real_time_factor else "-")
        for r in rows
    ]
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h) for i, h in enumerate(head)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(head, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(b, widths)) for b in body]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hpn.bench", description=__doc__.split("\n")[0])
    ap.add_argument("--problem", default="cook", choices=problems.names())
    ap.add_argument("--objects", type=int, nargs="*", default=None, help="object counts (several allowed)")
    ap.add_argument("--cook", default=None, help="objects to cook: an int, or 'half' (n//2)")
    ap.add_argument("--mode", default="hierarchical", choices=("hierarchical", "flat", "both"))
    ap.add_argument("--seeds", default="0", help="e.g. 0-4 or 0,3,7")
    ap.add_argument("--budget", type=float, default=30.0, help="seconds per PLAN call")
    ap.add_argument("--flat-nodes", type=int, default=20000, help="node budget per PLAN call in flat mode")
    ap.add_argument("--world", default="kinematic", choices=("kinematic", "physics"))
    ap.add_argument("--disturb", action="store_true",
                    help="turn disturbances on (physics: Disturbances.default(seed); kinematic: random nudges)")
    ap.add_argument("--open-loop", action="store_true",
                    help="execute the first full plan without monitoring (HPN's primitives from an "
                         "undisturbed kinematic run, replayed blind)")
    ap.add_argument("--progress", action="store_true", help="show a progress bar on standard error")
    ap.add_argument("--json", action="store_true", help="print one JSON row per run")
    a = ap.parse_args(argv)
    modes = ("hierarchical", "flat") if a.mode == "both" else (a.mode,)
    sizes: list[int | None] = list(a.objects) if a.objects else [None]
    rows = []
    jobs = []
    for n in sizes:
        k: int | None = None
        if a.cook is not None:
            k = max(1, (n or 0) // 2) if a.cook == "half" else int(a.cook)
        jobs += [(n, k, seed, mode) for seed in _seeds(a.seeds) for mode in modes]
    progress = _progress(len(jobs)) if a.progress else None
    try:
        for n, k, seed, mode in jobs:
            row = run_one(a.problem, n, k, seed, mode, a.budget, a.flat_nodes, a.world, a.disturb, a.open_loop)
            rows.append(row)
            if progress is not None:
                progress.update(1)
            if a.json:
                print(json.dumps(row.__dict__), flush=True)
    except InvalidProblem as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    finally:
        if progress is not None:
            progress.close()
    if not a.json:
        print(format_table(rows))
        for r in rows:
            if r.note:
                print(f"note: {r.problem} n={r.objects} k={r.cook} seed={r.seed} {r.mode}: {r.note[:300]}")
    print(summary(rows), file=sys.stderr if a.json else sys.stdout)
    return 0


def summary(rows: Sequence[Row]) -> str:
    """One line per mode: success rate over the runs (and real-time factor in physics)."""
    out = []
    for mode in dict.fromkeys(r.mode for r in rows):
        mine = [r for r in rows if r.mode == mode]
        ok = sum(r.solved for r in mine)
        line = f"{mode}: solved {ok}/{len(mine)} ({100.0 * ok / len(mine):.0f}%)"
        rtf = [r.real_time_factor for r in mine if r.real_time_factor > 0]
        if rtf:
            line += f"; simulation {min(rtf):.0f}x-{max(rtf):.0f}x real time"
        out.append(line)
    return "\n".join(out)


def _progress(total: int) -> tqdm:
    return tqdm(total=total, file=sys.stderr, unit="run")


if __name__ == "__main__":
    sys.exit(main())
