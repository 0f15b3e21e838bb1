"""``pnp``: the camera pose from 3D points and their images (thesis 4.3), for one problem or many.

The front-end validates the input, maps the camera to its intrinsics (undistorting the pixels
when the camera has lens distortion), picks a start method per problem, and hands the flat batch
to one compiled kernel per method; the kernels refine and rank the start poses
(posekit.estimate.pnp.candidates) and the result is assembled here.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posekit._core.errors import DegenerateConfigurationError
from posekit._core.lazy import LazyModule
from posekit._core.status import (
    COINCIDENT,
    COLLINEAR,
    IMAGE_COLLINEAR,
    NO_SOLUTION,
    NONFINITE,
    NOT_PLANAR,
    OK,
)
from posekit._core.validate import FloatArray, as_float, broadcast, result_dtype, shape_text
from posekit.camera import PinholeCamera, as_camera
from posekit.estimate._checks import rank_tolerance
from posekit.estimate.p3p.solve import p3p
from posekit.estimate.pnp.result import PnPResult
from posekit.estimate.results import as_pose
from posekit.robust.losses import Loss, get_loss

_geometry = LazyModule("posekit.estimate.pnp.geometry")
_sqpnp = LazyModule("posekit.estimate.pnp.sqpnp")
_ippe = LazyModule("posekit.estimate.pnp.ippe")
_haralick = LazyModule("posekit.estimate.pnp.haralick")
_given = LazyModule("posekit.estimate.pnp.given")
_robust = LazyModule("posekit.estimate.pnp.robust")

METHODS = ("auto", "sqpnp", "ippe", "haralick1", "haralick2", "p3p")
ROBUST = {"modified_residuals": 1, "modified_weights": 2}
_REFINE = {"gn": 1, "lm": 2}

# Constants of the kernels' layouts (posekit.estimate.pnp.geometry and .candidates), repeated
# here so that a call does not import the kernel modules before it needs them.
_STATUS, _ITERATIONS, _FLAGS, _COUNT = 0, 1, 2, 3
_CONVERGED, _PLANAR, _AMBIGUOUS, _GLOBAL = 1, 2, 4, 8
_ROW = 13
_RANK_TOL = 3
_F64 = np.dtype(np.float64)
_BOOL = (np.bool_(False), np.bool_(True))
_ONE = np.ones(1, np.int64)

AMBIGUITY = 2.0 * math.log(1e4)
"""Default ``ambiguity``: two candidates whose sums of squared errors differ by at most this many
noise variances have a likelihood ratio above 1e-4 under Gaussian pixel noise."""

_MESSAGES = {
    NONFINITE: (ValueError, "image_points, world_points: expected finite coordinates, got NaN or "
                            "infinity"),
    COINCIDENT: (DegenerateConfigurationError,
                 "world_points: degenerate configuration: all world points coincide; a camera "
                 "pose needs at least 3 world points that are not on one line"),
    COLLINEAR: (DegenerateConfigurationError,
                "world_points: degenerate configuration: the world points are collinear, so the "
                "rotation about their line is undetermined; a camera pose needs at least 3 world "
                "points that are not on one line"),
    IMAGE_COLLINEAR: (DegenerateConfigurationError,
                      "image_points: degenerate configuration: the image points are collinear (or "
                      "coincide): the world points lie in a plane or on a line through the camera "
                      "centre, seen edge-on, which leaves the pose undetermined"),
}


def pnp(
    image_points: ArrayLike,
    world_points: ArrayLike,
    camera: Any,
    *,
    method: str = "auto",
    init: Any = None,
    refine: bool | str = True,
    robust: str | None = None,
    loss: str | Loss = "tukey",
    noise: float = 1.0,
    max_rms: float | None = None,
    ambiguity: float = AMBIGUITY,
    max_iterations: int = 50,
    tol: float = 1e-10,
    planar_tol: float = 1e-3,
    estimate_focal: bool = False,
) -> PnPResult:
    """Camera pose x_cam = R X_world + t from N >= 3 world points and their pixels (thesis 4.3).

    Parameters
    ----------
    image_points : array_like, shape (..., N, 2)
        Observed pixels (distorted, when the camera has lens distortion).
    world_points : array_like, shape (..., N, 3)
        The world points; the batch shapes of the two broadcast (one model seen in many images
        costs no copy).
    camera : PinholeCamera, (3, 3) K, or (K, distCoeffs)
        Anything :func:`posekit.camera.as_camera` takes, such as OpenCV's camera matrix and
        distortion vector; one camera for the whole batch.
    method : {"auto", "sqpnp", "ippe", "haralick1", "haralick2", "p3p"}
        The start pose. "sqpnp": the global minimum of the object-space cost (Terzakis & Lourakis
        2020), any configuration. "p3p": the up to four roots of P3P on the first three points
        (:func:`posekit.estimate.p3p`, Persson & Nordberg 2018), ranked by all the points.
        "ippe": both poses of a planar target (Collins & Bartoli 2014); "auto" falls back to
        SQPnP where both put a point behind the camera (nearly edge-on).
        "haralick1", "haralick2": Haralick's iterative Methods 1 and 2 (thesis 4.3.1), from
        ``init`` when given. "auto": P3P for 3 points, IPPE for planar world points (within
        ``planar_tol``), SQPnP otherwise, or the refinement of ``init`` when it is given.
    init : RigidTransform, (..., 4, 4) matrices, or an earlier result, optional
        A start pose (anything :func:`posekit.estimate.results.as_pose` takes), batched like the
        problems or one for all.
    refine : bool or {"lm", "gn"}
        Refine every start pose on SE(3) by the reprojection error: Levenberg-Marquardt (True,
        "lm") or Gauss-Newton ("gn"); False keeps the start poses.
    robust : {"modified_residuals", "modified_weights"}, optional
        Then M-estimate the pose from the least-squares one (thesis 4.3.2) with ``loss`` and the
        MAD scale.
    loss : str or Loss
        Any loss of :mod:`posekit.robust` (default Tukey's biweight, c = 4.685).
    noise : float
        The standard deviation of the pixel noise per coordinate (pixels) that the bounds below
        are multiples of.
    max_rms : float, optional
        ``converged`` needs rms <= max_rms; default 3 * noise. With per-coordinate noise sigma the
        rms of a correct pose is about sigma sqrt(2 - 6 / N) (at most 3 sigma with a probability
        above 1 - 1e-7 for any N >= 4).
    ambiguity : float
        ``ambiguous`` marks problems whose runner-up's sum of squared errors is within
        ``ambiguity * noise**2`` of the best one's (default 2 ln 1e4 = 18.4: a likelihood ratio of
        1e-4).
    max_iterations : int
        Refinement steps (robust re-weightings) per problem; Haralick's methods may iterate 20
        times as often (Method 2 converges linearly, often slowly).
    tol : float
        Relative decrease of the cost below which the refinement (and Haralick's iteration)
        stops; the robust iteration stops at steps below ``tol`` (radians).
    planar_tol : float
        World points within ``planar_tol`` times their spread of one plane count as planar.
    estimate_focal : bool
        Estimate the focal length fx together with the pose, for n >= 4 non-coplanar points:
        P4Pf starts (:mod:`posekit.estimate.pnp.p4pf`) refined jointly on all points
        (:mod:`posekit.estimate.pnp.focal_solve` describes the camera model). ``camera`` then
        gives the principal point, aspect ratio and skew only (None: square pixels, principal
        point at the origin); ``method`` must be "auto" and ``init``, ``robust`` unset. The
        result has ``focal``.

    Returns
    -------
    PnPResult
        ``R``, ``t`` (OpenCV's tvec; ``rotation.as_rotvec()`` is its rvec), ``pose`` (a
        :class:`~posekit.RigidTransform`), ``residuals``, ``rms``, ``converged``, ``iterations``,
        ``planar``, ``ambiguous``, ``candidates`` (every distinct pose found, ranked) and, for
        robust fits, ``weights``, ``inliers`` and ``sigma``. float32 inputs give float32 results
        (computed in float64).

    Raises
    ------
    DegenerateConfigurationError
        For a single problem (no batch dimensions) whose world points coincide or are collinear,
        or whose image points are collinear (a plane through the camera centre); and for fewer
        than 3 points. A batch marks such problems in ``valid``.
    ValueError, TypeError
        For bad shapes, a bad camera or option, non-finite coordinates in a single problem, and
        ``method="ippe"`` on a single non-planar problem.

    Examples
    --------
    >>> import numpy as np
    >>> from posekit.estimate import pnp
    >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
    >>> world = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1.0]])
    >>> cam = world + [-0.5, -0.5, 5.0]  # the true pose: R = I, t = (-0.5, -0.5, 5)
    >>> pixels = cam[:, :2] / cam[:, 2:] * 800 + [320, 240]
    >>> res = pnp(pixels, world, K)
    >>> res.t.round(9).tolist(), bool(res.converged), float(res.rms) < 1e-9
    ([-0.5, -0.5, 5.0], True, True)
    """
    opts = _options(method, refine, robust, loss, noise, max_rms, ambiguity, max_iterations, tol,
                    planar_tol)
    u, p, batch, dtype = _points(image_points, world_points)
    single = batch == ()
    if estimate_focal:  # the unknown focal length (posekit.estimate.pnp.focal_solve)
        return _focal_pnp(u, p, batch, dtype, camera, method, init, robust, refine, opts.bound,
                          opts.max_iterations, opts.tol, opts.planar_tol)
    cam, u = _intrinsics(camera, u, single)
    n, m = u.shape[0], u.shape[1]
    info = np.empty((n, 4), np.int64)
    fopt = opts.fopt64 if dtype == _F64 else opts.fopt32
    p, scale = _geometry.classify_scaled(u, p, cam, fopt[_RANK_TOL], opts.planar_tol, info)
    iopt = opts.iopt
    out = np.empty((n, 4 if m == 3 else 2, _ROW))
    res = np.empty((n, m))
    if single:
        status, _, flags, _ = info[0].tolist()
        _raise_for_status(status)
        if init is None and opts.lean and m >= 6 and not flags & _PLANAR:
            # The common call, with as little glue as _auto and _run_sqpnp would do for it.
            _sqpnp.solve(u, p, cam, fopt, iopt, out, res, info)
            if info[0, _FLAGS] & _GLOBAL:
                _sqpnp.solve_global(u, p, cam, fopt, iopt, out, res, info)
            return _single_result(_unscale(out, scale), res, info, opts.bound, dtype)
    if init is not None:
        if method not in ("auto", "haralick1", "haralick2"):
            raise ValueError(f"init: a start pose is used by method 'auto' (refinement) or "
                             f"'haralick1'/'haralick2', not by {method!r}")
        init_r, init_t = _init_arrays(init, batch, n)
        if scale is not None:
            init_t = init_t / scale[:, None]
        if method == "auto":
            ones = _ONE if init_r.shape[0] == 1 else np.ones(init_r.shape[0], np.int64)
            _given.solve(u, p, cam, init_r[:, None], init_t[:, None], ones, fopt, iopt, out, res,
                         info)
        else:
            _haralick.solve(int(method[-1]), u, p, cam, init_r, init_t, fopt, iopt, out, res, info)
    elif method in ("haralick1", "haralick2"):
        empty = np.empty((0, 3, 3))
        _haralick.solve(int(method[-1]), u, p, cam, empty, empty[:, 0], fopt, iopt, out, res, info)
    elif method == "ippe":
        _ippe.solve(u, p, cam, fopt, iopt, out, res, info)
        if single and info[0, _STATUS] == NOT_PLANAR:
            raise ValueError(f"world_points: method 'ippe' needs coplanar world points (within "
                             f"planar_tol={opts.planar_tol:g} of their spread); use 'auto' or "
                             f"'sqpnp'")
    elif method == "sqpnp":
        _run_sqpnp(u, p, cam, fopt, iopt, out, res, info, single)
    elif method == "p3p" or m == 3:
        _run_p3p(u, p, cam, fopt, iopt, out, res, info)
    else:
        _auto(u, p, cam, fopt, iopt, out, res, info, single)

    extra: dict[str, Any] = {}
    if single and opts.rho is None:
        return _single_result(_unscale(out, scale), res, info, opts.bound, dtype)
    valid = info[:, _STATUS] == OK
    if not valid.all():
        _invalidate(out, res, info, valid)
    converged = (info[:, _FLAGS] & _CONVERGED) != 0
    if opts.rho is not None:
        converged, extra = _m_estimate(opts.robust, opts.rho, u, p, cam, out, res, info, valid,
                                       opts.bound, opts.max_iterations, opts.tol)
    return _result(_unscale(out, scale), res, info, valid, converged, opts.bound, batch, dtype, extra)


def _unscale(out: FloatArray, scale: FloatArray | None) -> FloatArray:
    """The poses in ``out`` (n, k, ROW) of world points that ``classify_scaled`` scaled, with
    their translations scaled back (invalid rows hold NaN and stay so)."""
    if scale is not None:
        out[:, :, 9:12] *= scale[:, None, None]
    return out


class _Options(NamedTuple):
    """The validated options of a call, and the kernels' option vectors (never written)."""

    fopt64: FloatArray
    fopt32: FloatArray
    iopt: NDArray[np.int64]
    rho: Loss | None
    robust: int
    bound: float
    tol: float
    planar_tol: float
    max_iterations: int
    lean: bool  # method "auto", refined, not robust: the common call's short path in pnp


