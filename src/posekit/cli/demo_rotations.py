"""``posekit demo`` sections of chapters 1-2: one rotation in every representation, gimbal lock,
half turns, the thesis' formulas, the Meca500 example and SU(2).
"""

import warnings
from typing import Any

import numpy as np

from posekit import GimbalLockWarning, RigidTransform, Rotation, euler
from posekit.cli.demo_figure import figure
from posekit.lie.su2 import stereographic, su2_mobius
from posekit.rotation import rotation_error
from posekit.rotation.elementary import angle_axis, conical, rot_x, rot_z


def _arr(a: np.ndarray, digits: int = 6) -> str:
    return np.array2string(np.asarray(a), precision=digits, suppress_small=True, separator=", ")


def representations(plot: str | None = None) -> str:
    """One rotation in every representation (chapters 1-3); with ``plot`` a directory, also the
    figure of its two Euler conventions there."""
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
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "representations", _conventions) if plot is not None else "")


def _placed(rotations: list[Rotation], height: float = 0.0) -> RigidTransform:
    """The rotations as poses in a row along x at ``height``, 3 apart."""
    at = np.array([[3.0 * k, 0.0, height] for k in range(len(rotations))])
    return RigidTransform(Rotation.concatenate(rotations), at)


def _conventions() -> Any:
    """Intrinsic ZYX (30, 20, 10) deg one turn at a time, beside extrinsic xyz (10, 20, 30) deg."""
    from posekit.plot import frames

    z, y, x = (Rotation.from_euler(a, d, degrees=True) for a, d in (("z", 30), ("y", 20), ("x", 10)))
    ax = frames(_placed([Rotation.identity(), z, z * y, z * y * x], 2.6), length=0.9,
                labels=["I", "Z 30", "Z 30, Y' 20", "Z 30, Y' 20, X'' 10"])
    frames(_placed([Rotation.identity(), x, y * x, z * y * x]), ax, length=0.9, legend=False,
           labels=["I", "x 10", "x 10, y 20", "x 10, y 20, z 30"])
    ax.set_title("One rotation, two Euler conventions. Top: intrinsic ZYX (30, 20, 10) deg, each turn\n"
                 "about the already turned axes. Bottom: extrinsic xyz (10, 20, 30) deg, each about the\n"
                 "fixed axes. Both end in the same frame", fontsize=9)
    ax.view_init(elev=12, azim=-75)
    ax.figure.set_size_inches(9, 5.5)
    return ax


def gimbal_lock(plot: str | None = None) -> str:
    """Angles near gimbal lock still reproduce the rotation to rounding (1.6.2); with ``plot``, the
    error against the distance to the lock, posekit beside scipy."""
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
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "gimbal-lock", _gimbal_figure) if plot is not None else "")


def _gimbal_figure() -> Any:
    from posekit.plot import gimbal_lock as draw

    return draw()


def half_turns(plot: str | None = None) -> str:
    """Axis and angle of a matrix at and near pi, where the skew part vanishes (1.2.1); with
    ``plot``, the axis error against pi - phi beside scipy's and the skew-part formula's."""
    lines = ["Axis and angle near a half turn (the thesis' skew-part formula divides by sin(phi) -> 0)"]
    n = np.array([1.0, 2.0, 2.0]) / 3.0
    for delta in (1e-2, 1e-8, 0.0):
        m = Rotation.from_rotvec((np.pi - delta) * n).as_matrix()
        phi, axis = angle_axis(m)
        lines.append(f"  pi - {delta:5.0e}: angle {float(phi):.15f}, axis {_arr(axis, 15)}")
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "half-turns", _half_turn_figure) if plot is not None else "")


def _half_turn_figure() -> Any:
    from posekit.plot import half_turn

    return half_turn()


def thesis_formulas(plot: str | None = None) -> str:
    """Elementary rotations (1.2), the conical transformation (1.2.2), Euler rates (1.3.3); with
    ``plot``, the frames of the product Rot(z, 90 deg) Rot(x, 90 deg) built factor by factor."""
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
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "thesis-formulas", _product_figure) if plot is not None else "")


