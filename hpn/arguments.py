"""Command-line arguments shared by ``hpn demo`` and ``python -m hpn.bench``: which kitchen, which problem."""

from __future__ import annotations

import argparse
import contextlib
import os
from pathlib import Path

from hpn import kitchens


def add_kitchen_argument(ap: argparse.ArgumentParser, help_text: str | None = None) -> None:
    """``--domain KITCHEN``: one of :data:`hpn.kitchens.KITCHENS` (default ``kitchen_1d``)."""
    ap.add_argument("--domain", default="kitchen_1d", choices=tuple(kitchens.KITCHENS), metavar="KITCHEN",
                    help=help_text or "the kitchen: " + "; ".join(f"{k.name}: {k.summary}"
                                                                  for k in kitchens.KITCHENS.values())
                    + " (default kitchen_1d)")


def add_problem_arguments(ap: argparse.ArgumentParser) -> None:
    """The three ways ``hpn demo`` and ``hpn bench`` are told the problem (checked by :func:`settle_problem`)."""
    names = "; ".join(f"{k.name}: {', '.join(k.problem_names())}" for k in kitchens.KITCHENS.values())
    ap.add_argument("problem_arg", nargs="?", default=None, metavar="PROBLEM",
                    help=f"a named problem ({names}; default cook); same as --problem")
    ap.add_argument("--problem", default=None, metavar="NAME", help=f"a named problem ({names}; default cook)")
    ap.add_argument("--problem-file", default=None, metavar="FILE",
                    help="pose your own problem: a TOML or JSON file with the layout and the goal"
                         "; its kitchen key names the kitchen (default kitchen_1d; see hpn.problems.kitchen_1d_file, "
                         "hpn.problems.kitchen_2d_file)")


def settle_problem(args: argparse.Namespace) -> str | None:
    """Set ``args.problem`` from the positional or ``--problem`` (default cook); return what is wrong, or None.

    With ``--problem-file`` no name, ``--objects`` or ``--cook`` may be given
    (the file poses the whole problem) and ``args.problem`` stays None.
    """
    if args.problem_arg is not None and args.problem is not None and args.problem_arg != args.problem:
        return f"the problem is given twice: {args.problem_arg!r} and --problem {args.problem}"
    name = args.problem if args.problem is not None else args.problem_arg
    kitchen = kitchens.get(getattr(args, "domain", "kitchen_1d"))
    if args.problem_file is not None:
        if name is not None or args.objects or args.cook is not None:
            return "--problem-file poses the whole problem: give no problem name, --objects or --cook"
        if kitchen.problem_file is None:
            return f"--problem-file poses {', '.join(k.name for k in kitchens.KITCHENS.values() if k.problem_file)} " \
                   f"problems only; the {kitchen.name} kitchen takes a problem name"
        args.problem = None
        return None
    args.problem = name if name is not None else kitchen.demo[0]
    if args.problem not in kitchen.problem_names():
        return (f"unknown {kitchen.name} problem {args.problem!r}; choose from {', '.join(kitchen.problem_names())}"
                + (" (or pose your own with --problem-file)" if kitchen.problem_file else ""))
    return None


def unwritable(path: str) -> str | None:
    """Say why a run could not write the file ``path`` at its end (None: it can).

    Opens it the way the run will, so that what permissions, a read-only
    mount or a missing folder forbid is found before any work; ``os.access``
    alone says yes to root on a read-only file. An existing file is opened
    to append and left as it was; a new one is created and removed again. A
    full disk only shows when the bytes are written: the caller still
    handles a failed write.
    """
    target = Path(path)
    if target.is_dir():
        return f"{path}: is a folder; give a file name"
    folder = target.parent
    if not folder.is_dir():
        return f"{path}: the folder {str(folder)!r} does not exist"
    existed = target.exists()
    try:
        # Not blocking: a FIFO with no reader is refused (ENXIO) rather than waited on for ever.
        os.close(os.open(target, os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_NONBLOCK", 0), 0o666))
    except OSError as e:
        return f"{path}: cannot write it ({e.strerror or e})"
    if not existed:
        with contextlib.suppress(OSError):  # a folder that lets us create but not remove: the run overwrites it
            target.unlink()
    return None
