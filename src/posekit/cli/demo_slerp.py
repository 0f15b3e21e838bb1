"""``posekit demo`` section: SLERP against LERP, the angle covered per step (thesis 3.9 figure).

The thesis' figure shows equal steps of t along the chord (LERP, then projected back onto the
sphere) sweeping unequal angles, fast in the middle and slow at the ends, while SLERP sweeps
equal angles. The table prints both for a 160 degree turn about z in ten equal steps of t.
"""

from typing import Any

import numpy as np

from posekit import RigidTransform, Rotation, nlerp, slerp
from posekit.cli.demo_figure import figure

__all__ = ["slerp_table"]


def slerp_table(angle_deg: float = 160.0, steps: int = 10, plot: str | None = None) -> str:
    """A printable table: the rotation angle reached and covered per step by LERP and SLERP; with
    ``plot`` a directory, also the figure ``slerp.png`` of both paths there.

    LERP here is the chord (1 - t) q1 + t q2 projected back to a unit quaternion (NLERP), the
    rotation that LERP stands for; the plain chord has no rotation until it is normalised.

    Examples
    --------
    >>> print(slerp_table(160.0, 10).splitlines()[-1])
        max - min                    6.7985                    0.0000
    """
    start = Rotation.identity()
    end = Rotation.from_rotvec([0.0, 0.0, np.deg2rad(angle_deg)])
    t = np.linspace(0.0, 1.0, steps + 1)
    paths = {"LERP": nlerp(start, end, t), "SLERP": slerp(start, end, t)}
    reached = {k: np.rad2deg(start.angle_to(p)) for k, p in paths.items()}
    covered = {k: np.rad2deg(p[:-1].angle_to(p[1:])) for k, p in paths.items()}
    lines = [
        f"SLERP vs LERP from the identity to a {angle_deg:g} deg turn about z, {steps} equal "
        "steps of t",
        "  LERP: chord (1 - t) q1 + t q2, normalised; SLERP: along the great circle (3.9)",
        "",
        f"  {'step':>4} {'t':>6}   {'LERP angle':>11} {'LERP step':>11}   "
        f"{'SLERP angle':>11} {'SLERP step':>11}",
    ]
    for k in range(1, steps + 1):
        lines.append(
            f"  {k:>4} {t[k]:>6.3f}   {reached['LERP'][k]:>11.4f} {covered['LERP'][k - 1]:>11.4f}"
            f"   {reached['SLERP'][k]:>11.4f} {covered['SLERP'][k - 1]:>11.4f}"
        )
    for label, stat in (("mean", np.mean), ("max - min", np.ptp)):
        lines.append(
            f"  {label:>11}   {'':>11} {float(stat(covered['LERP'])):>11.4f}"
            f"   {'':>11} {float(stat(covered['SLERP'])):>11.4f}"
        )
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "slerp", lambda: _figure(paths, angle_deg)) if plot is not None else "")


def _figure(paths: dict[str, Rotation], angle_deg: float) -> Any:
    """Both paths of e_x on the sphere with a radius per step (thesis 3.9's figure), the angle of
    each step, and both paths as frames moving at constant speed along two rows."""
    from posekit.plot import pyplot, rotation_sphere, trajectory

    fig = pyplot().figure(figsize=(11, 9))
    for k, (name, path) in enumerate(paths.items()):
        ax = rotation_sphere(path, fig.add_subplot(2, 2, k + 1, projection="3d"),
                             labels=[f"{name}: R(t) e_x"], spokes=True)
        ax.view_init(elev=90, azim=-90)
        ax.set_zticks([])
        ax.set_title(f"{name}: e_x turned by R(t), t = 0, 0.1, ..., 1 (seen from +z)", fontsize=10)
    ax = fig.add_subplot(2, 2, 3)
    for name, path in paths.items():
        steps = np.rad2deg(path[:-1].angle_to(path[1:]))
        ax.plot(np.arange(1, len(steps) + 1), steps, "o-", label=name)
    ax.set_xlabel("step")
    ax.set_ylabel("angle turned in the step (deg)")
    ax.set_title("the angle of each equal step of t", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 2, 4, projection="3d")
    count = len(paths["SLERP"])
    for row, (name, path) in enumerate(paths.items()):
        where = np.column_stack([np.linspace(0.0, 20.0, count), np.full(count, 4.0 * (1 - row)),
                                 np.zeros(count)])
        trajectory(RigidTransform(path, where), ax, length=1.4, label=name, color=f"C{row}")
    ax.legend(fontsize=8, loc="upper left")
    ax.view_init(elev=90, azim=-90)  # the turn is about z: seen from above, each frame's x axis turns
    ax.set_zticks([])
    ax.set_zlabel("")
    ax.set_title("the same steps as frames moving at constant speed (seen from +z)", fontsize=10)
    fig.suptitle(f"SLERP vs LERP (3.9): from the identity to {angle_deg:g} deg about z in equal steps of t.\n"
                 "LERP (the chord, normalised) turns fast in the middle and slowly at the ends; SLERP turns "
                 "at constant speed")
    fig.tight_layout()
    return fig
