"""The ``posekit`` command line.

    posekit convert FROM VALUES... --to TO       a rotation from one representation to another
    posekit estimate METHOD FILE                  a pose from correspondences in a file
    posekit demo [SECTION ...] [--plot DIR]       a tour of the library on built-in examples
    posekit study p3p [--n N ...]                 Haralick et al.'s P3P accuracy study (1994, Table II)
    posekit --version                             the installed version

Each command lives in its own module with ``add_parser(sub)`` and ``run(args)``; the modules
import nothing heavy at the top, so that ``posekit --help`` imports no numba and compiles nothing.
"""

import argparse
import sys
from collections.abc import Sequence
from importlib import import_module

from posekit.cli.errors import CommandError

COMMANDS = ("convert", "estimate", "demo", "study")

EXAMPLES = """examples:
  posekit convert euler ZYX 30 20 10 --degrees --to quat
  posekit estimate pnp points.csv --K 800,800,320,240 --json
  posekit demo gimbal-lock --plot figures
  posekit study p3p --n 10000

Run `posekit COMMAND --help` for a command's options and examples.
"""


def parser() -> argparse.ArgumentParser:
    """The argument parser of the ``posekit`` command, with every subcommand."""
    from posekit import __version__

    p = argparse.ArgumentParser(prog="posekit", description="Rotations, quaternions and pose estimation.",
                                epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"posekit {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        import_module(f"posekit.cli.{name}").add_parser(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``posekit`` console command; returns the exit status."""
    args = parser().parse_args(argv)
    try:
        return int(import_module(f"posekit.cli.{args.command}").run(args))
    except CommandError as exc:
        sys.stderr.write(f"posekit {args.command}: error: {exc}\n")
        return 1
