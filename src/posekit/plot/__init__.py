"""Figures of posekit's ideas (the ``plot`` extra: ``pip install 'posekit[plot]'``).

``import posekit.plot`` imports no matplotlib: each function imports it when called (or raises
an ImportError that names the extra). Every function takes ``ax=None`` (a new figure's axes,
3D where the figure needs them) and returns the axes it drew on. ``posekit demo --plot DIR``
draws one figure per demo section with them.
"""

from typing import TYPE_CHECKING

from posekit._core.lazy import attributes

if TYPE_CHECKING:
    from posekit.plot._backend import pyplot, save
    from posekit.plot.p3p_study import p3p_histograms
    from posekit.plot.poses import frames, trajectory
    from posekit.plot.residuals import registration, reprojection
    from posekit.plot.riemann import mobius
    from posekit.plot.scenes import contour_scene, plane_scene
    from posekit.plot.singularities import gimbal_lock, half_turn
    from posekit.plot.sphere import rotation_sphere

_WHERE = {
    "pyplot": "posekit.plot._backend",
    "save": "posekit.plot._backend",
    "p3p_histograms": "posekit.plot.p3p_study",
    "frames": "posekit.plot.poses",
    "trajectory": "posekit.plot.poses",
    "registration": "posekit.plot.residuals",
    "reprojection": "posekit.plot.residuals",
    "mobius": "posekit.plot.riemann",
    "contour_scene": "posekit.plot.scenes",
    "plane_scene": "posekit.plot.scenes",
    "gimbal_lock": "posekit.plot.singularities",
    "half_turn": "posekit.plot.singularities",
    "rotation_sphere": "posekit.plot.sphere",
}

__all__ = [
    "contour_scene",
    "frames",
    "gimbal_lock",
    "half_turn",
    "mobius",
    "p3p_histograms",
    "plane_scene",
    "pyplot",
    "registration",
    "reprojection",
    "rotation_sphere",
    "save",
    "trajectory",
]

__getattr__, __dir__ = attributes(__name__, _WHERE)
