"""``posekit demo`` sections of chapters 1-2: one rotation in every representation, gimbal lock,
half turns, the thesis' formulas, the Meca500 example and SU(2).
"""

import warnings
from typing import Any

import numpy as np

from posekit import GimbalLockWarning, Rotation, euler
from posekit.cli.demo_figure import figure
from posekit.cli.demo_text import arr
from posekit.lie.su2 import stereographic, su2_mobius
from posekit.rotation import rotation_error
from posekit.rotation.elementary import angle_axis, conical, rot_x, rot_z


def representations(plot: str | None = None) -> str:
    """One rotation in every representation (chapters 1-3); with ``plot`` a directory, also the
    figure of its two Euler conventions there."""
    r = Rotation.from_euler("ZYX", [30, 20, 10], degrees=True)
    axis, angle = r.as_axis_angle(degrees=True)
    lines = [
        "One rotation, every representation: intrinsic ZYX (yaw, pitch, roll) = (30, 20, 10) deg",
        f"  quaternion (w, x, y, z)  {arr(r.as_quat())}",
        f"  rotation vector (rad)    {arr(r.as_rotvec())}",
        f"  axis, angle              {arr(axis)}, {angle:.6f} deg",
        f"  modified Rodrigues       {arr(r.as_mrp())}",
        "  matrix                   " + arr(r.as_matrix()).replace("\n", "\n" + " " * 27),
        "  SU(2)                    " + arr(r.as_su2(), 4).replace("\n", "\n" + " " * 27),
    ]
    for seq in ("ZYX", "xyz", "ZYZ", "zxz"):
        lines.append(f"  Euler {seq}                {arr(r.as_euler(seq, degrees=True))} deg")
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "representations", _conventions) if plot is not None else "")


def _panels(rows: list[list[tuple[str, Rotation]]], title: str) -> Any:
    """One 3D panel a rotation: its frame over the fixed axes (faint), rows of panels."""
    from posekit.plot import frames, pyplot

    cols = max(len(row) for row in rows)
    fig = pyplot().figure(figsize=(2.6 * cols, 2.9 * len(rows) + 0.6))
    for i, row in enumerate(rows):
        for j, (label, r) in enumerate(row):
            ax = fig.add_subplot(len(rows), cols, i * cols + j + 1, projection="3d")
            frames(Rotation.identity(), ax, legend=False, alpha=0.25)
            frames(r, ax, legend=i == 0 and j == 0)
            ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(-1, 1), xticks=[-1, 0, 1], yticks=[-1, 0, 1],
                   zticks=[-1, 0, 1])
            ax.set_box_aspect((1, 1, 1))
            ax.set_title(label, fontsize=9)
            ax.tick_params(labelsize=7, pad=0)
            for name in ("x", "y", "z"):
                getattr(ax, f"set_{name}label")(name, labelpad=-6)
    fig.suptitle(title, fontsize=10)
    return fig


def _conventions() -> Any:
    """Intrinsic ZYX (30, 20, 10) deg one turn at a time, beside extrinsic xyz (10, 20, 30) deg."""
    z, y, x = (Rotation.from_euler(a, d, degrees=True) for a, d in (("z", 30), ("y", 20), ("x", 10)))
    return _panels(
        [[("I", Rotation.identity()), ("Z 30", z), ("Z 30, Y' 20", z * y),
          ("Z 30, Y' 20, X'' 10", z * y * x)],
         [("I", Rotation.identity()), ("x 10", x), ("x 10, y 20", y * x), ("x 10, y 20, z 30", z * y * x)]],
        "One rotation, two Euler conventions (the fixed axes faint). Top: intrinsic ZYX (30, 20, 10) deg,\n"
        "each turn about the axes already turned. Bottom: extrinsic xyz (10, 20, 30) deg, each about the "
        "fixed axes.\nBoth end in the same frame.")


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
        lines.append(f"  {delta:7.0e}  {arr(a, 9):<42}  {ours:7.1e}   {peer:7.1e}"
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
        lines.append(f"  pi - {delta:5.0e}: angle {float(phi):.15f}, axis {arr(axis, 15)}")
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
        "  Rot(z, 90 deg) Rot(x, 90 deg) e_y  = " + arr(zx @ [0, 1, 0]),
        "  conical R(pi/2 z) (1, 0, 0)       = " + arr(conical([0, 0, np.pi / 2], r)),
        "  ZYZ (0.1, 0.5, 0.2) with rates (1, 2, 3) rad/s:",
        "    omega in space " + arr(euler.angular_velocity("ZYZ", [0.1, 0.5, 0.2], [1, 2, 3])),
        "    omega in body  " + arr(euler.angular_velocity("ZYZ", [0.1, 0.5, 0.2], [1, 2, 3], frame="body")),
        "  Euler to Euler (1.6.3): xyz (10, 20, 30) deg -> ZXZ "
        + arr(euler.convert([10, 20, 30], "xyz", "ZXZ", degrees=True)) + " deg",
    ]
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "thesis-formulas", _product_figure) if plot is not None else "")


def _product_figure() -> Any:
    """I, Rot(x, 90), Rot(z, 90) Rot(x, 90) (the right factor acts first) and the other order."""
    x, z = Rotation.from_matrix(rot_x(90, degrees=True)), Rotation.from_matrix(rot_z(90, degrees=True))
    image = tuple(int(c) for c in np.rint((z * x).apply([0, 1, 0])))
    return _panels([[("I", Rotation.identity()), ("Rot(x, 90)", x), ("Rot(z, 90) Rot(x, 90)", z * x),
                     ("Rot(x, 90) Rot(z, 90)", x * z)]],
                   "Elementary rotations (1.2): Rot(z, 90 deg) Rot(x, 90 deg) turns about x first, then "
                   f"about the fixed z;\nit sends e_y to {image} (its green axis). The other order (right) "
                   "is another rotation.")


def meca500(plot: str | None = None) -> str:
    """The worked example of 1.3.4: a dispensing valve on a Meca500 flange; with ``plot``, the
    flange's frame, the frame after the first turn, and the valve's."""
    r = Rotation.from_euler("ZY", [45, 45], degrees=True)
    text = (
        "Meca500 dispensing valve (1.3.4): 45 deg about the flange z, then the valve axis 45 deg\n"
        f"  mobile XYZ Euler angles {arr(r.as_euler('XYZ', degrees=True), 4)} deg; the tool axis "
        f"{arr(r.apply([0, 0, 1]), 4)}\n"
        "  (the third angle spins the axisymmetric tool about its own axis and is free)\n"
    )
    return text + (figure(plot, "meca500", _tool_figure) if plot is not None else "")


def _tool_figure() -> Any:
    """The flange, the flange turned 45 deg about its z, and the valve tilted 45 deg about y'."""
    z = Rotation.from_euler("Z", 45, degrees=True)
    valve = Rotation.from_euler("ZY", [45, 45], degrees=True)
    fig = _panels([[("flange", Rotation.identity()), ("Z 45", z), ("Z 45, then Y' 45: the valve", valve)]],
                  "Meca500 dispensing valve (1.3.4): 45 deg about the flange's z, then 45 deg about the "
                  "new y.\nThe valve's z (blue, dashed on) is the tool axis; its spin about it is free.")
    axis = valve.apply([0.0, 0.0, 1.0])
    ax = fig.axes[-1]
    shown = ", ".join(f"{c:.3f}" for c in axis)
    ax.plot(*np.stack([np.zeros(3), 1.4 * axis], axis=1), "k--", lw=1, label=f"tool axis ({shown})")
    ax.legend(loc="upper left", fontsize=7)
    return fig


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
