"""matplotlib, imported on first use: the plot functions' shared helpers.

``import posekit.plot`` imports no matplotlib; each plot function calls :func:`pyplot` (or
:func:`axes`), which imports it then, or raises an ImportError that says what to install.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

MISSING = "posekit.plot needs matplotlib: pip install 'posekit[plot]'"

# The colours of a frame's x, y and z axes (the usual red, green, blue triad).
RGB = ("tab:red", "tab:green", "tab:blue")


def pyplot() -> Any:
    """``matplotlib.pyplot``, or an ImportError naming the extra to install."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise ImportError(MISSING, name="matplotlib") from exc
    return plt


def axes(ax: Any, *, three_d: bool = False, figsize: tuple[float, float] = (6.4, 4.8)) -> Any:
    """``ax``, or the axes of a new figure (3D ones when ``three_d``)."""
    plt = pyplot()
    if ax is not None:
        if three_d and getattr(ax, "name", "") != "3d":
            raise ValueError(f"ax: expected 3D axes (projection='3d'), got {type(ax).__name__}")
        return ax
    fig = plt.figure(figsize=figsize)
    return fig.add_subplot(projection="3d") if three_d else fig.add_subplot()


def equal_3d(ax: Any, points: np.ndarray, margin: float = 0.1, *, cube: bool = True) -> None:
    """Equal scales on the three axes of 3D ``ax``, over a box that holds ``points`` and the
    points of earlier calls on the same axes: a cube, or (``cube=False``) the points' own box,
    drawn in its proportions."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    earlier = getattr(ax, "_posekit_reach", None)
    if earlier is not None:
        p = np.concatenate([earlier, p])
    ax._posekit_reach = p  # several plot functions may draw on the same axes
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre = (lo + hi) / 2
    half = np.full(3, max(float((hi - lo).max()) / 2, 1e-9)) if cube else np.maximum((hi - lo) / 2, 1e-9)
    half = (1 + margin) * np.maximum(half, 0.05 * half.max())  # a flat box still shows its thin side
    ax.set_xlim(centre[0] - half[0], centre[0] + half[0])
    ax.set_ylim(centre[1] - half[1], centre[1] + half[1])
    ax.set_zlim(centre[2] - half[2], centre[2] + half[2])
    ax.set_box_aspect(tuple(half / half.max()), zoom=1.1)
    ax.locator_params(nbins=4)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def save(figure: Figure | Axes, directory: str | Path, name: str, dpi: int = 100, *,
         palette: bool = True) -> Path:
    """Write the figure of ``figure`` (a figure or one of its axes) as ``directory/name.png`` and
    close it; returns the path.

    ``palette``: store 256 colours (an octree palette, white kept white), which makes dense
    scatter plots three to five times smaller than full colour.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import tempfile
    >>> from posekit.plot import frames, save
    >>> path = save(frames(np.eye(3)), tempfile.mkdtemp(), "triad")
    >>> path.name, path.read_bytes()[:4] == b"\\x89PNG"
    ('triad.png', True)
    """
    plt = pyplot()
    fig = figure if hasattr(figure, "savefig") else figure.get_figure()
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.png"
    if not palette:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")  # type: ignore[union-attr]
    else:
        from io import BytesIO

        from PIL import Image

        buffer = BytesIO()
        fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")  # type: ignore[union-attr]
        image = Image.open(buffer).convert("RGB").quantize(256, method=Image.Quantize.FASTOCTREE,
                                                           dither=Image.Dither.NONE)
        colours = np.array(image.getpalette(), dtype=np.uint8).reshape(-1, 3)
        colours[colours.min(axis=1) >= 248] = 255  # the octree's near-white cells are the background
        image.putpalette(colours.ravel().tolist())
        image.save(path, optimize=True)
    plt.close(fig)
    return path
