"""``posekit convert``: rotations from one representation to another, one on the command line or a
file of them.

Every conversion is the Python API's (``posekit.Rotation.from_*`` and ``as_*``); this module only
reads the numbers, names the columns and prints or writes the result. It imports nothing heavy at
its top, so that ``posekit --help`` stays fast.
"""

from __future__ import annotations

import argparse
import re
import sys
from typing import Any

from posekit.cli.errors import CommandError

SOURCES = ("quat", "matrix", "rotvec", "axis-angle", "mrp", "euler")
TARGETS = ("quat", "matrix", "rotvec", "axis-angle", "mrp", "euler:SEQ", "su2", "homogeneous")

EXAMPLES = """examples:
  posekit convert euler ZYX 30 20 10 --degrees --to quat
  posekit convert quat 0.5 0.5 0.5 0.5 --to matrix
  posekit convert quat 0.5 0.5 0.5 0.5 --xyzw --to euler:zxz --degrees
  posekit convert axis-angle 0 0 1 90 --degrees --to rotvec --json
  posekit convert matrix 0 -1 0 1 0 0 0 0 1 --to axis-angle
  posekit convert euler ZYX --input angles.csv --degrees --to quat --output quats.csv
  posekit convert quat --input quats.npy --to matrix --output matrices.npy

representations (the numbers on the command line, or the columns of an --input file):
  quat W X Y Z          unit quaternion, scalar first (columns w,x,y,z; --xyzw: x,y,z,w)
  matrix R11 ... R33    rotation matrix, 9 numbers row by row (columns r11,...,r33, or an
                        (N, 3, 3) NPY)
  rotvec X Y Z          rotation vector, axis times angle in radians (columns rx,ry,rz)
  axis-angle X Y Z A    axis (any length) and angle (columns ax,ay,az,angle)
  mrp X Y Z             modified Rodrigues parameters (columns px,py,pz)
  euler SEQ A B C       1 to 3 angles about the axes of SEQ: uppercase intrinsic (rotating
                        axes), lowercase extrinsic (fixed axes), e.g. ZYX, zxz (columns
                        angle1,angle2,angle3)
  --to also takes euler:SEQ (three axes), su2 (the 2x2 complex matrix of non-negative trace,
  as real and imaginary parts) and homogeneous (the 4x4 matrix, 16 numbers row by row).

An input CSV may start with a header row naming the columns (it must then name those above);
lines starting with # are skipped. --output writes CSV (full precision), NPY (.npy: matrices
as (N, 3, 3), homogeneous as (N, 4, 4), su2 as complex (N, 2, 2)) or JSON (.json).
Near gimbal lock the warning is printed once on stderr with the rows concerned; the angles
written still reproduce each rotation.
"""

_QUAT = ("w", "x", "y", "z")
_MATRIX = tuple(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3))
COLUMNS: dict[str, tuple[str, ...]] = {
    "quat": _QUAT,
    "matrix": _MATRIX,
    "rotvec": ("rx", "ry", "rz"),
    "axis-angle": ("ax", "ay", "az", "angle"),
    "mrp": ("px", "py", "pz"),
    "su2": tuple(f"u{i}{j}_{part}" for i in (1, 2) for j in (1, 2) for part in ("re", "im")),
    "homogeneous": tuple(f"h{i}{j}" for i in (1, 2, 3, 4) for j in (1, 2, 3, 4)),
}
_SQUARE = {"matrix": 3, "homogeneous": 4}
# argparse reads "-1e-3" as an option; here anything starting -digit is a value.
_NEGATIVE = re.compile(r"^-\.?\d")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """The ``convert`` command."""
    p = sub.add_parser("convert", help="convert rotations between representations", epilog=EXAMPLES,
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description="Convert one rotation given on the command line, or a file of them "
                                   "(--input), from one representation to another.")
    p._negative_number_matcher = _NEGATIVE
    p.add_argument("source", choices=SOURCES, metavar="FROM",
                   help="the representation of the input: " + ", ".join(SOURCES))
    p.add_argument("values", nargs="*", metavar="VALUE",
                   help="its numbers (for euler: the sequence, then the angles); none with --input")
    p.add_argument("--to", required=True, dest="target", metavar="TO",
                   help="the representation wanted: " + ", ".join(TARGETS))
    p.add_argument("--degrees", action="store_true",
                   help="Euler and axis-angle angles in degrees, in and out (rotation vectors stay in "
                        "radians)")
    p.add_argument("--xyzw", action="store_true",
                   help="quaternions scalar-last (x, y, z, w), in and out")
    p.add_argument("--canonical", action="store_true",
                   help="write quaternions with w >= 0 (q and -q are the same rotation)")
    p.add_argument("--orthonormalize", action="store_true",
                   help="accept matrices that are rotations only to a few digits (the nearest rotation)")
    p.add_argument("--input", metavar="FILE", help="read one rotation per row from FILE (CSV or NPY)")
    p.add_argument("--output", metavar="FILE",
                   help="write the result to FILE (CSV, NPY or JSON by extension)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--digits", type=int, default=10, metavar="N",
                   help="significant digits of the printed table (default 10)")


