"""The ``hpn`` command: ``hpn demo``, ``hpn problems``, ``hpn bench``.

    hpn demo                              # cook(6, 3) with clutter, in physics; prints the plan outline
    hpn demo --out demo.gif               # ... and writes a GIF of the whole episode
    hpn demo wash --world kinematic --nudge 3:t0:0.5
    hpn demo --problem-file examples/kitchen_1d/breakfast.toml
    hpn problems                          # the named problems
    hpn bench --problem cook --objects 4 6 8 --cook half --mode both

``python -m hpn`` is the same command.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from hpn.arguments import add_problem_arguments, settle_problem
from hpn.errors import HPNError, InvalidInput
from hpn.executive import hpn
from hpn.problems import kitchen_1d as problems
from hpn.problems.kitchen_1d_file import load_problem
from hpn.world.kitchen_1d.kinematic import Faults, KinematicWorld, Nudge
from hpn.world.kitchen_1d.physics import Disturbances, PhysicsWorld

#: Exit status of a run refused for bad input (a flag, a problem, a world): nothing was simulated.
EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (no usage block), exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {_one_line(message)}\n")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _int_at_least(lo: int, hi: int | None = None) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < lo or (hi is not None and value > hi):
            where = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
            raise argparse.ArgumentTypeError(f"expected an integer {where}, got {text!r}")
        return value

    parse.__name__ = "integer"  # what argparse calls the type in its messages
    return parse


def _nudge(text: str) -> Nudge:
    usage = "wants STEP:OBJECT:DX (e.g. 12:t0:-0.5)"
    parts = text.split(":")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"{usage}, got {text!r}")
    step_text, obj, dx_text = parts
    try:
        step = int(step_text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{usage}: STEP must be an integer >= 1, got {text!r}") from None
    if step < 1:
        raise argparse.ArgumentTypeError(f"{usage}: STEP must be an integer >= 1, got {text!r}")
    if not obj.strip():
        raise argparse.ArgumentTypeError(f"{usage}: OBJECT is empty in {text!r}")
    try:
        dx = float(dx_text)
    except ValueError:
        dx = math.nan
    if not math.isfinite(dx):
        raise argparse.ArgumentTypeError(f"{usage}: DX must be a finite number, got {text!r}")
    return Nudge(step, obj.strip(), dx)


def _movie_name(text: str) -> str:
    if not text.lower().endswith((".gif", ".mp4")):
        raise argparse.ArgumentTypeError(f"use a .gif or .mp4 file name, got {text!r}")
    return text


def _refuse(message: str) -> int:
    print(f"hpn demo: error: {_one_line(message)}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _check_flags(args: argparse.Namespace) -> str | None:
    """What is wrong with a combination of flags, or with the --out path (None: nothing)."""
    if args.world == "kinematic":
        if args.out is not None:
            return "--out needs the physics world (the kinematic twin records no frames)"
        if args.disturb:
            return "--disturb is for the physics world; use --nudge in the kinematic world"
    elif args.nudge:
        return "--nudge is for the kinematic world; use --disturb in physics"
    if args.out is not None:
        out = Path(args.out)
        folder = out.parent
        if out.is_dir():
            return f"--out {args.out}: is a folder; give a file name ending in .gif or .mp4"
        if not folder.is_dir():
            return f"--out {args.out}: the folder {str(folder)!r} does not exist"
        if not os.access(folder, os.W_OK):
            return f"--out {args.out}: the folder {str(folder)!r} is not writable"
    return None


def _print_run(r: Any, trace: Any) -> None:
    """The plan tree's outline and the primitives executed, with refusals and disturbances."""
    print("\nplan tree (each PLAN call, indented under the step it refines):")
    print(r.tree.outline())
    print("\nprimitives executed:")
    for t in trace:
        note = "" if t.outcome.ok else f"  <- {t.outcome.fault}: {t.outcome.detail}"
        moved = f"  [disturbed: {', '.join(t.disturbed)}]" if t.disturbed else ""
        print(f"  {t.step:3d}. {t.command}{note}{moved}")


