"""``pnp_ransac``: the camera pose from correspondences of which only some are right.

LO-RANSAC (Fischler & Bolles 1981; Chum, Matas & Kittler 2003) with the MSAC score (Torr &
Zisserman 2000): the compiled loop of :mod:`posekit.estimate.pnp.ransac_kernels` finds the
pose with the least truncated reprojection cost from minimal samples (P3P, or P4Pf with an
unknown focal length); here the front-end validates, converts the pixels, runs it, and ends
with a robust M-estimation of the pose on the inliers (thesis 4.3.2, modified weights, each
weighted fit solved by the PnP refinement, with the focal length when it is estimated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posekit._core.errors import DegenerateConfigurationError
from posekit._core.lazy import LazyModule
from posekit._core.status import OK
from posekit._core.validate import BoolArray, FloatArray, as_float, result_dtype, shape_text
from posekit.estimate._checks import rank_tolerance
from posekit.estimate.pnp.focal_solve import COPLANAR, PLANAR_MESSAGE, FocalCamera, focal_camera
from posekit.estimate.pnp.solve import _intrinsics, _positive, _raise_for_status
from posekit.estimate.results import PoseResult
from posekit.robust.losses import Loss, get_loss
from posekit.robust.scale import mad_scale

_kernels = LazyModule("posekit.estimate.pnp.ransac_kernels")
_geometry = LazyModule("posekit.estimate.pnp.geometry")
_refine = LazyModule("posekit.estimate.pnp.refine")
_rep = LazyModule("posekit.estimate.pnp.reprojection")
_focal = LazyModule("posekit.estimate.pnp.focal")
_p3p = LazyModule("posekit.estimate.p3p.methods")

METHODS = ("lambda_twist", "ding")
_SAMPLES, _DEGENERATE, _HYPOTHESES = 0, 1, 2  # posekit.estimate.pnp.ransac_kernels' stats
FALSE_ALARMS = 1e-3
"""The largest expected number of poses that random correspondences would support as well, for
``converged`` (the a contrario test of :func:`_false_alarms`)."""
_PLANAR = 2  # posekit.estimate.pnp.geometry.PLANAR
_LEVENBERG_MARQUARDT = 2  # posekit.estimate.pnp.refine.LEVENBERG_MARQUARDT


@dataclass(frozen=True)
class PnPRansacResult(PoseResult):
    """The camera pose x_cam = R X_world + t of :func:`posekit.estimate.pnp_ransac`.

    Attributes
    ----------
    R, t, valid : ndarray
        The pose (``R (3, 3)``, ``t (3,)``); ``valid`` is False when no hypothesis had enough
        inliers (R = I, t = 0, NaN residuals then).
    inliers : ndarray of bool, shape (N,)
        The points whose pixel error under the final pose is below ``threshold``.
    residuals : ndarray, shape (N,)
        Pixel error of every point under the final pose (inliers and outliers).
    rms : float
        Root mean square of the inliers' pixel errors.
    converged : bool
        True only where the final robust refinement converged, every inlier is in front of the
        camera, there are enough inliers to fix the model with redundancy (4, or 5 with the focal
        length), ``rms <= max_rms``, and random correspondences would not explain as many
        points (fewer than ``FALSE_ALARMS`` = 1e-3 such poses expected among the hypotheses
        tried, the a contrario test of Moisan & Stival 2004): a pose that does not explain its
        inliers, or that chance explains as well, is never a success.
    max_rms : float
        The bound ``converged`` used (pixels).
    iterations : int
        Minimal samples drawn.
    degenerate : int
        Samples that gave no hypothesis (degenerate points or no real solution).
    weights : ndarray, shape (N,)
        The final robust weights (zero outside the inliers of the best hypothesis).
    score : float
        MSAC cost sum_n min(e_n^2, threshold^2) of the final pose (pixels squared).
    focal : float or None
        The focal length fx in pixels (``estimate_focal=True``; fy = fx times the camera's
        aspect ratio), else None.
    """

    inliers: BoolArray | None = None
    residuals: FloatArray | None = None
    rms: float = math.nan
    converged: bool = False
    max_rms: float = 0.0
    iterations: int = 0
    degenerate: int = 0
    weights: FloatArray | None = None
    score: float = math.inf
    focal: float | None = None


def pnp_ransac(
    image_points: ArrayLike,
    world_points: ArrayLike,
    camera: Any,
    *,
    threshold: float,
    confidence: float = 0.999,
    rng: int | np.random.Generator | None = None,
    method: str = "lambda_twist",
    estimate_focal: bool = False,
    min_iterations: int = 10,
    max_iterations: int = 10_000,
    loss: str | Loss = "tukey",
    noise: float = 1.0,
    max_rms: float | None = None,
) -> PnPRansacResult:
    """Camera pose from N >= 4 correspondences with outliers, by LO-RANSAC and M-estimation.

    Parameters
    ----------
    image_points : array_like, shape (N, 2)
        Observed pixels (distorted, when the camera has lens distortion).
    world_points : array_like, shape (N, 3)
        Their world points; some pairs may be wrong (outliers).
    camera : PinholeCamera, (3, 3) K, or (K, distCoeffs)
        Anything :func:`posekit.camera.as_camera` takes. With ``estimate_focal`` only its
        principal point, aspect ratio fy / fx and skew / fx are used (or None: principal point
        at the origin, square pixels), and it must have no lens distortion.
    threshold : float
        Inlier threshold on the pixel reprojection error, also the MSAC truncation (pixels).
    confidence : float
        Probability of having drawn at least one all-inlier sample when the iteration stops:
        k = log(1 - confidence) / log(1 - epsilon^s) samples for the best inlier ratio epsilon.
    rng : int or numpy.random.Generator, optional
        Seed or generator of the samples; the same seed gives the same result.
    method : {"lambda_twist", "ding"}
        The P3P solver of the minimal samples (Persson & Nordberg 2018; Ding et al. 2023).
    estimate_focal : bool
        Estimate the focal length too: P4Pf samples (:mod:`posekit.estimate.pnp.p4pf`) and the
        joint refinement of pose and focal length.
    min_iterations, max_iterations : int
        Bounds on the number of samples.
    loss : str or Loss
        The loss of the final M-estimation on the inliers (any of :mod:`posekit.robust`; Tukey's
        biweight by default) with the MAD scale.
    noise : float
        Standard deviation of the inliers' pixel noise per coordinate; ``max_rms`` defaults to
        3 * noise.
    max_rms : float, optional
        ``converged`` needs the inliers' rms at most this (pixels).

    Returns
    -------
    PnPRansacResult
        ``R``, ``t``, ``pose``, ``inliers``, ``residuals``, ``rms``, ``converged``,
        ``iterations``, ``weights``, ``score`` and ``focal``. float32 inputs give float32
        arrays (computed in float64).

    Raises
    ------
    DegenerateConfigurationError
        For fewer than 4 points, coincident or collinear world points, collinear image points,
        and data on which every sample is degenerate.
    ValueError, TypeError
        For bad shapes, non-finite coordinates, a bad camera or option.

    Examples
    --------
    >>> import numpy as np
    >>> from posekit.estimate import pnp_ransac
    >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
    >>> g = np.random.default_rng(0)
    >>> cam = np.column_stack([g.uniform(-2, 2, (50, 2)), g.uniform(4, 8, 50)])
    >>> pixels = cam[:, :2] / cam[:, 2:] * 800 + [320, 240]
    >>> pixels[:15] = g.uniform(0, 640, (15, 2))  # 15 gross outliers
    >>> res = pnp_ransac(pixels, cam, K, threshold=4.0, rng=0)  # world = camera frame
    >>> bool(res.converged), int(res.inliers.sum()), bool(np.allclose(res.R, np.eye(3)))
    (True, 35, True)
    """
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(map(repr, METHODS))}, got {method!r}")
    if not isinstance(estimate_focal, bool | np.bool_):
        raise TypeError(f"estimate_focal: expected True or False, got {type(estimate_focal).__name__}")
    thr = _positive(threshold, "threshold")
    conf = _positive(confidence, "confidence")
    if not conf < 1.0:
        raise ValueError(f"confidence: expected a value in (0, 1), got {conf!r}")
    for name, value in (("min_iterations", min_iterations), ("max_iterations", max_iterations)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
            raise ValueError(f"{name}: expected an integer >= 0, got {value!r}")
    if max_iterations < 1:
        raise ValueError(f"max_iterations: expected an integer >= 1, got {max_iterations!r}")
    rho = get_loss(loss)
    bound = 3.0 * _positive(noise, "noise") if max_rms is None else _positive(max_rms, "max_rms")
    if isinstance(rng, np.random.Generator):
        gen = rng
    elif rng is None or (isinstance(rng, int | np.integer) and not isinstance(rng, bool) and rng >= 0):
        gen = np.random.default_rng(rng)
    else:
        raise TypeError(f"rng: expected a non-negative int seed, a numpy Generator or None, got "
                        f"{rng!r}")

    u, p, dtype = _single_problem(image_points, world_points)
    n = u.shape[0]
    if estimate_focal:
        fc = focal_camera(camera)
        q = np.ascontiguousarray(fc.square_pixels(u))
        cam = np.array([1.0, 1.0, 0.0, 0.0, 0.0])  # q is already in square pixels
        xn = q
    else:
        cam, ub = _intrinsics(camera, u[None], True)
        u = ub[0]
        xn = np.empty((n, 2))
        _rep.normalise(u[None], 0, cam, xn)
        q = xn * cam[0]
    p, scale = _check_geometry(q if estimate_focal else u, p, cam, bool(estimate_focal))

    fopt = np.array([thr * thr, conf, 0.0, 1.0, 0.0])
    iopt = np.array([min_iterations, max_iterations], np.int64)
    _kernels.seed(int(gen.integers(2**31 - 1)))
    stats = np.zeros(4, np.int64)
    r = np.eye(3)
    t = np.zeros(3)
    p3 = p[None]
    if estimate_focal:
        fopt[2], fopt[3] = fc.skew, fc.aspect
        cost, f = _kernels.p4pf(q, p3, fopt, iopt, r, t, stats)
    else:
        fopt[2], fopt[3], fopt[4] = cam[4] / cam[0], cam[1] / cam[0], cam[0]
        cost = _p3p_ransac(getattr(_p3p, method), xn, q, p3, cam, fopt, iopt, r, t, stats)
        f = float(cam[0])
    if stats[_SAMPLES] > 0 and stats[_DEGENERATE] == stats[_SAMPLES]:
        raise DegenerateConfigurationError(
            f"image_points, world_points: degenerate configuration: all {int(stats[_SAMPLES])} "
            f"minimal samples were degenerate or had no solution")
    minimum = 5 if estimate_focal else 4
    if not math.isfinite(cost):
        return _invalid(n, bound, stats, dtype, estimate_focal)

    res = np.empty(n)
    if estimate_focal:
        _focal_residuals(q, p3, fc, r, t, f, res)
    else:
        _rep.residuals(xn, p3, 0, cam, r, t, res)
    keep = res < thr
    if keep.sum() < minimum:
        return _invalid(n, bound, stats, dtype, estimate_focal)
    idx = np.flatnonzero(keep)
    w = np.zeros(n)
    if estimate_focal:
        f, wk, stepped = _final_fit_focal(rho, q[idx], p[idx], fc, r, t, f)
        _focal_residuals(q, p3, fc, r, t, f, res)
    else:
        wk, stepped = _final_fit(rho, xn[idx], p[idx], cam, r, t)
        _rep.residuals(xn, p3, 0, cam, r, t, res)
    w[idx] = wk
    inliers = res < thr
    count = int(inliers.sum())
    rms = float(np.sqrt(np.mean(res[inliers] ** 2))) if count else math.nan
    depth = p @ r[2] + t[2]
    front = bool((depth[inliers] > 0.0).all())
    chance = _false_alarms(count - minimum + 1, n - minimum + 1, thr, u, int(stats[_HYPOTHESES]))
    converged = bool(stepped and front and count >= minimum and rms <= bound
                     and chance <= FALSE_ALARMS)
    score = float(np.minimum(res * res, thr * thr).sum())
    return PnPRansacResult._build(
        R=r.astype(dtype), t=(t * scale).astype(dtype), valid=np.bool_(True), inliers=inliers,
        residuals=res.astype(dtype), rms=rms, converged=converged, max_rms=bound,
        iterations=int(stats[_SAMPLES]), degenerate=int(stats[_DEGENERATE]),
        weights=w.astype(dtype), score=score, focal=float(f) if estimate_focal else None)


def _final_fit(loss: Loss, xn: FloatArray, p: FloatArray, cam: FloatArray, r: FloatArray,
               t: FloatArray) -> tuple[FloatArray, bool]:
    """:func:`_m_estimate` of (R, t) (in place) on the normalised points xn (M, 2) of the world
    points p (M, 3), by the Levenberg-Marquardt refinement on SE(3); (weights, converged)."""
    xk, pk = np.ascontiguousarray(xn), np.ascontiguousarray(p[None])
    ws = _refine.workspace(len(xk))

    def refit(w: FloatArray, f: float) -> float:
        _refine.refine(_LEVENBERG_MARQUARDT, xk, pk, 0, cam, w, r, t, 50, 1e-12, ws)
        return f

    def errors(f: float, out: FloatArray) -> None:
        _rep.residuals(xk, pk, 0, cam, r, t, out)

    _, w, converged = _m_estimate(loss, refit, errors, r, t, 1.0, len(xk))
    return w, converged


def _final_fit_focal(loss: Loss, q: FloatArray, p: FloatArray, fc: FocalCamera, r: FloatArray,
                     t: FloatArray, f: float) -> tuple[float, FloatArray, bool]:
    """:func:`_m_estimate` of (R, t) (in place) and f on the square-pixel points q (M, 2) of the
    world points p (M, 3), by the joint refinement; (f, weights, converged)."""
    qk, pk = np.ascontiguousarray(q), np.ascontiguousarray(p[None])
    ws = _focal.workspace(len(qk))

    def refit(w: FloatArray, f: float) -> float:
        return float(_focal.refine(qk, pk, 0, fc.skew, fc.aspect, w, r, t, f, 50, 1e-12, ws)[0])

    def errors(f: float, out: FloatArray) -> None:
        _focal.residuals(qk, pk, 0, fc.skew, fc.aspect, r, t, f, out)

    return _m_estimate(loss, refit, errors, r, t, f, len(qk))


def _m_estimate(loss: Loss, refit: Any, errors: Any, r: FloatArray, t: FloatArray, f: float,
                m: int, max_reweightings: int = 20,
                tol: float = 1e-10) -> tuple[float, FloatArray, bool]:
    """M-estimation by modified weights (thesis 4.3.2) with the MAD scale, on the inliers.

    Each re-weighting sets w_n = loss.weight(r_n / S), S = median |r_n| / 0.6745, and solves the
    weighted problem by the PnP refinement (``refit(w, f) -> f``: Levenberg-Marquardt on SE(3),
    :mod:`posekit.estimate.pnp.refine`, or with the focal length, :mod:`posekit.estimate.pnp.focal`);
    it stops when a re-weighting moves the rotation by less than ``tol`` (radians, about
    |R - R0|_F for small turns) and t and f by less than ``tol`` relative. (R, t) change in place.
    Returns (f, weights, converged).
    """
    res = np.empty(m)
    tiny = np.finfo(np.float64).tiny
    w = np.ones(m)
    for _ in range(max_reweightings):
        errors(f, res)
        s = max(float(mad_scale(res)), tiny)
        w = np.ascontiguousarray(loss.weight(res / s), dtype=np.float64)
        r0, t0, f0 = r.copy(), t.copy(), f
        f = refit(w, f)
        turn = float(np.linalg.norm(r - r0))
        move = float(np.linalg.norm(t - t0)) / max(float(np.linalg.norm(t)), tiny)
        if max(turn, move, abs(f - f0) / f) <= tol:
            return f, w, True
    return f, w, False


def _p3p_ransac(solver: Any, xn: FloatArray, q: FloatArray, p3: FloatArray, cam: FloatArray,
                fopt: FloatArray, iopt: NDArray[np.int64], r: FloatArray, t: FloatArray,
                stats: NDArray[np.int64]) -> float:
    """The LO-RANSAC loop with P3P hypotheses (posekit.estimate.pnp.ransac_kernels): per block,
    draw the samples, solve them all in one call of the P3P kernel ``solver``, score them.
    Writes the best pose into r, t and returns its MSAC cost (inf if none)."""
    block = _kernels.BLOCK
    idx = np.empty((block, 3), np.int64)
    jb = np.empty((block, 3, 3))
    pb = np.empty((block, 3, 3))
    out = np.empty((block, 4, 16))
    info = np.empty((block, 2), np.int64)
    perm = np.zeros(1, np.int64)
    best = np.full(1, np.inf)
    min_it, cap = int(iopt[0]), int(iopt[1])
    state = np.array([0, cap], np.int64)  # samples drawn, samples needed
    while (limit := max(min(int(state[1]), cap), min_it)) > state[0]:
        todo = min(block, limit - int(state[0]))
        _kernels.gather(xn, p3, todo, idx, jb, pb)
        solver(jb[:todo], pb[:todo], perm, True, out[:todo], info[:todo])
        _kernels.score_block(xn, q, p3, cam, fopt, iopt, out, info, todo, r, t, best, state, stats)
    return float(best[0])


def _false_alarms(k: int, n: int, threshold: float, pixels: FloatArray, tests: int) -> float:
    """The number of false alarms of a pose with k of n points within ``threshold`` (beyond a
    minimal sample): tests * P(X >= k) for X ~ Binomial(n, p), p = pi threshold^2 / A the chance
    that a pixel uniform in the bounding box A of the pixels falls within the threshold of a given
    projection (the a contrario criterion of Moisan & Stival 2004, "A probabilistic criterion to
    detect rigid point matches between two images and estimate the fundamental matrix", IJCV
    57(3)). Random correspondences give about tests * P(X >= k) poses as good; a real pose
    gives a tiny number.
    """
    if k <= 0:
        return math.inf
    span = np.ptp(pixels, axis=0)
    area = max(float(span[0] * span[1]), math.pi * threshold * threshold)
    p = min(math.pi * threshold * threshold / area, 1.0)
    if p >= 1.0:
        return float(tests)
    # P(X >= k) = sum_{j >= k} C(n, j) p^j (1 - p)^(n - j); the terms fall fast beyond k > n p.
    log_p, log_q = math.log(p), math.log1p(-p)
    total = 0.0
    for j in range(k, n + 1):
        term = math.exp(math.lgamma(n + 1) - math.lgamma(j + 1) - math.lgamma(n - j + 1)
                        + j * log_p + (n - j) * log_q)
        total += term
        if term <= 1e-16 * total:
            break
    return tests * total


def _single_problem(image_points: Any, world_points: Any) -> tuple[FloatArray, FloatArray,
                                                                   np.dtype[Any]]:
    """C-contiguous float64 u (N, 2), p (N, 3) of one problem, and the result dtype."""
    ua = as_float(image_points, "image_points")
    pa = as_float(world_points, "world_points")
    if ua.ndim != 2 or ua.shape[-1] != 2:
        raise ValueError(f"image_points: expected pixels of shape (N, 2) (one problem), got "
                         f"{shape_text(ua.shape)}")
    if pa.ndim != 2 or pa.shape[-1] != 3:
        raise ValueError(f"world_points: expected points of shape (N, 3) (one problem), got "
                         f"{shape_text(pa.shape)}")
    n = ua.shape[0]
    if pa.shape[0] != n:
        raise ValueError(f"world_points: expected as many points as image_points (N = {n}), got "
                         f"shape {shape_text(pa.shape)}")
    if n < 4:
        raise DegenerateConfigurationError(
            f"image_points, world_points: degenerate configuration: {n} point"
            f"{'' if n == 1 else 's'}; RANSAC needs at least 4 (a minimal sample and one more)")
    dtype = result_dtype(ua, pa)
    return (np.ascontiguousarray(ua, dtype=np.float64), np.ascontiguousarray(pa, dtype=np.float64),
            dtype)


def _check_geometry(u: FloatArray, p: FloatArray, cam: FloatArray,
                    focal: bool) -> tuple[FloatArray, float]:
    """Raise for non-finite input and for degenerate point sets (the PnP geometry tests; with
    the focal length, coplanar world points too). Returns the world points, scaled by a power
    of two to about 1 (``classify_scaled``), and that scale."""
    info = np.empty((1, 4), np.int64)
    tol = rank_tolerance(np.dtype(np.float64))
    scaled, scale = _geometry.classify_scaled(u[None], p[None], cam, tol, COPLANAR, info)
    if int(info[0, 0]) != OK:
        _raise_for_status(int(info[0, 0]))
    if focal and info[0, 2] & _PLANAR:
        raise DegenerateConfigurationError(PLANAR_MESSAGE)
    return (p, 1.0) if scale is None else (scaled[0], float(scale[0]))


def _focal_residuals(q: FloatArray, p3: FloatArray, fc: FocalCamera, r: FloatArray, t: FloatArray,
                     f: float, out: FloatArray) -> None:
    _focal.residuals(q, p3, 0, fc.skew, fc.aspect, r, t, f, out)


def _invalid(n: int, bound: float, stats: NDArray[np.int64], dtype: np.dtype[Any],
             focal: bool) -> PnPRansacResult:
    return PnPRansacResult._build(
        R=np.eye(3, dtype=dtype), t=np.zeros(3, dtype), valid=np.bool_(False),
        inliers=np.zeros(n, bool), residuals=np.full(n, np.nan, dtype), rms=math.nan,
        converged=False, max_rms=bound, iterations=int(stats[_SAMPLES]),
        degenerate=int(stats[_DEGENERATE]), weights=np.zeros(n, dtype), score=math.inf,
        focal=math.nan if focal else None)