def source_columns(source: str, seq: str | None, xyzw: bool) -> tuple[str, ...]:
    """The column names of a source (or target) representation."""
    if source == "euler":
        return tuple(f"angle{k}" for k in range(1, len(seq or "") + 1))
    if source == "quat" and xyzw:
        return (*_QUAT[1:], _QUAT[0])
    return COLUMNS[source]


def _target(text: str) -> tuple[str, str | None]:
    """``--to``: a representation name, and the sequence of euler:SEQ."""
    if text.startswith("euler"):
        seq = text[len("euler"):].lstrip(":")
        if not seq:
            raise CommandError("argument --to: euler needs its sequence, e.g. euler:ZYX or euler:zxz")
        return "euler", seq
    if text not in COLUMNS:
        raise CommandError(f"argument --to: expected one of {', '.join(TARGETS)}, got {text!r}")
    return text, None


def _numbers(values: list[str], columns: tuple[str, ...], source: str) -> list[float]:
    if len(values) != len(columns):
        raise CommandError(f"{source} takes {len(columns)} numbers ({' '.join(columns)}), got {len(values)}")
    out = []
    for k, text in enumerate(values, 1):
        try:
            out.append(float(text))
        except ValueError:
            raise CommandError(f"argument VALUE {k}: expected a number, got {text!r}") from None
    return out


def run(args: argparse.Namespace) -> int:
    """``posekit convert`` with parsed ``args``."""
    from posekit.cli import files

    if args.digits < 1:
        raise CommandError(f"argument --digits: expected an integer >= 1, got {args.digits}")
    target, out_seq = _target(args.target)
    data, table, seq = _inputs(args)
    rotation = _located(lambda a: _from(args, seq, a), data, table)
    natural, flat = _converted(rotation, target, out_seq, args, table)
    out_columns = source_columns(target, out_seq, args.xyzw)
    document = {"from": args.source + (f" {seq}" if seq else ""), "to": args.target,
                "degrees": bool(args.degrees), "columns": list(out_columns), "rows": flat.tolist()}
    if args.output is not None:
        _write(args.output, document, natural, out_columns, flat)
    if args.json:
        sys.stdout.write(files.dumps(document) + "\n")
    elif args.output is None:
        sys.stdout.write(_table(out_columns, flat, args.digits, target if table is None else None))
    return 0


def _inputs(args: argparse.Namespace) -> tuple[Any, Any, str | None]:
    """The rows of numbers (N, k), the table they come from (None on the command line) and the
    Euler sequence of the source."""
    import numpy as np

    from posekit.cli import files

    values = list(args.values)
    seq = None
    if args.source == "euler":
        if not values:
            raise CommandError("euler needs its sequence first, e.g. euler ZYX 30 20 10")
        seq = values.pop(0)
        if not 1 <= len(seq) <= 3 or not seq.isalpha():
            raise CommandError(f"euler: expected a sequence of 1 to 3 axes such as ZYX or zxz, got {seq!r}")
    columns = source_columns(args.source, seq, args.xyzw)
    if args.input is None:
        if not values:
            raise CommandError(f"{args.source}: give its numbers ({' '.join(columns)}) or --input FILE")
        return np.array([_numbers(values, columns, args.source)]), None, seq
    if values:
        raise CommandError(f"give the values on the command line or --input, not both (got "
                           f"{' '.join(values)!r} and --input {args.input})")
    shapes: dict[tuple[int, ...], str] = {(3, 3): "matrices"} if args.source == "matrix" else {}
    table = files.read_table(args.input, columns, header=False, what=args.source, shapes=shapes)
    return table.values, table, seq


def _converted(rotation: Any, target: str, seq: str | None, args: argparse.Namespace,
               table: Any) -> tuple[Any, Any]:
    """:func:`_to`, with posekit's GimbalLockWarning printed once on stderr with its rows."""
    import warnings

    from posekit import GimbalLockWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", GimbalLockWarning)
        try:
            result = _to(rotation, target, seq, args)
        except ValueError as exc:
            raise CommandError(str(exc)) from None
    locks = [w for w in caught if issubclass(w.category, GimbalLockWarning)]
    for w in caught:
        if w not in locks:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if locks:
        rows = _bisect(lambda a, b: _warns(rotation[a:b], target, seq, args), len(rotation))
        sys.stderr.write(f"posekit convert: warning: {locks[0].message}\n")
        where = [table.where(i) for i in rows] if table is not None else ["the rotation given"]
        sys.stderr.write(f"  rows concerned: {', '.join(where)}\n")
    return result


