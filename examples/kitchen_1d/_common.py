"""What the scripted demos share: run HPN in physics, print the outline, write the movie and the tree."""

from __future__ import annotations

from pathlib import Path

from hpn import hpn
from hpn.executive import HPNResult
from hpn.problems.kitchen_1d import Problem
from hpn.replay.kitchen_1d import save_movie
from hpn.world.kitchen_1d.physics import Disturbances, PhysicsWorld


def run_and_replay(p: Problem, out: Path, stem: str, disturb: Disturbances = Disturbances(),
                   max_frames: int = 240) -> tuple[HPNResult, PhysicsWorld]:
    """Solve ``p`` in the physics kitchen; write ``stem.gif`` and ``stem_tree.png`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    world = PhysicsWorld(p.state, disturb=disturb)
    result = hpn(world, p.goal, p.domain())
    print(result.tree.outline())
    print(f"{'solved' if result.solved else 'NOT solved'} in {result.primitive_steps} primitive steps, "
          f"{result.plan_calls} PLAN calls, {result.replans} replans")
    world.mark("goal reached: every goal fluent holds" if result.solved else f"stopped: {result.failure[:120]}")
    movie = save_movie(out / f"{stem}.gif", world.frames, world.initial, max_frames=max_frames)
    ax = result.tree.draw()
    ax.figure.savefig(out / f"{stem}_tree.png", dpi=90, bbox_inches="tight")
    print(f"wrote {movie} and {out / f'{stem}_tree.png'}")
    return result, world
