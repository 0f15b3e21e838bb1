"""Rotations as the path of one rotated vector on the unit sphere (thesis 3.9's figure)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.plot._backend import axes, equal_3d
from posekit.rotation import Rotation

if TYPE_CHECKING:
    from mpl_toolkits.mplot3d.axes3d import Axes3D

__all__ = ["rotation_sphere"]


def _points(path: Any, vector: np.ndarray) -> np.ndarray:
    if isinstance(path, Rotation):
        return np.asarray(path.apply(vector), dtype=float).reshape(-1, 3)
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"rotations_or_vectors: expected Rotations or vectors of shape (N, 3), got "
                         f"an array of shape {p.shape}")
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def rotation_sphere(rotations_or_vectors: Any, ax: Axes3D | None = None, *,
                    vector: Sequence[float] = (1.0, 0.0, 0.0), labels: Sequence[str] | None = None,
                    spokes: bool = False, fmt: str | Sequence[str] = "o-") -> Axes3D:
    """The path R_k v of a vector v under a sequence of rotations, drawn on the unit sphere.

    Parameters
    ----------
    rotations_or_vectors
        One path or a list of paths; a path is a batch of Rotations (each applied to ``vector``)
        or an array of points of shape (N, 3) (normalised onto the sphere).
    ax : 3D matplotlib axes, optional
        Where to draw (default: a new figure's 3D axes).
    vector : 3 floats
        The vector the rotations move.
    labels : sequence of str, optional
        One legend entry per path.
    spokes : bool
        Also draw the radius to every point, so that equal angles look equal (thesis 3.9).
    fmt : str or sequence of str
        matplotlib format of the paths (one for all, or one per path): "o-" points joined, "-" a
        curve, "o" points alone.

    Returns
    -------
    The 3D axes, with equal scales: a wire sphere, then per path a line with a marker per point.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from posekit import slerp
    >>> path = slerp(Rotation.identity(), Rotation.from_rotvec([0, 0, 2.0]), np.linspace(0, 1, 5))
    >>> ax = rotation_sphere(path, labels=["SLERP"])
    >>> xyz = np.array(ax.lines[-1].get_data_3d())
    >>> xyz.shape, bool(np.allclose(np.linalg.norm(xyz, axis=0), 1))  # 5 points on the sphere
    ((3, 5), True)
    """
    v = np.asarray(vector, dtype=float)
    single = isinstance(rotations_or_vectors, Rotation | np.ndarray)
    paths = [rotations_or_vectors] if single else list(rotations_or_vectors)
    if labels is not None and len(labels) != len(paths):
        raise ValueError(f"labels: expected one per path ({len(paths)}), got {len(labels)}")
    formats = [fmt] * len(paths) if isinstance(fmt, str) else list(fmt)
    if len(formats) != len(paths):
        raise ValueError(f"fmt: expected one per path ({len(paths)}), got {len(formats)}")
    ax = axes(ax, three_d=True)
    u, w = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    ax.plot_wireframe(np.cos(u) * np.sin(w), np.sin(u) * np.sin(w), np.cos(w), color="0.85", lw=0.5)
    for k, path in enumerate(paths):
        p = _points(path, v)
        if spokes:
            for q in p:
                ax.plot([0, q[0]], [0, q[1]], [0, q[2]], color="0.6", lw=0.6)
        ax.plot(*p.T, formats[k], ms=4, lw=1.5, label=None if labels is None else labels[k])
    equal_3d(ax, np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]), margin=0.0)
    if labels is not None:
        ax.legend(fontsize=8)
    return ax