def _print_goal(goal: Any, final: Any) -> None:
    """Each goal fluent, checked on the final observed state."""
    print("\ngoal fluents on the final observed state:")
    for f in goal:
        print(f"  {'ok  ' if f.holds(final) else 'FAIL'} {f}")


def demo(args: argparse.Namespace) -> int:
    """Solve a named problem (or one from a problem file) with HPN, print what happened, optionally write a movie."""
    bad = settle_problem(args)
    if bad is not None:
        return _refuse(bad)
    if args.domain == "kitchen_2d":
        return demo_2d(args)
    params: dict[str, int] = {"seed": args.seed}
    if args.objects is not None:
        params["objects"] = args.objects
    if args.cook is not None:
        params["cook"] = args.cook
    elif args.problem == "cook" and args.objects is None and args.problem_file is None:
        params.update(objects=6, cook=3)
    t0 = time.perf_counter()
    # Everything the flags say is checked before anything is planned or simulated.
    bad = _check_flags(args)
    if bad is not None:
        return _refuse(bad)
    try:
        if args.problem_file is not None:
            p = load_problem(args.problem_file)
        else:
            p = problems.make(args.problem, **params)
    except InvalidInput as e:
        if args.problem_file is not None:
            return _refuse(str(e))
        flags = " ".join(f"--{k} {v}" for k, v in params.items())
        return _refuse(f"{args.problem} {flags}: {e}")
    for n in args.nudge:
        if n.obj not in p.state:
            return _refuse(f"--nudge {n.after_step}:{n.obj}:{n.dx:g}: problem {p.name!r} has no object {n.obj!r} "
                           f"(objects: {', '.join(p.state.names)})")
    world: KinematicWorld | PhysicsWorld
    try:
        if args.world == "kinematic":
            world = KinematicWorld(p.state, Faults(nudges=tuple(args.nudge)))
        else:
            world = PhysicsWorld(p.state, disturb=Disturbances.default(args.seed) if args.disturb else Disturbances())
    except InvalidInput as e:
        return _refuse(str(e))
    try:
        r = hpn(world, p.goal, p.domain())
    except HPNError as e:
        print(f"{type(e).__name__}: {e}", file=sys.stderr)
        return 2
    print(f"problem: {p.name}({', '.join(f'{k}={v}' for k, v in p.params)})  {p.description}")
    print(f"goal:    {p.goal}")
    if not args.quiet:
        _print_run(r, world.trace)
    final = world.observe()
    print("\nfinal state:")
    width = max(4, *(len(o.name) for o in final.objects))
    places = max(9, *(len(r.name) for r in final.regions)) if final.regions else 9
    for o in final.in_counter_order():
        where = next((rg.name for rg in final.regions if rg.contains(o.x, o.hi)), "counter")
        flags = ", ".join(x for x, on in (("clean", o.clean), ("cooked", o.cooked)) if on)
        print(f"  {o.name:>{width}} [{o.x:7.3f}, {o.hi:7.3f}]  {where:<{places}} {flags}")
    _print_goal(p.goal, final)
    if isinstance(world, PhysicsWorld):
        print(f"\nsimulated {world.sim_seconds:.1f} s in {world.wall_seconds:.2f} s "
              f"({world.sim_seconds / max(world.wall_seconds, 1e-9):.0f}x real time), {len(world.frames)} frames")
    print(f"\n{'solved' if r.solved else 'NOT solved'}: {r.plan_calls} PLAN calls, longest plan {r.longest_plan}, "
          f"{r.primitive_steps} primitive steps, {r.expansions} nodes expanded, {r.plan_seconds:.2f} s planning"
          + ("" if r.solved else f"\nfailure: {r.failure}"))
    if args.out is not None and isinstance(world, PhysicsWorld):
        from hpn.replay.kitchen_1d import save_movie

        world.mark("goal reached: every goal fluent holds" if r.solved else f"stopped: {r.failure[:120]}")
        try:
            path = save_movie(args.out, world.frames, world.initial)
        except (RuntimeError, OSError, ValueError) as e:  # e.g. MP4 without ffmpeg, a full disk
            print(f"could not write {args.out}: {e}", file=sys.stderr)
            return 2
        print(f"wrote {path} ({len(world.frames)} frames recorded) in {time.perf_counter() - t0:.1f} s in all")
    return 0 if r.solved else 1


