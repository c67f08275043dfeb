"""The ICRA 2011 problems in the 2-D kitchen: solve each in the kinematic world, print the table
against the paper's figures, and draw each problem's start and end (``--out DIR``).

    python examples/kitchen_2d/icra_problems.py                 # the table
    python examples/kitchen_2d/icra_problems.py swap --tree     # one problem, with its plan outline
    python examples/kitchen_2d/icra_problems.py --out out_2d    # also start/end pictures per problem
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from hpn import hpn
from hpn.problems import kitchen_2d as problems_2d
from hpn.replay.kitchen_2d import draw_state
from hpn.world.kitchen_2d.kinematic import KinematicWorld


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("names", nargs="*", metavar="NAME",
                    help=f"problems to run (default: the paper's five; known: {', '.join(problems_2d.names())})")
    ap.add_argument("--tree", action="store_true", help="print each plan outline")
    ap.add_argument("--out", type=Path, default=None, help="write <name>_start.png and <name>_end.png here")
    a = ap.parse_args()
    bad = [n for n in a.names if n not in problems_2d.names()]
    if bad:
        ap.error(f"unknown problem {bad[0]!r} (known: {', '.join(problems_2d.names())})")
    a.names = a.names or list(problems_2d.PAPER)
    print(f"{'problem':<15} {'solved':>6} {'plans':>5} {'longest':>7} {'prims':>5} {'plan s':>6}   paper (plans / longest / prims)")
    for name in a.names:
        p = problems_2d.make(name)
        world = KinematicWorld(p.state)
        t = time.perf_counter()
        r = hpn(world, p.goal, p.domain())
        ok = r.solved and p.goal.holds(world.observe())
        paper = problems_2d.PAPER.get(name)
        ref = f"{paper[0]} / {paper[1]} / {paper[2]}" if paper else "-"
        print(f"{name:<15} {'yes' if ok else 'NO':>6} {r.plan_calls:>5} {r.longest_plan:>7} {r.primitive_steps:>5} "
              f"{r.plan_seconds:>6.2f}   {ref}   ({time.perf_counter() - t:.2f} s wall)")
        if a.tree:
            print(r.tree.outline())
        if a.out is not None:
            a.out.mkdir(parents=True, exist_ok=True)
            for tag, s in (("start", p.state), ("end", world.observe())):
                ax = draw_state(s, title=f"{name}: {tag}")
                ax.figure.savefig(a.out / f"{name}_{tag}.png", dpi=80, bbox_inches="tight")
    if a.out is not None:
        print(f"wrote pictures to {a.out}/")


if __name__ == "__main__":
    main()
