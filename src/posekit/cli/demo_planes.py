"""``posekit demo --section planes``: Faugeras' recognition of a part from planes (thesis 4.5).

A seeded scene of the bundled cast part on a table among boxes, scanned by the simulated laser
rangefinder (three cameras, 1 mm range noise); then the whole chain: triangulation of the spots,
the surface, its planar patches, the interpretation-tree search with the Kalman filter, and the
pose with its covariance. With ``--plot DIR`` (matplotlib) it draws the point cloud, the patches
and the recognised part in its estimated pose into DIR/planes.png.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from posekit.cli.demo_figure import figure
from posekit.cli.demo_text import arr


def planes(plot: str | None = None) -> str:
    """The text of the section; the figure too when ``plot`` names a directory."""
    from posekit.estimate.planes import pose_from_planes
    from posekit.estimate.planes.pipeline import recognize_scan
    from posekit.estimate.planes.scene import simulate_scan
    from posekit.rotation import rotation_error

    scan = simulate_scan(2026)
    start = time.perf_counter()
    found = recognize_scan(scan)
    elapsed = time.perf_counter() - start
    rec, patches = found.recognition, found.patches
    part = scan.model
    r_true, t_true = scan.pose.rotation.as_matrix(), scan.pose.translation
    labels = scan.labels[found.triangulation.valid]
    lines = [
        f"Scene: the {part.name} ({len(part.names)} faces) on a table with {len(scan.boxes)} boxes, "
        f"{len(scan)} laser spots seen by {len(scan.rig.cameras)} cameras",
        f"  pixel noise {scan.rig.pixel_sigma[0]:.2f} px for {scan.range_noise:.1f} mm RMS range noise; "
        f"{len(patches)} planar patches (noise estimate {patches.noise:.2f} mm)",
        "  patch  area mm^2  normal                  paired with        truth",
    ]
    for i in range(len(patches)):
        v, c = np.unique(labels[patches.point_labels == i], return_counts=True)
        truth = int(v[np.argmax(c)]) if len(v) else -1
        name = part.names[truth] if truth >= 0 else "table/clutter"
        got = rec.scene_labels[i]
        paired = part.names[got] if got >= 0 else "none"
        lines.append(f"  {i:5d}  {patches.areas[i]:9.0f}  {arr(patches.planes[i, :3], 3):22}  "
                     f"{paired:17}  {name}")
    sd = np.sqrt(np.diag(rec.covariance))
    lines += [
        f"Recognition: {len(rec.pairs)} pairings, score eps_n = {rec.score:.2f}, "
        f"{rec.hypotheses} sequence(s) scored; whole chain {elapsed:.2f} s",
        f"  rotation error {np.degrees(rotation_error(rec.R, r_true)):.3f} deg "
        f"(1-sigma {np.degrees(np.linalg.norm(sd[:3])):.3f} deg); translation error "
        f"{np.linalg.norm(rec.t - t_true):.3f} mm (1-sigma {np.linalg.norm(sd[3:]):.3f} mm)",
    ]
    # The closed form on exact planes (thesis 4.5.2).
    faces = [1, 2, 8, 9]
    moved = np.column_stack([part.planes[faces, :3] @ r_true.T,
                             part.planes[faces, 3] + part.planes[faces, :3] @ r_true.T @ t_true])
    exact = pose_from_planes(part.planes[faces], moved)
    lines.append(f"pose_from_planes on 4 exact planes: rotation error "
                 f"{rotation_error(exact.R, r_true):.1e} rad, translation error "
                 f"{np.abs(exact.t - t_true).max():.1e} mm")
    text = "\n".join(lines) + "\n"
    return text + (figure(plot, "planes", lambda: _figure(found, scan)) if plot is not None else "")


def _figure(found: Any, scan: Any) -> Any:
    """Point cloud, patches and the part in its estimated pose, near the part."""
    from posekit.plot import plane_scene, pyplot

    pts, lab = found.surface.points, found.patches.point_labels
    near = np.linalg.norm(pts[:, :2] - found.recognition.t[:2], axis=1) < 180
    fig = pyplot().figure(figsize=(15, 5.2))
    views = [("the scan's points (1 mm range noise)", {}),
             ("its planar patches, one colour each", {"labels": lab[near]}),
             ("the part recognised, in its estimated pose",
              {"model": scan.model, "pose": found.recognition.pose})]
    for k, (title, extra) in enumerate(views):
        ax = plane_scene(pts[near], fig.add_subplot(1, 3, k + 1, projection="3d"), title=title, every=2,
                         **extra)
        ax.view_init(elev=35, azim=-70)
    fig.suptitle(f"Recognition from planes (4.5): the {scan.model.name} on a table among boxes, scanned by "
                 "the laser rangefinder (the part's surroundings, 180 mm around it)")
    fig.tight_layout()
    return fig
