"""Recovery: the washed object is shoved out of the sink's reach of the stove mid-plan; HPN notices and replans.

The shove comes right after the object is put on the stove, before it is
cooked: the next step's pre-image no longer holds, so the executive pops
and re-refines (a "replan" node in the tree; the frames show the object
sliding away and being fetched back).

    python examples/kitchen_1d/recovery.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from _common import run_and_replay

from hpn import hpn
from hpn.problems import kitchen_1d as problems
from hpn.world.kitchen_1d.kinematic import KinematicWorld
from hpn.world.kitchen_1d.physics import Disturbances, Shove


def main(out: str = "demo_out", max_frames: int = 240) -> bool:
    p = problems.make("cook", objects=4, cook=1, seed=0)
    # Find, in an undisturbed rehearsal, the primitive after which t0 first sits on the stove.
    rehearsal = KinematicWorld(p.state)
    hpn(rehearsal, p.goal, p.domain())
    stove = p.region("stove")
    k = next(e.step for e in rehearsal.trace if stove.contains(e.state["t0"].x, e.state["t0"].hi))
    r = run_and_replay(p, Path(out), "recovery", Disturbances(shoves=(Shove(k, "t0", -1.2),)),
                                   max_frames=max_frames)
    shoved = r.world.trace[k - 1]
    print(f"after primitive {k} t0 was shoved to x={shoved.state['t0'].x:.3f} (stove starts at {stove.lo:g})")
    res = r.result
    return res.solved and res.replans + sum(rec.kind != "plan" for rec in res.tree.records) > 0


if __name__ == "__main__":
    sys.exit(0 if main(*sys.argv[1:2]) else 1)
