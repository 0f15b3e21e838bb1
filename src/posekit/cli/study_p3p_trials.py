"""The trials of ``posekit study p3p``: Haralick et al.'s experiment, one chunk at a time.

Haralick, Lee, Ottenberg, Nolle 1994, section 4: three vertices with x, y ~ U[-25, 25] and
z ~ U[z_lo, z_hi] in the camera frame, focal length 1, no noise; the unit rays j_i = p_i / |p_i|,
the true distances s_i = |p_i|. A method solves each trial in each of the six vertex orders; the
error of an order is the absolute distance error ADE = sum_i |s_i - s_i*| of the candidate
nearest the truth, whatever its residual (their Step 4.1; p_i = s_i j_i, so it is also the
summed vertex error). Five
choices of the order are scored per trial:

- ``random``: the order as generated (the vertices are drawn independently, so it is random);
- ``best``: ``posekit.estimate.p3p.ordering``'s residual choice;
- ``sensitivity``: its S_wn choice;
- ``true best`` and ``true worst``: the orders with the smallest and the largest ADE, chosen with
  the ground truth (the paper's best and worst permutation, Tables III-IV).

A candidate counts as returned when ``p3p`` would keep it unrefined: positive distances and the
cosine equations satisfied to eps^(1/4) (relative residual, ``equations.residual``, in the
working precision). A trial has its true pose when a returned candidate is within ``FOUND``
(relative distance error) of the truth; a returned candidate is wrong when Newton's method on
the cosine equations (float64) moves it by more than that, i.e. when it is not within ``FOUND``
of any solution of the trial.

A chunk is a pure function of (seed, depth, chunk index, size): the same on one core and on a
cluster. Its statistics merge by addition (sums, counts and a fixed log10 histogram of the ADE),
so medians and percentiles of a billion trials need no list of errors.
"""

from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
from numba import njit, types

from posekit.estimate.p3p.driver import PERMUTATIONS
from posekit.estimate.p3p.equations import refine, residual
from posekit.estimate.p3p.ordering import BEST, SENSITIVITY, method_type, score
from posekit.linalg.precision import epsilon

ROWS = ("random", "best", "sensitivity", "true best", "true worst")
DEPTHS = ((1.0, 5.0), (5.0, 20.0))
# The relative distance error within which a returned candidate is the true pose.
FOUND = {"float64": 1e-6, "float32": 1e-3}
# log10 ADE histogram: bins of 0.02 decades from 1e-18 to 1e4; bin 0 holds the smaller errors
# (zero included), the last bin the larger ones.
LOG_LO, LOG_HI, PER_DECADE = -18.0, 4.0, 50
BINS = int((LOG_HI - LOG_LO) * PER_DECADE) + 2


