"""The ``hpn`` command: ``hpn demo``, ``hpn problems``, ``hpn bench``.

    hpn demo                              # cook(6, 3) with clutter, in physics; prints the plan outline
    hpn demo --out demo.gif               # ... and writes a GIF of the whole episode
    hpn demo wash --world kinematic --nudge 3:t0:0.5
    hpn demo --problem-file examples/kitchen_1d/breakfast.toml
    hpn problems                          # the named problems
    hpn bench --problem cook --objects 4 6 8 --cook half --mode both
    hpn bench --problem cook --objects 4 8 --cook half --heuristic h_add   # a built-in heuristic by name

``python -m hpn`` is the same command.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any, NoReturn

from hpn import kitchens
from hpn.arguments import add_kitchen_argument, add_problem_arguments, settle_problem, unwritable
from hpn.errors import HPNError, InvalidInput
from hpn.problems import MAX_OBJECTS
from hpn.run import report, run, save_replay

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


def _nudge(text: str) -> tuple[int, str, float]:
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
    return step, obj.strip(), dx  # the kitchen's Nudge is made once the kitchen is known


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
    elif args.nudge:
        return "--nudge is for the kinematic world; use --disturb in physics"
    if args.out is not None:
        bad = unwritable(args.out)  # tried now: a movie that cannot be written is refused before the run
        if bad is not None:
            return f"--out {bad}"
    return None


def demo(args: argparse.Namespace) -> int:
    """Solve a named problem (or one from a problem file) with HPN, print what happened, optionally write a movie."""
    bad = settle_problem(args)
    if bad is not None:
        return _refuse(bad)
    kitchen = kitchens.get(args.domain)
    params: dict[str, int] = {}
    if args.objects is not None:
        params["objects"] = args.objects
    if args.cook is not None:
        params["cook"] = args.cook
    elif args.problem == kitchen.demo[0] and args.objects is None and args.problem_file is None:
        params.update(kitchen.demo[1])
    t0 = time.perf_counter()
    # Everything the flags say is checked before anything is planned or simulated.
    bad = _check_flags(args)
    if bad is not None:
        return _refuse(bad)
    try:
        if args.problem_file is not None:
            p = kitchens.load_problem(args.problem_file)
            kitchen = kitchens.of(p)  # the file names its kitchen
        else:
            p = kitchen.make_problem(args.problem, seed=args.seed, **params)
    except InvalidInput as e:
        if args.problem_file is not None:
            return _refuse(str(e))
        flags = " ".join(f"--{k} {v}" for k, v in params.items())
        return _refuse(f"{args.problem} {flags}: {e}" if flags else f"{args.problem}: {e}")
    for step, obj, dx in args.nudge:
        if obj not in p.state:
            return _refuse(f"--nudge {step}:{obj}:{dx:g}: problem {p.name!r} has no object {obj!r} "
                           f"(objects: {', '.join(p.state.names)})")
    faults: Any = None  # the world's default(seed) with --disturb, else none
    if args.nudge:  # kinematic only (checked above); along x, in either kitchen
        nudge = kitchen.module("kinematic").Nudge
        faults = replace(kitchen.disturbances("kinematic", args.seed, args.disturb),
                         nudges=tuple(nudge(step, obj, dx) for step, obj, dx in args.nudge))
    try:
        r = run(p, world=args.world, disturb=args.disturb, seed=args.seed, faults=faults)
    except InvalidInput as e:
        return _refuse(str(e))
    except HPNError as e:
        print(f"{type(e).__name__}: {e}", file=sys.stderr)
        return 2
    report(r, outline=not args.quiet)
    if args.out is not None:
        try:
            path = save_replay(r, args.out)
        except (HPNError, OSError) as e:  # e.g. MP4 without an encoder (ReplayError), a full disk
            print(f"could not write {args.out}: {e}", file=sys.stderr)
            return 2
        print(f"wrote {path} ({len(r.world.frames)} frames recorded) in {time.perf_counter() - t0:.1f} s in all")
    return 0 if r.result.solved else 1


def list_problems(args: argparse.Namespace) -> int:
    """Print the named problems of a kitchen and what they are."""
    kitchen = kitchens.get(args.domain)
    names = kitchen.problem_names()
    width = max(9, *(len(n) for n in names))
    for name in names:
        p = kitchen.make_problem(name)
        params = ", ".join(f"{k}={v}" for k, v in p.params)
        paper = kitchen.paper(name)
        print(f"{name:<{width}} {p.description}" + (f"  (defaults: {params})" if params else "")
              + (f"  [ICRA 2011: {paper[0]} plans / longest {paper[1]} / {paper[2]} primitives]" if paper else ""))
    return 0


def parser() -> argparse.ArgumentParser:
    """The ``hpn`` argument parser; its errors are one line on stderr and exit status 2."""
    ap = _Parser(prog="hpn", description="Hierarchical Planning in the Now, in a kitchen.")
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="solve a problem and show what happened")
    add_problem_arguments(d)
    add_kitchen_argument(d)
    d.add_argument("--objects", type=_int_at_least(1, MAX_OBJECTS), default=None,
                   help="number of objects (problem default if omitted)")
    d.add_argument("--cook", type=_int_at_least(1, MAX_OBJECTS), default=None,
                   help="objects to cook (cook problem only)")
    d.add_argument("--seed", type=_int_at_least(0), default=0, help="seed of the layout (and disturbances)")
    d.add_argument("--world", default="physics", choices=("physics", "kinematic"),
                   help="the pymunk kitchen (default) or its exact kinematic twin")
    d.add_argument("--disturb", action="store_true",
                   help="the world's seeded default disturbances: in physics placement noise, shoves and grasp slips; "
                        "in the kinematic twin random nudges")
    d.add_argument("--nudge", type=_nudge, action="append", default=[],
                   help="kinematic: move OBJECT by DX along x after primitive STEP (STEP:OBJECT:DX, repeatable)")
    d.add_argument("--out", type=_movie_name, default=None,
                   help="write the episode as FILE.gif (Pillow) or FILE.mp4 (ffmpeg)")
    d.add_argument("--quiet", action="store_true", help="print the summary only")
    d.set_defaults(run=demo)
    pr = sub.add_parser("problems", help="list the named problems")
    add_kitchen_argument(pr)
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
