"""``posekit study p3p``: Haralick et al.'s accuracy study of the P3P solutions, reproduced.

Haralick, Lee, Ottenberg, Nolle, "Review and analysis of solutions of the three point
perspective pose estimation problem", IJCV 13(3), 1994, sections 4-6: random triangles, every
solution in double and single precision, every vertex order. The command prints their Table II
(and the best, worst and S_wn figures of Tables III-V) beside the measured table, which adds the
median and the 99th percentile (the errors have long tails), the share of trials whose true pose
is among the solutions, the share with a wrong solution, and the two modern solvers.

Trials run in chunks of ``CHUNK`` (``posekit.cli.study_p3p_trials``); each chunk is seeded from
``--seed`` and its index alone, so ``--workers`` (a local Dask cluster) or ``--scheduler`` (an
existing one) give the same table as one process.
"""

import json
import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from posekit.cli.study import PRECISIONS
from posekit.cli.study_p3p_trials import DEPTHS, FOUND, ROWS, Stats, run_chunk

CHUNK = 10_000
SOURCE = "Haralick et al. 1994"
# MADE of Haralick et al. 1994 for 1 < z < 5 (N = 10,000, Sun 3/280): Table II (random order,
# double and single), Table IV (double, best and worst order), Table III (single, best and
# worst), Table V (double, the order of least S_wn).
PAPER_RANDOM = {
    ("grunert", "float64"): 0.19e-8, ("grunert", "float32"): 0.31e-1,
    ("finsterwalder", "float64"): 0.22e-10, ("finsterwalder", "float32"): 0.89e-2,
    ("merritt", "float64"): 0.11e-5, ("merritt", "float32"): 0.28e-1,
    ("fischler_bolles", "float64"): 0.62e-8, ("fischler_bolles", "float32"): 0.14e-1,
    ("linnainmaa", "float64"): 0.74e-7, ("linnainmaa", "float32"): 0.32e-1,
    ("grafarend", "float64"): 0.46e-8, ("grafarend", "float32"): 0.20e-1,
}
PAPER_BEST_WORST = {
    ("grunert", "float64"): (0.41e-12, 0.60e-8), ("finsterwalder", "float64"): (0.34e-12, 0.20e-9),
    ("merritt", "float64"): (0.26e-10, 0.18e-4),
    ("grunert", "float32"): (0.10e-3, 0.81e-1), ("finsterwalder", "float32"): (0.74e-4, 0.59e-1),
}
PAPER_SENSITIVITY = {("grunert", "float64"): 0.89e-12}


def method_kernels(names: Iterable[str]) -> dict[str, Any]:
    """The ``distances`` kernel of each named method."""
    import importlib

    return {name: importlib.import_module(f"posekit.estimate.p3p.{name}").distances for name in names}


def tasks(n: int) -> list[tuple[int, int, int]]:
    """(depth, chunk, size) of every chunk of a study of ``n`` trials per depth range."""
    out = []
    for depth in range(len(DEPTHS)):
        for chunk in range(math.ceil(n / CHUNK)):
            out.append((depth, chunk, min(CHUNK, n - chunk * CHUNK)))
    return out


def _chunk(seed: int, depth: int, chunk: int, size: int, names: tuple[str, ...],
           precisions: tuple[str, ...]) -> dict[tuple[str, str], Stats]:
    return run_chunk(seed, depth, chunk, size, method_kernels(names), precisions)


