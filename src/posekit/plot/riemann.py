"""SU(2) as Mobius maps of the stereographic plane (thesis 2.2): a rotation of the sphere moves
the stereographic image w of every direction by w -> (a w + b) / (c w + d)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.plot._backend import axes
from posekit.rotation import Rotation

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["mobius"]

REACH = 3.0
"""Half-width of the drawn part of the plane (the images of directions near n = +z go far out)."""


def _grid(lines: int = 7, samples: int = 181) -> list[np.ndarray]:
    """Parallels and meridians of the unit sphere, each (samples, 3)."""
    s = np.linspace(0.0, 2 * np.pi, samples)
    out = []
    for polar in np.linspace(0.0, np.pi, lines + 2)[1:-1]:
        out.append(np.column_stack([np.sin(polar) * np.cos(s), np.sin(polar) * np.sin(s),
                                    np.full(samples, np.cos(polar))]))
    p = np.linspace(0.0, np.pi, samples)
    for azimuth in np.linspace(0.0, np.pi, lines, endpoint=False):
        out.append(np.column_stack([np.sin(p) * np.cos(azimuth), np.sin(p) * np.sin(azimuth), np.cos(p)]))
        out.append(np.column_stack([np.sin(p) * np.cos(azimuth + np.pi), np.sin(p) * np.sin(azimuth + np.pi),
                                    np.cos(p)]))
    return out


def _plane(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real and imaginary parts, broken (NaN) where the curve leaves the drawn square."""
    far = ~np.isfinite(w) | (np.abs(w) > 8 * REACH)
    w = np.where(far, np.nan, w)
    return w.real, w.imag


def mobius(rotation: Rotation, ax: Axes | None = None, *, directions: Any = None) -> Axes:
    """The stereographic images of the sphere's parallels and meridians (grey) and their images
    under the Mobius map of ``rotation``'s SU(2) matrix (blue), which are the images of the
    rotated sphere's lines; ``directions`` n are marked at w(n) with an arrow to U(w(n)).

    Parameters
    ----------
    rotation : Rotation
        One rotation.
    ax : matplotlib axes, optional
        Where to draw (default: a new figure's axes).
    directions : array_like, shape (K, 3), optional
        Unit directions to mark.

    Returns
    -------
    The axes: the complex plane of w = (n_x - i n_y) / (1 - n_z), equal scales.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = mobius(Rotation.from_rotvec([0.0, 0.0, 0.5]), directions=[[0.0, 0.6, 0.8]])
    >>> len(ax.lines)  # 21 lines of the sphere, their 21 images, the marked direction before and after
    44
    """
    from posekit.lie.su2 import stereographic, su2_mobius

    u = rotation.as_su2()
    ax = axes(ax, figsize=(6.4, 6.4))
    for k, line in enumerate(_grid()):
        w = stereographic(line)
        ax.plot(*_plane(w), color="0.75", lw=0.8, label="parallels and meridians" if k == 0 else None)
        ax.plot(*_plane(su2_mobius(u, w)), color="tab:blue", lw=0.8,
                label="their images U(w), = w(R n)" if k == 0 else None)
    if directions is not None:
        n = np.asarray(directions, dtype=float).reshape(-1, 3)
        before, after = stereographic(n), su2_mobius(u, stereographic(n))
        ax.plot(before.real, before.imag, "o", color="k", label="w(n)")
        ax.plot(after.real, after.imag, "o", color="tab:red", label="U(w(n)) = w(R n)")
        for b, a in zip(before, after, strict=True):
            ax.annotate("", xy=(a.real, a.imag), xytext=(b.real, b.imag),
                        arrowprops={"arrowstyle": "->", "color": "tab:red"})
    reach = REACH
    if directions is not None:
        marked = np.concatenate([before, after])
        reach = max(reach, 1.15 * float(np.abs(marked[np.isfinite(marked)]).max(initial=0.0)))
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_xlabel("Re w")
    ax.set_ylabel("Im w")
    ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
    return ax
