"""Benchmark: the dish rack for n = 3 ... 10, side effect as a regression rule and as a side effect.

Prints one row per size: expansions of the top-level PLAN call, of the whole
HPN run, primitive steps (the minimum is 5n) and planning seconds. Before
the heuristic charged declared side effects, the top-level plan took 36, 264
and 1744 expansions for n = 2, 3, 4 and failed its node budget from n = 5 on.

    python examples/dish_rack/bench.py
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from dish_rack import domain, goal, world  # noqa: E402

from hpn import hpn, plan  # noqa: E402


def rows(sizes: range = range(3, 11)) -> list[tuple]:
    out = []
    for how in ("regression rule", "side effect"):
        d = domain(side_effects=how == "side effect")
        for n in sizes:
            top = plan(world(n).observe(), goal(n), d)
            w = world(n)
            r = hpn(w, goal(n), d)
            out.append((how, n, top.expansions, r.expansions, r.primitive_steps, 5 * n, r.solved,
                        round(r.plan_seconds, 3)))
    return out


if __name__ == "__main__":
    print(f"{'written as':>16} {'n':>3} {'top expanded':>12} {'run expanded':>12} {'prims':>6} {'min':>4} "
          f"{'solved':>6} {'plan s':>7}")
    for how, n, top, run, prims, least, ok, secs in rows():
        print(f"{how:>16} {n:>3} {top:>12} {run:>12} {prims:>6} {least:>4} {'yes' if ok else 'NO':>6} {secs:>7.3f}")