def _write(path: str, document: dict[str, Any], natural: Any, columns: tuple[str, ...], flat: Any) -> None:
    """The result as JSON, NPY (its natural shape) or CSV, by the extension of ``path``."""
    import numpy as np

    from posekit.cli import files

    if path.lower().endswith(".json"):
        files.write_json(path, document)
    elif path.lower().endswith(".npy"):
        files.write_atomic(path, lambda f: np.save(f, natural))
    else:
        files.write_table(path, columns, flat)


def _from(args: argparse.Namespace, seq: str | None, a: Any) -> Any:
    """The rotations of the rows ``a`` of the source representation (the Python API)."""
    from posekit import Rotation

    source = args.source
    if source == "quat":
        return Rotation.from_quat(a, scalar_first=not args.xyzw)
    if source == "matrix":
        return Rotation.from_matrix(a.reshape(-1, 3, 3), orthonormalize=args.orthonormalize)
    if source == "rotvec":
        return Rotation.from_rotvec(a)
    if source == "axis-angle":
        return Rotation.from_axis_angle(a[:, :3], a[:, 3], degrees=args.degrees)
    if source == "mrp":
        return Rotation.from_mrp(a)
    return Rotation.from_euler(seq or "", a, degrees=args.degrees)


def _to(rotation: Any, target: str, seq: str | None, args: argparse.Namespace) -> tuple[Any, Any]:
    """The rotations in the target representation: its natural array (for NPY) and its rows."""
    import numpy as np

    if target == "quat":
        q = rotation.as_quat(scalar_first=not args.xyzw, canonical=args.canonical)
        return q, q
    if target in _SQUARE:
        m = rotation.as_matrix() if target == "matrix" else rotation.as_homogeneous()
        return m, m.reshape(len(m), -1)
    if target == "rotvec":
        v = rotation.as_rotvec()
        return v, v
    if target == "axis-angle":
        axis, angle = rotation.as_axis_angle(degrees=args.degrees)
        a = np.column_stack([axis, angle])
        return a, a
    if target == "mrp":
        p = rotation.as_mrp()
        return p, p
    if target == "su2":
        u = rotation.as_su2()
        return u, np.stack([u.real, u.imag], axis=-1).reshape(len(u), -1)
    e = rotation.as_euler(seq or "", degrees=args.degrees)
    return e, e


def _warns(rotation: Any, target: str, seq: str | None, args: argparse.Namespace) -> bool:
    import warnings

    from posekit import GimbalLockWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", GimbalLockWarning)
        _to(rotation, target, seq, args)
    return any(issubclass(w.category, GimbalLockWarning) for w in caught)


def _bisect(bad: Any, n: int, start: int = 0) -> list[int]:
    """The rows i of [start, start + n) for which ``bad(i, i + 1)`` holds, asking ``bad(a, b)``
    of halves only where it holds: a few calls for a few such rows in a long file."""
    if n == 1:
        return [start]
    half = n // 2
    rows = []
    for a, m in ((start, half), (start + half, n - half)):
        if bad(a, a + m):
            rows += _bisect(bad, m, a)
    return rows


def _located(make: Any, data: Any, table: Any) -> Any:
    """``make(data)``; a ValueError of a file's row is given again with the place of the first
    bad row."""
    try:
        return make(data)
    except ValueError as exc:
        if table is None or len(data) == 1:
            raise CommandError(str(exc)) from None

        def fails(a: int, b: int) -> bool:
            try:
                make(data[a:b])
            except ValueError:
                return True
            return False

        rows = _bisect(fails, len(data))
        first = rows[0] if rows else 0
        try:
            make(data[first:first + 1])
        except ValueError as row_exc:
            raise CommandError(f"{table.where(first)}: {row_exc}") from None
        raise CommandError(str(exc)) from None


def _table(columns: tuple[str, ...], rows: Any, digits: int, single: str | None) -> str:
    """The rows as aligned text; one matrix (or homogeneous matrix) is shown square."""
    cells = [[_fmt(v, digits) for v in row] for row in rows]
    if single in _SQUARE and len(cells) == 1:
        k = _SQUARE[single]
        cells = [cells[0][i * k:(i + 1) * k] for i in range(k)]
        width = max(len(c) for row in cells for c in row)
        return "".join("  ".join(c.rjust(width) for c in row) + "\n" for row in cells)
    widths = [max(len(name), *(len(row[j]) for row in cells)) for j, name in enumerate(columns)]
    lines = ["  ".join(n.rjust(w) for n, w in zip(columns, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)) for row in cells]
    return "\n".join(lines) + "\n"


def _fmt(value: float, digits: int) -> str:
    text = f"{value:.{digits}g}"
    return "0" if text == "-0" else text
