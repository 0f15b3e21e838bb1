"""Result types of the pose estimators.

Every estimate of a pose x_target = R x_source + t is a frozen :class:`PoseResult`. Its ``pose``
is a batched :class:`~posekit.RigidTransform` (a :class:`~posekit.RigidTransform2D` in 2D), and
``R (..., d, d)``, ``t (..., d)``, ``rotation`` and ``valid (...)`` come with it. Solvers add what
they know: :class:`RigidResult` for point-set registration (the least-squares and robust fits),
:class:`ICPResult` for ICP. Solvers with several solutions per problem (P3P) return a
:class:`MultiPoseResult`, whose batch has one more axis, the k candidate solutions, with a
``valid`` flag each. Entries of invalid problems hold R = I, t = 0 and NaN for their residuals,
never a guess.

Every ``init=`` of an estimator takes a pose in any of the forms :func:`as_pose` accepts.
"""

from __future__ import annotations

from dataclasses import MISSING, dataclass, fields
from functools import cache, cached_property
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posekit._core.validate import BoolArray, FloatArray, as_float, shape_text
from posekit.rotation import Rotation
from posekit.transform import RigidTransform, RigidTransform2D

_P = TypeVar("_P", bound="PoseResult")


@cache
def _defaults(cls: Any) -> dict[str, Any]:
    return {f.name: f.default for f in fields(cls) if f.default is not MISSING}


@dataclass(frozen=True)
class PoseResult:
    """A batch of poses x_target = R x_source + t.

    Attributes
    ----------
    R : ndarray, shape (..., d, d)
        Rotation matrices, det = +1 (identity where ``valid`` is False).
    t : ndarray, shape (..., d)
        Translations (zero where ``valid`` is False).
    valid : ndarray of bool, shape (...)
        False for a problem whose geometry did not determine the pose.

    Notes
    -----
    ``pose`` is the same poses as a :class:`~posekit.RigidTransform` of batch shape (...)
    (:class:`~posekit.RigidTransform2D` for d = 2), and ``rotation`` their rotations; both are
    built on first access.
    """

    R: FloatArray
    t: FloatArray
    valid: BoolArray

    @classmethod
    def _build(cls: type[_P], **values: Any) -> _P:
        """An instance without the frozen ``__init__`` (one field store each): a single small
        problem is solved in about a microsecond, and the generated ``__init__`` would double it.
        Every field must be given or have a default."""
        obj = object.__new__(cls)
        obj.__dict__.update(_defaults(cast(Any, cls)))
        obj.__dict__.update(values)
        return obj

    @cached_property
    def pose(self) -> Any:
        """The poses as a batched :class:`~posekit.RigidTransform` (or ``RigidTransform2D``)."""
        if self.R.shape[-1] == 2:
            theta = getattr(self, "theta", None)
            if theta is None:
                theta = np.arctan2(self.R[..., 1, 0], self.R[..., 0, 0])
            return RigidTransform2D(theta, self.t)
        return RigidTransform._from_rotation_matrix(self.R, self.t)

    @cached_property
    def rotation(self) -> Rotation | None:
        """The rotations as a :class:`posekit.Rotation` (3D only; None for 2D)."""
        if self.R.shape[-1] != 3:
            return None
        return cast(Rotation, self.pose.rotation)

    def as_matrix(self) -> FloatArray:
        """Homogeneous transforms ``[[sR, t], [0, 1]]`` of shape (..., d + 1, d + 1)."""
        d = self.R.shape[-1]
        out = np.zeros((*self.R.shape[:-2], d + 1, d + 1), self.R.dtype)
        scale = getattr(self, "scale", None)
        out[..., :d, :d] = self.R if scale is None else self.R * np.asarray(scale)[..., None, None]
        out[..., :d, d] = self.t
        out[..., d, d] = 1.0
        return out


@dataclass(frozen=True)
class MultiPoseResult(PoseResult):
    """k candidate poses per problem, for solvers with several solutions (P3P).

    ``R (..., k, 3, 3)``, ``t (..., k, 3)`` and ``valid (..., k)``: the last batch axis holds
    the candidates, and ``pose`` has the batch shape (..., k). Invalid candidates hold R = I and
    t = 0. The valid ones come first, so ``R[..., :count]`` are the solutions of a problem.
    """

    @property
    def count(self) -> NDArray[np.int64]:
        """The number of valid solutions of each problem, shape (...)."""
        return self.valid.sum(axis=-1)

    def select(self, index: ArrayLike) -> PoseResult:
        """One candidate per problem: ``index`` (...) picks it; a negative index gives an
        invalid entry (R = I, t = 0, ``valid`` False)."""
        k = np.asarray(index, dtype=np.int64)
        batch = self.valid.shape[:-1]
        if k.shape != batch:
            raise ValueError(f"index: expected shape {shape_text(batch)}, got {shape_text(k.shape)}")
        pick = np.maximum(k, 0)[..., None]
        ok = (k >= 0) & np.take_along_axis(self.valid, pick, axis=-1)[..., 0]
        r = np.take_along_axis(self.R, pick[..., None, None], axis=-3)[..., 0, :, :]
        t = np.take_along_axis(self.t, pick[..., None], axis=-2)[..., 0, :]
        r = np.where(ok[..., None, None], r, np.eye(3, dtype=r.dtype))
        t = np.where(ok[..., None], t, 0.0).astype(self.t.dtype, copy=False)
        return PoseResult._build(R=r, t=t, valid=ok)


