"""``posekit.cli.files``: tables read from CSV, NPY, JSON and NPZ, with errors that say where, and
writers that leave a whole file or none."""

import json

import numpy as np
import pytest

from posekit.cli.errors import CommandError
from posekit.cli.files import dumps, read_json, read_table, write_atomic, write_json, write_table

COLUMNS = ("x", "y", "z", "u", "v")
GROUPS = {"world": ("x", "y", "z"), "pixels": ("u", "v")}
ROWS = np.array([[0.5, -1.0, 4.0, 320.25, 240.0], [1.0, 2.0, 5.5, 100.0, 80.125]])


def _read(path, **kw):
    return read_table(path, COLUMNS, groups=GROUPS, what="pnp", **kw)


def _fails(path, message, **kw):
    with pytest.raises(CommandError) as err:
        _read(path, **kw)
    assert str(err.value) == message
    return err


def test_every_format_gives_the_same_table(tmp_path):
    csv = tmp_path / "p.csv"
    csv.write_text("# a comment\n\nv,u,z,y,x\n" + "".join(
        f"{r[4]},{r[3]},{r[2]},{r[1]},{r[0]}\n" for r in ROWS))
    npy = tmp_path / "p.npy"
    np.save(npy, ROWS)
    grouped = tmp_path / "p.json"
    grouped.write_text(json.dumps({"world": ROWS[:, :3].tolist(), "pixels": ROWS[:, 3:].tolist()}))
    columns = tmp_path / "c.json"
    columns.write_text(json.dumps({c: ROWS[:, j].tolist() for j, c in enumerate(COLUMNS)}))
    npz = tmp_path / "p.npz"
    np.savez(npz, world=ROWS[:, :3], pixels=ROWS[:, 3:])
    for path in (csv, npy, grouped, columns, npz):
        table = _read(path)
        assert table.columns == COLUMNS
        np.testing.assert_array_equal(table.values, ROWS)
        np.testing.assert_array_equal(table.group(("u", "v")), ROWS[:, 3:])
    assert _read(csv).where(1) == "p.csv:5"  # the comment and the blank line count
    assert _read(npy).where(1) == "p.npy row 1"


def test_optional_columns_all_or_none(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("x,y,z,nx,ny,nz\n1,2,3,0,0,1\n")
    table = read_table(path, ("x", "y", "z"), optional=("nx", "ny", "nz"))
    assert table.columns == ("x", "y", "z", "nx", "ny", "nz")
    path.write_text("x,y,z,nx\n1,2,3,0\n")
    with pytest.raises(CommandError, match=r"^t.csv:1: the header names nx but not ny,nz"):
        read_table(path, ("x", "y", "z"), optional=("nx", "ny", "nz"))
    np.save(tmp_path / "t.npy", np.ones((4, 6)))
    assert read_table(tmp_path / "t.npy", ("x", "y", "z"), optional=("nx", "ny", "nz")).values.shape == (4, 6)


def test_headerless_csv_when_allowed(tmp_path):
    path = tmp_path / "q.csv"
    path.write_text("1,0,0,0\n0,1,0,0\n")
    table = read_table(path, ("w", "x", "y", "z"), header=False)
    assert table.values.tolist() == [[1, 0, 0, 0], [0, 1, 0, 0]] and table.where(0) == "q.csv:1"


@pytest.mark.parametrize("text, message", [
    ("x,y,z,u,v\n1,2,3,4,5\n1,2,abc,4,5\n", "p.csv:3:3: expected a number, got 'abc'"),
    ("x,y,z,u,v\n1,2,3,4,5\n\n1,2,3,4,inf\n", "p.csv:4:5: expected a finite number, got 'inf'"),
    ("x,y,z,u,v\n1,2,3,4,nan\n", "p.csv:2:5: expected a finite number, got 'nan'"),
    ("x,y,z,u,v\n1,2,3,4,5\n1,2,3,4\n", "p.csv:3: expected 5 columns (x,y,z,u,v), got 4"),
    ("x,y,z,u,v\n1,2,3,4,5,6\n", "p.csv:2: expected 5 columns (x,y,z,u,v), got 6"),
    ("x,y,z,u\n1,2,3,4\n", "p.csv:1: the header lacks the column v (pnp takes x,y,z,u,v)"),
    ("x,y,u\n1,2,3\n", "p.csv:1: the header lacks the columns z,v (pnp takes x,y,z,u,v)"),
    ("x,y,z,u,w\n1,2,3,4,5\n", "p.csv:1:5: unknown column 'w' (expected x,y,z,u,v)"),
    ("x,y,z,u,u\n1,2,3,4,5\n", "p.csv:1:5: column 'u' named twice"),
    ("x,y,,u,v\n1,2,3,4,5\n", "p.csv:1:3: expected a column name, got an empty one"),
    ("1,2,3,4,5\n", "p.csv:1: expected a header row naming the columns x,y,z,u,v, got numbers"),
    ("", "p.csv: expected a header row naming the columns x,y,z,u,v, got an empty file"),
    ("x,y,z,u,v\n", "p.csv: no data rows (pnp takes x,y,z,u,v)"),
])
def test_malformed_csv_names_the_line_and_column(tmp_path, text, message):
    path = tmp_path / "p.csv"
    path.write_text(text)
    _fails(path, message)


def test_binary_file_read_as_csv(tmp_path):
    path = tmp_path / "p.csv"
    path.write_bytes(b"x,y\xff\xfe\n")
    with pytest.raises(CommandError, match=r"^p.csv: expected a text \(CSV\) file"):
        _read(path)


@pytest.mark.parametrize("data, message", [
    ({"world": [[1, 2, 3]]}, 'p.json: missing "pixels" (expected "world" (x,y,z), "pixels" (u,v), '
                             'or one list per column x,y,z,u,v)'),
    ({"world": [[1, 2, 3]], "pixels": [[1, "a"]]}, 'p.json: pixels[0][1]: expected a number, got "a"'),
    ({"world": [[1, 2, 3]], "pixels": [[1, True]]}, "p.json: pixels[0][1]: expected a number, got true"),
    ({"world": [[1, 2]], "pixels": [[1, 2]]}, "p.json: world[0]: expected 3 numbers, got 2 numbers"),
    ({"world": [[1, 2, 3], [4, 5, 6]], "pixels": [[1, 2]]},
     "p.json: expected as many rows in each list, got world 2, pixels 1"),
    ({"world": "abc", "pixels": [[1, 2]]}, "p.json: world: expected a list of rows, got str"),
    ([1, 2], 'p.json: expected an object with the keys "world" (x,y,z), "pixels" (u,v), or one list '
             "per column x,y,z,u,v, got list"),
    ({"x": [1], "y": [2], "z": [3], "u": [4], "v": [None]}, "p.json: v[0]: expected a number, got null"),
])
def test_malformed_json_names_the_path(tmp_path, data, message):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(data))
    _fails(path, message)


