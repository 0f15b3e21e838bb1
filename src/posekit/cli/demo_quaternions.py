"""``posekit demo`` section of chapter 3: quaternions as numbers, and as rotations.

Hamilton's units and their products (3.2), the conjugate, norm and inverse (3.3), exp, log and
power (3.4), a unit quaternion rotating a vector as q v q* (3.6), and the angular displacement
between two orientations (3.7).
"""

from typing import Any

import numpy as np

from posekit import Quaternion, Rotation
from posekit.cli.demo_figure import figure


def _q(q: Quaternion) -> str:
    w, x, y, z = (float(c) for c in q.as_array())
    return f"{w:+.6f} {x:+.6f}i {y:+.6f}j {z:+.6f}k"


def _unit(q: Quaternion) -> str:
    """A signed unit 1, i, j or k, the value of a product of Hamilton's units."""
    c = q.as_array()
    n = int(np.argmax(np.abs(c)))
    return ("-" if c[n] < 0 else "") + "1ijk"[n]


def quaternions(plot: str | None = None) -> str:
    """The text of the section; with ``plot`` a directory, also the figure ``quaternions.png``:
    u^t v u^t* on the sphere, and the angular displacement between the two orientations."""
    i, j, k = Quaternion(0, 1, 0, 0), Quaternion(0, 0, 1, 0), Quaternion(0, 0, 0, 1)
    q = Quaternion(1.0, 2.0, 3.0, 4.0)
    unit = Rotation.from_rotvec([0.0, 0.0, np.pi / 2])
    u = Quaternion.from_rotation(unit)
    v = Quaternion.from_scalar_vector(0.0, [1.0, 0.0, 0.0])
    a = Rotation.from_euler("ZYX", [10, 20, 30], degrees=True)
    b = Rotation.from_euler("ZYX", [40, 20, 30], degrees=True)
    lines = [
        f"Hamilton's units (3.2): i j = {_unit(i * j)}, j i = {_unit(j * i)}, i^2 = {_unit(i * i)}, "
        f"i j k = {_unit(i * j * k)}",
        f"q = {_q(q)}",
        f"  conjugate q*        {_q(q.conj())}",
        f"  norm |q|            {float(q.norm()):.12f}  (sqrt 30 = {np.sqrt(30.0):.12f})",
        f"  inverse q^-1 q      {_q(q.inverse() * q)}",
        f"  exp(log q)          {_q(q.log().exp())}",
        f"  (q^0.5)^2           {_q((q ** 0.5) * (q ** 0.5))}",
        "A quarter turn about z as a unit quaternion u, acting on v = i (3.6):",
        f"  u = {_q(u)};  u v u* = {_q(u * v * u.conj())}",
        "Angular displacement (3.7) from yaw 10 to yaw 40 deg (same pitch and roll): "
        f"{np.degrees(float(a.angle_to(b))):.9f} deg",
    ]
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "quaternions", lambda: _figure(u, v, a, b)) if plot is not None else "")


def _figure(u: Quaternion, v: Quaternion, a: Rotation, b: Rotation) -> Any:
    """The vector part of u^t v u^t* for t in [0, 1], and the frames of a and b with the axis of
    the displacement b a^-1."""
    from posekit.plot import frames, pyplot, rotation_sphere

    fig = pyplot().figure(figsize=(11, 5.2))
    turned = np.array([((u ** t) * v * (u ** t).conj()).as_array()[1:] for t in np.linspace(0.0, 1.0, 9)])
    ax = rotation_sphere(turned, fig.add_subplot(1, 2, 1, projection="3d"), labels=["u^t i u^t*"],
                         spokes=True)
    ax.view_init(elev=30, azim=45)
    ax.set_title("a unit quaternion acting as q v q* (3.6): powers u^t of the\nquarter turn u about k "
                 "take i to j, t = 0, 1/8, ... 1", fontsize=10)
    ax = frames(a, fig.add_subplot(1, 2, 2, projection="3d"), alpha=0.3, legend=False)
    frames(b, ax)
    d = b * a.inv()
    axis, angle = d.as_axis_angle(degrees=True)
    ax.plot(*np.stack([-1.2 * axis, 1.2 * axis], axis=1), "k--", lw=1,
            label=f"axis of b a^-1, {float(angle):.1f} deg")
    ax.legend(fontsize=8, loc="upper left")
    ax.set(xlim=(-1.2, 1.2), ylim=(-1.2, 1.2), zlim=(-1.2, 1.2))
    ax.set_box_aspect((1, 1, 1))
    ax.set_title("angular displacement (3.7): ZYX (10, 20, 30) deg (faint) to\n(40, 20, 30) deg is one "
                 "turn about the fixed z", fontsize=10)
    fig.suptitle("Quaternions as rotations")
    fig.tight_layout()
    return fig