def _options(method: Any, refine: Any, robust: Any, loss: Any, noise: Any, max_rms: Any,
             ambiguity: Any, max_iterations: Any, tol: Any, planar_tol: Any) -> _Options:
    """The options, validated once for each distinct set of values. The key holds the types of
    the numbers too, so that ``refine=1`` or ``noise=True`` is not taken for ``True`` or 1.0."""
    key = (method, refine, type(refine), robust, loss, noise, type(noise), max_rms, type(max_rms),
           ambiguity, type(ambiguity), max_iterations, type(max_iterations), tol, type(tol),
           planar_tol, type(planar_tol))
    try:
        return _cached_options(key)
    except TypeError as error:
        if "unhashable" not in str(error):
            raise
        return _validate(method, refine, robust, loss, noise, max_rms, ambiguity, max_iterations,
                         tol, planar_tol)


@lru_cache(maxsize=64)
def _cached_options(key: tuple[Any, ...]) -> _Options:
    (method, refine, _, robust, loss, noise, _, max_rms, _, ambiguity, _, max_iterations, _, tol, _,
     planar_tol, _) = key
    return _validate(method, refine, robust, loss, noise, max_rms, ambiguity, max_iterations, tol,
                     planar_tol)


def _validate(method: Any, refine: Any, robust: Any, loss: Any, noise: Any, max_rms: Any,
              ambiguity: Any, max_iterations: Any, tol: Any, planar_tol: Any) -> _Options:
    if not (isinstance(method, str) and method in METHODS):
        raise ValueError(f"method: expected one of {', '.join(map(repr, METHODS))}, got {method!r}")
    mode = _refine_mode(refine)
    if robust is not None and not (isinstance(robust, str) and robust in ROBUST):
        raise ValueError(f"robust: expected None, 'modified_residuals' or 'modified_weights', got "
                         f"{robust!r}")
    rho = get_loss(loss) if robust is not None else None
    sigma = _positive(noise, "noise")
    bound = 3.0 * sigma if max_rms is None else _positive(max_rms, "max_rms")
    kappa = _positive(ambiguity, "ambiguity", allow_zero=True)
    if not (isinstance(max_iterations, int | np.integer) and not isinstance(max_iterations, bool)
            and max_iterations >= 1):
        raise ValueError(f"max_iterations: expected an integer >= 1, got {max_iterations!r}")
    ftol = _positive(tol, "tol", allow_zero=True)
    ptol = _positive(planar_tol, "planar_tol", allow_zero=True)
    it = int(max_iterations)

    def fopt(dtype: Any) -> FloatArray:
        return np.array([bound, ftol, kappa * sigma * sigma, rank_tolerance(np.dtype(dtype)), ptol])

    return _Options(fopt(np.float64), fopt(np.float32), np.array([mode, it, 20 * it, 0], np.int64),
                    rho, ROBUST.get(robust, 0) if robust is not None else 0, bound, ftol, ptol, it,
                    method == "auto" and mode != 0 and rho is None)


