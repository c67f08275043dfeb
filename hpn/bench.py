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

from hpn import problems
from hpn.errors import HPNError, InvalidProblem
from hpn.executive import HPNConfig, hpn
from hpn.planner import PlannerConfig
from hpn.world.kinematic import KinematicKitchen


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
    note: str = ""


def run_one(name: str, objects: int | None, cook: int | None, seed: int, mode: str,
            budget: float, flat_nodes: int) -> Row:
    """Run HPN once in the kinematic world and return its row."""
    p = problems.make(name, objects=objects, cook=cook, seed=seed)
    if mode == "flat":
        cfg = HPNConfig(planner=PlannerConfig(max_expansions=flat_nodes, max_seconds=budget), flat=True)
    else:
        cfg = HPNConfig(planner=PlannerConfig(max_seconds=budget))
    t0 = time.perf_counter()
    try:
        r = hpn(KinematicKitchen(p.state), p.goal, p.domain(), cfg)
    except HPNError as e:
        return Row(name, objects, cook, seed, mode, False, 0, 0, 0, 0, time.perf_counter() - t0,
                   f"refused: {e}")
    ok = r.solved and p.goal.holds(r.state)
    note = "" if ok else ("not solved within budget: " + r.failure)
    return Row(name, objects, cook, seed, mode, ok, r.plan_calls, r.longest_plan, r.primitive_steps,
               r.expansions, r.plan_seconds, note)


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
    head = ("problem", "n", "k", "seed", "mode", "solved", "plans", "longest", "prims", "expanded", "plan s")
    body = [
        (r.problem, "-" if r.objects is None else str(r.objects), "-" if r.cook is None else str(r.cook),
         str(r.seed), r.mode, "yes" if r.solved else "NO", str(r.plans), str(r.longest_plan),
         str(r.primitive_steps), str(r.expansions), f"{r.plan_seconds:.2f}")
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
    ap.add_argument("--json", action="store_true", help="print one JSON row per run")
    a = ap.parse_args(argv)
    modes = ("hierarchical", "flat") if a.mode == "both" else (a.mode,)
    sizes: list[int | None] = list(a.objects) if a.objects else [None]
    rows = []
    try:
        for n in sizes:
            k: int | None = None
            if a.cook is not None:
                k = max(1, (n or 0) // 2) if a.cook == "half" else int(a.cook)
            for seed in _seeds(a.seeds):
                for mode in modes:
                    row = run_one(a.problem, n, k, seed, mode, a.budget, a.flat_nodes)
                    rows.append(row)
                    if a.json:
                        print(json.dumps(row.__dict__), flush=True)
    except InvalidProblem as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not a.json:
        print(format_table(rows))
        for r in rows:
            if r.note:
                print(f"note: {r.problem} n={r.objects} k={r.cook} seed={r.seed} {r.mode}: {r.note[:300]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
