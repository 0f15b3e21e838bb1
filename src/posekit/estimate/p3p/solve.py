"""The three-point pose problem (P3P, thesis 4.4): every camera pose that sees three known world
points along three given rays."""

from __future__ import annotations

import importlib
import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from posekit._core.errors import DegenerateConfigurationError
from posekit._core.lazy import LazyModule
from posekit._core.status import COINCIDENT, COLLINEAR, NONFINITE, OK, PARALLEL_BEARINGS, ZERO_BEARING
from posekit._core.validate import FloatArray, as_float, broadcast, result_dtype, shape_text
from posekit.camera import as_camera
from posekit.estimate.p3p.result import P3PResult

_entry = LazyModule("posekit.estimate.p3p.methods")
_ordering = LazyModule("posekit.estimate.p3p.ordering")

# Method name -> Gauss-Newton refinement by default (the entry point of the same name is in
# posekit.estimate.p3p.methods).
METHODS: dict[str, bool] = {"lambda_twist": True, "ding": True, "grunert": True,
                            "finsterwalder": True, "merritt": True, "fischler_bolles": True,
                            "linnainmaa": True, "grafarend": True}
# Ordering name -> its code. "given" keeps the input's vertex order; the orderings that choose
# a permutation per problem plug in here and return the permutation index of each problem.
ORDERINGS: dict[str, int] = {"given": 0, "best": 1, "sensitivity": 2}

_WIDTH = 16


def p3p(
    bearings: ArrayLike,
    points: ArrayLike,
    *,
    method: str = "lambda_twist",
    ordering: str = "given",
    camera: Any = None,
    refine: bool | None = None,
) -> P3PResult:
    """Every camera pose x_cam = R X + t that puts three world points on three rays.

    Parameters
    ----------
    bearings : array_like, shape (..., 3, 3)
        Direction of the ray to each point in the camera frame, one per row (unit vectors;
        others are normalised). With ``camera``: pixels, shape (..., 3, 2).
    points : array_like, shape (..., 3, 3)
        The world points, one per row. The batch shapes of both arguments broadcast.
    method : str
        "lambda_twist" (Persson & Nordberg 2018) or "ding" (Ding et al. 2023); or one of the
        classical solutions reviewed by Haralick et al. 1994: "grunert", "finsterwalder",
        "merritt", "fischler_bolles", "linnainmaa", "grafarend". Pass ``refine=False`` to see a
        method's own accuracy, as ``posekit study p3p`` does.
    ordering : str
        "given": the vertices in the order given; "best": of the six vertex orders, the one
        whose solutions satisfy the equations best; "sensitivity": the one of least normalised
        root sensitivity S_wn (Haralick et al. 1994, appendix II). See
        :mod:`posekit.estimate.p3p.ordering`.
    camera : PinholeCamera, 3x3 K or (K, distCoeffs), optional
        Turns pixels into bearings (``posekit.camera.as_camera(camera).bearings``, which
        undoes OpenCV's lens distortion).
    refine : bool, optional
        Gauss-Newton refinement of the distances on the three law-of-cosines equations; None
        means the default, on for every method (the classical solutions lose up to several
        digits to their eliminations, which one or two Newton steps restore).

    Returns
    -------
    P3PResult
        ``R (..., 4, 3, 3)``, ``t (..., 4, 3)``, ``valid (..., 4)`` (solutions first),
        ``distances (..., 4, 3)``, ``sensitivity (..., 4)``, ``status (...)``, ``pose`` and
        ``best()``. Every
        solution has its three points in front of the camera (positive distances along the
        rays). float32 inputs give float32 results computed in float32.

    Raises
    ------
    DegenerateConfigurationError
        For a single problem (no batch dimensions) with two coincident world points, three
        collinear ones, or two parallel bearings. A batch marks such problems invalid.
    ValueError
        For bad shapes, names, NaN or infinite values and zero bearings in a single problem
        (a batch marks those problems invalid).

    Examples
    --------
    >>> import numpy as np
    >>> from posekit.estimate import p3p
    >>> X = np.array([[0.0, 0, 5], [1, 0, 6], [0, 1, 5]])
    >>> res = p3p(X / np.linalg.norm(X, axis=1, keepdims=True), X)
    >>> int(res.count)
    2
    >>> [bool(np.allclose(r, np.eye(3)) and np.allclose(t, 0)) for r, t in zip(res.R[:2], res.t[:2])]
    [False, True]
    """
    refined = METHODS.get(method)
    if refined is None:
        names = ", ".join(repr(m) for m in sorted(METHODS))
        raise ValueError(f"method: expected one of {names}, got {method!r}")
    if ordering not in ORDERINGS:
        names = ", ".join(repr(m) for m in ORDERINGS)
        raise ValueError(f"ordering: expected one of {names}, got {ordering!r}")
    if refine is not None:
        if not isinstance(refine, _FLAGS):
            raise TypeError(f"refine: expected True, False or None, got {type(refine).__name__}")
        refined = bool(refine)
    # One test of shape[-2:] per argument: with fewer than two axes it is shorter than its target.
    b = as_float(bearings, "bearings")
    if camera is not None:
        if b.shape[-2:] != (3, 2):
            raise ValueError(f"bearings: expected pixels of shape (..., 3, 2) with a camera, got "
                             f"{shape_text(b.shape)}")
        b = as_camera(camera).bearings(b)
    elif b.shape[-2:] != (3, 3):
        raise ValueError(f"bearings: expected shape (..., 3, 3), got {shape_text(b.shape)}")
    x = as_float(points, "points")
    if x.shape[-2:] != (3, 3):
        raise ValueError(f"points: expected shape (..., 3, 3), got {shape_text(x.shape)}")
    dtype = result_dtype(b, x)
    bb, xb = b.shape[:-2], x.shape[:-2]
    batch = bb if bb == xb else broadcast([bb, xb], ["bearings", "points"])
    jf, pf = _stack(b, batch, dtype), _stack(x, batch, dtype)
    n = math.prod(batch)
    out = np.empty((n, 4, _WIDTH), dtype)
    info = np.empty((n, 2), _INT)
    perm = _GIVEN
    if ordering != "given":  # posekit.estimate.p3p.ordering: the vertex order per problem
        perm = np.empty(n, np.int64)
        kernel = importlib.import_module(f"posekit.estimate.p3p.{method}").distances
        _ordering.choose(dtype.name)(kernel, ORDERINGS[ordering], jf, pf, perm)
    getattr(_entry, method)(jf, pf, perm, refined, out, info)
    if batch or info[0, 0] != OK:
        _rescue_extreme(method, refined, jf, pf, perm, out, info)
    if not batch:
        status = info[0, 0]
        if status != OK:
            _raise_for_status(int(status), b, x)
        return P3PResult._from_packed(out[0], _MASKS[info[0, 1]], status)
    return P3PResult._from_packed(out.reshape((*batch, 4, _WIDTH)),
                                  (_COLUMNS < info[:, 1:2]).reshape((*batch, 4)),
                                  info[:, 0].reshape(batch))


