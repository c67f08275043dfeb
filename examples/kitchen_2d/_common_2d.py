"""What the 2-D scripted demos share: the library's run sequence (hpn.run) in the top-down pymunk kitchen."""

from __future__ import annotations

import sys
from pathlib import Path

from hpn import kitchens
from hpn.run import report, run, save_replay


def solve(name: str, out: Path | None = None, *, disturb: bool = False, seed: int = 0, max_frames: int = 160) -> bool:
    """Solve the named 2-D problem in physics, print the report; write ``<name>.gif`` and ``<name>_tree.png``."""
    p = kitchens.get("kitchen_2d").make_problem(name, seed=seed)
    r = run(p, world="physics", disturb=disturb, seed=seed)
    report(r, outline=True)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        movie = save_replay(r, out / f"{name}.gif", tree=out / f"{name}_tree.png", max_frames=max_frames)
        print(f"wrote {movie} and {out / f'{name}_tree.png'}")
    return r.result.solved


def main(name: str) -> None:
    """``python examples/kitchen_2d/<name>.py [OUT_DIR] [--disturb]``."""
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    ok = solve(name, Path(args[0]) if args else Path("out_2d"), disturb="--disturb" in sys.argv)
    sys.exit(0 if ok else 1)
