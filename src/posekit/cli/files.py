"""Tables of numbers in files, for the ``posekit`` commands: read with errors that say where, write
whole or not at all.

A table has named columns, one row per item (a rotation, a correspondence, a point). It comes as

- CSV (any extension but ``.npy``, ``.npz`` and ``.json``): comma-separated numbers, one row a line;
  a header row names the columns (in any order); blank lines and lines starting with ``#`` are
  skipped. Errors give ``FILE:LINE:COLUMN`` (1-based, as editors count).
- NPY: a 2-D array with the columns in the documented order (or the shape the reader names, such
  as (N, 3, 3) matrices). Errors give ``FILE[row, column]`` (0-based, as NumPy counts).
- JSON and NPZ: named groups of columns, such as ``{"world": [[x, y, z], ...], "pixels": [[u, v],
  ...]}``, or one list per column (``{"x": [...], "y": [...], ...}``). Errors give the JSON path.

Writers build the whole file in a temporary file of the same directory and move it into place with
``os.replace``, so that an output file is complete or absent, never half-written.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> _ = (folder / "q.csv").write_text("w,x,y,z\\n1,0,0,0\\n0.5,0.5,0.5,0.5\\n")
>>> table = read_table(folder / "q.csv", ("w", "x", "y", "z"))
>>> table.values.tolist(), table.where(1)
([[1.0, 0.0, 0.0, 0.0], [0.5, 0.5, 0.5, 0.5]], 'q.csv:3')
>>> _ = (folder / "bad.csv").write_text("w,x,y,z\\n1,0,abc,0\\n")
>>> read_table(folder / "bad.csv", ("w", "x", "y", "z"))
Traceback (most recent call last):
...
posekit.cli.errors.CommandError: bad.csv:2:3: expected a number, got 'abc'
"""

from __future__ import annotations

import csv
import json
import math
import os
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from posekit.cli.errors import CommandError

__all__ = ["Table", "dumps", "read_json", "read_table", "write_atomic", "write_json", "write_table"]

Groups = Mapping[str, tuple[str, ...]]


@dataclass(frozen=True)
class Table:
    """The rows of a file: ``values (N, k)`` float64 in the order of ``columns``.

    ``lines`` holds the CSV line of each row (None for NPY, NPZ and JSON, whose rows are counted
    from 0), so that a message about row i can say where it is: :meth:`where`.
    """

    path: Path
    columns: tuple[str, ...]
    values: np.ndarray
    lines: tuple[int, ...] | None = None

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def where(self, row: int) -> str:
        """Where row ``row`` (0-based) is: ``FILE:LINE`` for CSV, ``FILE row i`` otherwise."""
        if self.lines is not None:
            return f"{self.path.name}:{self.lines[row]}"
        return f"{self.path.name} row {row}"

    def column(self, name: str) -> np.ndarray:
        """One column by name."""
        return self.values[:, self.columns.index(name)]

    def group(self, names: Sequence[str]) -> np.ndarray:
        """Several columns by name, as an (N, len(names)) array."""
        return self.values[:, [self.columns.index(n) for n in names]]


def _names(columns: Sequence[str]) -> str:
    return ",".join(columns)


def read_table(path: str | os.PathLike[str], columns: Sequence[str], *, optional: Sequence[str] = (),
               groups: Groups | None = None, header: bool = True, what: str = "",
               shapes: Mapping[tuple[int, ...], str] | None = None) -> Table:
    """Read the table of ``columns`` (and the ``optional`` ones, all or none) from ``path``.

    Parameters
    ----------
    columns : sequence of str
        The column names, in the order of an NPY file's columns.
    optional : sequence of str
        Further columns that may come, all together.
    groups : mapping, optional
        JSON and NPZ keys and the columns each holds (``{"world": ("x", "y", "z"), ...}``).
    header : bool
        Whether a CSV file must start with a header row; when False a first row of numbers is
        data, and a header, if there is one, must still name the columns.
    what : str
        What reads the table ("pnp"), for the messages.
    shapes : mapping, optional
        Other NPY shapes accepted, by their trailing dimensions, such as ``{(3, 3): "matrices"}``;
        each is flattened row-major to the columns.
    """
    p = _existing(path)
    suffix = p.suffix.lower()
    if suffix == ".npy":
        return _read_npy(p, tuple(columns), tuple(optional), shapes or {})
    if suffix in (".json", ".npz"):
        if not groups:
            raise CommandError(f"{p.name}: expected a CSV or NPY file{' for ' + what if what else ''}")
        data = _load_json(p) if suffix == ".json" else _load_npz(p)
        return _read_groups(p, data, tuple(columns), tuple(optional), groups)
    return _read_csv(p, tuple(columns), tuple(optional), header, what)


