"""PnP with an unknown focal length: the camera model it assumes, and ``pnp(..., estimate_focal=True)``.

The thesis' chapter 4 asks for the focal length f together with the pose. The camera is then
K = [[f, s f, cx], [0, a f, cy], [0, 0, 1]]: the principal point (cx, cy), the aspect ratio
a = fy / fx and the skew ratio s = K01 / fx are known (from the ``camera`` argument, whose own
focal length is ignored; square pixels and the principal point at the origin without one), and
f = fx is estimated. Lens distortion cannot be undone before f is known, so a camera with
distortion is refused. The pixels become "square-pixel" coordinates q = (u - cx - s (v - cy) / a,
(v - cy) / a), in which a camera point X images at q = f pi(X)
(:mod:`posekit.estimate.pnp.focal`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit._core.errors import DegenerateConfigurationError
from posekit._core.lazy import LazyModule
from posekit._core.status import NO_SOLUTION, OK
from posekit._core.validate import FloatArray
from posekit.camera import as_camera
from posekit.estimate.pnp.result import PnPResult

_kernels = LazyModule("posekit.estimate.pnp.focal_kernels")

_STATUS, _ITERATIONS, _FLAGS, _COUNT = 0, 1, 2, 3  # posekit.estimate.pnp.geometry's columns
_CONVERGED, _PLANAR = 1, 2
_ROW = 14  # posekit.estimate.pnp.focal_kernels.ROW
COPLANAR = 1e-8
"""World points within COPLANAR times their spread of one plane are degenerate for P4Pf."""
PLANAR_MESSAGE = ("world_points: degenerate configuration for estimate_focal=True: the world "
                  "points are coplanar, and the four-point focal-length solver needs points off "
                  "one plane")


@dataclass(frozen=True)
class FocalCamera:
    """The known part of a camera whose focal length is unknown: principal point (cx, cy),
    aspect ratio fy / fx and skew ratio K01 / fx."""

    cx: float = 0.0
    cy: float = 0.0
    aspect: float = 1.0
    skew: float = 0.0

    def square_pixels(self, u: FloatArray) -> FloatArray:
        """q (..., 2) of the pixels u (..., 2): f pi(X) for the camera point X."""
        y = (u[..., 1] - self.cy) / self.aspect
        return np.stack([u[..., 0] - self.cx - self.skew * y, y], axis=-1)


def focal_camera(camera: Any) -> FocalCamera:
    """The :class:`FocalCamera` of a ``camera`` argument (None: square pixels, principal point at
    the origin)."""
    if camera is None:
        return FocalCamera()
    cam = as_camera(camera)
    if cam.distortion is not None:
        raise ValueError("camera: expected no lens distortion with estimate_focal=True (the "
                         "distortion acts on normalised coordinates, which need the unknown focal "
                         f"length), got distortion {cam.distortion}")
    return FocalCamera(cam.cx, cam.cy, cam.fy / cam.fx, cam.skew / cam.fx)


def pnp_focal(u: FloatArray, p: FloatArray, batch: tuple[int, ...], dtype: np.dtype[Any],
              camera: Any, bound: float, max_iterations: int, tol: float,
              rank_tol: float, planar_tol: float) -> PnPResult:
    """``pnp(..., estimate_focal=True)`` on the validated flat problems u (n, N, 2), p (1 or n,
    N, 3): the result with ``focal`` (the focal length fx in pixels)."""
    from posekit.estimate.pnp.solve import _raise_for_status

    geometry = LazyModule("posekit.estimate.pnp.geometry")
    fc = focal_camera(camera)
    q = np.ascontiguousarray(fc.square_pixels(u))
    n, m = u.shape[0], u.shape[1]
    single = batch == ()
    unit = np.array([1.0, 1.0, 0.0, 0.0, 0.0])  # q is already in square pixels
    info = np.empty((n, 4), np.int64)
    p, scale = geometry.classify_scaled(q, p, unit, rank_tol, planar_tol, info)
    planar = (info[:, _FLAGS] & _PLANAR) != 0
    if single:
        _raise_for_status(int(info[0, _STATUS]))
    # Coplanar world points (to COPLANAR of their spread) are degenerate for P4Pf; nearly
    # coplanar ones are not, whatever ``planar_tol`` says (which only sets ``planar``).
    flat = np.empty((n, 4), np.int64)
    geometry.classify(q, p, unit, rank_tol, COPLANAR, flat)
    coplanar = (flat[:, _FLAGS] & _PLANAR) != 0
    if single and coplanar[0]:
        raise DegenerateConfigurationError(PLANAR_MESSAGE)
    info[coplanar & (info[:, _STATUS] == OK), _STATUS] = NO_SOLUTION
    out = np.zeros((n, _ROW))
    out[:, [0, 4, 8]] = 1.0
    out[:, 12:] = np.nan
    res = np.full((n, m), np.nan)
    _kernels.solve(q, p, fc.skew, fc.aspect, bound, int(max_iterations), tol, out, res, info)
    if scale is not None:
        out[:, 9:12] *= scale[:, None]
    valid = info[:, _STATUS] == OK
    if single and not valid[0]:
        raise DegenerateConfigurationError(
            "image_points, world_points: no camera with a positive focal length puts the points "
            "in front of it")
    bad = ~valid
    out[bad, :12] = np.eye(3).ravel().tolist() + [0.0, 0.0, 0.0]
    out[bad, 12:] = np.nan
    converged = valid & ((info[:, _FLAGS] & _CONVERGED) != 0)
    if dtype != np.float64:
        out = out.astype(dtype)
        res = res.astype(dtype)
    packed = out[:, None, :13]
    shape = batch
    take = (lambda a: a[0]) if single else (lambda a: a.reshape((*shape, *a.shape[1:])))
    return PnPResult._build(
        R=take(out[:, :9].reshape(n, 3, 3)), t=take(out[:, 9:12]), valid=take(valid),
        residuals=take(res), rms=take(out[:, 12]), converged=take(converged), max_rms=bound,
        iterations=take(info[:, _ITERATIONS]), planar=take(planar),
        ambiguous=take(np.zeros(n, bool)), _packed=take(packed), _count=take(info[:, _COUNT]),
        focal=take(out[:, 13]))