def _rows(a: Any, rows: Any) -> Any:
    """The given rows of a per-problem stack, or of a stack shared by every problem (one row)."""
    return np.ascontiguousarray(a[rows] if a.shape[0] > 1 else np.broadcast_to(a, (rows.size, *a.shape[1:])))


def _rescue_extreme(method: str, refined: bool, jf: FloatArray, pf: FloatArray, perm: Any,
                    out: FloatArray, info: Any) -> None:
    """Scale invariance: the problems found degenerate or non-finite only because the squared
    distances of their world points over- or underflow (largest |coordinate| beyond
    2^(maxexp / 16): 2^64 in float64) solved again with the points scaled by a power of two
    (exactly), their translations and distances scaled back."""
    status = info[:, 0]
    suspect = np.flatnonzero((status == COINCIDENT) | (status == COLLINEAR) | (status == NONFINITE))
    if suspect.size == 0:
        return
    x = _rows(pf, suspect)
    big = np.abs(x).max(axis=(1, 2))
    exponent = np.frexp(big)[1]
    keep = np.isfinite(big) & (np.abs(exponent) > np.finfo(pf.dtype).maxexp // 16)
    if not keep.any():
        return
    rows, exponent = suspect[keep], exponent[keep]
    scaled = np.ldexp(x[keep], -exponent[:, None, None]).astype(pf.dtype)
    sub_out = np.empty((rows.size, *out.shape[1:]), out.dtype)
    sub_info = np.empty((rows.size, 2), _INT)
    sub_perm = perm if perm.shape[0] == 1 else np.ascontiguousarray(perm[rows])
    getattr(_entry, method)(_rows(jf, rows), scaled, sub_perm, refined, sub_out, sub_info)
    sub_out[..., 9:15] *= np.ldexp(1.0, exponent).astype(out.dtype)[:, None, None]
    # A solution whose distances fall below the normal numbers (subnormal points) is not kept.
    found = _COLUMNS < sub_info[:, 1:2]
    distances = np.abs(sub_out[..., 12:15])
    lost = (found & ~(distances >= np.finfo(out.dtype).tiny).all(axis=-1)).any(axis=1)
    out[rows[~lost]] = sub_out[~lost]
    info[rows[~lost]] = sub_info[~lost]


_GIVEN = np.zeros(1, np.int64)
_FLAGS = (bool, np.bool_)  # a tuple made once (``bool | np.bool_`` builds a union every call)
_INT = np.dtype(np.int64)  # a dtype object: np.empty converts a type on every call
_COLUMNS = np.arange(4)
_MASKS = tuple(np.arange(4) < k for k in range(5))
for _m in _MASKS:
    _m.flags.writeable = False


def _stack(a: FloatArray, batch: tuple[int, ...], dtype: np.dtype[Any]) -> FloatArray:
    """``a`` as a C-contiguous (n or 1, 3, 3) stack of the given dtype."""
    if a.ndim == 2 and a.dtype == dtype and a.flags.c_contiguous:
        return a[None]
    if a.shape[:-2] not in ((), batch):
        a = np.broadcast_to(a, (*batch, 3, 3))
    if a.dtype != dtype or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=dtype)
    return a.reshape(-1, 3, 3)


def _raise_for_status(code: int, b: FloatArray, x: FloatArray) -> None:
    """The error of a single problem whose kernel returned ``code`` (not OK)."""
    if code == NONFINITE:
        name = "bearings" if not np.isfinite(b).all() else "points"
        raise ValueError(f"{name}: expected finite values, got NaN or infinity")
    if code == ZERO_BEARING:
        raise ValueError("bearings: expected non-zero direction vectors, got a zero row")
    messages = {
        COINCIDENT: "points: two of the three world points coincide, so P3P has infinitely "
        "many solutions; it needs three distinct points",
        COLLINEAR: "points: the three world points are collinear, so the rotation about their "
        "line is undetermined; P3P needs a proper triangle",
        PARALLEL_BEARINGS: "bearings: two bearings are parallel (the same ray, or opposite "
        "rays), so they do not fix their points; P3P needs three distinct rays",
    }
    raise DegenerateConfigurationError(f"degenerate configuration: {messages[code]}")
