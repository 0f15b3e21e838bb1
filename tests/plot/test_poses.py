"""Frames and trajectories: each triad is three lines from the pose's origin along the columns of
its rotation matrix (scipy's), in x, y, z order."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRot

from posekit import RigidTransform, Rotation
from posekit.plot import frames, save, trajectory
from posekit.plot.poses import as_matrices


def _segment(line):
    xyz = np.array(line.get_data_3d())
    return xyz[:, 0], xyz[:, 1]


def test_triads_follow_the_rotation_columns(tmp_path):
    sci = SciRot.random(4, random_state=3)
    t = np.arange(12.0).reshape(4, 3)
    pose = RigidTransform(Rotation.from_quat(sci.as_quat(scalar_first=True)), t)
    ax = frames(pose, length=0.5, labels=list("abcd"))
    assert len(ax.lines) == 12
    for k in range(4):
        for axis in range(3):
            start, end = _segment(ax.lines[3 * k + axis])
            np.testing.assert_allclose(start, t[k], atol=1e-12)
            np.testing.assert_allclose(end, t[k] + 0.5 * sci[k].as_matrix()[:, axis], atol=1e-12)
    assert [x.get_text() for x in ax.texts] == list("abcd")
    path = save(ax, tmp_path, "frames")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 1000


def test_rotations_matrices_and_lists_are_poses():
    sci = SciRot.from_rotvec([0.3, -0.2, 0.9])
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = sci.as_matrix(), [1.0, 2.0, 3.0]
    both = as_matrices([Rotation.from_rotvec([0.3, -0.2, 0.9]), m])
    np.testing.assert_allclose(both[0, :3, :3], sci.as_matrix(), atol=1e-15)
    np.testing.assert_allclose(both[0, :3, 3], 0.0)
    np.testing.assert_allclose(both[1], m)
    np.testing.assert_allclose(as_matrices(sci.as_matrix())[0, :3, :3], sci.as_matrix(), atol=1e-15)


def test_trajectory_draws_the_positions_and_every_kth_frame():
    sci = SciRot.from_rotvec(np.linspace([0, 0, 0], [0, 0, 2.0], 7))
    where = np.linspace([0.0, 0.0, 0.0], [6.0, 1.0, 0.0], 7)
    ax = trajectory(RigidTransform(Rotation.from_quat(sci.as_quat(scalar_first=True)), where), every=3,
                    length=0.4)
    np.testing.assert_allclose(np.array(ax.lines[0].get_data_3d()).T, where)
    assert len(ax.lines) == 1 + 3 * 3  # poses 0, 3, 6
    start, end = _segment(ax.lines[1 + 3 * 1])  # pose 3's x axis
    np.testing.assert_allclose(end - start, 0.4 * sci[3].as_matrix()[:, 0], atol=1e-12)


def test_two_calls_on_one_axes_keep_both_in_view():
    ax = frames(np.eye(4))
    far = np.eye(4)
    far[:3, 3] = [10.0, 0.0, 0.0]
    frames(far, ax, legend=False)
    assert ax.get_xlim()[0] <= 0.0 and ax.get_xlim()[1] >= 11.0


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="labels: expected one per pose \\(1\\), got 2"):
        frames(np.eye(3), labels=["a", "b"])
    with pytest.raises(ValueError, match="every: expected a positive integer, got 0"):
        trajectory(np.eye(4), every=0)
    with pytest.raises(ValueError, match=r"poses: expected .* got an array of shape \(2, 3\)"):
        as_matrices(np.zeros((2, 3)))
    import matplotlib.pyplot as plt

    with pytest.raises(ValueError, match="ax: expected 3D axes"):
        frames(np.eye(3), plt.figure().add_subplot())
