"""``posekit demo`` section: the pose of a camera from points (thesis 4.3, 4.4).

A camera with f = 800 px and a 640 x 480 image looks at points 4-8 m away. The section shows the
three-point problem (every root, Grunert's and Lambda Twist's), Haralick's iterative Method 2
beside SQPnP with the SE(3) refinement on 20 points with 1 px noise, a square marker's two-fold
ambiguity (both poses kept and ranked), RANSAC on 500 points with 50 percent outliers, and the
focal length recovered with the pose.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit.camera import PinholeCamera
from posekit.cli.demo_figure import figure
from posekit.estimate import p3p, pnp, pnp_ransac
from posekit.rotation import Rotation, rotation_error

__all__ = ["camera_pose"]

SEED = 7
CAMERA = PinholeCamera(800.0, 800.0, 320.0, 240.0)


def _scene(rng: np.random.Generator, n: int, planar: bool = False) -> tuple[np.ndarray, ...]:
    """n world points seen at 4-8 m (a 40 cm square marker when ``planar``), the pose, the pixels."""
    r = Rotation.random(rng=rng)
    t = np.array([0.2, -0.1, 6.0])
    if planar:
        corners = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float) * 0.2
        world: np.ndarray = corners
    else:
        z = rng.uniform(4.0, 8.0, n)
        cam = np.stack([rng.uniform(-0.35, 0.35, n) * z, rng.uniform(-0.27, 0.27, n) * z, z], 1)
        world = r.inv().apply(cam - t)
    pixels = CAMERA.project(r.apply(world) + t)
    return world, pixels, r.as_matrix(), t


def _deg(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(rotation_error(a, b)))


def camera_pose(plot: str | None = None) -> str:
    """The section's text; with ``plot`` a directory, also the figure ``camera-pose.png`` there:
    RANSAC's reprojections and the P3P solvers' error histograms.

    Examples
    --------
    >>> print(camera_pose().splitlines()[0])
    Camera pose from points (4.3, 4.4): f = 800 px, points 4-8 m away
    """
    rng = np.random.default_rng(SEED)
    lines = ["Camera pose from points (4.3, 4.4): f = 800 px, points 4-8 m away"]
    world, pixels, r, t = _scene(rng, 3)
    bearings = CAMERA.bearings(pixels)
    for method in ("grunert", "lambda_twist"):
        roots = p3p(bearings, world, method=method)
        errors = [_deg(roots.R[k], r) for k in range(4) if roots.valid[k]]
        lines.append(f"  P3P {method:<13}{len(errors)} roots; the true pose to "
                     f"{min(errors):.1e} deg")
    world, pixels, r, t = _scene(rng, 20)
    noisy = pixels + rng.normal(0.0, 1.0, pixels.shape)
    for method, refine in (("haralick2", False), ("sqpnp", True)):
        res = pnp(noisy, world, CAMERA, method=method, refine=refine)
        how = "SQPnP + SE(3) LM" if refine else "Haralick Method 2"
        lines.append(f"  PnP {how:<18} 20 points, 1 px noise: rotation error {_deg(res.R, r):.3f} "
                     f"deg, rms {float(np.asarray(res.rms)):.2f} px, "
                     f"{int(np.asarray(res.iterations))} iterations, "
                     f"{'converged' if res.converged else 'not converged'}")
    world, pixels, r, t = _scene(rng, 4, planar=True)
    res = pnp(pixels + rng.normal(0.0, 1.0, pixels.shape), world, CAMERA)
    rms, both = np.asarray(res.candidates.rms), res.candidates.R
    lines.append(f"  40 cm marker at 6 m (IPPE), 1 px noise: both poses kept, rms {rms[0]:.2f} and "
                 f"{rms[1]:.2f} px, {_deg(both[0], r):.1f} and {_deg(both[1], r):.1f} deg from the "
                 f"truth: {'ambiguous, and said so' if res.ambiguous else 'not ambiguous'}")
    world, pixels, r, t = _scene(rng, 500)
    noisy = pixels + rng.normal(0.0, 1.0, pixels.shape)
    out = rng.random(500) < 0.5
    noisy[out] = rng.uniform([0.0, 0.0], [640.0, 480.0], (int(out.sum()), 2))
    fit = pnp_ransac(noisy, world, CAMERA, threshold=8.0, rng=SEED)
    found = np.asarray(fit.inliers) & ~out
    lines.append(f"  RANSAC (LO-MSAC) 500 points, 50 % outliers: {int(fit.iterations)} samples, "
                 f"{int(found.sum())} of {int((~out).sum())} inliers found, rotation error "
                 f"{_deg(fit.R, r):.3f} deg")
    ransac = world, noisy, fit
    world, pixels, r, t = _scene(rng, 12)
    res = pnp(pixels, world, PinholeCamera(500.0, 500.0, 320.0, 240.0), estimate_focal=True)
    lines.append(f"  unknown focal length (P4Pf): f = {float(np.asarray(res.focal)):.9f} px (true 800), "
                 f"rotation error {_deg(res.R, r):.1e} deg")
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "camera-pose", lambda: _figure(*ransac)) if plot is not None else "")


def _figure(world: np.ndarray, pixels: np.ndarray, fit: Any) -> Any:
    """RANSAC's fit over its 500 points, and Grunert's and Lambda Twist's ADE on random triangles
    (a small run of ``posekit study p3p``)."""
    from posekit.cli.study_p3p import ade_edges, study
    from posekit.cli.study_p3p_trials import ROWS
    from posekit.plot import p3p_histograms, pyplot, reprojection

    fig = pyplot().figure(figsize=(15, 5))
    grid = fig.add_gridspec(1, 3, width_ratios=[1.5, 1, 1])
    ax = reprojection(CAMERA, world, pixels, fit, fig.add_subplot(grid[0]), inliers=fit.inliers)
    ax.set_title(f"PnP RANSAC (4.3): 500 points, 50 % outliers, {int(np.sum(fit.inliers))} inliers kept",
                 fontsize=10)
    names = ("grunert", "lambda_twist")
    stats = {name: st for (depth, name, _), st in study(2000, SEED, names, ["float64"]).items() if depth == 0}
    bins = stats["grunert"].hist.shape[1]
    p3p_histograms(stats, ade_edges(bins), ROWS, [fig.add_subplot(grid[1]), fig.add_subplot(grid[2])],
                   merge=10)
    fig.suptitle("Camera pose from points. Right: P3P's absolute distance error (sum of |s_i - s_i*| over "
                 "the 3 vertices)\non 2,000 random triangles at 1 < z < 5, per vertex order, 5 bins a decade "
                 "(Haralick et al. 1994)")
    fig.tight_layout()
    return fig