def as_pose(value: Any, name: str = "init") -> RigidTransform:
    """A pose argument as a :class:`~posekit.RigidTransform`.

    Accepts a ``RigidTransform``, homogeneous matrices (..., 4, 4), or an earlier result (any
    object with a ``pose``, such as a :class:`PoseResult`).

    Examples
    --------
    >>> as_pose(np.eye(4)).translation
    array([0., 0., 0.])
    """
    if isinstance(value, RigidTransform):
        return value
    pose = getattr(value, "pose", None)
    if isinstance(pose, RigidTransform):
        return pose
    if isinstance(value, RigidTransform2D | PoseResult) or isinstance(pose, RigidTransform2D):
        raise TypeError(f"{name}: expected a 3D pose, got a 2D one")
    if isinstance(value, np.ndarray | list | tuple):
        a = value if isinstance(value, np.ndarray) else as_float(value, name)  # names a ragged list
        if a.shape[-2:] != (4, 4):
            raise ValueError(f"{name}: expected a 4x4 homogeneous matrix, a RigidTransform or an "
                             f"earlier result, got an array of shape {shape_text(a.shape)}")
        return RigidTransform._from_matrix(a, 1e-6, name)
    raise TypeError(f"{name}: expected a 4x4 homogeneous matrix, a RigidTransform or an earlier "
                    f"result, got {type(value).__name__}")


@dataclass(frozen=True)
class RigidResult(PoseResult):
    """Registration of two point sets, y_n ~ s R x_n + t.

    Attributes
    ----------
    theta : ndarray, shape (...), or None
        Counterclockwise rotation angle in radians (2D only).
    scale : ndarray, shape (...), or None
        Umeyama's scale s (None when the scale was not estimated, i.e. s = 1).
    residuals : ndarray, shape (..., N)
        Distances |y_n - (s R x_n + t)|.
    rms : ndarray, shape (...)
        sqrt(sum w_n r_n^2 / sum w_n) with the final weights.
    weights : ndarray, shape (..., N)
        Final weights, normalised to sum to one (thesis 4.1.3, step 4).
    inliers : ndarray of bool, shape (..., N), or None
        Points with a positive final weight (robust fits only).
    iterations : ndarray of int, shape (...), or None
        Re-weighting iterations (robust fits only).
    converged : ndarray of bool, shape (...), or None
        Whether the robust iteration met its tolerance (robust fits only).
    status : ndarray of int, shape (...), or None
        Why each problem is invalid: the named codes of ``posekit._core.status`` (0 = OK).
    """

    theta: FloatArray | None = None
    scale: FloatArray | None = None
    residuals: FloatArray | None = None
    rms: FloatArray | None = None
    weights: FloatArray | None = None
    inliers: BoolArray | None = None
    iterations: NDArray[np.int64] | None = None
    converged: BoolArray | None = None
    status: NDArray[np.int64] | None = None


@dataclass(frozen=True)
class ICPResult(PoseResult):
    """Result of :func:`posekit.estimate.icp` (one problem: ``valid`` has shape ()).

    Attributes
    ----------
    fitness : float
        Fraction of source points with a correspondence within the maximum distance.
    inlier_rmse : float
        RMS of the point-to-point distances of those correspondences (for point-to-plane too, so
        that both variants report the same measure).
    iterations : int
        ICP iterations performed.
    converged : bool
        Whether the relative change of fitness and RMSE fell below the tolerances.
    correspondences : ndarray of int, shape (M,)
        Index into the target of each source point, -1 where there is none.
    weights : ndarray, shape (M,)
        Robust weights of the last iteration (1 for inliers with the plain L2 kernel).
    """

    fitness: float = 0.0
    inlier_rmse: float = 0.0
    iterations: int = 0
    converged: bool = False
    correspondences: NDArray[np.int64] | None = None
    weights: FloatArray | None = None

    @property
    def transformation(self) -> FloatArray:
        """The 4x4 homogeneous matrix of the pose (Open3D's ``transformation``)."""
        return self.as_matrix()
