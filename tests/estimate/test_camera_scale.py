"""Scale invariance of the camera-pose estimators: world points scaled by s (1e-300 .. 1e300)
give the same rotation and the translation times s. Beyond about 1e+-154 the squared distances
of the points overflow or underflow; the estimators rescale such points by a power of two
instead of calling them degenerate. The oracle is the true pose of the synthetic scene."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRot

from posekit.camera import PinholeCamera
from posekit.estimate import p3p, pnp, pnp_ransac
from posekit.rotation import rotation_error

CAMERA = PinholeCamera(800.0, 800.0, 320.0, 240.0)
SCALES = [1e-300, 1e-200, 1e-160, 1e-30, 1.0, 1e30, 1e160, 1e200, 1e300]
TRUE_R = SciRot.from_rotvec([0.1, -0.2, 0.3]).as_matrix()
TRUE_T = np.array([0.1, 0.0, 0.5])


def _scene(n: int = 20, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    world = np.random.default_rng(seed).uniform([-1, -1, 4], [1, 1, 8], (n, 3))
    cam = world @ TRUE_R.T + TRUE_T
    return cam[:, :2] / cam[:, 2:] * 800.0 + [320.0, 240.0], world


def _assert_pose(r: np.ndarray, t: np.ndarray, s: float, tol: float = 1e-11) -> None:
    assert rotation_error(r, TRUE_R) <= tol
    assert np.abs(t / s - TRUE_T).max() <= tol


@pytest.mark.parametrize("s", SCALES)
@pytest.mark.parametrize("options", [{}, {"method": "haralick2"}, {"robust": "modified_weights"},
                                     {"estimate_focal": True}])
def test_pnp_single_problem(s, options):
    pixels, world = _scene()
    res = pnp(pixels, world * s, CAMERA, **options)
    assert bool(res.valid)
    _assert_pose(res.R, res.t, s)


def test_pnp_batch_of_mixed_scales():
    pixels, world = _scene()
    scales = np.array(SCALES)
    res = pnp(np.broadcast_to(pixels, (len(SCALES), *pixels.shape)), world * scales[:, None, None],
              CAMERA)
    assert res.valid.all()
    for r, t, s in zip(res.R, res.t, scales, strict=True):
        _assert_pose(r, t, s)


def test_pnp_start_pose_is_scaled_with_the_points():
    pixels, world = _scene()
    init = np.eye(4)
    init[:3, :3], init[:3, 3] = TRUE_R, TRUE_T * 1e200
    res = pnp(pixels, world * 1e200, CAMERA, method="haralick2", init=init)
    _assert_pose(res.R, res.t, 1e200)


@pytest.mark.parametrize("s", [1e-300, 1e-200, 1.0, 1e200, 1e300])
def test_pnp_ransac(s):
    pixels, world = _scene(60)
    pixels[:15] += 50.0  # a quarter outliers
    res = pnp_ransac(pixels, world * s, CAMERA, threshold=2.0, rng=0)
    assert int(res.inliers.sum()) == 45
    _assert_pose(res.R, res.t, s)


@pytest.mark.parametrize("s", SCALES)
def test_p3p_single_problem(s):
    pixels, world = _scene(3)
    res = p3p(CAMERA.bearings(pixels), world * s)
    errors = [rotation_error(r, TRUE_R) + np.abs(t / s - TRUE_T).max()
              for r, t in zip(res.R[res.valid], res.t[res.valid], strict=True)]
    assert min(errors) <= 1e-11
    assert np.isfinite(res.distances[res.valid]).all()


def test_p3p_batch_of_mixed_scales_in_both_precisions():
    pixels, world = _scene(3)
    scales = np.array(SCALES)
    bearings = np.broadcast_to(CAMERA.bearings(pixels), (len(SCALES), 3, 3))
    res = p3p(bearings, world * scales[:, None, None])
    for k, s in enumerate(scales):
        valid = res.valid[k]
        best = min(rotation_error(r, TRUE_R) + np.abs(t / s - TRUE_T).max()
                   for r, t in zip(res.R[k][valid], res.t[k][valid], strict=True))
        assert best <= 1e-11
    small = p3p(bearings[:3].astype(np.float32), (world * [[[1e-30]], [[1.0]], [[1e30]]]).astype(np.float32))
    assert small.t.dtype == np.float32 and small.valid.any(axis=1).all()


def test_truly_degenerate_points_stay_degenerate_at_any_scale():
    pixels, world = _scene(3)
    line = np.outer([0.0, 1.0, 2.0], [1.0, 2.0, 3.0]) + [0.0, 0.0, 5.0]
    for s in (1e-300, 1.0, 1e300):
        res = p3p(np.broadcast_to(CAMERA.bearings(pixels), (1, 3, 3)), (line * s)[None])
        assert not res.valid.any()
