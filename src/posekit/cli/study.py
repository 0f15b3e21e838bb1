"""``posekit study``: published studies reproduced (today Haralick et al.'s P3P study).

The parser lives here, apart from the study's kernels, so that ``posekit --help`` imports no
numba.
"""

from __future__ import annotations

import argparse

CLASSICAL = ("grunert", "finsterwalder", "merritt", "fischler_bolles", "linnainmaa", "grafarend")
MODERN = ("lambda_twist", "ding")
PRECISIONS = ("float64", "float32")

EXAMPLES = """examples:
  posekit study p3p --n 10000                      Table II of Haralick et al. 1994, 10,000 trials per depth
  posekit study p3p --methods grunert ding --precision float64 --plot figures --json p3p.json
  posekit study p3p --n 1000000 --workers 2        on a local Dask cluster (the cluster extra)
"""


def add_parser(sub: argparse._SubParsersAction) -> None:
    """The ``study`` command and its ``p3p`` study."""
    study = sub.add_parser("study", help="reproduce a published study", epilog=EXAMPLES,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    studies = study.add_subparsers(dest="study", required=True, metavar="STUDY")
    p = studies.add_parser("p3p", help="Haralick et al.'s P3P accuracy study (1994, Tables II-V)",
                           epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=10_000, help="trials per depth range (default 10,000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--methods", nargs="+", default=[*CLASSICAL, *MODERN], choices=[*CLASSICAL, *MODERN],
                   help="methods to run (default: all)")
    p.add_argument("--precision", nargs="+", default=list(PRECISIONS), choices=list(PRECISIONS))
    p.add_argument("--plot", metavar="DIR", help="write ADE histograms as PNGs into DIR (matplotlib)")
    p.add_argument("--json", metavar="PATH", help="write the table as JSON")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask scheduler")
    where.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N workers")


def run(args: argparse.Namespace) -> int:
    """``posekit study STUDY`` with parsed ``args``."""
    from posekit.cli.study_p3p import run as run_p3p

    return run_p3p(args)