def problems(seed: int, depth: int, chunk: int, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(cosines (n, 3), squared sides (n, 3), true distances (n, 3)) of one chunk, float64.

    Cosines are (cos_alpha, cos_beta, cos_gamma) = (j2.j3, j1.j3, j1.j2), sides
    (a^2, b^2, c^2) = (|p2 - p3|^2, |p1 - p3|^2, |p1 - p2|^2)."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(depth, chunk)))
    z_lo, z_hi = DEPTHS[depth]
    p = np.empty((size, 3, 3))
    p[..., :2] = rng.uniform(-25.0, 25.0, (size, 3, 2))
    p[..., 2] = rng.uniform(z_lo, z_hi, (size, 3))
    s = np.linalg.norm(p, axis=-1)
    j = p / s[..., None]
    pairs = ((1, 2), (0, 2), (0, 1))
    cos = np.stack([np.einsum("ni,ni->n", j[:, a], j[:, b]) for a, b in pairs], axis=1)
    sides = np.stack([((p[:, a] - p[:, b]) ** 2).sum(-1) for a, b in pairs], axis=1)
    return cos, sides, s


@njit(cache=True, error_model="numpy")
def _newton_move(s: Any, cos3: Any, sides3: Any) -> float:
    """How far (relative, max norm) the front-end's Newton refinement on the cosine equations
    (1)-(3), in float64, moves the distances ``s`` to a solution."""
    t1, t2, t3 = refine(s[0], s[1], s[2], cos3[0], cos3[1], cos3[2], sides3[0], sides3[1], sides3[2],
                        np.finfo(np.float64).eps)
    move = max(abs(t1 - s[0]), abs(t2 - s[1]), abs(t3 - s[2])) / max(abs(t1), abs(t2), abs(t3))
    return move if np.isfinite(move) else np.inf


@njit(cache=True, error_model="numpy")
def _solve_in_order(kernel: Any, order: Any, cos3: Any, sides3: Any, s_out: Any, sens_out: Any) -> int:
    """``kernel`` on the vertices in ``order`` (new vertex i = given vertex order[i]), its
    candidates written back in the given vertex order: s_out[k, order[i]] = s'_i."""
    i, j, k = order[0], order[1], order[2]
    work = np.empty_like(s_out)
    n = kernel(cos3[i], cos3[j], cos3[k], sides3[i], sides3[j], sides3[k], work, sens_out)
    for m in range(n):
        s_out[m, i] = work[m, 0]
        s_out[m, j] = work[m, 1]
        s_out[m, k] = work[m, 2]
    return n


def _trials_py(kernel: Any, found_tol: float, cos: Any, sides: Any, cos64: Any, sides64: Any,
               truth: Any, ade: Any, found: Any, wrong: Any) -> None:
    """Per trial and per row of ``ROWS``: ``ade`` (over every candidate, inf without one),
    ``found`` and ``wrong`` (over the returned candidates). ``cos``, ``sides`` in the working
    precision; ``cos64``, ``sides64`` and ``truth`` in float64."""
    n = cos.shape[0]
    n_orders = PERMUTATIONS.shape[0]
    s = np.empty((n_orders, 4, 3), dtype=cos.dtype)
    sens = np.empty((n_orders, 4), dtype=cos.dtype)
    counts = np.empty(n_orders, dtype=np.int64)
    e = np.empty(n_orders)
    near = np.empty(n_orders)
    w = np.zeros(n_orders, dtype=np.bool_)
    tol = np.sqrt(np.sqrt(epsilon(cos[0, 0])))
    cand = np.empty(3)
    for i in range(n):
        ca, cb, cg, a2, b2, c2 = cos[i, 0], cos[i, 1], cos[i, 2], sides[i, 0], sides[i, 1], sides[i, 2]
        total = truth[i, 0] + truth[i, 1] + truth[i, 2]
        pick_best = pick_sens = 0
        best_found, best_bad, sens_found, sens_bad = -1, np.inf, -1, np.inf
        for o in range(n_orders):
            counts[o] = _solve_in_order(kernel, PERMUTATIONS[o], cos[i], sides[i], s[o], sens[o])
            e[o] = np.inf
            near[o] = np.inf
            w[o] = False
            for m in range(counts[o]):
                for k in range(3):
                    cand[k] = s[o, m, k]
                d = abs(cand[0] - truth[i, 0]) + abs(cand[1] - truth[i, 1]) + abs(cand[2] - truth[i, 2])
                if not np.isfinite(d):
                    continue
                e[o] = min(e[o], d)
                if not (cand[0] > 0 and cand[1] > 0 and cand[2] > 0):
                    continue
                if not residual(s[o, m, 0], s[o, m, 1], s[o, m, 2], ca, cb, cg, a2, b2, c2) <= tol:
                    continue
                near[o] = min(near[o], d)
                if not _newton_move(cand, cos64[i], sides64[i]) <= found_tol:
                    w[o] = True
            fb, bb = score(BEST, tol, ca, cb, cg, a2, b2, c2, s[o], sens[o], counts[o])
            if fb > best_found or (fb == best_found and bb < best_bad):
                best_found, best_bad, pick_best = fb, bb, o
            fs, bs = score(SENSITIVITY, tol, ca, cb, cg, a2, b2, c2, s[o], sens[o], counts[o])
            if fs > sens_found or (fs == sens_found and bs < sens_bad):
                sens_found, sens_bad, pick_sens = fs, bs, o
        lo = hi = 0
        for o in range(1, n_orders):
            if e[o] < e[lo]:
                lo = o
            if np.isfinite(e[o]) and (e[o] > e[hi] or not np.isfinite(e[hi])):
                hi = o
        for r, o in enumerate((0, pick_best, pick_sens, lo, hi)):
            ade[i, r] = e[o]
            found[i, r] = near[o] <= found_tol * total
            wrong[i, r] = w[o]


@cache
def _trials(precision: str) -> Any:
    """The trial kernel for one precision, compiled (and cached) on first use. The method
    kernel is a first-class function argument, so one compilation serves every method."""
    f = types.float32 if precision == "float32" else types.float64
    f8 = types.float64
    sig = types.void(method_type(precision), f8, f[:, ::1], f[:, ::1], f8[:, ::1], f8[:, ::1], f8[:, ::1],
                     f8[:, ::1], types.boolean[:, ::1], types.boolean[:, ::1])
    return njit(sig, cache=True, error_model="numpy")(_trials_py)


@dataclass
class Stats:
    """Mergeable statistics of the rows of ``ROWS`` for one (depth, method, precision)."""

    n: int = 0
    ade_sum: np.ndarray = field(default_factory=lambda: np.zeros(len(ROWS)))
    solved: np.ndarray = field(default_factory=lambda: np.zeros(len(ROWS), dtype=np.int64))
    found: np.ndarray = field(default_factory=lambda: np.zeros(len(ROWS), dtype=np.int64))
    wrong: np.ndarray = field(default_factory=lambda: np.zeros(len(ROWS), dtype=np.int64))
    hist: np.ndarray = field(default_factory=lambda: np.zeros((len(ROWS), BINS), dtype=np.int64))

    def add(self, other: "Stats") -> None:
        self.n += other.n
        self.ade_sum += other.ade_sum
        self.solved += other.solved
        self.found += other.found
        self.wrong += other.wrong
        self.hist += other.hist

    def made(self) -> np.ndarray:
        """Mean ADE over the trials with a candidate (Haralick et al.'s MADE)."""
        return self.ade_sum / np.maximum(self.solved, 1)

    def quantile(self, q: float) -> np.ndarray:
        """The q-quantile of the ADE per row (the centre of its 0.02-decade bin)."""
        out = np.full(len(ROWS), np.nan)
        for r in range(len(ROWS)):
            total = self.hist[r].sum()
            if total == 0:
                continue
            b = int(np.searchsorted(np.cumsum(self.hist[r]), q * total))
            out[r] = 10.0 ** (LOG_LO + (b - 0.5) / PER_DECADE)
        return out


def histogram(ade: np.ndarray) -> np.ndarray:
    """Counts of the finite errors ``ade`` (n,) in the fixed log10 bins."""
    finite = np.maximum(ade[np.isfinite(ade)], 10.0 ** (LOG_LO - 1))  # zero goes to bin 0
    b = np.floor((np.log10(finite) - LOG_LO) * PER_DECADE).astype(np.int64) + 1
    return np.bincount(np.clip(b, 0, BINS - 1), minlength=BINS)


def run_chunk(seed: int, depth: int, chunk: int, size: int, methods: dict[str, Any],
              precisions: tuple[str, ...]) -> dict[tuple[str, str], Stats]:
    """The statistics of one chunk for every method and precision."""
    cos64, sides64, truth = problems(seed, depth, chunk, size)
    out: dict[tuple[str, str], Stats] = {}
    for precision in precisions:
        dtype = np.dtype(precision)
        cos = np.ascontiguousarray(cos64, dtype=dtype)
        sides = np.ascontiguousarray(sides64, dtype=dtype)
        found_tol = FOUND[precision]
        for name, kernel in methods.items():
            ade = np.empty((size, len(ROWS)))
            found = np.empty((size, len(ROWS)), dtype=np.bool_)
            wrong = np.empty((size, len(ROWS)), dtype=np.bool_)
            _trials(precision)(kernel, found_tol, cos, sides, cos64, sides64, truth, ade, found, wrong)
            finite = np.isfinite(ade)
            st = Stats(n=size)
            st.ade_sum = np.where(finite, ade, 0.0).sum(axis=0)
            st.solved = finite.sum(axis=0)
            st.found = found.sum(axis=0)
            st.wrong = wrong.sum(axis=0)
            st.hist = np.stack([histogram(ade[:, r]) for r in range(len(ROWS))])
            out[name, precision] = st
    return out
