"""What the 1-D scripted demos share: the library's run sequence (hpn.run) in physics, movie and tree written."""

from __future__ import annotations

from pathlib import Path

from hpn.problems.kitchen_1d import Problem
from hpn.run import Run, report, run, save_replay
from hpn.world.kitchen_1d.physics import Disturbances


def run_and_replay(p: Problem, out: Path, stem: str, disturb: Disturbances | None = None,
                   max_frames: int = 240) -> Run:
    """Solve ``p`` in the physics kitchen, print the report; write ``stem.gif`` and ``stem_tree.png`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    r = run(p, world="physics", faults=disturb)
    report(r, outline=True)
    movie = save_replay(r, out / f"{stem}.gif", tree=out / f"{stem}_tree.png", max_frames=max_frames)
    print(f"wrote {movie} and {out / f'{stem}_tree.png'}")
    return r
