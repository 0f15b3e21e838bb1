"""``posekit convert``: a rotation from one representation to another (to be built)."""

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    """The ``convert`` command."""
    sub.add_parser("convert", help="convert a rotation between representations")


def run(args: argparse.Namespace) -> int:
    """``posekit convert`` with parsed ``args``."""
    raise NotImplementedError