def _auto(u: FloatArray, p: FloatArray, cam: FloatArray, fopt: FloatArray, iopt: Any,
          out: FloatArray, res: FloatArray, info: Any, single: bool) -> None:
    """IPPE for the planar problems, SQPnP for the others; SQPnP's global search where IPPE
    found no pose with every point in front of the camera (a nearly edge-on target)."""
    if single:
        if not info[0, _FLAGS] & _PLANAR:
            _run_sqpnp(u, p, cam, fopt, iopt, out, res, info, single)
            return
        _ippe.solve(u, p, cam, fopt, iopt, out, res, info)
        if info[0, _STATUS] == NO_SOLUTION:
            info[0, _STATUS] = OK
            info[0, _FLAGS] |= _GLOBAL
            _sqpnp.solve_global(u, p, cam, fopt, iopt, out, res, info)
        return
    planar = (info[:, _FLAGS] & _PLANAR) != 0
    if planar.all():
        _ippe.solve(u, p, cam, fopt, iopt, out, res, info)
    elif not planar.any():
        _run_sqpnp(u, p, cam, fopt, iopt, out, res, info, single)
    else:
        split = iopt.copy()
        split[3] = 1  # each kernel leaves the other's problems alone
        _run_sqpnp(u, p, cam, fopt, split, out, res, info, single)
        _ippe.solve(u, p, cam, fopt, split, out, res, info)
    retry = planar & (info[:, _STATUS] == NO_SOLUTION)
    if retry.any():
        info[retry, _STATUS] = OK
        info[retry, _FLAGS] |= _GLOBAL
        _sqpnp.solve_global(u, p, cam, fopt, iopt, out, res, info)


