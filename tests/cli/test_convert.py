"""``posekit convert``: every representation to every other agrees with ``posekit.Rotation`` called
directly and, through rotation matrices, with scipy; near gimbal lock and near half turns too."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as Sci

import posekit
from posekit import Rotation
from posekit.cli import main
from posekit.cli.convert import COLUMNS, source_columns
from posekit.cli.files import write_table

LOCK = np.pi / 2


def _rotations() -> Sci:
    """Random rotations, the identity, and the singular neighbourhoods: ZYX gimbal lock (middle
    angle pi/2 and 1e-9 from it), zxz and XYX lock (middle angle 0 and 1e-10), half turns (pi and
    pi - 1e-9 about skew axes) and a 1e-12 rad turn."""
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    return Sci.concatenate([
        Sci.random(4, rng=11),
        Sci.identity(),
        Sci.from_euler("ZYX", [[0.3, LOCK, -0.2], [1.1, LOCK - 1e-9, 0.4], [-2.0, -LOCK, 0.1]]),
        Sci.from_euler("zxz", [[0.3, 1e-10, 0.5], [0.7, 0.0, -0.2]]),
        Sci.from_euler("XYX", [[0.2, np.pi, 0.1]]),
        Sci.from_rotvec([axis * np.pi, axis * (np.pi - 1e-9), -axis * np.pi, axis * 1e-12]),
    ])


# The sources: the words after "convert", the extra flags, and the input rows from scipy.
SOURCES = {
    "quat": (["quat"], [], lambda s: s.as_quat(scalar_first=True)),
    "quat-xyzw": (["quat"], ["--xyzw"], lambda s: s.as_quat()),
    "matrix": (["matrix"], [], lambda s: s.as_matrix().reshape(-1, 9)),
    "rotvec": (["rotvec"], [], lambda s: s.as_rotvec()),
    "axis-angle": (["axis-angle"], [], lambda s: _axis_angle(s, 3.0)),
    "axis-angle-deg": (["axis-angle"], ["--degrees"], lambda s: _axis_angle(s, 0.5, degrees=True)),
    "mrp": (["mrp"], [], lambda s: s.as_mrp()),
    "euler-ZYX": (["euler", "ZYX"], [], lambda s: _euler(s, "ZYX")),
    "euler-zxz-deg": (["euler", "zxz"], ["--degrees"], lambda s: _euler(s, "zxz", degrees=True)),
    "euler-XYX": (["euler", "XYX"], [], lambda s: _euler(s, "XYX")),
    "euler-yx": (["euler", "yx"], [], lambda s: np.stack([np.linspace(-3, 3, len(s)),
                                                          np.linspace(-1.5, 1.5, len(s))], 1)),
}
TARGETS = ("quat", "matrix", "rotvec", "axis-angle", "mrp", "euler:ZYX", "euler:zxz", "euler:XYX",
           "euler:yzy", "su2", "homogeneous")


def _euler(s: Sci, seq: str, degrees: bool = False) -> np.ndarray:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return s.as_euler(seq, degrees=degrees)


def _axis_angle(s: Sci, length: float, degrees: bool = False) -> np.ndarray:
    """Axes of any length (the command normalises them), the identity's axis set to z."""
    v = s.as_rotvec()
    angle = np.linalg.norm(v, axis=1)
    axis = np.where(angle[:, None] > 0, v / np.where(angle > 0, angle, 1.0)[:, None], [0.0, 0.0, 1.0])
    return np.column_stack([axis * length, np.degrees(angle) if degrees else angle])


def _api(source: list[str], flags: list[str], rows: np.ndarray) -> Rotation:
    """The rotations of the input rows, by posekit.Rotation called directly."""
    degrees, xyzw = "--degrees" in flags, "--xyzw" in flags
    name = source[0]
    if name == "quat":
        return Rotation.from_quat(rows, scalar_first=not xyzw)
    if name == "matrix":
        return Rotation.from_matrix(rows.reshape(-1, 3, 3))
    if name == "rotvec":
        return Rotation.from_rotvec(rows)
    if name == "axis-angle":
        return Rotation.from_axis_angle(rows[:, :3], rows[:, 3], degrees=degrees)
    if name == "mrp":
        return Rotation.from_mrp(rows)
    return Rotation.from_euler(source[1], rows, degrees=degrees)


