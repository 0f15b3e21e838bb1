"""``posekit demo``: each section shows one part of the library on a built-in example.

A section is a function returning its text, so the demo is testable; each area of the library
adds its own section to ``SECTIONS`` as ``"module:function"`` of ``posekit.cli``, imported only
when it runs, so that ``posekit --help`` stays fast.
"""

from __future__ import annotations

import argparse
import inspect
import sys
from collections.abc import Callable, Iterable
from importlib import import_module

from posekit.cli.errors import CommandError

SECTIONS: dict[str, str] = {
    "representations": "demo_rotations:representations",
    "gimbal-lock": "demo_rotations:gimbal_lock",
    "half-turns": "demo_rotations:half_turns",
    "thesis-formulas": "demo_rotations:thesis_formulas",
    "meca500": "demo_rotations:meca500",
    "su2": "demo_rotations:su2",
    "quaternions": "demo_quaternions:quaternions",
    "slerp": "demo_slerp:slerp_table",
    "rigid-motion": "demo_motion:motion",
    "registration": "demo_registration:registration",
    "camera-pose": "demo_camera:camera_pose",
    "contours": "demo_contours:contours",
    "planes": "demo_planes:planes",
}

EXAMPLES = """examples:
  posekit demo                          every section
  posekit demo gimbal-lock slerp        two sections
  posekit demo --plot figures           every section, and its figures as PNGs in figures/
"""


def section(name: str) -> Callable[..., str]:
    """The function of the demo section ``name``."""
    module, function = SECTIONS[name].split(":")
    return getattr(import_module(f"posekit.cli.{module}"), function)


def run_demo(sections: Iterable[str] | None = None, plot: str | None = None,
             started: Callable[[str], None] | None = None) -> str:
    """The text of the chosen demo sections (all when ``sections`` is None); sections that take a
    ``plot`` argument also draw their figures into that directory when it is given. ``started``,
    when given, is called with each section's name before it runs (the progress bar)."""
    names = list(SECTIONS) if not sections else list(sections)

    def run(name: str) -> str:
        if started is not None:
            started(name)
        function = section(name)
        takes_plot = "plot" in inspect.signature(function).parameters
        return function(plot=plot) if takes_plot and plot is not None else function()

    return "\n".join(f"== {name} ==\n{run(name)}" for name in names)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """The ``demo`` command."""
    p = sub.add_parser("demo", help="tour the library on built-in examples", epilog=EXAMPLES,
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description="Run the demo sections (default: all): " + ", ".join(SECTIONS) + ".")
    p.add_argument("sections", nargs="*", metavar="SECTION", help="sections to run (default: all)")
    p.add_argument("--section", action="append", default=[], metavar="SECTION",
                   help="a section to run (repeatable; the same as naming it)")
    p.add_argument("--plot", metavar="DIR",
                   help="also draw each section's figure into DIR (needs the plot extra: matplotlib)")


def run(args: argparse.Namespace) -> int:
    """``posekit demo`` with parsed ``args``."""
    names = [*args.sections, *args.section]
    unknown = [n for n in names if n not in SECTIONS]
    if unknown:
        raise CommandError(f"argument SECTION: invalid choice: {unknown[0]!r} "
                           f"(choose from {', '.join(SECTIONS)})")
    if not sys.stderr.isatty():
        sys.stdout.write(run_demo(names or None, args.plot))
        return 0
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    chosen = names or list(SECTIONS)
    with Progress(TextColumn("demo: {task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=Console(stderr=True), transient=True) as progress:
        bar = progress.add_task("", total=len(chosen))
        seen: list[str] = []

        def started(name: str) -> None:
            progress.update(bar, completed=len(seen), description=f"{name} (a first run compiles)")
            seen.append(name)

        text = run_demo(chosen, args.plot, started)
    sys.stdout.write(text)
    return 0
