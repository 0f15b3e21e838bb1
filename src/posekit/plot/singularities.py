"""Conversions near their singularities: the error against the distance to it, posekit beside
scipy (and beside the thesis' formula for a half turn), as a median line inside a 5-95 % band
over random rotations at each distance."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from posekit.plot._backend import axes
from posekit.rotation import Rotation, rotation_error

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["gimbal_lock", "half_turn"]

FLOOR = 1e-17
"""Errors below this (exact zeros) are drawn at it, so that a log scale can show them."""


def _bands(ax: Axes, distance: np.ndarray, errors: dict[str, np.ndarray]) -> None:
    """One median line and one 5-95 % band per method; ``errors[name]`` has shape (D, samples)."""
    for name, e in errors.items():
        e = np.maximum(e, FLOOR)
        lo, mid, hi = np.quantile(e, [0.05, 0.5, 0.95], axis=1)
        (line,) = ax.plot(distance, mid, "o-", ms=3, label=f"{name} (median)")
        ax.fill_between(distance, lo, hi, color=line.get_color(), alpha=0.25, label=f"{name} (5-95 %)")
    ax.axhline(np.finfo(float).eps, color="0.4", ls=":", lw=1, label="machine epsilon")
    ax.text(0.01, 0.01, f"exact results (error 0) are drawn at {FLOOR:.0e}", transform=ax.transAxes,
            fontsize=7, color="0.4")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=8)


def _distances(lo: float, hi: float) -> np.ndarray:
    return np.logspace(np.log10(lo), np.log10(hi), 31)


def gimbal_lock(ax: Axes | None = None, *, samples: int = 200, seed: int = 0) -> Axes:
    """The error of R -> ZYX Euler angles -> R against the distance to gimbal lock (thesis 1.6.2).

    At each distance d from 1e-16 to 1e-1 rad, ``samples`` rotations with random yaw and roll and
    pitch +-(pi/2 - d) go to angles and back, by posekit and by scipy; the error is the angle
    between the rotation and its round trip. Near the lock the angles are ill-conditioned but
    the rotation they make need not be.

    Returns
    -------
    The axes (log-log).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = gimbal_lock(samples=20)
    >>> len(ax.collections)  # a band for posekit and one for scipy
    2
    """
    from scipy.spatial.transform import Rotation as SciRot

    rng = np.random.default_rng(seed)
    distance = _distances(1e-16, 1e-1)
    ours, theirs = np.empty((len(distance), samples)), np.empty((len(distance), samples))
    for k, d in enumerate(distance):
        sign = rng.choice([-1.0, 1.0], samples)
        angles = np.column_stack([rng.uniform(-np.pi, np.pi, samples), sign * (np.pi / 2 - d),
                                  rng.uniform(-np.pi, np.pi, samples)])
        m = SciRot.from_euler("ZYX", angles).as_matrix()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # both warn near the lock; the figure is about it
            back = Rotation.from_euler("ZYX", Rotation.from_matrix(m).as_euler("ZYX")).as_matrix()
            peer = SciRot.from_euler("ZYX", SciRot.from_matrix(m).as_euler("ZYX")).as_matrix()
        ours[k], theirs[k] = rotation_error(back, m), rotation_error(peer, m)
    ax = axes(ax)
    _bands(ax, distance, {"posekit": ours, "scipy": theirs})
    ax.set_xlabel("distance to gimbal lock, pi/2 - |pitch| (rad)")
    ax.set_ylabel("rotation error of R -> angles -> R (rad)")
    ax.set_title(f"ZYX Euler angles near gimbal lock ({samples} random rotations per distance)")
    return ax


def _skew_axis(m: np.ndarray) -> np.ndarray:
    """The direction of the thesis' axis n = vee(A - A') / (2 sin phi) (1.2.1), the figure's foil:
    near a half turn the skew part vanishes and rounding is all that is left of it."""
    v = np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], axis=1)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _axis_error(n: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Angle between axes, up to sign (at a half turn n and -n are the same rotation)."""
    return np.arctan2(np.linalg.norm(np.cross(n, truth), axis=1), np.abs((n * truth).sum(axis=1)))


def half_turn(ax: Axes | None = None, *, samples: int = 200, seed: int = 0) -> Axes:
    """The error of the axis read from a rotation matrix against the distance pi - phi of its
    angle to a half turn (thesis 1.2.1): posekit, scipy and the skew-part formula.

    Returns
    -------
    The axes (log-log).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = half_turn(samples=20)
    >>> [t.get_text() for t in ax.get_legend().get_texts()][:2]
    ['posekit (median)', 'posekit (5-95 %)']
    """
    from scipy.spatial.transform import Rotation as SciRot

    from posekit.rotation.elementary import angle_axis

    rng = np.random.default_rng(seed)
    distance = _distances(1e-15, 1e-1)
    methods: dict[str, Callable[[np.ndarray], np.ndarray]] = {
        "posekit": lambda m: angle_axis(m)[1],
        "scipy": lambda m: SciRot.from_matrix(m).as_rotvec(),
        "skew part / (2 sin phi)": _skew_axis,
    }
    errors = {name: np.empty((len(distance), samples)) for name in methods}
    for k, d in enumerate(distance):
        truth = rng.normal(size=(samples, 3))
        truth /= np.linalg.norm(truth, axis=1, keepdims=True)
        m = SciRot.from_rotvec((np.pi - d) * truth).as_matrix()
        for name, method in methods.items():
            errors[name][k] = _axis_error(method(m), truth)
    ax = axes(ax)
    _bands(ax, distance, errors)
    ax.set_xlabel("distance to a half turn, pi - phi (rad)")
    ax.set_ylabel("axis error (rad)")
    ax.set_title(f"Axis of a rotation matrix near a half turn ({samples} random axes per distance)")
    return ax