# ---------------------------------------------------------------------------------------- CSV
def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise CommandError(f"{where}: expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise CommandError(f"{where}: expected a finite number, got {text!r}")
    return value


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_csv(path: Path, columns: tuple[str, ...], optional: tuple[str, ...], header: bool,
              what: str) -> Table:
    name = path.name
    try:
        with path.open(newline="", encoding="utf-8") as f:
            rows = [(i, [c.strip() for c in row]) for i, row in enumerate(csv.reader(f), 1)
                    if row and any(c.strip() for c in row) and not row[0].lstrip().startswith("#")]
    except UnicodeDecodeError as exc:
        raise CommandError(f"{name}: expected a text (CSV) file, got bytes that are not UTF-8 "
                           f"({exc.reason} at byte {exc.start})") from None
    for_what = f" ({what} takes {_names(columns)})" if what else ""
    order: list[int] | None = None
    used = columns
    if rows and not all(_is_number(c) for c in rows[0][1]):
        line, names = rows.pop(0)
        order, used = _header(name, line, names, columns, optional, for_what)
    elif header:
        want = f"a header row naming the columns {_names(columns)}" + (
            f" (and optionally {_names(optional)})" if optional else "")
        if not rows:
            raise CommandError(f"{name}: expected {want}, got an empty file")
        raise CommandError(f"{name}:{rows[0][0]}: expected {want}, got numbers")
    if not rows:
        raise CommandError(f"{name}: no data rows{for_what}")
    width = len(order) if order is not None else len(columns)
    if order is None and optional and len(rows[0][1]) == len(columns) + len(optional):
        width, used = len(columns) + len(optional), columns + optional
    values = np.empty((len(rows), width))
    for k, (line, cells) in enumerate(rows):
        if len(cells) != width:
            raise CommandError(f"{name}:{line}: expected {width} columns ({_names(used)}), "
                               f"got {len(cells)}")
        for j, cell in enumerate(cells):
            values[k, j] = _number(cell, f"{name}:{line}:{j + 1}")
    if order is not None:
        values = values[:, order]
    return Table(path, used, values, tuple(line for line, _ in rows))


def _header(name: str, line: int, names: list[str], columns: tuple[str, ...], optional: tuple[str, ...],
            for_what: str) -> tuple[list[int], tuple[str, ...]]:
    """The order that takes the file's columns to ``columns`` (+ ``optional``), from its header."""
    for j, n in enumerate(names):
        if not n:
            raise CommandError(f"{name}:{line}:{j + 1}: expected a column name, got an empty one")
        if names.index(n) != j:
            raise CommandError(f"{name}:{line}:{j + 1}: column {n!r} named twice")
        if n not in columns and n not in optional:
            known = _names(columns + optional)
            raise CommandError(f"{name}:{line}:{j + 1}: unknown column {n!r} (expected {known})")
    missing = [c for c in columns if c not in names]
    if missing:
        raise CommandError(f"{name}:{line}: the header lacks the column{'s' if len(missing) > 1 else ''} "
                           f"{_names(missing)}{for_what}")
    some = [c for c in optional if c in names]
    if some and len(some) != len(optional):
        lack = [c for c in optional if c not in names]
        raise CommandError(f"{name}:{line}: the header names {_names(some)} but not {_names(lack)} "
                           "(give all of them or none)")
    used = columns + (optional if some else ())
    return [names.index(c) for c in used], used


# ---------------------------------------------------------------------------------------- NPY
def _read_npy(path: Path, columns: tuple[str, ...], optional: tuple[str, ...],
              shapes: Mapping[tuple[int, ...], str]) -> Table:
    name = path.name
    try:
        a = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise CommandError(f"{name}: not a readable NPY file ({exc})") from None
    widths = {len(columns): columns}
    if optional:
        widths[len(columns) + len(optional)] = columns + optional
    if a.ndim >= 2 and a.shape[1:] in shapes:
        a = a.reshape(a.shape[0], -1)
    if a.ndim != 2 or a.shape[1] not in widths:
        want = " or ".join(f"(N, {w}) with the columns {_names(c)}" for w, c in widths.items())
        others = "".join(f" or (N, {', '.join(map(str, s))}) {what}" for s, what in shapes.items())
        raise CommandError(f"{name}: expected an array of shape {want}{others}, got shape "
                           f"{tuple(a.shape)}")
    used = widths[a.shape[1]]
    if a.dtype.kind not in "fiu":
        raise CommandError(f"{name}: expected an array of real numbers, got dtype {a.dtype}")
    values = a.astype(np.float64)
    _finite(values, lambda i, j: f"{name}[{i}, {j}] ({used[j]})")
    if values.shape[0] == 0:
        raise CommandError(f"{name}: no data rows")
    return Table(path, used, values)


def _finite(values: np.ndarray, where: Callable[[int, int], str]) -> None:
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        i, j = (int(k) for k in bad[0])
        raise CommandError(f"{where(i, j)}: expected a finite number, got {float(values[i, j])!r}")


# ------------------------------------------------------------------------------- JSON and NPZ
def read_json(path: str | os.PathLike[str]) -> Any:
    """The parsed JSON of ``path``; a syntax error names its line and column."""
    return _load_json(_existing(path))


def _existing(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if not p.exists():
        raise CommandError(f"{p}: no such file")
    if p.is_dir():
        raise CommandError(f"{p}: expected a file, got a directory")
    return p


def _load_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise CommandError(f"{path.name}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
    except UnicodeDecodeError:
        raise CommandError(f"{path.name}: expected a JSON text file, got bytes that are not UTF-8") from None


def _load_npz(path: Path) -> dict[str, Any]:
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (ValueError, OSError) as exc:
        raise CommandError(f"{path.name}: not a readable NPZ file ({exc})") from None


def _read_groups(path: Path, data: Any, columns: tuple[str, ...], optional: tuple[str, ...],
                 groups: Groups) -> Table:
    name = path.name
    if not isinstance(data, dict):
        raise CommandError(f"{name}: expected an object with the keys {_keys(groups, columns)}, "
                           f"got {type(data).__name__}")
    if all(c in data for c in columns):  # one list per column
        used = columns + (optional if all(c in data for c in optional) and optional else ())
        parts = [_rows(name, data[c], c, 1)[:, 0] for c in used]
        _same_length(name, list(used), parts)
        return Table(path, used, np.column_stack(parts) if parts else np.empty((0, 0)))
    needed = [k for k, cols in groups.items() if not set(cols) <= set(optional)]
    missing = [k for k in needed if k not in data]
    if missing:
        raise CommandError(f"{name}: missing {', '.join(map(json.dumps, missing))} (expected "
                           f"{_keys(groups, columns)})")
    present = [k for k in groups if k in data]
    parts = [_rows(name, data[k], k, len(groups[k])) for k in present]
    _same_length(name, present, parts)
    used = tuple(c for k in present for c in groups[k])
    values = np.concatenate(parts, axis=1)
    order = [used.index(c) for c in columns + tuple(c for c in optional if c in used)]
    return Table(path, tuple(used[i] for i in order), values[:, order])


def _keys(groups: Groups, columns: tuple[str, ...]) -> str:
    listed = ", ".join(f'"{k}" ({_names(c)})' for k, c in groups.items())
    return f"{listed}, or one list per column {_names(columns)}"


def _rows(name: str, value: Any, key: str, width: int) -> np.ndarray:
    """A JSON (or NPZ) value as an (N, width) float array; errors give the path of the entry."""
    if isinstance(value, np.ndarray):
        a = value.reshape(-1, 1) if value.ndim == 1 and width == 1 else value
        if a.ndim != 2 or a.shape[1] != width or a.dtype.kind not in "fiu":
            raise CommandError(f"{name}: {key}: expected an array of shape (N, {width}) of real numbers, "
                               f"got shape {tuple(value.shape)} of {value.dtype}")
        out = a.astype(np.float64)
    else:
        if not isinstance(value, list):
            raise CommandError(f"{name}: {key}: expected a list of rows, got {type(value).__name__}")
        out = np.empty((len(value), width))
        for i, row in enumerate(value):
            cells = [row] if width == 1 and not isinstance(row, list) else row
            if not isinstance(cells, list) or len(cells) != width:
                got = f"{len(cells)} numbers" if isinstance(cells, list) else type(cells).__name__
                raise CommandError(f"{name}: {key}[{i}]: expected {width} numbers, got {got}")
            for j, cell in enumerate(cells):
                at = f"{key}[{i}]" if width == 1 and cells is not row else f"{key}[{i}][{j}]"
                if isinstance(cell, bool) or not isinstance(cell, int | float):
                    raise CommandError(f"{name}: {at}: expected a number, got {json.dumps(cell)}")
                out[i, j] = cell
    _finite(out, lambda i, j: f"{name}: {key}[{i}]" + (f"[{j}]" if width > 1 else ""))
    return out


def _same_length(name: str, keys: list[str], parts: list[np.ndarray]) -> None:
    lengths = [len(p) for p in parts]
    if len(set(lengths)) > 1:
        said = ", ".join(f"{k} {n}" for k, n in zip(keys, lengths, strict=True))
        raise CommandError(f"{name}: expected as many rows in each list, got {said}")


# ------------------------------------------------------------------------------------- writers
def write_atomic(path: str | os.PathLike[str], write: Callable[[IO[bytes]], object]) -> None:
    """Call ``write`` on a temporary file beside ``path``, then move it to ``path``.

    On any error the temporary file is removed and ``path`` is left as it was.
    """
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise CommandError(f"{p}: the directory {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, p)
    except BaseException:
        os.unlink(tmp)
        raise


def dumps(obj: Any, indent: str = "") -> str:
    """JSON with one key a line and each list of numbers (or of lists of numbers) on one line.

    Examples
    --------
    >>> print(dumps({"t": [0.0, 1.5], "R": [[1, 0], [0, 1]], "roots": [{"rms": 0.5}]}))
    {
      "t": [0.0, 1.5],
      "R": [[1, 0], [0, 1]],
      "roots": [
        {
          "rms": 0.5
        }
      ]
    }
    """
    inner = indent + "  "
    if isinstance(obj, dict) and obj:
        items = [f"{inner}{json.dumps(str(k))}: {dumps(v, inner)}" for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + f"\n{indent}}}"
    if isinstance(obj, list) and any(isinstance(v, dict) for v in obj):
        return "[\n" + ",\n".join(inner + dumps(v, inner) for v in obj) + f"\n{indent}]"
    return json.dumps(obj)


def write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Write ``obj`` as JSON (:func:`dumps`), whole or not at all."""
    text = dumps(obj) + "\n"
    write_atomic(path, lambda f: f.write(text.encode()))


def write_table(path: str | os.PathLike[str], columns: Sequence[str], values: np.ndarray) -> None:
    """Write ``values (N, k)`` as CSV with a header (17 significant digits: every float64 comes
    back exactly) or, for a ``.npy`` path, as an (N, k) NPY; whole or not at all."""
    p = Path(path)
    if p.suffix.lower() == ".npy":
        write_atomic(p, lambda f: np.save(f, np.asarray(values)))
        return
    lines = [",".join(columns)] + [",".join(repr(float(v)) for v in row) for row in values]
    text = "\n".join(lines) + "\n"
    write_atomic(p, lambda f: f.write(text.encode()))
