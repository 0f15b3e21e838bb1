"""What a fitted pose leaves unexplained: PnP's reprojection errors in the image (thesis 4.3)
and a registration's point residuals (thesis 4.1-4.2), inliers and outliers apart."""

from __future__ import annotations

from collections.abc import Mapping
from itertools import cycle
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.plot._backend import axes
from posekit.plot.poses import as_matrices

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from posekit.camera import PinholeCamera

__all__ = ["registration", "reprojection"]


def _matrix(pose: Any) -> np.ndarray:
    """One pose (RigidTransform, 4x4 array, or a result with a ``pose``) as a 4x4 matrix."""
    m = as_matrices(getattr(pose, "pose", pose))
    if len(m) != 1:
        raise ValueError(f"pose: expected one pose, got {len(m)}")
    return m[0]


def reprojection(camera: PinholeCamera, world: Any, pixels: Any, pose: Any, ax: Axes | None = None, *,
                 inliers: Any = None, threshold: float | None = None, title: str | None = None) -> Axes:
    """Observed pixels, the world points reprojected under ``pose`` and the residual segment
    between each pair; inliers in blue, outliers in red.

    Parameters
    ----------
    camera : PinholeCamera
    world : array_like, shape (N, 3)
        World points X.
    pixels : array_like, shape (N, 2)
        Their observed pixels.
    pose : RigidTransform, 4x4 array or a PnP result
        World to camera, x_cam = R X + t.
    ax : matplotlib axes, optional
        Where to draw (default: a new figure's axes).
    inliers : array_like of bool, shape (N,), optional
        Which points are inliers (default: those within ``threshold`` pixels, or all).
    threshold : float, optional
        Pixel error that separates inliers from outliers when ``inliers`` is not given.
    title : str, optional

    Returns
    -------
    The axes, in image coordinates (pixels, v down, equal scales).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from posekit.camera import PinholeCamera
    >>> camera = PinholeCamera(800.0, 800.0, 320.0, 240.0)
    >>> world = np.array([[0.0, 0, 5], [1, 0, 5], [0, 1, 6], [1, 1, 6]])
    >>> pixels = camera.project(world) + [[0, 0], [1, 0], [0, 2], [40, 0]]
    >>> ax = reprojection(camera, world, pixels, np.eye(4), threshold=8.0)
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['observed, inlier (3)', 'observed, outlier (1)', 'reprojected', 'residual']
    """
    from matplotlib.collections import LineCollection

    m = _matrix(pose)
    x = np.asarray(world, dtype=float)
    uv = np.asarray(pixels, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3 or uv.shape != (len(x), 2):
        raise ValueError(f"world, pixels: expected shapes (N, 3) and (N, 2), got {x.shape} and {uv.shape}")
    projected = camera.project(x @ m[:3, :3].T + m[:3, 3])
    error = np.linalg.norm(projected - uv, axis=1)
    if inliers is None:
        inliers = error <= threshold if threshold is not None else np.ones(len(x), bool)
    inside = np.asarray(inliers, dtype=bool)
    ax = axes(ax)
    ax.plot(*uv[inside].T, "o", ms=3.5, mfc="none", color="tab:blue",
            label=f"observed, inlier ({inside.sum()})")
    ax.plot(*uv[~inside].T, "o", ms=3.5, mfc="none", color="tab:red",
            label=f"observed, outlier ({(~inside).sum()})")
    ax.plot(*projected.T, "+", ms=4, color="k", label="reprojected")
    colours = np.where(inside[:, None], [0.12, 0.47, 0.71, 1.0], [0.84, 0.15, 0.16, 0.3])
    ax.add_collection(LineCollection(list(np.stack([uv, projected], axis=1)), colors=colours,
                                     linewidths=np.where(inside, 1.2, 0.5), label="residual"))
    w, h = 2 * camera.cx, 2 * camera.cy
    ax.set_xlim(min(0.0, uv[:, 0].min()), max(w, uv[:, 0].max()))
    ax.set_ylim(max(h, uv[:, 1].max()), min(0.0, uv[:, 1].min()))
    ax.set_aspect("equal")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    if title is not None:
        ax.set_title(title)
    return ax


def registration(source: Any, target: Any, fits: Mapping[str, Any], ax: Axes | None = None, *,
                 outliers: Any = None, title: str | None = None) -> Axes:
    """The residual |y_n - (R x_n + t)| of every point pair under each fitted pose, the known
    outliers first and shaded (log scale).

    Parameters
    ----------
    source, target : array_like, shape (N, 3)
        The paired points x_n and y_n.
    fits : mapping of str to pose
        Each fit's name and its pose (RigidTransform, 4x4 array or a registration result).
    ax : matplotlib axes, optional
        Where to draw (default: a new figure's axes).
    outliers : array_like of bool, shape (N,), optional
        The pairs known to be outliers.
    title : str, optional

    Returns
    -------
    The axes: one series of markers per fit, point pairs along x.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> x = np.eye(3)
    >>> ax = registration(x, x + [0, 0, 1], {"identity": np.eye(4)})
    >>> np.array(ax.lines[0].get_ydata())
    array([1., 1., 1.])
    """
    x, y = np.asarray(source, dtype=float), np.asarray(target, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3 or y.shape != x.shape:
        raise ValueError(f"source, target: expected two arrays of shape (N, 3), got {x.shape} and {y.shape}")
    bad = np.zeros(len(x), bool) if outliers is None else np.asarray(outliers, dtype=bool)
    order = np.concatenate([np.flatnonzero(bad), np.flatnonzero(~bad)])
    ax = axes(ax)
    if bad.any():
        ax.axvspan(-0.5, bad.sum() - 0.5, color="tab:red", alpha=0.08, label=f"gross outliers ({bad.sum()})")
    for (name, pose), marker in zip(fits.items(), cycle("osd^v<>"), strict=False):
        m = _matrix(pose)
        r = np.linalg.norm(y - (x @ m[:3, :3].T + m[:3, 3]), axis=1)
        ax.plot(np.arange(len(x)), r[order], marker, ms=4, mfc="none", ls="none", label=name)
    ax.set_yscale("log")
    ax.set_xlabel("point pair (outliers first)")
    ax.set_ylabel("residual |y - (R x + t)|")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    if title is not None:
        ax.set_title(title)
    return ax
