"""``posekit demo`` section of chapter 3: quaternions as numbers, and as rotations.

Hamilton's units and their products (3.2), the conjugate, norm and inverse (3.3), exp, log and
power (3.4), a unit quaternion rotating a vector as q v q* (3.6), and the angular displacement
between two orientations (3.7).
"""

import numpy as np

from posekit import Quaternion, Rotation


def _q(q: Quaternion) -> str:
    w, x, y, z = (float(c) for c in q.as_array())
    return f"{w:+.6f} {x:+.6f}i {y:+.6f}j {z:+.6f}k"


def _unit(q: Quaternion) -> str:
    """A signed unit 1, i, j or k, the value of a product of Hamilton's units."""
    c = q.as_array()
    n = int(np.argmax(np.abs(c)))
    return ("-" if c[n] < 0 else "") + "1ijk"[n]


def quaternions() -> str:
    """The text of the section."""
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
    return "\n".join(lines) + "\n"
