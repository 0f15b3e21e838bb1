"""The sphere path, the two singularity figures and the Mobius figure draw what scipy and the
closed forms say."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRot

from posekit import Rotation
from posekit.plot import gimbal_lock, half_turn, mobius, rotation_sphere, save
from posekit.plot.riemann import _grid


def test_rotation_sphere_draws_the_rotated_vector(tmp_path):
    sci = SciRot.from_rotvec(np.outer(np.linspace(0, 1, 6), [0.2, 0.5, 1.4]))
    path = Rotation.from_quat(sci.as_quat(scalar_first=True))
    ax = rotation_sphere([path, np.array([[0.0, 0.0, 2.0], [0.0, 3.0, 0.0]])], vector=[0.0, 0.6, 0.8],
                         labels=["a", "b"], spokes=True, fmt=["o-", "s"])
    lines = [np.array(line.get_data_3d()).T for line in ax.lines]
    assert len(lines) == 6 + 1 + 2 + 1  # spokes and path, twice
    np.testing.assert_allclose(lines[6], sci.apply([0.0, 0.6, 0.8]), atol=1e-12)
    np.testing.assert_allclose(lines[-1], [[0, 0, 1], [0, 1, 0]])  # points are normalised
    assert ax.lines[-1].get_marker() == "s" and ax.lines[-1].get_linestyle() == "None"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["a", "b"]
    assert save(ax, tmp_path, "sphere").stat().st_size > 1000


def test_rotation_sphere_bad_input():
    with pytest.raises(ValueError, match=r"rotations_or_vectors: expected .* shape \(N, 3\), got .* \(4,\)"):
        rotation_sphere(np.zeros(4))
    with pytest.raises(ValueError, match=r"labels: expected one per path \(1\), got 2"):
        rotation_sphere(Rotation.identity(), labels=["a", "b"])
    with pytest.raises(ValueError, match=r"fmt: expected one per path \(2\), got 1"):
        rotation_sphere([Rotation.identity(), Rotation.identity()], fmt=["o"])


def _medians(ax):
    return {line.get_label(): np.asarray(line.get_ydata())
            for line in ax.lines if "median" in line.get_label()}


def test_gimbal_lock_shows_scipy_losing_digits_and_posekit_not(tmp_path):
    ax = gimbal_lock(samples=40)
    medians = _medians(ax)
    assert set(medians) == {"posekit (median)", "scipy (median)"}
    x = np.asarray(ax.lines[0].get_xdata())
    assert x[0] == pytest.approx(1e-16) and x[-1] == pytest.approx(1e-1)
    # scipy's known loss near the lock (its angles are not corrected there); posekit stays at rounding.
    assert medians["scipy (median)"].max() > 1e-10
    assert medians["posekit (median)"].max() < 1e-14
    assert len(ax.collections) == 2
    assert save(ax, tmp_path, "gimbal").stat().st_size > 1000


def test_half_turn_shows_the_skew_formula_failing():
    medians = _medians(half_turn(samples=40))
    # The skew part is O(pi - phi) with O(eps) rounding: its axis error grows like eps / (pi - phi).
    skew = medians["skew part / (2 sin phi) (median)"]
    assert skew[0] > 1e-3 and skew[-1] < 1e-13
    assert medians["posekit (median)"].max() < 1e-14 and medians["scipy (median)"].max() < 1e-14


def test_mobius_images_are_the_stereographic_images_of_the_rotated_lines():
    sci = SciRot.from_rotvec([0.3, -0.2, 0.9])
    n = np.array([0.0, 0.6, 0.8])
    ax = mobius(Rotation.from_rotvec([0.3, -0.2, 0.9]), directions=[n])
    grid = _grid()
    assert len(ax.lines) == 2 * len(grid) + 2
    for k, line in enumerate(grid):
        drawn = ax.lines[2 * k + 1]
        u, v = np.asarray(drawn.get_xdata()), np.asarray(drawn.get_ydata())
        r = sci.apply(line)
        with np.errstate(divide="ignore", invalid="ignore"):
            w = (r[:, 0] - 1j * r[:, 1]) / (1 - r[:, 2])  # w = (n_x - i n_y) / (1 - n_z)
        shown = np.isfinite(u)
        assert shown.sum() > 100
        np.testing.assert_allclose(u[shown] + 1j * v[shown], w[shown], atol=1e-9)
    m = sci.apply(n)
    after = ax.lines[-1]
    drawn = complex(after.get_xdata()[0], after.get_ydata()[0])
    assert drawn == pytest.approx((m[0] - 1j * m[1]) / (1 - m[2]))
