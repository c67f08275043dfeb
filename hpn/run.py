"""The run sequence every demo shares: a problem, a world, HPN, a report, a movie.

``hpn demo``, the scripted examples and the notebooks all run a problem
through :func:`run` and print it with :func:`report`; :func:`save_replay`
writes the movie and the plan tree's picture. The kitchen comes from the
problem (:func:`hpn.kitchens.of`), so the same three calls serve every kitchen.

>>> from hpn import kitchens
>>> p = kitchens.get("kitchen_1d").make_problem("wash", seed=0)
>>> r = run(p, world="kinematic")
>>> r.result.solved, r.goal_holds
(True, True)
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from hpn import kitchens
from hpn.executive import HPNConfig, HPNResult, hpn
from hpn.problems import Problem

__all__ = ["Run", "run", "report", "save_replay"]


@dataclass
class Run:
    """One problem solved by HPN in one world: the problem, the world (as it ended) and HPN's result."""

    problem: Problem
    world: Any
    result: HPNResult

    @property
    def kitchen(self) -> kitchens.Kitchen:
        return kitchens.of(self.problem)

    @property
    def goal_holds(self) -> bool:
        """Whether every goal fluent holds in the world's final observed state."""
        return self.problem.goal.holds(self.world.observe())


def run(problem: Problem, *, world: str = "physics", disturb: bool = False, seed: int = 0, faults: Any = None,
        config: HPNConfig = HPNConfig()) -> Run:
    """Solve ``problem`` with HPN in its kitchen's ``world`` (``"physics"`` or ``"kinematic"``).

    Disturbances: ``faults`` if given, else the world's ``default(seed)`` when
    ``disturb``, else none. Bad input raises from the :class:`~hpn.errors.HPNError`
    tree before anything runs.
    """
    kitchen = kitchens.of(problem)
    w = kitchen.make_world(problem.state, world, disturb=disturb, seed=seed, faults=faults)
    return Run(problem, w, hpn(w, problem.goal, problem.domain(), config))


def report(r: Run, *, outline: bool = True, out: TextIO | None = None) -> None:
    """Print what happened: the problem, the plan tree and the primitives, the final state, each goal fluent."""
    out = out if out is not None else sys.stdout
    p, res, world = r.problem, r.result, r.world
    params = ", ".join(f"{k}={v}" for k, v in p.params)
    print(f"problem: {p.name} ({r.kitchen.name}{', ' if params else ''}{params})  {p.description}", file=out)
    print(f"goal:    {p.goal}", file=out)
    if outline:
        print("\nplan tree (each PLAN call, indented under the step it refines):", file=out)
        print(res.tree.outline(), file=out)
        print("\nprimitives executed:", file=out)
        for t in getattr(world, "trace", ()):
            note = "" if t.outcome.ok else f"  <- {t.outcome.fault}: {t.outcome.detail}"
            moved = f"  [disturbed: {', '.join(t.disturbed)}]" if t.disturbed else ""
            print(f"  {t.step:3d}. {t.command}{note}{moved}", file=out)
    final = world.observe()
    print("\nfinal state:", file=out)
    for line in r.kitchen.describe(final):
        print(f"  {line}", file=out)
    print("\ngoal fluents on the final observed state:", file=out)
    for f in p.goal:
        print(f"  {'ok  ' if f.holds(final) else 'FAIL'} {f}", file=out)
    sim, wall = getattr(world, "sim_seconds", None), getattr(world, "wall_seconds", None)
    if sim is not None and wall is not None:
        print(f"\nsimulated {sim:.1f} s in {wall:.2f} s ({sim / max(wall, 1e-9):.0f}x real time), "
              f"{len(world.frames)} frames", file=out)
    paper = r.kitchen.paper(p.name)
    print(f"\n{'solved' if res.solved else 'NOT solved'}: {res.plan_calls} PLAN calls, longest plan "
          f"{res.longest_plan}, {res.primitive_steps} primitive steps, {res.expansions} nodes expanded, "
          f"{res.plan_seconds:.2f} s planning"
          + (f" (ICRA 2011 paper: {paper[0]} / {paper[1]} / {paper[2]}, its primitives being pick, place and "
             "move)" if paper else "") + ("" if res.solved else f"\nfailure: {res.failure}"), file=out)


def save_replay(r: Run, movie: str | Path, *, tree: str | Path | None = None, max_frames: int | None = None) -> Path:
    """Write the physics run's movie (``.gif`` or ``.mp4``) and, if asked, the plan tree as a picture.

    ``max_frames`` defaults to the kitchen's ``movie_frames``. The last frame's caption says how the run ended. Raises
    :class:`~hpn.errors.InvalidInput` for a world that records no frames.
    """
    from hpn.errors import InvalidInput

    if not hasattr(r.world, "frames"):
        raise InvalidInput("a movie needs the physics world (the kinematic twin records no frames)")
    res = r.result
    r.world.mark("goal reached: every goal fluent holds" if res.solved else f"stopped: {(res.failure or '')[:120]}")
    path = r.kitchen.save_movie(movie, r.world, r.problem, max_frames=max_frames)
    if tree is not None:
        ax = res.tree.draw()
        ax.figure.savefig(tree, dpi=90, bbox_inches="tight")
    return path
