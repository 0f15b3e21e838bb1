"""The result of :func:`posekit.estimate.pnp`: the pose, its reprojection errors, its verdict.

A PnP problem can have several poses that explain the image: a planar target has two (the
two-fold ambiguity: the plane tilted one way or the other, Schweighofer & Pinz 2006), three
points up to four. The solver keeps them, refined and ranked by their reprojection error, in
``candidates``; the result's own pose is the best of them, and ``ambiguous`` says where the
runner-up fits almost as well, so that the choice between the two is never made silently.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from posekit._core.validate import BoolArray, FloatArray
from posekit.estimate.results import MultiPoseResult, PoseResult


@dataclass(frozen=True)
class PnPCandidates(MultiPoseResult):
    """The k ranked candidate poses of each PnP problem (``R (..., k, 3, 3)``, ``t (..., k, 3)``).

    Attributes
    ----------
    rms : ndarray, shape (..., k)
        Reprojection rms of each candidate in pixels, increasing; NaN for an empty slot.

    Notes
    -----
    Slot 0 is the result's pose. k = 2 for n >= 4 points (the planar two-fold ambiguity, or
    SQPnP's second regional minimum) and 4 for n = 3 (P3P's roots). An empty slot has
    ``valid`` False, R = I, t = 0.
    """

    rms: FloatArray | None = None


@dataclass(frozen=True)
class PnPResult(PoseResult):
    """Camera poses x_cam = R X_world + t of :func:`posekit.estimate.pnp`.

    Attributes
    ----------
    R, t, valid : ndarray
        The best pose of each problem (``R (..., 3, 3)``, ``t (..., 3)``); ``valid`` (...) is False
        where the geometry is degenerate or no pose puts every point in front of the camera
        (R = I, t = 0, NaN residuals there).
    residuals : ndarray, shape (..., N)
        Pixel distance between each observed (undistorted) point and the projection of its world
        point.
    rms : ndarray, shape (...)
        sqrt(sum w_n r_n^2 / sum w_n) in pixels (w_n = 1 unless ``robust``).
    converged : ndarray of bool, shape (...)
        True only where the iteration converged, every point is in front of the camera and
        ``rms <= max_rms``: a pose that does not explain the image is never a success.
    max_rms : float
        The bound ``converged`` used (pixels).
    iterations : ndarray of int, shape (...)
        Iterations of the start method (Haralick's depth iterations; 0 for the closed forms)
        plus refinement steps (the most any candidate took), or robust re-weightings.
    planar : ndarray of bool, shape (...)
        Whether the world points were found coplanar (within ``planar_tol``).
    ambiguous : ndarray of bool, shape (...)
        True where the second candidate's sum of squared pixel errors exceeds the best one's by
        at most ``ambiguity * noise**2``: the image does not tell the two poses apart.
    candidates : PnPCandidates
        Every distinct pose found, refined and ranked by rms (built on first access).
    weights : ndarray, shape (..., N), or None
        Robust fits only: the final weights w_n = loss.weight(r_n / S) in [0, 1].
    inliers : ndarray of bool, shape (..., N), or None
        Robust fits only: the points the loss keeps (|r_n| <= c S for a redescending loss).
    sigma : ndarray, shape (...), or None
        Robust fits only: the scale S = median |r_n| / 0.6745 of the last re-weighting (pixels).
    focal : ndarray, shape (...), or None
        ``estimate_focal=True`` only: the focal length fx in pixels (fy = fx times the camera's
        aspect ratio), NaN where ``valid`` is False.
    """

    residuals: FloatArray | None = None
    rms: FloatArray | None = None
    converged: BoolArray | None = None
    max_rms: float = 0.0
    iterations: NDArray[np.int64] | None = None
    planar: BoolArray | None = None
    ambiguous: BoolArray | None = None
    weights: FloatArray | None = None
    inliers: BoolArray | None = None
    sigma: FloatArray | None = None
    focal: FloatArray | None = None
    _packed: FloatArray | None = field(default=None, repr=False)
    _count: NDArray[np.int64] | None = field(default=None, repr=False)

    @cached_property
    def candidates(self) -> PnPCandidates:
        """The ranked candidate poses (see :class:`PnPCandidates`)."""
        packed: Any = self._packed
        count: Any = self._count
        k = packed.shape[-2]
        batch = packed.shape[:-2]
        slots = np.arange(k)
        valid = (slots < count[..., None]) & np.asarray(self.valid)[..., None]
        return PnPCandidates._build(
            R=packed[..., :9].reshape((*batch, k, 3, 3)), t=packed[..., 9:12],
            valid=valid, rms=packed[..., 12])
