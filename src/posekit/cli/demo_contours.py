"""``posekit demo`` section: the pose of rigid free-form contours from image points (thesis 4.3.3).

A body with a circle, an ellipse, a closed space spline and the letters K and T is seen in a
1280 x 960 image: 2000 edge points with 0.5 px noise, the K half hidden and 30 percent clutter,
from a start 12 degrees and 9 percent of the distance off. The coupled fit (all contours one
rigid body) recovers the pose; the uncoupled fit, each contour alone, loses the hidden K even
without the clutter. With ``--plot DIR`` it also draws the contours reprojected at the start and at
the end over the image points (``contours.png``, matplotlib).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit.cli.demo_figure import figure
from posekit.estimate import ContourResult, contour_pose
from posekit.estimate.contours.scene import ContourScene, make_scene
from posekit.rotation import rotation_error

__all__ = ["contours"]

SEED = 41


def contours(plot: str | None = None) -> str:
    """The section's text; with ``plot`` a directory, also the figure ``contours.png`` there.

    Examples
    --------
    >>> print(contours().splitlines()[0])
    Contour pose (4.3.3): circle, ellipse, spline, letter K, letter T, 500 samples each
    """
    scene = make_scene(SEED)
    coupled = contour_pose(scene.image_points, scene.contours, scene.camera, scene.init)
    quiet = make_scene(SEED, clutter=0.0)  # the same view, without the clutter
    alone = contour_pose(quiet.image_points, quiet.contours, quiet.camera, quiet.init, coupled=False)
    clutter = scene.labels < 0
    hidden = scene.names[scene.occluded]
    start = _angle(scene.init.rotation.as_matrix(), scene), _offset(scene.init.translation, scene)
    lines = [
        f"Contour pose (4.3.3): {', '.join(scene.names)}, 500 samples each",
        f"  {scene.image_points.shape[0]} image points, 0.5 px noise, {hidden} half hidden, "
        f"{int(clutter.sum())} clutter points; start {start[0]:.1f} deg and {start[1]:.1f} % of the "
        "distance off",
        f"  coupled   rotation error {_angle(coupled.R, scene):.4f} deg, translation "
        f"{_offset(coupled.t, scene):.4f} %, {int(coupled.iterations)} iterations, "
        f"{'converged' if coupled.converged else 'not converged'}",
        f"            RMS {float(coupled.rms):.3f} px over {int(coupled.inliers.sum())} inliers; "
        f"clutter kept {int(coupled.inliers[clutter].sum())} of {int(clutter.sum())}",
        "            RMS per contour (px): " + ", ".join(
            f"{name} {rms:.2f}" for name, rms in zip(scene.names, coupled.contour_rms, strict=True)),
        "  uncoupled rotation error per contour (deg), each fitted alone, even without the clutter",
        "            (a plane conic alone does not fix its spin or its mirror pose):",
        "            " + ", ".join(_alone(scene, alone, c) for c in range(len(scene.contours))),
    ]
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "contours", lambda: _figure(scene, coupled)) if plot is not None else "")


def _angle(r: np.ndarray, scene: ContourScene) -> float:
    return float(np.degrees(rotation_error(r, scene.truth.rotation.as_matrix())))


def _offset(t: np.ndarray, scene: ContourScene) -> float:
    truth = scene.truth.translation
    return float(100.0 * np.linalg.norm(t - truth) / np.linalg.norm(truth))


def _alone(scene: ContourScene, res: ContourResult, c: int) -> str:
    name = scene.names[c] + (" (hidden)" if c == scene.occluded else "")
    if not res.valid[c]:
        return f"{name} lost"
    return f"{name} {_angle(res.R[c], scene):.2f}"


def _figure(scene: ContourScene, fit: ContourResult) -> Any:
    """The contours reprojected at the start and at the end over the image points."""
    from posekit.plot import contour_scene, pyplot

    fig, axes = pyplot().subplots(1, 2, figsize=(12, 5), sharex=True, sharey=True)
    start = _angle(scene.init.rotation.as_matrix(), scene)
    contour_scene(scene, scene.init, axes[0], legend=False,
                  title=f"start: {start:.1f} deg and {_offset(scene.init.translation, scene):.1f} % off")
    contour_scene(scene, fit, axes[1], title=f"coupled fit: {_angle(fit.R, scene):.3f} deg off, "
                  f"RMS {float(fit.rms):.2f} px, {int(fit.iterations)} iterations")
    edge, clutter = int((scene.labels >= 0).sum()), int((scene.labels < 0).sum())
    fig.suptitle(f"Contour pose (4.3.3): {len(scene.contours)} contours of one rigid body reprojected over "
                 f"{edge:,} noisy edge points\n(black; the {scene.names[scene.occluded]} half hidden) and "
                 f"{clutter:,} clutter points (grey)")
    fig.tight_layout()
    return fig