def demo_2d(args: argparse.Namespace) -> int:
    """``hpn demo NAME --domain kitchen_2d``: the 2-D kitchen, in its pymunk world (or the kinematic one)."""
    from hpn.problems import kitchen_2d as problems_2d
    from hpn.world.kitchen_2d.kinematic import Faults as Faults2D
    from hpn.world.kitchen_2d.kinematic import KinematicWorld
    from hpn.world.kitchen_2d.physics import Disturbances as Disturbances2D
    from hpn.world.kitchen_2d.physics import PhysicsWorld

    if args.problem_file is not None:
        return _refuse("--problem-file poses 1-D problems only; the 2-D kitchen takes a problem name")
    if args.nudge:
        return _refuse("--nudge is for the 1-D kinematic world; use --disturb in the 2-D kitchen")
    if args.out is not None and args.world == "kinematic":
        return _refuse("--out needs the physics world (the kinematic twin records no frames)")
    bad = _check_flags(argparse.Namespace(**{**vars(args), "world": "physics", "disturb": False}))
    if bad is not None:
        return _refuse(bad)
    t0 = time.perf_counter()
    params: dict[str, int] = {"seed": args.seed}
    if args.objects is not None:
        params["objects"] = args.objects
    if args.cook is not None:
        params["cook"] = args.cook
    elif args.problem == "cook" and args.objects is None:
        params.update(objects=8, cook=4)
    try:
        p = problems_2d.make(args.problem, **params)
        world: Any = (KinematicWorld(p.state, Faults2D(shove_rate=0.15, seed=args.seed) if args.disturb
                                         else Faults2D()) if args.world == "kinematic" else
                      PhysicsWorld(p.state, disturb=Disturbances2D.default(args.seed) if args.disturb
                                       else Disturbances2D()))
    except InvalidInput as e:
        return _refuse(f"{args.problem}: {e}")
    try:
        r = hpn(world, p.goal, p.domain())
    except HPNError as e:
        print(f"{type(e).__name__}: {e}", file=sys.stderr)
        return 2
    print(f"problem: {p.name} (2-D kitchen{', ' if p.params else ''}"
          f"{', '.join(f'{k}={v}' for k, v in p.params)})  {p.description}")
    print(f"goal:    {p.goal}")
    if not args.quiet:
        _print_run(r, world.trace)
    final = world.observe()
    print("\nfinal state:")
    for o in final.objects:
        where = next((rg.name for rg in final.regions if rg.covers(o.rect)), "floor")
        flags = ", ".join(x for x, on in (("clean", o.clean), ("cooked", o.cooked)) if on)
        print(f"  {o.name:>4} at ({o.x:6.3f}, {o.y:6.3f})  {where:<14} {flags}")
    _print_goal(p.goal, final)
    if isinstance(world, PhysicsWorld):
        print(f"\nsimulated {world.sim_seconds:.1f} s in {world.wall_seconds:.2f} s "
              f"({world.sim_seconds / max(world.wall_seconds, 1e-9):.0f}x real time), {len(world.frames)} frames")
    paper = problems_2d.PAPER.get(p.name)
    print(f"\n{'solved' if r.solved else 'NOT solved'}: {r.plan_calls} PLAN calls, longest plan {r.longest_plan}, "
          f"{r.primitive_steps} primitive steps, {r.expansions} nodes expanded, {r.plan_seconds:.2f} s planning"
          + (f" (ICRA 2011 paper: {paper[0]} / {paper[1]} / {paper[2]}, its primitives being pick, place "
             "and move)" if paper else "") + ("" if r.solved else f"\nfailure: {r.failure}"))
    if args.out is not None and isinstance(world, PhysicsWorld):
        from hpn.replay.kitchen_2d import save_movie as save_movie_2d

        world.mark("goal reached: every goal fluent holds" if r.solved else f"stopped: {r.failure[:120]}")
        try:
            path = save_movie_2d(args.out, world.frames, p.state, max_frames=160)
        except (RuntimeError, OSError, ValueError) as e:
            print(f"could not write {args.out}: {e}", file=sys.stderr)
            return 2
        print(f"wrote {path} ({len(world.frames)} frames recorded) in {time.perf_counter() - t0:.1f} s in all")
    return 0 if r.solved else 1


