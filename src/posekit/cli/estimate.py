"""``posekit estimate``: a pose from correspondences in a file (to be built)."""

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    """The ``estimate`` command."""
    sub.add_parser("estimate", help="estimate a rotation between representations")


def run(args: argparse.Namespace) -> int:
    """``posekit estimate`` with parsed ``args``."""
    raise NotImplementedError