def _product_figure() -> Any:
    """I, Rot(x, 90), Rot(z, 90) Rot(x, 90) (the right factor acts first) and the other order."""
    from posekit.plot import frames

    x, z = Rotation.from_matrix(rot_x(90, degrees=True)), Rotation.from_matrix(rot_z(90, degrees=True))
    ax = frames(_placed([Rotation.identity(), x, z * x, x * z]),
                labels=["I", "Rot(x, 90)", "Rot(z, 90) Rot(x, 90)", "Rot(x, 90) Rot(z, 90)"])
    image = tuple(int(c) for c in np.rint((z * x).apply([0, 1, 0])))
    ax.set_title("Elementary rotations (1.2): Rot(z, 90 deg) Rot(x, 90 deg) turns about x first, then\n"
                 f"about the fixed z; it sends e_y to {image} (its green "
                 "axis). The other order (right) is another rotation", fontsize=9)
    ax.view_init(elev=20, azim=-70)
    ax.figure.set_size_inches(9, 5)
    return ax


def meca500(plot: str | None = None) -> str:
    """The worked example of 1.3.4: a dispensing valve on a Meca500 flange; with ``plot``, the
    flange's frame, the frame after the first turn, and the valve's."""
    r = Rotation.from_euler("ZY", [45, 45], degrees=True)
    text = (
        "Meca500 dispensing valve (1.3.4): 45 deg about the flange z, then the valve axis 45 deg\n"
        f"  mobile XYZ Euler angles {_arr(r.as_euler('XYZ', degrees=True), 4)} deg; the tool axis "
        f"{_arr(r.apply([0, 0, 1]), 4)}\n"
        "  (the third angle spins the axisymmetric tool about its own axis and is free)\n"
    )
    return text + (figure(plot, "meca500", _tool_figure) if plot is not None else "")


def _tool_figure() -> Any:
    """The flange, the flange turned 45 deg about its z, and the valve tilted 45 deg about y'."""
    from posekit.plot import frames

    z = Rotation.from_euler("Z", 45, degrees=True)
    valve = Rotation.from_euler("ZY", [45, 45], degrees=True)
    poses = _placed([Rotation.identity(), z, valve])
    ax = frames(poses, labels=["flange", "Z 45", "Z 45, Y' 45: valve"])
    axis = valve.apply([0.0, 0.0, 1.0])
    tip = poses.translation[2]
    ax.plot(*np.stack([tip, tip + 1.6 * axis], axis=1), "k--", lw=1,
            label=f"tool axis {_arr(axis, 3)}")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("Meca500 dispensing valve (1.3.4): 45 deg about the flange's z, then 45 deg about\n"
                 "the new y; the valve's z (blue) is the tool axis, its spin about it is free", fontsize=9)
    ax.view_init(elev=20, azim=-70)
    ax.figure.set_size_inches(8, 5)
    return ax


def su2(plot: str | None = None) -> str:
    """SU(2) and its Mobius action on the isotropic parameter (2.2); with ``plot``, the action on
    the stereographic images of the sphere's parallels and meridians."""
    r = Rotation.from_rotvec([0.3, -0.2, 0.9])
    u = r.as_su2()
    n = np.array([0.0, 0.6, 0.8])
    lhs = complex(su2_mobius(u, stereographic(n)))
    rhs = complex(stereographic(r.apply(n)))
    text = (
        "SU(2): the rotation's matrix U acts on the stereographic image w of a direction n\n"
        f"  Mobius U(w(n)) = {lhs:.12f}\n  w(R n)         = {rhs:.12f}\n"
    )
    return text + (figure(plot, "su2", lambda: _mobius_figure(r, n)) if plot is not None else "")


def _mobius_figure(r: Rotation, n: np.ndarray) -> Any:
    from posekit.plot import mobius

    ax = mobius(r, directions=[n])
    ax.set_title("SU(2) (2.2): the rotation R = exp([0.3, -0.2, 0.9]^) moves the stereographic image\n"
                 "w = (n_x - i n_y) / (1 - n_z) of each direction by the Mobius map of its matrix U",
                 fontsize=9)
    return ax
