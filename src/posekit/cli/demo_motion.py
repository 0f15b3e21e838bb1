"""``posekit demo`` section of chapter 2 and 3.9 on rigid motions: SO(3) and SE(3) exponentials,
a screw motion interpolated by ScLERP, and a C2 rotation spline through keyframes.
"""

from typing import Any

import numpy as np

from posekit import RigidTransform, Rotation, RotationSpline, lie, sclerp
from posekit.cli.demo_figure import figure
from posekit.cli.demo_text import arr
from posekit.rotation import rotation_error


def motion(plot: str | None = None) -> str:
    """The text of the section; with ``plot`` a directory, also the figure ``rigid-motion.png``:
    the ScLERP screw as moving frames, and the spline's path on the sphere."""
    half = np.pi * np.array([0.0, 0.6, 0.8])
    back = lie.so3_log(lie.so3_exp(half))
    xi = np.array([0.3, -0.2, 0.5, 1.0, 2.0, -0.5])  # (rotation, translation) exponential coordinates
    screw = RigidTransform(Rotation.from_rotvec([0.0, 0.0, np.pi / 2]), [0.0, 0.0, 2.0])
    path = sclerp(RigidTransform.identity(), screw, np.linspace(0.0, 1.0, 5))
    times = np.array([0.0, 1.0, 2.5, 4.0])
    keys = Rotation.from_euler("ZYX", [[0, 0, 0], [60, 20, 0], [90, -30, 40], [180, 0, 10]], degrees=True)
    spline = RotationSpline(times, keys)
    eps = 1e-7
    inner = times[1:-1]
    rate_jump = max(np.abs(spline(inner + eps, 1) - spline(inner - eps, 1)).max(axis=-1))
    accel_jump = max(np.abs(spline(inner + eps, 2) - spline(inner - eps, 2)).max(axis=-1))
    lines = [
        "SO(3) at a half turn (2.1): log(exp(pi n)) for n = (0, 0.6, 0.8)",
        f"  {arr(back, 15)}  (|.| - pi = {np.linalg.norm(back) - np.pi:.1e}; -pi n is the same rotation)",
        f"SE(3): xi = {arr(xi, 3)};  log(exp(xi)) - xi = "
        f"{np.abs(lie.se3_log(lie.se3_exp(xi)) - xi).max():.1e}",
        "ScLERP along the screw (quarter turn about z while rising 2 along it), t = 0, 1/4, ... 1:",
        "  rotation angle (deg) " + arr(np.degrees(path.rotation.magnitude()), 3),
        "  height               " + arr(path.translation[:, 2], 3),
        f"RotationSpline through {len(times)} keyframes: hits each one to "
        f"{max(rotation_error(spline(times).as_matrix(), keys.as_matrix())):.1e} rad;",
        f"  across the inner keyframes (t +/- {eps:.0e} s) the rate moves by {rate_jump:.1e} rad/s and "
        f"the acceleration by {accel_jump:.1e} rad/s^2 (C2)",
    ]
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "rigid-motion", lambda: _figure(screw, spline, times, keys))
                   if plot is not None else "")


def _figure(screw: RigidTransform, spline: RotationSpline, times: np.ndarray, keys: Rotation) -> Any:
    from posekit.plot import pyplot, rotation_sphere, trajectory

    fig = pyplot().figure(figsize=(11, 5.2))
    ax = trajectory(sclerp(RigidTransform.identity(), screw, np.linspace(0.0, 1.0, 9)),
                    fig.add_subplot(1, 2, 1, projection="3d"), length=0.6, label="ScLERP, t = 0, 1/8, ... 1")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title("ScLERP from the identity to a screw: a quarter turn about z\nwhile rising 2 along it "
                 "(every frame drawn)", fontsize=10)
    dense = spline(np.linspace(times[0], times[-1], 200))
    ax = rotation_sphere([dense, keys], fig.add_subplot(1, 2, 2, projection="3d"), vector=[1.0, 0.0, 0.0],
                         labels=["RotationSpline R(t) e_x", "keyframes R_k e_x"], fmt=["-", "o"])
    ax.view_init(elev=25, azim=-40)
    ax.set_title(f"a C2 rotation spline through {len(times)} keyframes (3.9), e_x's path", fontsize=10)
    fig.suptitle("Rigid motion: interpolating poses and rotations")
    fig.tight_layout()
    return fig