def _api_out(r: Rotation, target: str, flags: list[str], quiet: bool = True) -> np.ndarray:
    """The target rows by posekit.Rotation called directly (its warnings silenced if ``quiet``)."""
    import warnings

    degrees, xyzw = "--degrees" in flags, "--xyzw" in flags
    with warnings.catch_warnings():
        if quiet:
            warnings.simplefilter("ignore")
        if target == "quat":
            return r.as_quat(scalar_first=not xyzw)
        if target == "matrix":
            return r.as_matrix().reshape(-1, 9)
        if target == "rotvec":
            return r.as_rotvec()
        if target == "axis-angle":
            axis, angle = r.as_axis_angle(degrees=degrees)
            return np.column_stack([axis, angle])
        if target == "mrp":
            return r.as_mrp()
        if target == "su2":
            u = r.as_su2()
            return np.stack([u.real, u.imag], -1).reshape(len(u), 8)
        if target == "homogeneous":
            return r.as_homogeneous().reshape(-1, 16)
        return r.as_euler(target.split(":")[1], degrees=degrees)


def _api_warns(r: Rotation, target: str) -> bool:
    """Whether posekit.Rotation warns of gimbal lock on the conversion."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _api_out(r, target, [], quiet=False)
    return any(issubclass(w.category, posekit.GimbalLockWarning) for w in caught)


def _scipy_matrix(rep: str, rows: np.ndarray, flags: list[str]) -> np.ndarray | None:
    """The rotation matrices of rows of a representation, by scipy (None for su2)."""
    degrees, xyzw = "--degrees" in flags, "--xyzw" in flags
    if rep == "quat":
        return Sci.from_quat(rows, scalar_first=not xyzw).as_matrix()
    if rep == "matrix":
        return rows.reshape(-1, 3, 3)
    if rep == "homogeneous":
        return rows.reshape(-1, 4, 4)[:, :3, :3]
    if rep == "rotvec":
        return Sci.from_rotvec(rows).as_matrix()
    if rep == "axis-angle":
        angle = np.radians(rows[:, 3]) if degrees else rows[:, 3]
        axis = rows[:, :3] / np.linalg.norm(rows[:, :3], axis=1, keepdims=True)
        return Sci.from_rotvec(axis * angle[:, None]).as_matrix()
    if rep == "mrp":
        return Sci.from_mrp(rows).as_matrix()
    if rep.startswith("euler"):
        return Sci.from_euler(rep.split(":")[1], rows, degrees=degrees).as_matrix()
    return None


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """2 asin(|A - B|_F / (2 sqrt 2)) for each pair of matrices."""
    return 2 * np.arcsin(np.minimum(np.linalg.norm(a - b, axis=(1, 2)) / (2 * np.sqrt(2)), 1.0))


@pytest.mark.parametrize("key", list(SOURCES))
def test_every_pair_agrees_with_the_api_and_scipy(key, tmp_path, capsys):
    source, flags, make = SOURCES[key]
    rows = make(_rotations())
    seq = source[1] if source[0] == "euler" else None
    path = tmp_path / "in.csv"
    write_table(path, source_columns(source[0], seq, "--xyzw" in flags), rows)
    r = _api(source, flags, rows)
    truth = _scipy_matrix("euler:" + seq if seq else source[0], rows, flags)
    for target in TARGETS:
        out = tmp_path / f"{target.replace(':', '_')}.csv"
        assert main(["convert", *source, "--input", str(path), "--to", target, *flags,
                     "--output", str(out)]) == 0
        got = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
        np.testing.assert_array_equal(got, _api_out(r, target, flags), err_msg=f"{key} -> {target}")
        back = _scipy_matrix(target, got, flags)
        if back is not None:  # the output is the input's rotation, to rounding, by scipy
            assert _angle(back, truth).max() <= 4e-15, f"{key} -> {target}"
        assert ("gimbal lock" in capsys.readouterr().err) == _api_warns(r, target), f"{key} -> {target}"


def test_gimbal_lock_rows_are_named_once_and_the_angles_written(tmp_path, capsys):
    angles = np.array([[30, 20, 10], [10, 90, 5], [-45, -90, 30], [170, -60, -100], [1, 90 - 1e-4, 2],
                       [0, 90 - 1e-9, 0]])
    path = tmp_path / "angles.csv"
    write_table(path, ("angle1", "angle2", "angle3"), angles)
    out = tmp_path / "out.csv"
    assert main(["convert", "euler", "ZYX", "--input", str(path), "--degrees", "--to", "euler:ZYX",
                 "--degrees", "--output", str(out)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and err[0].startswith("posekit convert: warning: as_euler('ZYX'): 3 of 6 ")
    assert err[1] == "  rows concerned: angles.csv:3, angles.csv:4, angles.csv:7"
    got = np.loadtxt(out, delimiter=",", skiprows=1)
    m = Sci.from_euler("ZYX", angles, degrees=True).as_matrix()
    assert _angle(Sci.from_euler("ZYX", got, degrees=True).as_matrix(), m).max() <= 1e-15
    assert got[1, 2] == 0.0 and got[2, 2] == 0.0  # the third angle is zero at the lock itself


def _installed(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """The installed ``posekit`` script, importing the posekit under test."""
    script = Path(sys.executable).with_name("posekit")
    env = {**os.environ, "PYTHONPATH": str(Path(posekit.__file__).parents[1])}
    return subprocess.run([str(script), *args], cwd=cwd, env=env, capture_output=True, text=True)


def test_the_installed_command_agrees_with_the_api_and_scipy(tmp_path):
    s = _rotations()
    angles = _euler(s, "ZYX", degrees=True)
    write_table(tmp_path / "angles.csv", ("angle1", "angle2", "angle3"), angles)
    run = _installed("convert", "euler", "ZYX", "--input", "angles.csv", "--degrees", "--to", "quat",
                     "--output", "q.csv", cwd=tmp_path)
    assert run.returncode == 0 and run.stdout == run.stderr == ""
    q = np.loadtxt(tmp_path / "q.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(q, Rotation.from_euler("ZYX", angles, degrees=True).as_quat())
    want = Sci.from_euler("ZYX", angles, degrees=True).as_quat(scalar_first=True)
    np.testing.assert_allclose(q * np.sign(np.sum(q * want, axis=1))[:, None], want, rtol=0, atol=4e-16)

    np.save(tmp_path / "q.npy", s.as_quat())  # scalar last
    run = _installed("convert", "quat", "--xyzw", "--input", "q.npy", "--to", "euler:zxz", "--output",
                     "e.npy", cwd=tmp_path)
    assert run.returncode == 0 and run.stdout == ""
    # zxz locks at a middle angle 0: the identity (row 4), the two zxz rows (8, 9), the 1e-12 turn (14)
    assert run.stderr.count("warning") == 1
    assert run.stderr.endswith("rows concerned: q.npy row 4, q.npy row 8, q.npy row 9, q.npy row 14\n")
    e = np.load(tmp_path / "e.npy")
    np.testing.assert_array_equal(e, _api_out(Rotation.from_quat(s.as_quat(), scalar_first=False),
                                              "euler:zxz", []))
    assert _angle(Sci.from_euler("zxz", e).as_matrix(), s.as_matrix()).max() <= 4e-15

    np.save(tmp_path / "m.npy", s.as_matrix())  # (N, 3, 3)
    run = _installed("convert", "matrix", "--input", "m.npy", "--to", "axis-angle", "--degrees",
                     "--output", "a.json", cwd=tmp_path)
    assert run.returncode == 0
    doc = json.loads((tmp_path / "a.json").read_text())
    assert doc["columns"] == ["ax", "ay", "az", "angle"] and doc["degrees"] is True
    got = np.array(doc["rows"])
    axis, angle = Rotation.from_matrix(s.as_matrix()).as_axis_angle(degrees=True)
    np.testing.assert_array_equal(got, np.column_stack([axis, angle]))
    np.testing.assert_allclose(np.radians(got[:, 3]), s.magnitude(), rtol=0, atol=1e-15)


def test_help_starts_without_numba_scipy_or_matplotlib(tmp_path):
    code = ("import sys; from posekit.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('numba', 'scipy', 'matplotlib') if m in sys.modules))")
    env = {**os.environ, "PYTHONPATH": str(Path(posekit.__file__).parents[1])}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout
    assert out.splitlines()[-1] == "[]"


def test_help_shows_examples(capsys):
    with pytest.raises(SystemExit):
        main(["convert", "--help"])
    out = capsys.readouterr().out
    assert "examples:\n  posekit convert euler ZYX 30 20 10 --degrees --to quat" in out
    assert "--xyzw" in out and "representations" in out


def test_one_rotation_printed(capsys):
    assert main(["convert", "euler", "ZYX", "30", "20", "10", "--degrees", "--to", "quat"]) == 0
    head, row = capsys.readouterr().out.splitlines()
    assert head.split() == ["w", "x", "y", "z"]
    want = Sci.from_euler("ZYX", [30, 20, 10], degrees=True).as_quat(scalar_first=True)
    np.testing.assert_allclose([float(v) for v in row.split()], want, rtol=1e-9)
    assert main(["convert", "quat", "0.5", "0.5", "0.5", "0.5", "--to", "matrix"]) == 0
    assert capsys.readouterr().out == "0  0  1\n1  0  0\n0  1  0\n"
    assert main(["convert", "rotvec", "-1e-3", "0", "-.5", "--to", "rotvec", "--digits", "3"]) == 0
    assert capsys.readouterr().out.splitlines()[1].split() == ["-0.001", "0", "-0.5"]


def test_json_output(capsys):
    assert main(["convert", "axis-angle", "0", "0", "2", "90", "--degrees", "--to", "rotvec", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["from"] == "axis-angle" and doc["to"] == "rotvec" and doc["columns"] == ["rx", "ry", "rz"]
    np.testing.assert_allclose(doc["rows"], [[0, 0, np.pi / 2]], rtol=0, atol=1e-15)
    assert main(["convert", "quat", "0", "0", "0", "-1", "--canonical", "--to", "quat", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rows"] == [[0.0, 0.0, 0.0, 1.0]]


def test_npy_outputs_keep_their_shapes(tmp_path, capsys):
    for target, shape, dtype in (("matrix", (1, 3, 3), float), ("homogeneous", (1, 4, 4), float),
                                 ("su2", (1, 2, 2), complex), ("quat", (1, 4), float)):
        out = tmp_path / f"{target}.npy"
        assert main(["convert", "rotvec", "0.1", "0.2", "0.3", "--to", target, "--output", str(out)]) == 0
        a = np.load(out)
        assert a.shape == shape and a.dtype == dtype
    su2 = np.load(tmp_path / "su2.npy")[0]
    np.testing.assert_allclose(su2 @ su2.conj().T, np.eye(2), atol=1e-15)
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize("argv, message", [
    (["quat", "1", "0", "0", "--to", "matrix"], "quat takes 4 numbers (w x y z), got 3"),
    (["quat", "1", "0", "0", "--xyzw", "--to", "matrix"], "quat takes 4 numbers (x y z w), got 3"),
    (["rotvec", "1", "x", "0", "--to", "matrix"], "argument VALUE 2: expected a number, got 'x'"),
    (["quat", "--to", "matrix"], "quat: give its numbers (w x y z) or --input FILE"),
    (["euler", "--to", "quat"], "euler needs its sequence first, e.g. euler ZYX 30 20 10"),
    (["euler", "ZYXZ", "1", "2", "3", "4", "--to", "quat"],
     "euler: expected a sequence of 1 to 3 axes such as ZYX or zxz, got 'ZYXZ'"),
    (["euler", "ZZX", "1", "2", "3", "--to", "quat"], "seq: expected 1 to 3 axes"),
    (["rotvec", "1", "0", "0", "--to", "euler"],
     "argument --to: euler needs its sequence, e.g. euler:ZYX or euler:zxz"),
    (["rotvec", "1", "0", "0", "--to", "euler:ZY"], "seq: as_euler expected three axes, got 'ZY'"),
    (["rotvec", "1", "0", "0", "--to", "quaternion"], "argument --to: expected one of quat, matrix"),
    (["quat", "0", "0", "0", "0", "--to", "matrix"], "quat: expected non-zero finite quaternions"),
    (["matrix", "1", "0", "0", "0", "1", "0", "0", "0", "-1", "--to", "quat"],
     "matrix: expected a rotation (determinant +1), got determinant -1"),
])
def test_bad_arguments(argv, message, tmp_path, capsys):
    out = tmp_path / "out.csv"
    assert main(["convert", *argv, "--output", str(out)]) == 1
    assert capsys.readouterr().err.startswith(f"posekit convert: error: {message}")
    assert list(tmp_path.iterdir()) == []


def test_bad_rows_of_a_file_are_located(tmp_path, capsys):
    path = tmp_path / "q.csv"
    path.write_text("w,x,y,z\n1,0,0,0\n0.5,0.5,0.5,0.5\n# a comment\n0,0,0,0\n0,1,0,0\n")
    out = tmp_path / "out.csv"
    assert main(["convert", "quat", "--input", str(path), "--to", "matrix", "--output", str(out)]) == 1
    assert capsys.readouterr().err.startswith("posekit convert: error: q.csv:5: quat: expected non-zero")
    assert not out.exists()
    path.write_text("x,y,z,w\n0,0,0.6,0.8\n")  # the header names the order: scalar last here
    assert main(["convert", "quat", "--input", str(path), "--to", "matrix", "--output", str(out)]) == 0
    want = Sci.from_quat([0, 0, 0.6, 0.8]).as_matrix().reshape(1, 9)
    np.testing.assert_allclose(np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2), want, atol=1e-15)
    out.unlink()
    path.write_text("w,x,y,z,angle\n1,0,0,0,1\n")
    assert main(["convert", "quat", "--input", str(path), "--to", "matrix", "--output", str(out)]) == 1
    assert capsys.readouterr().err == ("posekit convert: error: q.csv:1:5: unknown column 'angle' "
                                       "(expected w,x,y,z)\n")
    assert not out.exists()
    assert main(["convert", "quat", "1", "0", "0", "0", "--input", str(path), "--to", "matrix"]) == 1
    assert "give the values on the command line or --input, not both" in capsys.readouterr().err
    rows = Sci.random(3, rng=1).as_matrix().reshape(3, 9).round(4)  # rotations to 4 digits only
    write_table(tmp_path / "m.csv", COLUMNS["matrix"], rows)
    assert main(["convert", "matrix", "--input", str(tmp_path / "m.csv"), "--to", "quat"]) == 1
    assert capsys.readouterr().err.startswith("posekit convert: error: m.csv:2: matrix: expected")
    assert main(["convert", "matrix", "--input", str(tmp_path / "m.csv"), "--orthonormalize",
                 "--to", "quat"]) == 0


def test_json_with_output_prints_and_writes(tmp_path, capsys):
    out = tmp_path / "q.csv"
    assert main(["convert", "rotvec", "0", "0", "1", "--to", "quat", "--json", "--output", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    np.testing.assert_array_equal(np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2), doc["rows"])
    assert main(["convert", "rotvec", "0", "0", "1", "--to", "quat", "--digits", "0"]) == 1
    err = capsys.readouterr().err
    assert err == "posekit convert: error: argument --digits: expected an integer >= 1, got 0\n"