def _invalidate(out: FloatArray, res: FloatArray, info: Any, valid: Any) -> None:
    """R = I, t = 0, NaN errors and no candidate for the problems that are not valid."""
    bad = ~valid
    out[bad] = _empty_rows(out.shape[1])
    res[bad] = np.nan
    info[bad, _FLAGS] &= _PLANAR
    info[bad, _COUNT] = 0


def _focal_pnp(u: FloatArray, p: FloatArray, batch: tuple[int, ...], dtype: np.dtype[Any],
               camera: Any, method: str, init: Any, robust: Any, refine: Any, bound: float,
               max_iterations: int, ftol: float, ptol: float) -> PnPResult:
    """Route ``estimate_focal=True`` to posekit.estimate.pnp.focal_solve, refusing the options it
    does not take."""
    from posekit.estimate.pnp.focal_solve import pnp_focal

    for name, value, default in (("method", method, "auto"), ("init", init, None),
                                 ("robust", robust, None), ("refine", refine, True)):
        if not (value is default or (isinstance(value, str) and value == default)):
            raise ValueError(f"{name}: estimate_focal=True takes only the default {default!r}, got "
                             f"{value!r}")
    if u.shape[1] < 4:
        raise DegenerateConfigurationError(
            f"image_points, world_points: degenerate configuration: {u.shape[1]} points; the pose "
            f"with the focal length needs at least 4")
    return pnp_focal(u, p, batch, dtype, camera, bound, max_iterations, ftol,
                     rank_tolerance(dtype), ptol)