def test_json_syntax_error_names_the_line_and_column(tmp_path):
    path = tmp_path / "p.json"
    path.write_text('{"world": [[1, 2, 3]],\n "pixels": [[1, 2]]]\n}')
    _fails(path, "p.json:2:20: invalid JSON: Expecting ',' delimiter")
    path.write_text('{"world": [[1, 2, NaN]], "pixels": [[1, 2]]}')  # Python's json reads NaN
    _fails(path, "p.json: world[0][2]: expected a finite number, got nan")


def test_malformed_npy_and_npz(tmp_path):
    path = tmp_path / "p.npy"
    np.save(path, np.zeros((10, 4)))
    _fails(path, "p.npy: expected an array of shape (N, 5) with the columns x,y,z,u,v, got shape (10, 4)")
    np.save(path, np.zeros(5))
    _fails(path, "p.npy: expected an array of shape (N, 5) with the columns x,y,z,u,v, got shape (5,)")
    bad = ROWS.copy()
    bad[1, 2] = np.nan
    np.save(path, bad)
    _fails(path, "p.npy[1, 2] (z): expected a finite number, got nan")
    np.save(path, np.array([["a"] * 5]))
    _fails(path, "p.npy: expected an array of real numbers, got dtype <U1")
    path.write_bytes(b"not an npy file")
    with pytest.raises(CommandError, match=r"^p.npy: not a readable NPY file"):
        _read(path)
    npz = tmp_path / "p.npz"
    np.savez(npz, world=ROWS[:, :3], pixels=ROWS[:, :2, None])
    _fails(npz, "p.npz: pixels: expected an array of shape (N, 2) of real numbers, got shape (2, 2, 1) "
                "of float64")


def test_matrices_as_n_3_3(tmp_path):
    path = tmp_path / "m.npy"
    m = np.arange(18.0).reshape(2, 3, 3)
    np.save(path, m)
    names = tuple(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3))
    table = read_table(path, names, shapes={(3, 3): "matrices"})
    np.testing.assert_array_equal(table.values, m.reshape(2, 9))
    np.save(path, np.zeros((2, 4, 4)))
    with pytest.raises(CommandError, match=r"or \(N, 3, 3\) matrices, got shape \(2, 4, 4\)$"):
        read_table(path, names, shapes={(3, 3): "matrices"})


def test_missing_file_and_json_for_a_plain_table(tmp_path):
    with pytest.raises(CommandError, match=r"nope.csv: no such file$"):
        _read(tmp_path / "nope.csv")
    (tmp_path / "q.json").write_text("{}")
    with pytest.raises(CommandError, match=r"^q.json: expected a CSV or NPY file for quat$"):
        read_table(tmp_path / "q.json", ("w", "x", "y", "z"), what="quat")
    with pytest.raises(CommandError, match=r"c.json: no such file$"):
        read_json(tmp_path / "c.json")


def test_writers_round_trip_exactly(tmp_path):
    values = np.array([[0.1, 1 / 3, -2e-300], [np.pi, -0.0, 1e300]])
    write_table(tmp_path / "o.csv", ("a", "b", "c"), values)
    table = read_table(tmp_path / "o.csv", ("a", "b", "c"))
    np.testing.assert_array_equal(table.values, values)
    write_table(tmp_path / "o.npy", ("a", "b", "c"), values)
    np.testing.assert_array_equal(np.load(tmp_path / "o.npy"), values)
    write_json(tmp_path / "o.json", {"rows": values.tolist(), "ok": True})
    assert json.loads((tmp_path / "o.json").read_text()) == {"rows": values.tolist(), "ok": True}


def test_a_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "o.csv"

    def half(f):
        f.write(b"a,b\n1,")
        raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError):
        write_atomic(target, half)
    assert list(tmp_path.iterdir()) == []
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        write_atomic(target, half)
    assert target.read_text() == "old\n" and list(tmp_path.iterdir()) == [target]
    with pytest.raises(CommandError, match=r"the directory .*missing does not exist$"):
        write_json(tmp_path / "missing" / "o.json", {})


def test_dumps_keeps_number_lists_on_one_line():
    text = dumps({"R": [[1.0, 0.0], [0.0, 1.0]], "roots": [{"t": [1, 2]}], "name": "x"})
    assert json.loads(text) == {"R": [[1.0, 0.0], [0.0, 1.0]], "roots": [{"t": [1, 2]}], "name": "x"}
    assert '"R": [[1.0, 0.0], [0.0, 1.0]],' in text.splitlines()[1]
