"""The figure of a ``posekit demo`` section: drawn with :mod:`posekit.plot` into ``DIR/<section>.png``."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from posekit.cli.errors import CommandError


def figure(plot: str, name: str, draw: Callable[[], Any]) -> str:
    """Draw a section's figure (``draw`` returns the figure or one of its axes), save it as
    ``plot/name.png`` and return the line that says where; without matplotlib, a CommandError
    that says what to install."""
    try:
        import matplotlib

        matplotlib.use("Agg")  # files, not windows
        from posekit.plot import save

        path = save(draw(), plot, name)
    except ImportError as exc:
        if exc.name is None or not exc.name.startswith("matplotlib"):
            raise
        raise CommandError("--plot needs matplotlib: pip install 'posekit[plot]'") from exc
    return f"  figure: {path}\n"
