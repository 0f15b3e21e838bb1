"""``posekit demo`` section of thesis 4.1-4.2: rigid registration, robust fits and ICP."""

from typing import Any

import numpy as np

from posekit import Rotation
from posekit.cli.demo_figure import figure
from posekit.rotation import rotation_error


def registration(plot: str | None = None) -> str:
    """Rigid registration (4.1-4.2): least squares, Tukey IRLS with 30 percent outliers, ICP; with
    ``plot``, the residual of every pair under each fit."""
    from posekit.estimate import icp, rigid_2d, rigid_3d, robust_rigid_2d, robust_rigid_3d

    g = np.random.default_rng(4)
    truth = Rotation.from_rotvec([0.2, -0.4, 0.3])
    t = np.array([0.5, -1.0, 2.0])
    x = g.uniform(-1, 1, (60, 3))
    y = truth.apply(x) + t + 0.01 * g.standard_normal((60, 3))
    y[:18] += g.uniform(2, 5, (18, 3)) * g.choice([-1, 1], (18, 3))  # 30 percent gross outliers

    def deg(r: np.ndarray) -> float:
        return float(np.degrees(rotation_error(r, truth.as_matrix())))

    ls, rob, ref = rigid_3d(x, y), robust_rigid_3d(x, y), rigid_3d(x[18:], y[18:])
    a = g.uniform(-1, 1, (40, 2))
    turn = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    b = a @ turn.T + [3.0, -2.0] + 0.01 * g.standard_normal((40, 2))
    b[:12] += 4.0
    surface = g.uniform(-1, 1, (5000, 2))
    cloud = np.column_stack([surface, 0.3 * np.sin(2 * surface[:, 0]) * np.cos(3 * surface[:, 1])])
    start = Rotation.from_rotvec(np.radians(5.0) * np.array([0.6, 0.8, 0.0]))
    moved = start.apply(cloud) + [0.02, -0.03, 0.01]
    fit = icp(cloud, moved, max_correspondence_distance=0.2)
    inliers, iterations = np.count_nonzero(np.asarray(rob.inliers)), np.asarray(rob.iterations)
    theta_ls, theta_rob = np.asarray(rigid_2d(a, b).theta), np.asarray(robust_rigid_2d(a, b).theta)
    lines = [
        "3D-3D, 60 points, 30 percent gross outliers: rotation error (deg)",
        f"  least squares {deg(ls.R):.3f}   Tukey IRLS {deg(rob.R):.4f} "
        f"({inliers} inliers, {iterations} iterations)   inliers only {deg(ref.R):.4f}",
        "2D-2D, 40 points (12 outliers), true angle 0.7 rad:",
        f"  least squares {theta_ls:.4f}   Tukey IRLS {theta_rob:.6f}",
        f"ICP point-to-point, 5000 points of a smooth surface (same samples), 5 deg start: fitness "
        f"{fit.fitness:.3f}, inlier RMSE {fit.inlier_rmse:.2e}, {fit.iterations} iterations,",
        f"  rotation error {np.degrees(rotation_error(fit.R, start.as_matrix())):.2e} deg",
    ]
    text = "\n".join(lines) + "\n"
    fits = {"least squares": ls, "Tukey IRLS": rob, "least squares on the inliers only": ref}
    return text + (figure(plot, "registration", lambda: _figure(x, y, fits)) if plot is not None else "")


def _figure(x: np.ndarray, y: np.ndarray, fits: dict[str, Any]) -> Any:
    from posekit.plot import pyplot
    from posekit.plot import registration as draw

    outliers = np.arange(len(x)) < 18
    ax = draw(x, y, fits, pyplot().figure(figsize=(8, 4.8)).add_subplot(), outliers=outliers)
    ax.axhline(0.01 * np.sqrt(3), color="0.4", ls=":", lw=1, label="noise level, 0.01 sqrt(3)")
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title("3D-3D registration (4.1-4.2), 60 pairs with 1 cm noise and 18 gross outliers: least\n"
                 "squares spreads the outliers over every residual; Tukey IRLS fits the inliers to the noise",
                 fontsize=10)
    return ax
