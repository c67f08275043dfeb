"""Wash one object and put it back: clutter blocks its path and sits in the sink.

    python examples/kitchen_1d/wash.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from _common import run_and_replay

from hpn.problems import kitchen_1d as problems


def main(out: str = "demo_out", max_frames: int = 240) -> bool:
    p = problems.make("wash", objects=4, seed=0)
    r = run_and_replay(p, Path(out), "wash", max_frames=max_frames)
    return r.result.solved


if __name__ == "__main__":
    sys.exit(0 if main(*sys.argv[1:2]) else 1)
