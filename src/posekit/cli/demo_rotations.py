"""``posekit demo`` sections of chapters 1-2: one rotation in every representation, gimbal lock,
half turns, the thesis' formulas, the Meca500 example and SU(2).
"""

import warnings

import numpy as np

from posekit import GimbalLockWarning, Rotation, euler
from posekit.lie.su2 import stereographic, su2_mobius
from posekit.rotation import rotation_error
from posekit.rotation.elementary import angle_axis, conical, rot_x, rot_z


def _arr(a: np.ndarray, digits: int = 6) -> str:
    return np.array2string(np.asarray(a), precision=digits, suppress_small=True, separator=", ")


def representations() -> str:
    """One rotation in every representation (chapters 1-3)."""
    r = Rotation.from_euler("ZYX", [30, 20, 10], degrees=True)
    axis, angle = r.as_axis_angle(degrees=True)
    lines = [
        "One rotation, every representation: intrinsic ZYX (yaw, pitch, roll) = (30, 20, 10) deg",
        f"  quaternion (w, x, y, z)  {_arr(r.as_quat())}",
        f"  rotation vector (rad)    {_arr(r.as_rotvec())}",
        f"  axis, angle              {_arr(axis)}, {angle:.6f} deg",
        f"  modified Rodrigues       {_arr(r.as_mrp())}",
        "  matrix                   " + _arr(r.as_matrix()).replace("\n", "\n" + " " * 27),
        "  SU(2)                    " + _arr(r.as_su2(), 4).replace("\n", "\n" + " " * 27),
    ]
    for seq in ("ZYX", "xyz", "ZYZ", "zxz"):
        lines.append(f"  Euler {seq}                {_arr(r.as_euler(seq, degrees=True))} deg")
    return "\n".join(lines) + "\n"


def gimbal_lock() -> str:
    """Angles near gimbal lock still reproduce the rotation to rounding (1.6.2)."""
    from scipy.spatial.transform import Rotation as SciRot

    lines = [
        "Gimbal lock: ZYX with pitch 90 deg - delta; error (rad) of R -> angles -> R",
        "  delta    posekit angles                              posekit   scipy",
    ]
    for delta in (1e-4, 1e-7, 1e-10, 0.0):
        r = Rotation.from_euler("ZYX", [0.3, np.pi / 2 - delta, 0.2])
        m = r.as_matrix()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            a = r.as_euler("ZYX")
            theirs = SciRot.from_matrix(m).as_euler("ZYX")
        ours = rotation_error(Rotation.from_euler("ZYX", a).as_matrix(), m)
        peer = rotation_error(SciRot.from_euler("ZYX", theirs).as_matrix(), m)
        warned = any(issubclass(w.category, GimbalLockWarning) for w in caught)
        lines.append(f"  {delta:7.0e}  {_arr(a, 9):<42}  {ours:7.1e}   {peer:7.1e}"
                     + ("  (GimbalLockWarning)" if warned else ""))
    return "\n".join(lines) + "\n"


def half_turns() -> str:
    """Axis and angle of a matrix at and near pi, where the skew part vanishes (1.2.1)."""
    lines = ["Axis and angle near a half turn (the thesis' skew-part formula divides by sin(phi) -> 0)"]
    n = np.array([1.0, 2.0, 2.0]) / 3.0
    for delta in (1e-2, 1e-8, 0.0):
        m = Rotation.from_rotvec((np.pi - delta) * n).as_matrix()
        phi, axis = angle_axis(m)
        lines.append(f"  pi - {delta:5.0e}: angle {float(phi):.15f}, axis {_arr(axis, 15)}")
    return "\n".join(lines) + "\n"


def thesis_formulas() -> str:
    """Elementary rotations (1.2), the conical transformation (1.2.2), Euler rates (1.3.3)."""
    r = [1.0, 0.0, 0.0]
    zx = rot_z(90, degrees=True) @ rot_x(90, degrees=True)
    lines = [
        "Thesis formulas",
        "  Rot(z, 90 deg) Rot(x, 90 deg) e_y  = " + _arr(zx @ [0, 1, 0]),
        "  conical R(pi/2 z) (1, 0, 0)       = " + _arr(conical([0, 0, np.pi / 2], r)),
        "  ZYZ (0.1, 0.5, 0.2) with rates (1, 2, 3) rad/s:",
        "    omega in space " + _arr(euler.angular_velocity("ZYZ", [0.1, 0.5, 0.2], [1, 2, 3])),
        "    omega in body  " + _arr(euler.angular_velocity("ZYZ", [0.1, 0.5, 0.2], [1, 2, 3], frame="body")),
        "  Euler to Euler (1.6.3): xyz (10, 20, 30) deg -> ZXZ "
        + _arr(euler.convert([10, 20, 30], "xyz", "ZXZ", degrees=True)) + " deg",
    ]
    return "\n".join(lines) + "\n"


def meca500() -> str:
    """The worked example of 1.3.4: a dispensing valve on a Meca500 flange."""
    r = Rotation.from_euler("ZY", [45, 45], degrees=True)
    return (
        "Meca500 dispensing valve (1.3.4): 45 deg about the flange z, then the valve axis 45 deg\n"
        f"  mobile XYZ Euler angles {_arr(r.as_euler('XYZ', degrees=True), 4)} deg; the tool axis "
        f"{_arr(r.apply([0, 0, 1]), 4)}\n"
        "  (the third angle spins the axisymmetric tool about its own axis and is free)\n"
    )


def su2() -> str:
    """SU(2) and its Mobius action on the isotropic parameter (2.2)."""
    r = Rotation.from_rotvec([0.3, -0.2, 0.9])
    u = r.as_su2()
    n = np.array([0.0, 0.6, 0.8])
    lhs = complex(su2_mobius(u, stereographic(n)))
    rhs = complex(stereographic(r.apply(n)))
    return (
        "SU(2): the rotation's matrix U acts on the stereographic image w of a direction n\n"
        f"  Mobius U(w(n)) = {lhs:.12f}\n  w(R n)         = {rhs:.12f}\n"
    )