def study(n: int, seed: int, names: Sequence[str], precisions: Sequence[str], *, client: Any = None,
          advance: Callable[[], None] = lambda: None) -> dict[tuple[int, str, str], Stats]:
    """Statistics per (depth index, method, precision) of ``n`` trials per depth range.

    ``client``: a ``dask.distributed.Client`` to run the chunks on, or None for this process.
    ``advance`` is called once per finished chunk. The chunks merge in their own order, so the
    result does not depend on where or in which order they ran."""
    names, precisions = tuple(names), tuple(precisions)
    work = tasks(n)
    results: list[dict[tuple[str, str], Stats] | None] = [None] * len(work)
    if client is None:
        for k, (depth, chunk, size) in enumerate(work):
            results[k] = _chunk(seed, depth, chunk, size, names, precisions)
            advance()
    else:
        from distributed import as_completed

        futures = {client.submit(_chunk, seed, depth, chunk, size, names, precisions, pure=False): k
                   for k, (depth, chunk, size) in enumerate(work)}
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            advance()
    merged: dict[tuple[int, str, str], Stats] = {}
    for (depth, _, _), result in zip(work, results, strict=True):
        assert result is not None
        for (name, precision), st in result.items():
            merged.setdefault((depth, name, precision), Stats()).add(st)
    return merged


def table(stats: dict[tuple[int, str, str], Stats]) -> list[dict[str, Any]]:
    """One record per (depth, method, precision, ordering): the measured and the paper's figures."""
    rows = []
    for (depth, name, precision), st in stats.items():
        made, median, p99 = st.made(), st.quantile(0.5), st.quantile(0.99)
        for r, ordering in enumerate(ROWS):
            paper = None
            if DEPTHS[depth] == (1.0, 5.0):
                if ordering == "random":
                    paper = PAPER_RANDOM.get((name, precision))
                elif ordering in ("true best", "true worst") and (name, precision) in PAPER_BEST_WORST:
                    paper = PAPER_BEST_WORST[name, precision][ordering == "true worst"]
                elif ordering == "sensitivity":
                    paper = PAPER_SENSITIVITY.get((name, precision))
            rows.append({
                "z": list(DEPTHS[depth]), "method": name, "precision": precision, "ordering": ordering,
                "n": st.n, "made": float(made[r]), "median": float(median[r]), "p99": float(p99[r]),
                "found": float(st.found[r] / st.n), "wrong": float(st.wrong[r] / st.n),
                "no_solution": float(1.0 - st.solved[r] / st.n), "paper_made": paper,
            })
    return rows


def _e(x: float | None) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:.2e}"


def render(rows: list[dict[str, Any]], n: int, seed: int) -> Any:
    """The tables as a rich renderable: per depth range, Table II beside the measured MADE of
    every order, then median and p99 with the found and wrong shares."""
    from rich.console import Group
    from rich.table import Table

    parts: list[Any] = []
    for z in DEPTHS:
        sel = [r for r in rows if tuple(r["z"]) == z]
        if not sel:
            continue
        names = list(dict.fromkeys(r["method"] for r in sel))
        precisions = list(dict.fromkeys(r["precision"] for r in sel))
        made = Table(title=f"MADE, {z[0]:g} < z < {z[1]:g}, N = {n:,} (seed {seed}); "
                           f"'paper' = {SOURCE}, Tables II-V", title_justify="left")
        for col in ("method", "precision", "random", "paper (II)", "best", "sensitivity", "paper (V)",
                    "true best", "paper (III/IV)", "true worst", "paper (III/IV)"):
            made.add_column(col, justify="left" if col in ("method", "precision") else "right")
        spread = Table(title=f"median / 99th percentile of the ADE, share of trials with the true pose "
                             f"(found) and with a wrong solution, {z[0]:g} < z < {z[1]:g}",
                       title_justify="left")
        for col in ("method", "precision", *(f"{o} med / p99" for o in ROWS), "found", "wrong"):
            spread.add_column(col, justify="left" if col in ("method", "precision") else "right")
        for name in names:
            for precision in precisions:
                by = {r["ordering"]: r for r in sel if r["method"] == name and r["precision"] == precision}
                if not by:
                    continue
                made.add_row(name, precision, _e(by["random"]["made"]), _e(by["random"]["paper_made"]),
                             _e(by["best"]["made"]), _e(by["sensitivity"]["made"]),
                             _e(by["sensitivity"]["paper_made"]), _e(by["true best"]["made"]),
                             _e(by["true best"]["paper_made"]), _e(by["true worst"]["made"]),
                             _e(by["true worst"]["paper_made"]))
                spread.add_row(name, precision,
                               *(f"{_e(by[o]['median'])} / {_e(by[o]['p99'])}" for o in ROWS),
                               f"{by['random']['found']:.5f}", f"{by['random']['wrong']:.5f}")
        parts += [made, spread]
    found = ", ".join(f"{p}: {f:g}" for p, f in FOUND.items())
    from rich.text import Text

    parts.append(Text(
        "ADE = sum of |s_i - s_i*| over the 3 vertices for the candidate nearest the truth; "
        "MADE its mean. 'true best' / 'true worst': the vertex order chosen with the ground truth "
        "(the paper's best and worst permutation). Returned: what p3p keeps unrefined (positive "
        f"distances, cosine residual <= eps^(1/4)). Found: a returned solution within a relative "
        f"distance error of ({found}); "
        "wrong: a returned solution farther than that from every solution. found/wrong for the "
        "random order."))
    return Group(*parts)


