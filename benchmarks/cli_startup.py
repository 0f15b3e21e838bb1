"""Start-up time of the command line, each command in a fresh process (median of ``--runs``).

``posekit --help`` should start in at most 0.3 s: the parser imports no numba and compiles
nothing. The rows beside it give the floor (an empty Python) and the cost of ``import posekit``
(numpy) and of scipy's rotation module, the peer's import.

    python benchmarks/cli_startup.py [--runs 11]
"""

import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _timing import fmt


def command() -> list[str]:
    """The installed ``posekit`` script beside this interpreter, else ``python -m posekit``."""
    script = Path(sys.executable).with_name("posekit")
    found = str(script) if script.exists() else shutil.which("posekit")
    return [found] if found else [sys.executable, "-m", "posekit"]


def median_seconds(argv: list[str], runs: int) -> float:
    """The median wall time of ``runs`` fresh processes of ``argv`` (after one warm-up)."""
    subprocess.run(argv, capture_output=True, check=True)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(argv, capture_output=True, check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=11)
    runs = parser.parse_args().runs
    posekit = command()
    rows = [
        ("python -c pass", [sys.executable, "-c", "pass"]),
        ("python -c 'import posekit'", [sys.executable, "-c", "import posekit"]),
        ("python -c 'import scipy.spatial.transform'",
         [sys.executable, "-c", "import scipy.spatial.transform"]),
        ("posekit --help", [*posekit, "--help"]),
        ("posekit --version", [*posekit, "--version"]),
        ("posekit convert --help", [*posekit, "convert", "--help"]),
        ("posekit estimate --help", [*posekit, "estimate", "--help"]),
        ("posekit demo --help", [*posekit, "demo", "--help"]),
        ("posekit study p3p --help", [*posekit, "study", "p3p", "--help"]),
    ]
    print(f"fresh-process wall time, median of {runs}")
    for name, argv in rows:
        print(f"  {name:45s} {fmt(median_seconds(argv, runs)):>9s}")


if __name__ == "__main__":
    main()