def _run_sqpnp(u: FloatArray, p: FloatArray, cam: FloatArray, fopt: FloatArray, iopt: Any,
               out: FloatArray, res: FloatArray, info: Any, single: bool) -> None:
    """SQPnP's one-start kernel, then its global search where that did not apply (always for
    n <= 5 points, whose Omega has a null space of dimension >= 2, and without refinement, where
    the regional minimum itself is the answer)."""
    if u.shape[1] >= 6 and iopt[0] != 0:
        _sqpnp.solve(u, p, cam, fopt, iopt, out, res, info)
    else:
        mine = info[:, _STATUS] == OK
        if iopt[3]:
            mine &= (info[:, _FLAGS] & _PLANAR) == 0
        info[mine, _FLAGS] |= _GLOBAL
    if (info[0, _FLAGS] & _GLOBAL) if single else ((info[:, _FLAGS] & _GLOBAL) != 0).any():
        _sqpnp.solve_global(u, p, cam, fopt, iopt, out, res, info)


def _run_p3p(u: FloatArray, p: FloatArray, cam: FloatArray, fopt: FloatArray, iopt: Any,
             out: FloatArray, res: FloatArray, info: Any) -> None:
    """P3P's roots for the first three points (posekit.estimate.p3p, Persson & Nordberg 2018),
    each refined on all the points and ranked by their rms: with more than three points the
    others choose among the roots (the fourth point of OpenCV's P3P)."""
    n = u.shape[0]
    y = (u[:, :3, 1] - cam[3]) / cam[1]
    x = (u[:, :3, 0] - cam[2] - cam[4] * y) / cam[0]
    rays = np.stack([x, y, np.ones_like(x)], axis=-1)
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    # A batch of problems, so that P3P marks a bad one invalid rather than raising.
    roots = p3p(rays, np.broadcast_to(p[:, :3], (n, 3, 3)))
    counts = np.ascontiguousarray(roots.valid.sum(axis=-1))
    _given.solve(u, p, cam, np.ascontiguousarray(roots.R), np.ascontiguousarray(roots.t), counts,
                 fopt, iopt, out, res, info)


