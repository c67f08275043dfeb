"""The ``hpn`` command: ``hpn demo``, ``hpn problems``, ``hpn bench``.

    hpn demo                              # cook(6, 3) with clutter, in physics; prints the plan outline
    hpn demo --out demo.gif               # ... and writes a GIF of the whole episode
    hpn demo wash --world kinematic --nudge 3:t0:0.5
    hpn problems                          # the named problems
    hpn bench --problem cook --objects 4 6 8 --cook half --mode both

``python -m hpn`` is the same command.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from hpn import problems
from hpn.errors import HPNError, InvalidProblem
from hpn.executive import hpn
from hpn.world.kinematic import Faults, KinematicKitchen, Nudge
from hpn.world.physics import Disturbances, PhysicsKitchen


def _nudge(text: str) -> Nudge:
    try:
        step, obj, dx = text.split(":")
        return Nudge(int(step), obj, float(dx))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--nudge wants STEP:OBJECT:DX (e.g. 12:t0:-0.5), got {text!r}") from None


def demo(args: argparse.Namespace) -> int:
    """Solve a named problem with HPN, print what happened, optionally write a movie."""
    params: dict[str, int] = {"seed": args.seed}
    if args.objects is not None:
        params["objects"] = args.objects
    if args.cook is not None:
        params["cook"] = args.cook
    elif args.problem == "cook" and args.objects is None:
        params.update(objects=6, cook=3)
    t0 = time.perf_counter()
    try:
        if args.out is not None and not args.out.lower().endswith((".gif", ".mp4")):
            raise InvalidProblem(f"--out {args.out}: use a .gif or .mp4 file name")
        p = problems.make(args.problem, **params)
        world: KinematicKitchen | PhysicsKitchen
        if args.world == "kinematic":
            if args.out is not None:
                raise InvalidProblem("--out needs the physics world (the kinematic twin records no frames)")
            world = KinematicKitchen(p.state, Faults(nudges=tuple(args.nudge)))
        else:
            if args.nudge:
                raise InvalidProblem("--nudge is for the kinematic world; use --disturb in physics")
            world = PhysicsKitchen(p.state, disturb=Disturbances.default(args.seed) if args.disturb else Disturbances())
        r = hpn(world, p.goal, p.domain())
    except HPNError as e:
        print(f"{type(e).__name__}: {e}", file=sys.stderr)
        return 2
    print(f"problem: {p.name}({', '.join(f'{k}={v}' for k, v in p.params)})  {p.description}")
    print(f"goal:    {p.goal}")
    if not args.quiet:
        print("\nplan tree (each PLAN call, indented under the step it refines):")
        print(r.tree.outline())
        print("\nprimitives executed:")
        for t in world.trace:
            note = "" if t.outcome.ok else f"  <- {t.outcome.fault}: {t.outcome.detail}"
            moved = f"  [disturbed: {', '.join(t.disturbed)}]" if t.disturbed else ""
            print(f"  {t.step:3d}. {t.command}{note}{moved}")
    final = world.observe()
    print("\nfinal state:")
    for o in final.in_counter_order():
        where = next((rg.name for rg in final.regions if rg.contains(o.x, o.hi)), "counter")
        flags = ", ".join(x for x, on in (("clean", o.clean), ("cooked", o.cooked)) if on)
        print(f"  {o.name:>4} [{o.x:7.3f}, {o.hi:7.3f}]  {where:<9} {flags}")
    print("\ngoal fluents on the final observed state:")
    for f in p.goal:
        print(f"  {'ok  ' if f.holds(final) else 'FAIL'} {f}")
    if isinstance(world, PhysicsKitchen):
        print(f"\nsimulated {world.sim_seconds:.1f} s in {world.wall_seconds:.2f} s "
              f"({world.sim_seconds / max(world.wall_seconds, 1e-9):.0f}x real time), {len(world.frames)} frames")
    print(f"\n{'solved' if r.solved else 'NOT solved'}: {r.plan_calls} PLAN calls, longest plan {r.longest_plan}, "
          f"{r.primitive_steps} primitive steps, {r.expansions} nodes expanded, {r.plan_seconds:.2f} s planning"
          + ("" if r.solved else f"\nfailure: {r.failure}"))
    if args.out is not None and isinstance(world, PhysicsKitchen):
        from hpn.replay import save_movie

        world.mark("goal reached: every goal fluent holds" if r.solved else f"stopped: {r.failure[:120]}")
        try:
            path = save_movie(args.out, world.frames, world.initial)
        except RuntimeError as e:  # e.g. MP4 without ffmpeg
            print(f"could not write {args.out}: {e}", file=sys.stderr)
            return 2
        print(f"wrote {path} ({len(world.frames)} frames recorded) in {time.perf_counter() - t0:.1f} s in all")
    return 0 if r.solved else 1


def list_problems(args: argparse.Namespace) -> int:
    """Print the named problems and what they are."""
    for name in problems.names():
        p = problems.make(name)
        params = ", ".join(f"{k}={v}" for k, v in p.params)
        print(f"{name:<9} {p.description}  (defaults: {params})")
    return 0


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="hpn", description="Hierarchical Planning in the Now, in a kitchen.")
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="solve a named problem and show what happened")
    d.add_argument("problem", nargs="?", default="cook", choices=problems.names())
    d.add_argument("--objects", type=int, default=None, help="number of objects (problem default if omitted)")
    d.add_argument("--cook", type=int, default=None, help="objects to cook (cook problem only)")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--world", default="physics", choices=("physics", "kinematic"))
    d.add_argument("--disturb", action="store_true",
                   help="physics: seeded default disturbances (placement noise, shoves, grasp slips)")
    d.add_argument("--nudge", type=_nudge, action="append", default=[],
                   help="kinematic: disturbance STEP:OBJECT:DX, applied after primitive STEP (repeatable)")
    d.add_argument("--out", default=None, help="write the episode as FILE.gif (Pillow) or FILE.mp4 (ffmpeg)")
    d.add_argument("--quiet", action="store_true", help="print the summary only")
    d.set_defaults(run=demo)
    pr = sub.add_parser("problems", help="list the named problems")
    pr.set_defaults(run=list_problems)
    sub.add_parser("bench", help="benchmark (python -m hpn.bench; --help there)", add_help=False)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in ("demo", "problems", "bench", "-h", "--help"):
        argv.insert(0, "demo")  # ``hpn`` alone (or ``hpn wash ...``) means ``hpn demo``
    if argv[0] == "bench":
        from hpn import bench

        rest = argv[1:]
        return bench.main(rest if "--json" in rest or "--progress" in rest else [*rest, "--progress"])
    args = parser().parse_args(argv)
    return int(args.run(args))


if __name__ == "__main__":
    raise SystemExit(main())
