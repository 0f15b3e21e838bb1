"""``posekit estimate``: on files written from seeded synthetic scenes, every method prints the true
pose and the pose of the Python API called directly; bad files and degenerate scenes give one-line
errors and leave no output file."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as Sci

from posekit import estimate
from posekit.camera import PinholeCamera
from posekit.cli import main
from posekit.cli.files import write_table

K = "800,800,320,240"
CAMERA = PinholeCamera(800.0, 800.0, 320.0, 240.0)


def _angle(a, b) -> float:
    """2 asin(|A - B|_F / (2 sqrt 2))."""
    return float(2 * np.arcsin(min(np.linalg.norm(np.asarray(a) - np.asarray(b)) / (2 * np.sqrt(2)), 1.0)))


def _scene(seed: int, n: int, noise: float = 0.0):
    """n world points 4-8 m in front of a camera at a random pose, and their pixels."""
    g = np.random.default_rng(seed)
    r = Sci.random(rng=seed)
    t = np.array([0.2, -0.1, 6.0])
    z = g.uniform(4.0, 8.0, n)
    cam = np.stack([g.uniform(-0.35, 0.35, n) * z, g.uniform(-0.27, 0.27, n) * z, z], 1)
    world = r.inv().apply(cam - t)
    pixels = cam[:, :2] / cam[:, 2:] * 800.0 + [320.0, 240.0] + g.normal(0.0, noise, (n, 2))
    return world, pixels, r.as_matrix(), t


def _run(capsys, *argv: str) -> dict:
    assert main(["estimate", *argv, "--json"]) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def _same_pose(doc: dict, res) -> None:
    """The JSON pose is the API's, and its rotation vector and quaternion are R's (by scipy)."""
    np.testing.assert_array_equal(doc["R"], res.R)
    np.testing.assert_array_equal(doc["t"], res.t)
    if len(doc["t"]) == 3:
        s = Sci.from_matrix(doc["R"])
        np.testing.assert_allclose(doc["rotvec"], s.as_rotvec(), rtol=0, atol=1e-13)
        np.testing.assert_allclose(doc["quat"], s.as_quat(scalar_first=True, canonical=True), rtol=0,
                                   atol=1e-15)


def _pnp_file(tmp_path, world, pixels, fmt: str):
    if fmt == "csv":
        path = tmp_path / "points.csv"
        write_table(path, ("x", "y", "z", "u", "v"), np.c_[world, pixels])
    elif fmt == "npy":
        path = tmp_path / "points.npy"
        np.save(path, np.c_[world, pixels])
    elif fmt == "json":
        path = tmp_path / "points.json"
        path.write_text(json.dumps({"world": world.tolist(), "pixels": pixels.tolist()}))
    elif fmt == "columns":
        path = tmp_path / "columns.json"
        data = np.c_[world, pixels]
        path.write_text(json.dumps({c: data[:, j].tolist() for j, c in enumerate("xyzuv")}))
    else:
        path = tmp_path / "points.npz"
        np.savez(path, world=world, pixels=pixels)
    return path


@pytest.mark.parametrize("fmt", ["csv", "npy", "json", "columns", "npz"])
def test_pnp_recovers_the_true_pose_in_every_format(fmt, tmp_path, capsys):
    world, pixels, r, t = _scene(1, 30, noise=0.3)
    path = _pnp_file(tmp_path, world, pixels, fmt)
    doc = _run(capsys, "pnp", str(path), "--K", K)
    assert _angle(doc["R"], r) < np.radians(0.1) and np.linalg.norm(np.subtract(doc["t"], t)) < 0.02
    _same_pose(doc, estimate.pnp(pixels, world, CAMERA))
    assert doc["points"] == 30 and doc["converged"] is True and 0.1 < doc["rms"] < 0.6
    assert doc["file"] == path.name and doc["solver"] == "auto"


def test_pnp_options_robust_method_and_table(tmp_path, capsys):
    world, pixels, r, t = _scene(2, 25, noise=0.5)
    pixels[[3, 17]] += [40.0, -30.0]  # two gross outliers
    path = _pnp_file(tmp_path, world, pixels, "csv")
    doc = _run(capsys, "pnp", str(path), "--K", K, "--robust", "--method", "sqpnp")
    res = estimate.pnp(pixels, world, CAMERA, method="sqpnp", robust="modified_residuals")
    _same_pose(doc, res)
    assert doc["inliers"] == 23 and _angle(doc["R"], r) < np.radians(0.2)
    doc = _run(capsys, "pnp", str(path), "--K", K, "--robust", "modified_weights", "--loss", "huber")
    _same_pose(doc, estimate.pnp(pixels, world, CAMERA, robust="modified_weights", loss="huber"))
    assert main(["estimate", "pnp", str(path), "--K", K]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "pnp (auto): 25 points from points.csv; camera fx=800 fy=800 cx=320 cy=240"
    plain = estimate.pnp(pixels, world, CAMERA)
    assert [float(v) for v in lines[1].split()[1:]] == pytest.approx(plain.R[0], abs=1e-6)
    assert [float(v) for v in lines[4].split()[1:]] == pytest.approx(plain.t, abs=1e-5)
    assert lines[5].startswith("rotvec") and lines[6].startswith("quat (w,x,y,z)")
    assert lines[7].split()[:2] == ["rms", "(px)"] and "converged       no" in lines


def test_camera_files_and_distortion(tmp_path, capsys):
    world, pixels, r, t = _scene(3, 20)
    dist = (-0.2, 0.05, 0.001, -0.002, 0.0)
    cam = PinholeCamera(810.0, 790.0, 330.0, 235.0, distortion=dist)
    pixels = cam.project(Sci.from_matrix(r).apply(world) + t)
    path = _pnp_file(tmp_path, world, pixels, "csv")
    want = estimate.pnp(pixels, world, cam)
    (tmp_path / "k.json").write_text(json.dumps({"K": cam.K.tolist(), "dist": list(dist)}))
    (tmp_path / "f.json").write_text(json.dumps({"fx": 810, "fy": 790, "cx": 330, "cy": 235,
                                                 "distortion": list(dist)}))
    for argv in (["--camera", str(tmp_path / "k.json")], ["--camera", str(tmp_path / "f.json")],
                 ["--K", "810,790,330,235", "--dist", ",".join(map(str, dist))]):
        doc = _run(capsys, "pnp", str(path), *argv)
        _same_pose(doc, want)
        assert _angle(doc["R"], r) < 1e-9 and doc["camera"]["dist"] == list(dist)


def test_pnp_ransac_finds_the_inliers(tmp_path, capsys):
    world, pixels, r, t = _scene(4, 100, noise=0.5)
    out = np.random.default_rng(40).random(100) < 0.3
    pixels[out] = np.random.default_rng(41).uniform([0, 0], [640, 480], (int(out.sum()), 2))
    path = _pnp_file(tmp_path, world, pixels, "json")
    doc = _run(capsys, "pnp-ransac", str(path), "--K", K, "--threshold", "3", "--seed", "5")
    res = estimate.pnp_ransac(pixels, world, CAMERA, threshold=3.0, rng=5)
    _same_pose(doc, res)
    assert doc["inliers"] == int(res.inliers.sum()) and doc["iterations"] == int(res.iterations)
    assert abs(doc["inliers"] - int((~out).sum())) <= 2 and doc["converged"] is True
    assert _angle(doc["R"], r) < np.radians(0.2) and doc["seed"] == 5


def test_p3p_lists_every_root(tmp_path, capsys):
    world, pixels, r, t = _scene(5, 3)
    path = _pnp_file(tmp_path, world, pixels, "npz")
    for method in ("lambda_twist", "grunert", "finsterwalder"):
        doc = _run(capsys, "p3p", str(path), "--K", K, "--method", method)
        res = estimate.p3p(pixels, world, camera=CAMERA, method=method)
        assert doc["count"] == len(doc["roots"]) == int(res.count) >= 1
        for k, root in enumerate(doc["roots"]):
            _same_pose(root, res.select(k))
            np.testing.assert_array_equal(root["distances"], res.distances[k])
        best = min(_angle(root["R"], r) for root in doc["roots"])
        assert best < 1e-9
    assert main(["estimate", "p3p", str(path), "--K", K]) == 0
    text = capsys.readouterr().out
    assert f"root 1 of {doc['count']}" in text and "distances" in text


def test_rigid3d_with_scale_and_robust(tmp_path, capsys):
    g = np.random.default_rng(6)
    r = Sci.random(rng=6)
    x = g.uniform(-1, 1, (40, 3))
    y = 2.0 * r.apply(x) + [1.0, -2.0, 0.5] + g.normal(0, 1e-4, (40, 3))
    path = tmp_path / "pairs.npy"
    np.save(path, np.c_[x, y])
    doc = _run(capsys, "rigid3d", str(path), "--scale")
    _same_pose(doc, estimate.rigid_3d(x, y, scale=True))
    assert abs(doc["scale"] - 2.0) < 1e-4 and _angle(doc["R"], r.as_matrix()) < 1e-4
    y = r.apply(x) + [1.0, -2.0, 0.5] + g.normal(0, 1e-4, (40, 3))
    y[[2, 9, 30]] += 0.7
    path = tmp_path / "pairs.csv"
    write_table(path, ("x2", "y2", "z2", "x", "y", "z"), np.c_[y, x])  # any column order
    doc = _run(capsys, "rigid3d", str(path), "--robust")
    _same_pose(doc, estimate.robust_rigid_3d(x, y))
    assert doc["inliers"] == 37 and doc["converged"] is True
    assert _angle(doc["R"], r.as_matrix()) < 1e-4 and np.allclose(doc["t"], [1.0, -2.0, 0.5], atol=1e-4)


def test_rigid2d(tmp_path, capsys):
    g = np.random.default_rng(7)
    theta = 0.7
    rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    x = g.uniform(-1, 1, (15, 2))
    y = x @ rot.T + [0.5, -1.5]
    path = tmp_path / "pairs.json"
    path.write_text(json.dumps({"source": x.tolist(), "target": y.tolist()}))
    doc = _run(capsys, "rigid2d", str(path))
    _same_pose(doc, estimate.rigid_2d(x, y))
    assert abs(doc["theta"] - theta) < 1e-12 and abs(doc["theta_deg"] - np.degrees(theta)) < 1e-10
    doc = _run(capsys, "rigid2d", str(path), "--robust")
    assert abs(doc["theta"] - theta) < 1e-12 and doc["inliers"] == 15
    assert main(["estimate", "rigid2d", str(path), "--robust", "--scale"]) == 1
    assert "--scale is not available with --robust" in capsys.readouterr().err


def test_icp_point_to_point_and_plane(tmp_path, capsys):
    u, v = np.meshgrid(np.linspace(-1, 1, 20), np.linspace(-1, 1, 20))
    source = np.c_[u.ravel(), v.ravel(), 0.3 * np.sin(2 * u.ravel()) * np.cos(1.5 * v.ravel())]
    r = Sci.from_rotvec([0.03, -0.04, 0.05])
    target = r.apply(source) + [0.05, -0.02, 0.03]
    write_table(tmp_path / "s.csv", ("x", "y", "z"), source)
    write_table(tmp_path / "t.csv", ("x", "y", "z"), target)
    doc = _run(capsys, "icp", str(tmp_path / "s.csv"), str(tmp_path / "t.csv"), "--max-iterations", "60")
    _same_pose(doc, estimate.icp(source, target, max_iterations=60))
    assert _angle(doc["R"], r.as_matrix()) < 1e-6 and doc["fitness"] == 1.0 and doc["points"] == [400, 400]
    normals = np.c_[-0.6 * np.cos(2 * u.ravel()) * np.cos(1.5 * v.ravel()),
                    0.45 * np.sin(2 * u.ravel()) * np.sin(1.5 * v.ravel()), np.ones(400)]
    normals = r.apply(normals / np.linalg.norm(normals, axis=1, keepdims=True))
    np.save(tmp_path / "t.npy", np.c_[target, normals])
    doc = _run(capsys, "icp", str(tmp_path / "s.csv"), str(tmp_path / "t.npy"), "--point-to-plane")
    _same_pose(doc, estimate.icp(source, target, method="point_to_plane", target_normals=normals))
    assert doc["variant"] == "point_to_plane" and _angle(doc["R"], r.as_matrix()) < 1e-9
    (tmp_path / "init.json").write_text(json.dumps({"R": r.as_matrix().tolist(), "t": [0.05, -0.02, 0.03]}))
    doc = _run(capsys, "icp", str(tmp_path / "s.csv"), str(tmp_path / "t.csv"), "--init",
               str(tmp_path / "init.json"), "--max-distance", "0.01")
    assert doc["fitness"] == 1.0 and _angle(doc["R"], r.as_matrix()) < 1e-9


def test_output_file_is_the_json(tmp_path, capsys):
    world, pixels, _, _ = _scene(8, 12)
    path = _pnp_file(tmp_path, world, pixels, "csv")
    out = tmp_path / "pose.json"
    assert main(["estimate", "pnp", str(path), "--K", K, "--output", str(out)]) == 0
    assert capsys.readouterr().out == ""
    doc = json.loads(out.read_text())
    assert doc == _run(capsys, "pnp", str(path), "--K", K)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["points.csv", "pose.json"]


def test_help_shows_examples(capsys):
    with pytest.raises(SystemExit):
        main(["estimate", "--help"])
    out = capsys.readouterr().out
    assert "examples" in out and "posekit estimate pnp pnp.csv --camera camera.json" in out
    assert "x,y,z,u,v" in out
    for method in ("pnp", "pnp-ransac", "p3p", "rigid3d", "rigid2d", "icp"):
        with pytest.raises(SystemExit):
            main(["estimate", method, "--help"])
        assert f"examples:\n  posekit estimate {method} " in capsys.readouterr().out


BAD = [
    ("pnp", "x,y,z,u,v\n1,2,3,4,5\n1,2,abc,4,5\n", "p.csv:3:3: expected a number, got 'abc'"),
    ("pnp", "x,y,z,u,v\n1,2,3,4\n", "p.csv:2: expected 5 columns (x,y,z,u,v), got 4"),
    ("pnp", "x,y,z,u\n1,2,3,4\n", "p.csv:1: the header lacks the column v (pnp takes x,y,z,u,v)"),
    ("pnp", "1,2,3,4,5\n", "p.csv:1: expected a header row naming the columns x,y,z,u,v, got numbers"),
    ("pnp", "x,y,z,u,v\n1,2,3,4,-inf\n", "p.csv:2:5: expected a finite number, got '-inf'"),
    ("pnp", "x,y,z,u,v\n1,2,3,4,5\n2,2,3,4,5\n", "p.csv: pnp needs at least 3 points, got 2"),
    ("pnp-ransac", "x,y,z,u,v\n1,2,3,4,5\n2,2,3,4,5\n1,3,3,4,5\n", "p.csv: pnp-ransac needs at least 4 "
                                                                   "points, got 3"),
    ("p3p", "x,y,z,u,v\n1,2,3,4,5\n2,2,3,4,5\n1,3,3,4,5\n1,3,4,4,5\n",
     "p.csv: p3p takes exactly 3 points, got 4 (pnp takes more)"),
    ("rigid3d", "x,y,z,x2,y2,z2\n1,2,3,4,5,6\n1,2,4,4,5,6\n",
     "p.csv: rigid3d needs at least 3 points, got 2"),
    ("rigid2d", "x,y,x2,y2\n1,2,3,4\n", "p.csv: rigid2d needs at least 2 points, got 1"),
    ("rigid3d", "x,y,z,x2,y2,z2\n0,0,0,1,1,1\n1,1,1,2,2,2\n2,2,2,3,3,3\n",
     "p.csv: rigid3d: x, y: degenerate configuration: the points are collinear"),
    ("pnp", "x,y,z,u,v\n0,0,0,320,240\n1,1,1,330,250\n2,2,2,340,260\n3,3,3,350,270\n",
     "p.csv: pnp: world_points: degenerate configuration: the world points are collinear"),
]


@pytest.mark.parametrize("method, text, message", BAD)
def test_bad_files_name_the_place_and_leave_no_output(method, text, message, tmp_path, capsys):
    path = tmp_path / "p.csv"
    path.write_text(text)
    camera = ["--K", K] if method in ("pnp", "p3p") else []
    camera += ["--K", K, "--threshold", "2"] if method == "pnp-ransac" else []
    assert main(["estimate", method, str(path), *camera, "--output", str(tmp_path / "o.json")]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"posekit estimate: error: {message}") and err.count("\n") == 1
    assert [p.name for p in tmp_path.iterdir()] == ["p.csv"]


def test_bad_json_npy_and_camera_files(tmp_path, capsys):
    world, pixels, _, _ = _scene(9, 8)
    good = _pnp_file(tmp_path, world, pixels, "csv")
    cases = [
        ("p.json", '{"world": [[1, 2, 3]]}', ["--K", K], 'p.json: missing "pixels"'),
        ("p.json", '{"world": [[1, 2, 3]],\n "pixels": [[1, 2]]]}', ["--K", K],
         "p.json:2:20: invalid JSON: Expecting ',' delimiter"),
        ("c.json", '{"f": 800}', ["--camera", "c.json"], 'c.json: missing "K" or "fx"'),
        ("c.json", '{"fx": 800, "cy": 1, "k1": 0}', ["--camera", "c.json"], "c.json: unknown key 'k1'"),
        ("c.json", '{"K": [[800, 0, 320], [0, 800, 240], [0, 0, 2]]}', ["--camera", "c.json"],
         "c.json: K: expected the last row (0, 0, 1) of an intrinsic matrix, got [0.0, 0.0, 2.0]"),
        ("c.json", '{"fx": 800, "dist": [1, 2]}', ["--camera", "c.json"], "c.json: distortion: expected"),
        ("", "", ["--K", "800,800,320"], "argument --K: expected 4 comma-separated numbers, got 3"),
        ("", "", ["--K", "800,a,320,240"], "argument --K: number 2: expected a number, got 'a'"),
        ("", "", ["--K", "800,0,320,240"], "argument --K: fy: expected a positive finite focal length"),
        ("", "", ["--K", K, "--method", "dlt"], "points.csv: method: expected one of 'auto'"),
    ]
    for name, text, camera, message in cases:
        data = good
        if name:
            (tmp_path / name).write_text(text)
            data = tmp_path / name if name.startswith("p") else good
        camera = [str(tmp_path / a) if a.endswith(".json") else a for a in camera]
        assert main(["estimate", "pnp", str(data), *camera, "--output", str(tmp_path / "o.json")]) == 1
        err = capsys.readouterr().err
        assert err.startswith(f"posekit estimate: error: {message}"), (message, err)
        assert not (tmp_path / "o.json").exists()
    np.save(tmp_path / "p.npy", np.zeros((8, 6)))
    assert main(["estimate", "pnp", str(tmp_path / "p.npy"), "--K", K]) == 1
    assert capsys.readouterr().err == ("posekit estimate: error: p.npy: expected an array of shape (N, 5) "
                                       "with the columns x,y,z,u,v, got shape (8, 6)\n")
    assert main(["estimate", "icp", str(good), str(good)]) == 1
    assert "points.csv:1:4: unknown column 'u' (expected x,y,z)" in capsys.readouterr().err


def test_no_valid_pose_and_bad_digits(tmp_path, capsys):
    g = np.random.default_rng(10)  # random pixels: no pose explains four of them within 0.5 px
    path = tmp_path / "random.csv"
    world, pixels = g.uniform(-1, 1, (30, 3)) + [0, 0, 5], g.uniform(0, 640, (30, 2))
    write_table(path, tuple("xyzuv"), np.c_[world, pixels])
    out = tmp_path / "o.json"
    argv = ["pnp-ransac", str(path), "--K", K, "--threshold", "0.5", "--output", str(out)]
    assert main(["estimate", *argv]) == 1
    assert capsys.readouterr().err == ("posekit estimate: error: random.csv: no valid pose: no sample gave a "
                                       "pose with enough points within 0.5 px\n")
    assert not out.exists()
    assert main(["estimate", "rigid2d", str(path), "--digits", "0"]) == 1
    err = capsys.readouterr().err
    assert err == "posekit estimate: error: argument --digits: expected an integer >= 1, got 0\n"


def test_p3p_without_a_real_root(tmp_path, capsys):
    world = [[-0.8525671347509249, -0.5071880618980489, 5.148756096195864],
             [-0.21162646794220485, 0.98404645716289, 5.8474907147503625],
             [-0.6959841949549259, 0.17992118529906143, 5.392430212206913]]
    pixels = [[87.38778515256712, 200.0612141447496], [458.18742203231636, 576.7091797906154],
              [218.71529613192655, 152.92397548241956]]  # random pixels: rays the points cannot fit
    path = tmp_path / "p3p.json"
    path.write_text(json.dumps({"world": world, "pixels": pixels}))
    assert int(estimate.p3p(pixels, world, camera=CAMERA).count) == 0
    doc = _run(capsys, "p3p", str(path), "--K", K)
    assert doc["count"] == 0 and doc["roots"] == []
    assert main(["estimate", "p3p", str(path), "--K", K]) == 0
    assert capsys.readouterr().out.splitlines()[1].startswith("no real root")