def _refine_mode(refine: Any) -> int:
    if refine is True:
        return _REFINE["lm"]
    if refine is False:
        return 0
    if isinstance(refine, str) and refine in _REFINE:
        return _REFINE[refine]
    raise ValueError(f"refine: expected True, False, 'lm' or 'gn', got {refine!r}")


def _positive(value: Any, name: str, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    v = float(value)
    if not (math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)):
        want = "a finite number >= 0" if allow_zero else "a positive finite number"
        raise ValueError(f"{name}: expected {want}, got {v!r}")
    return v


def _points(image_points: Any, world_points: Any) -> tuple[FloatArray, FloatArray,
                                                            tuple[int, ...], np.dtype[Any]]:
    """Flat C-contiguous float64 u (n, N, 2), p (1 or n, N, 3), the batch and the result dtype."""
    if (type(image_points) is np.ndarray and type(world_points) is np.ndarray
            and image_points.ndim == 2 and world_points.ndim == 2
            and image_points.dtype == _F64 and world_points.dtype == _F64):
        # One problem in float64, the common call: no copy, no broadcasting.
        m = image_points.shape[0]
        if (image_points.shape[1] == 2 and world_points.shape == (m, 3) and m >= 3
                and image_points.flags.c_contiguous and world_points.flags.c_contiguous):
            return image_points[None], world_points[None], (), _F64
    ua = as_float(image_points, "image_points")
    pa = as_float(world_points, "world_points")
    if ua.ndim < 2 or ua.shape[-1] != 2:
        raise ValueError(f"image_points: expected pixels of shape (..., N, 2), got "
                         f"{shape_text(ua.shape)}")
    if pa.ndim < 2 or pa.shape[-1] != 3:
        raise ValueError(f"world_points: expected points of shape (..., N, 3), got "
                         f"{shape_text(pa.shape)}")
    m = ua.shape[-2]
    if pa.shape[-2] != m:
        raise ValueError(f"world_points: expected as many points as image_points (N = {m}), got "
                         f"shape {shape_text(pa.shape)}")
    if m < 3:
        raise DegenerateConfigurationError(
            f"image_points, world_points: degenerate configuration: {m} point"
            f"{'' if m == 1 else 's'}; a camera pose needs at least 3 (4 or more for a unique one)")
    dtype = result_dtype(ua, pa)
    ub, pb = ua.shape[:-2], pa.shape[:-2]
    batch = ub if ub == pb or pb == () else broadcast([ub, pb], ["image_points", "world_points"])
    n = math.prod(batch)
    if ub != batch:
        ua = np.broadcast_to(ua, (*batch, m, 2))
    u = np.ascontiguousarray(ua, dtype=np.float64).reshape(n, m, 2)
    if pb == ():
        p = np.ascontiguousarray(pa, dtype=np.float64).reshape(1, m, 3)
    else:
        if pb != batch:
            pa = np.broadcast_to(pa, (*batch, m, 3))
        p = np.ascontiguousarray(pa, dtype=np.float64).reshape(n, m, 3)
    return u, p, batch, dtype