def list_problems(args: argparse.Namespace) -> int:
    """Print the named problems and what they are."""
    if getattr(args, "domain", "kitchen_1d") == "kitchen_2d":
        from hpn.problems import kitchen_2d as problems_2d

        for name in problems_2d.NAMES:
            p2 = problems_2d.make(name)
            params = ", ".join(f"{k}={v}" for k, v in p2.params)
            paper = problems_2d.PAPER.get(name)
            print(f"{name:<15} {p2.description}" + (f"  (defaults: {params})" if params else "")
                  + (f"  [ICRA 2011: {paper[0]} plans / longest {paper[1]} / {paper[2]} primitives]" if paper else ""))
        return 0
    for name in problems.names():
        p = problems.make(name)
        params = ", ".join(f"{k}={v}" for k, v in p.params)
        print(f"{name:<9} {p.description}  (defaults: {params})")
    return 0


def parser() -> argparse.ArgumentParser:
    """The ``hpn`` argument parser; its errors are one line on stderr and exit status 2."""
    ap = _Parser(prog="hpn", description="Hierarchical Planning in the Now, in a kitchen.")
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="solve a problem and show what happened")
    add_problem_arguments(d)
    d.add_argument("--domain", default="kitchen_1d", choices=("kitchen_1d", "kitchen_2d"),
                   help="the 1-D counter (default) or the 2-D floor plan seen from above")
    d.add_argument("--objects", type=_int_at_least(1, problems.MAX_OBJECTS), default=None,
                   help="number of objects (problem default if omitted)")
    d.add_argument("--cook", type=_int_at_least(1, problems.MAX_OBJECTS), default=None,
                   help="objects to cook (cook problem only)")
    d.add_argument("--seed", type=_int_at_least(0), default=0, help="seed of the layout (and disturbances)")
    d.add_argument("--world", default="physics", choices=("physics", "kinematic"),
                   help="the pymunk kitchen (default) or its exact kinematic twin")
    d.add_argument("--disturb", action="store_true",
                   help="seeded default disturbances: physics (placement noise, shoves, grasp slips); in the "
                        "2-D kitchen's kinematic world, random shoves")
    d.add_argument("--nudge", type=_nudge, action="append", default=[],
                   help="kinematic: disturbance STEP:OBJECT:DX, applied after primitive STEP (repeatable)")
    d.add_argument("--out", type=_movie_name, default=None,
                   help="write the episode as FILE.gif (Pillow) or FILE.mp4 (ffmpeg)")
    d.add_argument("--quiet", action="store_true", help="print the summary only")
    d.set_defaults(run=demo)
    pr = sub.add_parser("problems", help="list the named problems")
    pr.add_argument("--domain", default="kitchen_1d", choices=("kitchen_1d", "kitchen_2d"),
                    help="the 1-D counter's problems (default) or the 2-D kitchen's")
    pr.set_defaults(run=list_problems)
    sub.add_parser("bench", help="benchmark (python -m hpn.bench; --help there)", add_help=False)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``hpn`` command; returns its exit status (2: bad input, refused before any work)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not all(isinstance(a, str) for a in argv):
        print(f"hpn: error: arguments must be strings, got {argv!r}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if not argv or argv[0] not in ("demo", "problems", "bench", "-h", "--help"):
        argv.insert(0, "demo")  # ``hpn`` alone (or ``hpn wash ...``) means ``hpn demo``
    if argv[0] == "bench":
        from hpn import bench

        rest = argv[1:]
        return bench.main(rest if "--json" in rest or "--progress" in rest else [*rest, "--progress"])
    try:
        args = parser().parse_args(argv)
    except SystemExit as e:  # --help (0) or a refused flag (2): a status, not an exception, for callers
        return e.code if isinstance(e.code, int) else EXIT_BAD_INPUT
    return int(args.run(args))


if __name__ == "__main__":
    raise SystemExit(main())
