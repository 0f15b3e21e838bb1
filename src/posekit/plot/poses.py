"""Poses drawn as frames: each an RGB triad of its x, y and z axes, alone or along a path."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.plot._backend import RGB, axes, equal_3d
from posekit.rotation import Rotation
from posekit.transform import RigidTransform

if TYPE_CHECKING:
    from mpl_toolkits.mplot3d.axes3d import Axes3D

__all__ = ["as_matrices", "frames", "trajectory"]


def as_matrices(poses: Any) -> np.ndarray:
    """Poses as homogeneous matrices of shape (N, 4, 4).

    ``poses``: a RigidTransform or a Rotation (one or a batch), 4x4 or 3x3 arrays (..., 4, 4) or
    (..., 3, 3), or a list of any of these.

    Examples
    --------
    >>> as_matrices([Rotation.identity(), np.eye(4)]).shape
    (2, 4, 4)
    """
    if isinstance(poses, RigidTransform):
        return np.asarray(poses.as_matrix(), dtype=float).reshape(-1, 4, 4)
    if isinstance(poses, Rotation):
        r = np.asarray(poses.as_matrix(), dtype=float).reshape(-1, 3, 3)
        out = np.tile(np.eye(4), (len(r), 1, 1))
        out[:, :3, :3] = r
        return out
    if isinstance(poses, list | tuple) and poses and all(
            isinstance(p, RigidTransform | Rotation) or np.ndim(p) >= 2 for p in poses):
        return np.concatenate([as_matrices(p) for p in poses])
    a = np.asarray(poses, dtype=float)
    if a.ndim >= 2 and a.shape[-2:] == (4, 4):
        return a.reshape(-1, 4, 4)
    if a.ndim >= 2 and a.shape[-2:] == (3, 3):
        return as_matrices(Rotation.from_matrix(a))
    raise ValueError("poses: expected RigidTransform, Rotation, 4x4 or 3x3 matrices, got an array of "
                     f"shape {a.shape}")


def frames(poses: Any, ax: Axes3D | None = None, *, length: float = 1.0,
           labels: Sequence[str] | None = None, legend: bool = True, alpha: float = 1.0) -> Axes3D:
    """Each pose as a triad: lines of ``length`` from its origin t along the columns of R (its x,
    y and z axes, red, green and blue).

    Parameters
    ----------
    poses
        One or many poses: RigidTransform, Rotation, 4x4 (or 3x3) matrices, or a list of them.
    ax : 3D matplotlib axes, optional
        Where to draw (default: a new figure's 3D axes).
    length : float
        Length of each axis line.
    labels : sequence of str, optional
        A name written at each pose's origin.
    legend : bool
        Name the three colours in a legend.
    alpha : float
        Opacity of the lines (a faint reference frame: 0.25).

    Returns
    -------
    The 3D axes, with equal scales.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> r = Rotation.from_euler("z", 90, degrees=True)
    >>> ax = frames([Rotation.identity(), r], labels=["I", "R(z, 90 deg)"])
    >>> len(ax.lines)  # two triads
    6
    >>> np.round(np.array(ax.lines[3].get_data_3d())[:, 1], 12) + 0.0  # R's x axis ends on y
    array([0., 1., 0.])
    """
    m = as_matrices(poses)
    ax = axes(ax, three_d=True)
    if labels is not None and len(labels) != len(m):
        raise ValueError(f"labels: expected one per pose ({len(m)}), got {len(labels)}")
    ends = [m[:, :3, 3]]
    for k, pose in enumerate(m):
        origin = pose[:3, 3]
        for axis in range(3):
            end = origin + length * pose[:3, axis]
            ends.append(end[None])
            ax.plot(*np.stack([origin, end], axis=1), color=RGB[axis], lw=2, alpha=alpha,
                    label=f"{'xyz'[axis]} axis" if k == 0 and legend else None)
        if labels is not None:
            under = origin - [0.0, 0.0, 0.25 * length]
            ends.append(under[None] - [0.0, 0.0, 0.2 * length])  # room for the text
            ax.text(*under, labels[k], fontsize=9, ha="center", va="top")
    equal_3d(ax, np.concatenate(ends), cube=False)
    if legend:
        ax.legend(loc="upper left", fontsize=8)
    return ax


def trajectory(poses: Any, ax: Axes3D | None = None, *, every: int = 1, length: float | None = None,
               label: str | None = None, color: str = "0.3") -> Axes3D:
    """The positions of a sequence of poses as a line, with the frames of every ``every``-th pose
    (and of the last one) as triads.

    Parameters
    ----------
    poses
        A sequence of poses (see :func:`frames`).
    ax : 3D matplotlib axes, optional
        Where to draw (default: a new figure's 3D axes).
    every : int
        Draw one frame in ``every``.
    length : float, optional
        Length of the triads' lines (default: a tenth of the path's extent, or 1 for a path that
        stays at one point).
    label : str, optional
        The path's name in the legend.
    color : str
        The path's colour.

    Returns
    -------
    The 3D axes, with equal scales.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> path = RigidTransform.from_translation(np.linspace([0, 0, 0], [4, 0, 0], 9))
    >>> ax = trajectory(path, every=4)
    >>> len(ax.lines)  # the path, then a triad at poses 0, 4 and 8
    10
    """
    if every < 1:
        raise ValueError(f"every: expected a positive integer, got {every}")
    m = as_matrices(poses)
    ax = axes(ax, three_d=True)
    positions = m[:, :3, 3]
    if length is None:
        extent = float((positions.max(axis=0) - positions.min(axis=0)).max())
        length = extent / 10 if extent > 0 else 1.0
    ax.plot(*positions.T, "-", color=color, lw=1.5, label=label)
    shown = sorted({*range(0, len(m), every), len(m) - 1})
    reach = [positions]
    for k in shown:
        for axis in range(3):
            end = positions[k] + length * m[k, :3, axis]
            reach.append(end[None])
            ax.plot(*np.stack([positions[k], end], axis=1), color=RGB[axis], lw=1.5)
    equal_3d(ax, np.concatenate(reach), cube=False)
    return ax