def ade_edges(bins: int) -> np.ndarray:
    """The edges of the ADE histogram's ``bins`` bins (``Stats.hist``): bin 0 holds the errors
    below 10^LOG_LO, the last one those above 10^LOG_HI."""
    from posekit.cli.study_p3p_trials import LOG_LO, PER_DECADE

    return 10.0 ** (LOG_LO + (np.arange(bins + 1) - 1) / PER_DECADE)


def plot(stats: dict[tuple[int, str, str], Stats], directory: Path) -> list[Path]:
    """Histograms of the ADE as PNGs in ``directory``: per depth range and precision, one panel
    per method with its five orders, 10 bins a decade (:func:`posekit.plot.p3p_histograms`)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        from posekit.plot import p3p_histograms, save

        written = []
        for depth, z in enumerate(DEPTHS):
            for precision in PRECISIONS:
                items = {name: st for (d, name, p), st in stats.items() if d == depth and p == precision}
                if not items:
                    continue
                bins = next(iter(items.values())).hist.shape[1]
                panels = p3p_histograms(items, ade_edges(bins), ROWS, merge=5,
                                        title=f"P3P absolute distance error, {precision}, "
                                              f"{z[0]:g} < z < {z[1]:g} (10 bins a decade)")
                written.append(save(panels[0], directory, f"p3p_ade_z{z[0]:g}-{z[1]:g}_{precision}"))
    except ImportError as exc:
        if exc.name is None or not exc.name.startswith("matplotlib"):
            raise
        raise SystemExit("--plot needs matplotlib: pip install 'posekit[plot]'") from exc
    return written


def _client(scheduler: str | None, workers: int | None) -> Any:
    if scheduler is None and workers is None:
        return None
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise SystemExit("--scheduler and --workers need dask: pip install 'posekit[cluster]'") from exc
    if scheduler is not None:
        return Client(scheduler)
    return Client(LocalCluster(n_workers=workers, threads_per_worker=1, processes=True))


def run(args: Any) -> int:
    """``posekit study p3p`` with parsed ``args``."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    names = tuple(args.methods)
    precisions = tuple(args.precision)
    console = Console()
    if not console.is_terminal:
        console = Console(width=200)  # the tables are wide; a pipe or a file gets them whole
    client = _client(args.scheduler, args.workers)
    try:
        with Progress(TextColumn("[progress.description]{task.description}"), BarColumn(),
                      MofNCompleteColumn(), TimeElapsedColumn(), console=console,
                      transient=True) as progress:
            bar = progress.add_task(f"P3P study, {len(names)} methods x {len(precisions)} precisions",
                                    total=len(tasks(args.n)))
            stats = study(args.n, args.seed, names, precisions, client=client,
                          advance=lambda: progress.advance(bar))
    finally:
        if client is not None:
            client.close()
    rows = table(stats)
    console.print(render(rows, args.n, args.seed))
    if args.json is not None:
        Path(args.json).write_text(json.dumps({"source": SOURCE, "n": args.n, "seed": args.seed,
                                               "rows": rows}, indent=1))
    if args.plot is not None:
        for path in plot(stats, Path(args.plot)):
            console.print(f"wrote {path}")
    return 0
