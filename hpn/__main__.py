"""``python -m hpn``: solve a named kitchen problem with HPN and print what happened.

It runs in the pymunk kitchen (or, with ``--world kinematic``, in the exact
twin) and prints the problem, the plan tree (every PLAN call and its steps),
the primitives that ran, and the final observed state with each goal fluent
checked.

    python -m hpn                      # cook(6, 3), seed 0, physics
    python -m hpn wash --objects 5 --seed 3
    python -m hpn cook --objects 8 --cook 4 --disturb --seed 2
    python -m hpn cook --world kinematic --nudge 12:t0:-0.5
"""

from __future__ import annotations

import argparse
import sys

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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hpn", description=__doc__.splitlines()[0])
    ap.add_argument("problem", nargs="?", default="cook", choices=problems.names())
    ap.add_argument("--objects", type=int, default=None, help="number of objects (problem default if omitted)")
    ap.add_argument("--cook", type=int, default=None, help="objects to cook (cook problem only)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--world", default="physics", choices=("physics", "kinematic"))
    ap.add_argument("--disturb", action="store_true",
                    help="physics: seeded default disturbances (placement noise, shoves, grasp slips)")
    ap.add_argument("--nudge", type=_nudge, action="append", default=[],
                    help="kinematic: disturbance STEP:OBJECT:DX, applied after primitive STEP (repeatable)")
    ap.add_argument("--quiet", action="store_true", help="print the summary only")
    args = ap.parse_args(argv)

    params: dict[str, int] = {"seed": args.seed}
    if args.objects is not None:
        params["objects"] = args.objects
    if args.cook is not None:
        params["cook"] = args.cook
    elif args.problem == "cook" and args.objects is None:
        params.update(objects=6, cook=3)
    try:
        p = problems.make(args.problem, **params)
        world: KinematicKitchen | PhysicsKitchen
        if args.world == "kinematic":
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
    return 0 if r.solved else 1


if __name__ == "__main__":
    raise SystemExit(main())
