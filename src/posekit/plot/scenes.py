"""The demo scenes of thesis 4.3.3 and 4.5: contours reprojected over their image points, and a
range scan with its planar patches and the recognised part."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.plot._backend import axes, equal_3d
from posekit.plot.poses import as_matrices

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from mpl_toolkits.mplot3d.axes3d import Axes3D

    from posekit.estimate.contours.scene import ContourScene
    from posekit.estimate.planes.model import PlaneModel

__all__ = ["contour_scene", "plane_scene"]


def contour_scene(scene: ContourScene, pose: Any = None, ax: Axes | None = None, *,
                  title: str | None = None, legend: bool = True) -> Axes:
    """A contour scene's image points (the clutter in grey) and its contours projected under
    ``pose`` (thesis 4.3.3).

    Parameters
    ----------
    scene : ContourScene
        From :func:`posekit.estimate.contours.scene.make_scene`.
    pose : RigidTransform, 4x4 array or result, optional
        Body to camera (default: the scene's starting pose ``scene.init``).
    ax : matplotlib axes, optional
        Where to draw (default: a new figure's axes).
    title : str, optional
    legend : bool

    Returns
    -------
    The axes, in image coordinates (pixels, v down, equal scales).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from posekit.estimate.contours.scene import make_scene
    >>> scene = make_scene(41)
    >>> ax = contour_scene(scene, scene.truth)
    >>> len(ax.lines) == 2 + len(scene.contours)  # clutter, contour points, one line a contour
    True
    """
    from posekit.estimate.contours.scene import HEIGHT, WIDTH

    m = as_matrices(scene.init if pose is None else getattr(pose, "pose", pose))[0]
    ax = axes(ax, figsize=(6.4, 5.2))
    uv, clutter = scene.image_points, scene.labels < 0
    ax.plot(*uv[clutter].T, ".", color="0.7", ms=1.5, label="clutter")
    ax.plot(*uv[~clutter].T, ".", color="k", ms=1.5, label="contour points")
    for c, (contour, name) in enumerate(zip(scene.contours, scene.names, strict=True)):
        x = contour.samples @ m[:3, :3].T + m[:3, 3]
        p = scene.camera.project(np.concatenate([x, x[:1]]))
        ax.plot(*p.T, "-", lw=1.2, label=name + (" (half hidden)" if c == scene.occluded else ""))
    ax.set_xlim(0, WIDTH)
    ax.set_ylim(HEIGHT, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    if title is not None:
        ax.set_title(title)
    if legend:
        ax.legend(loc="lower right", fontsize=7, markerscale=4)
    return ax


def plane_scene(points: Any, ax: Axes3D | None = None, *, labels: Any = None,
                model: PlaneModel | None = None, pose: Any = None, title: str | None = None,
                every: int = 1) -> Axes3D:
    """A range scan's points (coloured by planar patch when ``labels`` are given) and a plane
    model's faces in ``pose`` (thesis 4.5).

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The scanned points.
    ax : 3D matplotlib axes, optional
        Where to draw (default: a new figure's 3D axes).
    labels : array_like of int, shape (N,), optional
        The patch of each point, -1 for none (those are not drawn).
    model : PlaneModel, optional
        A part (``vertices``, ``triangles``, ``triangle_faces``) drawn as translucent faces.
    pose : RigidTransform or 4x4 array, optional
        Model to world, for ``model`` (default: the identity).
    title : str, optional
    every : int
        Draw one point in ``every``.

    Returns
    -------
    The 3D axes, with equal scales.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> g = np.random.default_rng(0)
    >>> cloud = np.column_stack([g.uniform(0, 1, (200, 2)), np.zeros(200)])
    >>> ax = plane_scene(cloud, labels=np.repeat([0, 1], 100))
    >>> len(ax.collections)  # one scatter
    1
    """
    if every < 1:
        raise ValueError(f"every: expected a positive integer, got {every}")
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points: expected an array of shape (N, 3), got {p.shape}")
    ax = axes(ax, three_d=True, figsize=(6.4, 5.2))
    reach = [p]
    if labels is None:
        ax.scatter(*p[::every].T, s=0.3, color="0.45")
    else:
        lab = np.asarray(labels)
        sel = lab >= 0
        ax.scatter(*p[sel][::every].T, s=0.3, c=lab[sel][::every] % 10, cmap="tab10", vmin=0, vmax=9)
    if model is not None:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        if model.vertices is None or model.triangles is None or model.triangle_faces is None:
            raise ValueError("model: expected a plane model with a mesh (vertices, triangles, "
                             "triangle_faces), got one without")
        m = np.eye(4) if pose is None else as_matrices(getattr(pose, "pose", pose))[0]
        world = model.vertices @ m[:3, :3].T + m[:3, 3]
        faces = world[model.triangles[model.triangle_faces >= 0]]
        ax.add_collection3d(Poly3DCollection(faces, facecolor=(0.9, 0.4, 0.1, 0.35), edgecolor="k",
                                             linewidth=0.3))
        reach.append(world)
    equal_3d(ax, np.concatenate(reach), margin=0.02, cube=False)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    if title is not None:
        ax.set_title(title)
    return ax
