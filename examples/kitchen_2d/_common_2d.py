"""What the 2-D scripted demos share: run HPN in the top-down pymunk kitchen, print, write the replay."""

from __future__ import annotations

import sys
from pathlib import Path

from hpn import hpn
from hpn.problems import kitchen_2d as problems_2d
from hpn.replay.kitchen_2d import save_movie
from hpn.world.kitchen_2d.physics import Disturbances, PhysicsWorld


def run(name: str, out: Path | None = None, *, disturb: bool = False, seed: int = 0, max_frames: int = 160) -> bool:
    """Solve the named 2-D problem in physics; write ``<name>.gif`` and ``<name>_tree.png`` into ``out``."""
    p = problems_2d.make(name, seed=seed)
    world = PhysicsWorld(p.state, disturb=Disturbances.default(seed) if disturb else Disturbances())
    r = hpn(world, p.goal, p.domain())
    print(r.tree.outline())
    paper = problems_2d.PAPER.get(name)
    print(f"{p.name}: {'solved' if r.solved else 'NOT solved'} with {r.plan_calls} PLAN calls, longest plan "
          f"{r.longest_plan}, {r.primitive_steps} primitive steps, {r.replans} replans; "
          f"{world.sim_seconds:.1f} s simulated at {world.sim_seconds / max(world.wall_seconds, 1e-9):.0f}x real time"
          + (f" (paper: {paper[0]} / {paper[1]} / {paper[2]}, its primitives being pick, place and move)"
             if paper else ""))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        world.mark("goal reached: every goal fluent holds" if r.solved else f"stopped: {(r.failure or '')[:120]}")
        movie = save_movie(out / f"{name}.gif", world.frames, p.state, max_frames=max_frames)
        ax = r.tree.draw()
        ax.figure.savefig(out / f"{name}_tree.png", dpi=90, bbox_inches="tight")
        print(f"wrote {movie} and {out / f'{name}_tree.png'}")
    return r.solved


def main(name: str) -> None:
    """``python examples/kitchen_2d/<name>.py [OUT_DIR] [--disturb]``."""
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    ok = run(name, Path(args[0]) if args else Path("out_2d"), disturb="--disturb" in sys.argv)
    sys.exit(0 if ok else 1)