def _intrinsics(camera: Any, u: FloatArray, single: bool) -> tuple[FloatArray, FloatArray]:
    """(fx, fy, cx, cy, skew) of the camera, and the pixels undistorted through its lens (NaN
    where the lens model has no preimage; a single problem raises there)."""
    vector, cam = _camera(camera)
    if cam.distortion is not None:
        ideal, ok = cam.undistort(u, return_valid=True)
        if single and not ok.all():
            k = int(np.flatnonzero(~ok.ravel())[0])
            raise ValueError(f"image_points: pixel {k} {tuple(u.reshape(-1, 2)[k].tolist())} lies "
                             f"outside the region where the camera's lens distortion is one-to-one, "
                             f"so it cannot be undistorted")
        u = np.where(ok[..., None], ideal, np.nan)
    return vector, u


_CAMERAS: dict[Any, tuple[FloatArray, PinholeCamera]] = {}


def _camera(camera: Any) -> tuple[FloatArray, PinholeCamera]:
    """The camera through :func:`posekit.camera.as_camera` and its intrinsics vector, remembered
    for the last few K matrices and cameras: a control loop passes the same K at every call, and
    checking it again would cost more than the pose."""
    key: Any = None
    if isinstance(camera, PinholeCamera):
        key = camera
    elif isinstance(camera, np.ndarray) and camera.dtype == _F64 and camera.shape == (3, 3):
        key = camera.tobytes()
    elif (isinstance(camera, tuple) and len(camera) == 2 and isinstance(camera[0], np.ndarray)
          and isinstance(camera[1], np.ndarray)):
        key = (camera[0].dtype.str, camera[0].shape, camera[0].tobytes(), camera[1].dtype.str,
               camera[1].shape, camera[1].tobytes())
    if key is not None:
        hit = _CAMERAS.get(key)
        if hit is not None:
            return hit
    cam = as_camera(camera)
    entry = (np.array([cam.fx, cam.fy, cam.cx, cam.cy, cam.skew]), cam)
    if key is not None:
        if len(_CAMERAS) >= 16:
            _CAMERAS.clear()
        _CAMERAS[key] = entry
    return entry


def _init_arrays(init: Any, batch: tuple[int, ...], n: int) -> tuple[FloatArray, FloatArray]:
    """Start rotations (1 or n, 3, 3) and translations of ``init`` for the batch."""
    pose = as_pose(init)
    m = pose.as_matrix().astype(np.float64)
    if pose.shape not in ((), batch):
        broadcast([pose.shape, batch], ["init", "the problems"])
        m = np.broadcast_to(m, (*batch, 4, 4))
    f = np.ascontiguousarray(m).reshape(-1, 4, 4)
    return np.ascontiguousarray(f[:, :3, :3]), np.ascontiguousarray(f[:, :3, 3])


def _empty_rows(k: int) -> FloatArray:
    rows = np.zeros((k, _ROW))
    rows[:, [0, 4, 8]] = 1.0
    rows[:, 12] = np.nan
    return rows


def _raise_for_status(code: int) -> None:
    if code in _MESSAGES:
        kind, message = _MESSAGES[code]
        raise kind(message)


