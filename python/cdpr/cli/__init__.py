"""cdpr - the command line (console script cdpr, or python -m cdpr).

ROBOT is a robot file (.toml, .json, WireX .wcrfx) or a preset name: seed_planar,
seed_spatial (optionally :conventional or :reflective, e.g. seed_spatial:reflective; or give
--design) and example_6dof. Example robot files ship with the package: python -m cdpr.examples
lists them.

Exit codes: 0 success, 1 when the answer is "no" (FK did not converge, tensions infeasible,
an empty workspace, a pose without cable geometry), 2 bad usage or bad input (cdpr without a
command prints its usage on stderr and exits 2). Errors are one line on stderr. --json prints
one JSON object on stdout, also when the answer is "no". Cables are numbered from 0.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Optional, Sequence

from .common import PROG, Parser, run

#: The command families, in help order: each is a module ``cdpr.cli.<family>`` whose
#: ``register(subparsers)`` adds its subcommands, each with ``set_defaults(run=f)`` where
#: ``f(args) -> int`` returns the exit code.
FAMILIES = ("kinematics", "interference", "workspace", "study", "robot", "calibration", "sweep", "simulate", "plan",
            "hardware", "bench")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the command line: every family's subcommands."""
    from .. import __version__

    parser = Parser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"cdpr {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for family in FAMILIES:
        importlib.import_module(f"{__name__}.{family}").register(subparsers)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_usage(sys.stderr)
        print(f"{PROG}: error: give a command (see {PROG} --help)", file=sys.stderr)
        return 2
    return run(args)
