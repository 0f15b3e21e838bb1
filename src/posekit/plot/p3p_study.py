"""The P3P accuracy study's histograms of the absolute distance error (Haralick et al. 1994)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.plot._backend import pyplot

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["p3p_histograms"]


def p3p_histograms(stats: Mapping[str, Any], edges: Any, orderings: Sequence[str],
                   ax: Axes | Sequence[Axes] | None = None, *, title: str | None = None,
                   merge: int = 1) -> list[Axes]:
    """One panel per method: the histogram of its ADE (the sum over the three vertices of
    |s_i - s_i*|, Haralick et al. 1994, section 5) for each vertex ordering, log-log.

    Parameters
    ----------
    stats : mapping of str to statistics
        Per method, an object whose ``hist`` holds the counts, shape (len(orderings), bins).
    edges : array_like, shape (bins + 1,)
        The bins' edges (ADE values).
    orderings : sequence of str
        The name of each row of ``hist``.
    ax : matplotlib axes or a sequence (or array) of them, optional
        One axes per method (default: a new figure with a grid of them; a single axes for a
        single method).
    title : str, optional
        The figure's title.
    merge : int
        Draw bins of ``merge`` bins each (coarser bins for fewer trials); a last partial group
        is merged too.

    Returns
    -------
    The axes, one per method.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from types import SimpleNamespace
    >>> edges = np.logspace(-16, 0, 17)
    >>> hist = np.ones((2, 16))
    >>> (ax,) = p3p_histograms({"grunert": SimpleNamespace(hist=hist)}, edges, ["random", "best"])
    >>> len(ax.patches), ax.get_title()  # one step line per ordering
    (2, 'grunert')
    """
    e = np.asarray(edges, dtype=float)
    if merge < 1:
        raise ValueError(f"merge: expected a positive integer, got {merge}")
    if ax is None:
        plt = pyplot()
        cols = min(4, len(stats))
        rows = math.ceil(len(stats) / cols)
        fig, grid = plt.subplots(rows, cols, figsize=(4 * cols, 3.2 * rows), squeeze=False, sharex=True,
                                 layout="tight")
        for spare in list(grid.flat)[len(stats):]:
            spare.axis("off")
        panels = list(grid.flat)[:len(stats)]
    else:
        many = isinstance(ax, Sequence | np.ndarray)
        panels = list(np.asarray(ax, dtype=object).ravel()) if many else [ax]
    if len(panels) != len(stats):
        raise ValueError(f"ax: expected one axes per method ({len(stats)}), got {len(panels)}")
    for panel, (name, st) in zip(panels, stats.items(), strict=True):
        hist = np.asarray(st.hist)
        if hist.shape != (len(orderings), len(e) - 1):
            raise ValueError(f"stats[{name!r}].hist: expected shape {(len(orderings), len(e) - 1)}, "
                             f"got {hist.shape}")
        starts = np.arange(0, hist.shape[1], merge)
        coarse, coarse_edges = np.add.reduceat(hist, starts, axis=1), np.append(e[starts], e[-1])
        for counts, ordering in zip(coarse, orderings, strict=True):
            panel.stairs(counts, coarse_edges, label=ordering)
        panel.set_xscale("log")
        panel.set_yscale("log")  # the long tails are the point
        panel.set_xlim(max(e[0], 1e-17), min(e[-1], 1e3))
        panel.set_title(name)
        panel.set_xlabel("ADE")
        panel.set_ylabel("trials")
    panels[0].legend(fontsize=7)
    if title is not None:
        panels[0].figure.suptitle(title)
    return panels