def _m_estimate(mode: int, rho: Loss, u: FloatArray, p: FloatArray, cam: FloatArray,
                out: FloatArray, res: FloatArray, info: Any, valid: Any, bound: float,
                max_iterations: int, tol: float) -> tuple[Any, dict[str, Any]]:
    """Thesis 4.3.2 from the least-squares poses in out[:, 0]; rewrites out[:, 0] and res."""
    n = out.shape[0]
    r = np.ascontiguousarray(out[:, 0, :9]).reshape(n, 3, 3)
    t = np.ascontiguousarray(out[:, 0, 9:12])
    w, s, inliers, iterations, stepped = _robust.m_estimate(mode, rho, u, p, cam, r, t, res, valid,
                                                            max_iterations, tol)
    wsum = w.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        rms = np.sqrt((w * res * res).sum(axis=1) / wsum)
    depth = np.einsum("nj,nkj->nk", r[:, 2], np.broadcast_to(p, (n, *p.shape[1:])))
    front = (depth + t[:, 2, None] > 0.0).all(axis=1)
    out[:, 0, :9] = r.reshape(n, 9)
    out[:, 0, 9:12] = t
    out[:, 0, 12] = rms
    info[:, _ITERATIONS] = iterations
    keep = valid & np.isfinite(rms)
    converged = keep & stepped & front & (rms <= bound) & ((w > 0).sum(axis=1) >= 4)
    extra = {"weights": w, "inliers": inliers & keep[:, None], "sigma": s}
    return converged, extra


def _single_result(out: FloatArray, res: FloatArray, info: Any, bound: float,
                   dtype: np.dtype[Any]) -> PnPResult:
    """The result of one problem (out (1, k, ROW), res (1, N), info (1, 4)), with Python scalars
    for the flags and numpy integers read straight from info: the common call, kept cheap."""
    status, _, flags, _ = info[0].tolist()
    if status != OK:
        out[0] = _empty_rows(out.shape[1])
        res[0] = np.nan
        flags &= _PLANAR
        info[0, _COUNT] = 0
    if dtype != _F64:
        out = out.astype(dtype)
        res = res.astype(dtype)
    return PnPResult._build(
        R=out[0, 0, :9].reshape(3, 3), t=out[0, 0, 9:12], valid=_BOOL[status == OK],
        residuals=res[0], rms=out[0, 0, 12], converged=_BOOL[flags & _CONVERGED != 0],
        max_rms=bound, iterations=info[0, _ITERATIONS], planar=_BOOL[flags & _PLANAR != 0],
        ambiguous=_BOOL[flags & _AMBIGUOUS != 0], _packed=out[0], _count=info[0, _COUNT])


def _result(out: FloatArray, res: FloatArray, info: Any, valid: Any, converged: Any,
            bound: float, batch: tuple[int, ...], dtype: np.dtype[Any],
            extra: dict[str, Any]) -> PnPResult:
    k = out.shape[1]
    m = res.shape[1]
    if dtype != np.float64:
        out = out.astype(dtype)
        res = res.astype(dtype)
        extra = {key: v.astype(dtype) if v.dtype.kind == "f" else v for key, v in extra.items()}
    flags = info[:, _FLAGS]
    if batch == ():
        best = out[0, 0]
        return PnPResult._build(
            R=best[:9].reshape(3, 3), t=best[9:12], valid=valid[0], residuals=res[0],
            rms=best[12], converged=converged[0], max_rms=bound,
            iterations=info[0, _ITERATIONS], planar=(flags[0] & _PLANAR) != 0,
            ambiguous=(flags[0] & _AMBIGUOUS) != 0, _packed=out[0], _count=info[0, _COUNT],
            **{key: v[0] for key, v in extra.items()})
    packed = out.reshape((*batch, k, _ROW))
    return PnPResult._build(
        R=packed[..., 0, :9].reshape((*batch, 3, 3)), t=packed[..., 0, 9:12],
        valid=valid.reshape(batch), residuals=res.reshape((*batch, m)), rms=packed[..., 0, 12],
        converged=converged.reshape(batch), max_rms=bound,
        iterations=info[:, _ITERATIONS].reshape(batch),
        planar=((flags & _PLANAR) != 0).reshape(batch),
        ambiguous=((flags & _AMBIGUOUS) != 0).reshape(batch), _packed=packed,
        _count=info[:, _COUNT].reshape(batch),
        **{key: v.reshape((*batch, *v.shape[1:])) for key, v in extra.items()})
