"""Command-line arguments shared by ``hpn demo`` and ``python -m hpn.bench``: which problem to run."""

from __future__ import annotations

import argparse

from hpn.problems import kitchen_1d as problems


def add_problem_arguments(ap: argparse.ArgumentParser) -> None:
    """The three ways ``hpn demo`` and ``hpn bench`` are told the problem (checked by :func:`settle_problem`)."""
    names = ", ".join(problems.names())
    ap.add_argument("problem_arg", nargs="?", default=None, metavar="PROBLEM",
                    help=f"a named problem ({names}; in the 2-D kitchen also clean_house, clean_and_tidy, "
                         "mirror, pass; default cook); same as --problem")
    ap.add_argument("--problem", default=None, metavar="NAME",
                    help=f"a named problem: {names}; in the 2-D kitchen also clean_house, clean_and_tidy, mirror, "
                         "pass (default cook)")
    ap.add_argument("--problem-file", default=None, metavar="FILE",
                    help="pose your own problem: a TOML or JSON file with the layout and the goal "
                         "(see hpn.problems.kitchen_1d_file)")


def settle_problem(args: argparse.Namespace) -> str | None:
    """Set ``args.problem`` from the positional or ``--problem`` (default cook); return what is wrong, or None.

    With ``--problem-file`` no name, ``--objects`` or ``--cook`` may be given
    (the file poses the whole problem) and ``args.problem`` stays None.
    """
    if args.problem_arg is not None and args.problem is not None and args.problem_arg != args.problem:
        return f"the problem is given twice: {args.problem_arg!r} and --problem {args.problem}"
    name = args.problem if args.problem is not None else args.problem_arg
    if args.problem_file is not None:
        if name is not None or args.objects or args.cook is not None:
            return "--problem-file poses the whole problem: give no problem name, --objects or --cook"
        args.problem = None
        return None
    args.problem = name if name is not None else "cook"
    if getattr(args, "domain", "kitchen_1d") == "kitchen_2d":
        from hpn.problems import kitchen_2d as problems_2d

        if args.problem not in problems_2d.NAMES:
            return f"unknown 2-D problem {args.problem!r}; choose from {', '.join(problems_2d.NAMES)}"
        return None
    if args.problem not in problems.names():
        return (f"unknown problem {args.problem!r}; choose from {', '.join(problems.names())} "
                "(or pose your own with --problem-file)")
    return None
