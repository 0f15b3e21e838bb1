"""The estimation figures: P3P histograms, PnP reprojections (against OpenCV's projectPoints),
registration residuals (against scipy), the contour and the plane scenes."""

from types import SimpleNamespace

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRot

from posekit import RigidTransform, Rotation
from posekit.camera import PinholeCamera
from posekit.plot import contour_scene, p3p_histograms, plane_scene, registration, reprojection, save

CAMERA = PinholeCamera(800.0, 800.0, 320.0, 240.0)


def _pose(rotvec, t):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = SciRot.from_rotvec(rotvec).as_matrix(), t
    return m


def test_p3p_histograms_draw_the_counts_merged(tmp_path):
    edges = np.logspace(-16, 0, 17)
    hist = np.arange(32.0).reshape(2, 16)
    panels = p3p_histograms({"a": SimpleNamespace(hist=hist), "b": SimpleNamespace(hist=2 * hist)}, edges,
                            ["random", "best"], merge=5, title="ADE")
    assert [p.get_title() for p in panels] == ["a", "b"]
    values, drawn_edges, _ = panels[1].patches[0].get_data()
    np.testing.assert_allclose(values, [2 * sum(range(a, min(a + 5, 16))) for a in (0, 5, 10, 15)])
    np.testing.assert_allclose(drawn_edges, edges[[0, 5, 10, 15, 16]])
    assert save(panels[0], tmp_path, "p3p").stat().st_size > 1000


def test_p3p_histograms_bad_input():
    with pytest.raises(ValueError, match=r"stats\['a'\].hist: expected shape \(2, 16\), got \(2, 3\)"):
        p3p_histograms({"a": SimpleNamespace(hist=np.ones((2, 3)))}, np.logspace(-16, 0, 17), ["r", "b"])
    with pytest.raises(ValueError, match="merge: expected a positive integer, got 0"):
        p3p_histograms({"a": SimpleNamespace(hist=np.ones((1, 16)))}, np.logspace(-16, 0, 17), ["r"], merge=0)


def test_reprojection_matches_opencv(tmp_path):
    g = np.random.default_rng(5)
    world = np.column_stack([g.uniform(-1, 1, (30, 2)), g.uniform(4, 6, 30)])
    rotvec, t = np.array([0.05, -0.1, 0.02]), np.array([0.1, 0.0, 0.5])
    cv, _ = cv2.projectPoints(world, rotvec, t, CAMERA.K, None)
    cv = cv.reshape(-1, 2)
    pixels = cv + g.normal(0, 1, cv.shape)
    pixels[:5] += 60.0
    ax = reprojection(CAMERA, world, pixels, RigidTransform.from_opencv(rotvec, t), threshold=8.0)
    observed_in, observed_out, reprojected = ax.lines
    np.testing.assert_allclose(np.column_stack(reprojected.get_data()), cv, atol=1e-9)
    assert len(observed_out.get_xdata()) == 5 and len(observed_in.get_xdata()) == 25
    (segments,) = ax.collections
    assert len(segments.get_segments()) == 30
    assert ax.yaxis_inverted()
    assert save(ax, tmp_path, "reprojection").stat().st_size > 1000


def test_reprojection_bad_input():
    with pytest.raises(ValueError, match=r"world, pixels: expected shapes \(N, 3\) and \(N, 2\)"):
        reprojection(CAMERA, np.ones((4, 3)), np.ones((3, 2)), np.eye(4))
    with pytest.raises(ValueError, match="pose: expected one pose, got 2"):
        reprojection(CAMERA, np.ones((4, 3)), np.ones((4, 2)), np.stack([np.eye(4)] * 2))


def test_registration_residuals_match_scipy(tmp_path):
    g = np.random.default_rng(2)
    x = g.normal(size=(20, 3))
    sci = SciRot.from_rotvec([0.3, 0.1, -0.2])
    y = sci.apply(x) + [1.0, 2.0, 3.0]
    y[15:] += 5.0
    outliers = np.arange(20) >= 15
    fit = _pose([0.31, 0.1, -0.2], [1.0, 2.0, 3.0])
    ax = registration(x, y, {"fit": fit}, outliers=outliers)
    expected = np.linalg.norm(y - SciRot.from_matrix(fit[:3, :3]).apply(x) - fit[:3, 3], axis=1)
    order = np.r_[15:20, 0:15]
    np.testing.assert_allclose(ax.lines[0].get_ydata(), expected[order], rtol=1e-12)
    assert ax.get_yscale() == "log"
    assert save(ax, tmp_path, "registration").stat().st_size > 1000
    with pytest.raises(ValueError, match=r"source, target: expected two arrays of shape \(N, 3\)"):
        registration(x, y[:3], {"fit": fit})


def test_contour_scene_projects_each_contour_like_opencv(tmp_path):
    from posekit.estimate.contours.scene import make_scene

    scene = make_scene(3, samples=60)
    ax = contour_scene(scene, scene.truth, title="truth")
    rotvec, t = scene.truth.as_opencv()
    assert len(ax.lines) == 2 + len(scene.contours)
    for contour, line in zip(scene.contours, ax.lines[2:], strict=True):
        cv, _ = cv2.projectPoints(contour.samples, rotvec, t, scene.camera.K, None)
        np.testing.assert_allclose(np.column_stack(line.get_data())[:-1], cv.reshape(-1, 2), atol=1e-8)
    assert len(ax.lines[0].get_xdata()) == int((scene.labels < 0).sum())
    assert save(ax, tmp_path, "contours").stat().st_size > 1000


def test_plane_scene_draws_points_patches_and_the_faces(tmp_path):
    from posekit.estimate.planes.model import part_model

    part = part_model()
    g = np.random.default_rng(0)
    cloud = np.column_stack([g.uniform(-100, 100, (300, 2)), np.zeros(300)])
    pose = RigidTransform(Rotation.from_rotvec([0.0, 0.0, 0.4]), [10.0, 0.0, 0.0])
    ax = plane_scene(cloud, labels=np.repeat([-1, 0, 1], 100), model=part, pose=pose)
    points, faces = ax.collections
    assert len(points.get_offsets()) == 200  # the unlabelled third is not drawn
    ax.figure.canvas.draw()  # 3D polygons are projected to paths when drawn
    assert len(faces.get_paths()) == int((part.triangle_faces >= 0).sum())
    assert save(ax, tmp_path, "planes").stat().st_size > 1000


def test_plane_scene_bad_input():
    with pytest.raises(ValueError, match="every: expected a positive integer, got 0"):
        plane_scene(np.zeros((3, 3)), every=0)
    with pytest.raises(ValueError, match=r"points: expected an array of shape \(N, 3\), got \(3, 2\)"):
        plane_scene(np.zeros((3, 2)))
    from posekit.estimate.planes.model import PlaneModel

    bare = PlaneModel(planes=np.array([[0.0, 0.0, 1.0, 0.0]]), areas=np.ones(1), names=("top",))
    with pytest.raises(ValueError, match="model: expected a plane model with a mesh"):
        plane_scene(np.zeros((3, 3)), model=bare)


def test_p3p_histograms_take_an_array_of_axes():
    import matplotlib.pyplot as plt

    _, grid = plt.subplots(1, 2)
    stats = {m: SimpleNamespace(hist=np.ones((1, 4))) for m in "ab"}
    panels = p3p_histograms(stats, np.logspace(-4, 0, 5), ["random"], grid)
    assert list(panels) == list(grid)
