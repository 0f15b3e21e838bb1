"""``posekit estimate``: a pose from correspondences in a file, by any estimator of posekit.

Each method is a subcommand with its own options; the pose comes from the Python API
(``posekit.estimate``), and this module reads the files, checks them, and prints or writes the
result. It imports nothing heavy at its top, so that ``posekit --help`` stays fast.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from typing import Any

from posekit.cli.errors import CommandError

# The columns of each input (CSV header names, NPY column order) and the JSON/NPZ keys holding them.
WORLD, PIXELS = ("x", "y", "z"), ("u", "v")
SOURCE3, TARGET3 = ("x", "y", "z"), ("x2", "y2", "z2")
SOURCE2, TARGET2 = ("x", "y"), ("x2", "y2")
POINTS, NORMALS = ("x", "y", "z"), ("nx", "ny", "nz")
LAYOUTS: dict[str, tuple[tuple[str, ...], dict[str, tuple[str, ...]]]] = {
    "camera": (WORLD + PIXELS, {"world": WORLD, "pixels": PIXELS}),
    "rigid3d": (SOURCE3 + TARGET3, {"source": SOURCE3, "target": TARGET3}),
    "rigid2d": (SOURCE2 + TARGET2, {"source": SOURCE2, "target": TARGET2}),
    "cloud": (POINTS, {"points": POINTS, "normals": NORMALS}),
}
LEAST = {"rigid2d": 2, "rigid3d": 3, "icp": 3, "p3p": 3, "pnp": 3, "pnp-ransac": 4}
LOSSES = "tukey, huber, cauchy, welsch or geman_mcclure"
# argparse reads "-0.2,0.05" or "-1e-3" as an option; here anything starting -digit is a value.
_NEGATIVE = re.compile(r"^-\.?\d")

EXAMPLES = """examples (the files are in posekit/data/examples of the source tree):
  posekit estimate pnp pnp.csv --camera camera.json
  posekit estimate pnp pnp.csv --K 800,800,320,240 --robust --json
  posekit estimate pnp-ransac pnp_ransac.csv --K 800,800,320,240 --threshold 4 --seed 1
  posekit estimate p3p p3p.csv --K 800,800,320,240 --method grunert
  posekit estimate rigid3d rigid3d.csv --robust --output pose.json
  posekit estimate rigid2d rigid2d.csv --scale
  posekit estimate icp icp_source.csv icp_target.csv --max-distance 0.5 --point-to-plane

Input files (one row a point; the same names in every format):
  pnp, pnp-ransac, p3p  x,y,z,u,v: the world point, then its pixel
  rigid3d               x,y,z,x2,y2,z2: the source point, then its target point (target = R source + t)
  rigid2d               x,y,x2,y2
  icp                   two clouds, x,y,z each (the target may add its normals nx,ny,nz)
  CSV: a header row naming the columns (any order), then numbers; lines starting with # are
  skipped. NPY: an (N, k) array with the columns in the order above. JSON or NPZ: the groups
  {"world": [[x, y, z], ...], "pixels": [[u, v], ...]}, {"source": ..., "target": ...} or
  {"points": ..., "normals": ...}, or one list per column ({"x": [...], "y": [...], ...}).
The camera: --K fx,fy,cx,cy (with --dist k1,k2,p1,p2[,k3]), or --camera FILE.json holding
  {"K": [[fx, s, cx], [0, fy, cy], [0, 0, 1]], "dist": [k1, k2, p1, p2, k3]} or
  {"fx": .., "fy": .., "cx": .., "cy": .., "skew": .., "dist": [..]}.
The pose maps the source (world) frame to the target (camera) frame: x_cam = R X + t.
"""


def add_parser(sub: argparse._SubParsersAction) -> None:
    """The ``estimate`` command and one subcommand a method."""
    from posekit.cli.study import CLASSICAL, MODERN

    estimate = sub.add_parser("estimate", help="estimate a pose from correspondences in a file",
                              epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter,
                              description="Estimate a pose from correspondences in a file.")
    methods = estimate.add_subparsers(dest="estimator", required=True, metavar="METHOD")

    def method(name: str, text: str, examples: str) -> argparse.ArgumentParser:
        p = methods.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".",
                               epilog="examples:\n" + examples + "\n" + EXAMPLES.split("\n\n", 1)[1],
                               formatter_class=argparse.RawDescriptionHelpFormatter)
        p._negative_number_matcher = _NEGATIVE
        if name != "icp":
            p.add_argument("file", metavar="FILE", help="the correspondences (CSV, NPY, JSON or NPZ)")
        return p

    p = method("pnp", "the camera pose from N >= 3 world points and their pixels",
               "  posekit estimate pnp pnp.csv --camera camera.json\n"
               "  posekit estimate pnp pnp.csv --K 800,800,320,240 --method sqpnp --json\n")
    _camera_options(p)
    p.add_argument("--method", dest="solver", default="auto",
                   help="the start pose: auto, sqpnp, ippe, haralick1, haralick2 or p3p (default auto)")
    p.add_argument("--robust", nargs="?", const="modified_residuals", metavar="KIND",
                   help="M-estimate the pose (thesis 4.3.2): modified_residuals (the default KIND) "
                        "or modified_weights")
    p.add_argument("--loss", default="tukey", help=f"the robust loss: {LOSSES} (default tukey)")
    p.add_argument("--noise", type=float, default=1.0, metavar="PX",
                   help="pixel noise per coordinate (default 1); converged needs rms <= 3 PX")
    p.add_argument("--no-refine", dest="refine", action="store_false",
                   help="keep the start pose (no SE(3) refinement of the reprojection error)")
    _output_options(p)

    p = method("pnp-ransac", "the camera pose from correspondences with outliers (LO-RANSAC)",
               "  posekit estimate pnp-ransac pnp_ransac.csv --K 800,800,320,240 --threshold 4\n")
    _camera_options(p)
    p.add_argument("--threshold", type=float, required=True, metavar="PX",
                   help="the inlier threshold on the reprojection error (pixels)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random samples (default 0)")
    p.add_argument("--confidence", type=float, default=0.999, help="stop at this probability of an "
                   "all-inlier sample (default 0.999)")
    p.add_argument("--method", dest="solver", default="lambda_twist", help="the P3P solver of the samples: "
                   "lambda_twist or ding (default lambda_twist)")
    p.add_argument("--noise", type=float, default=1.0, metavar="PX",
                   help="pixel noise of the inliers (default 1); converged needs rms <= 3 PX")
    _output_options(p)

    p = method("p3p", "every camera pose from three world points and their pixels",
               "  posekit estimate p3p p3p.csv --K 800,800,320,240\n"
               "  posekit estimate p3p p3p.csv --K 800,800,320,240 --method finsterwalder --json\n")
    _camera_options(p)
    p.add_argument("--method", dest="solver", default="lambda_twist", choices=[*MODERN, *CLASSICAL],
                   help="the solver (default lambda_twist): " + ", ".join([*MODERN, *CLASSICAL]))
    p.add_argument("--no-refine", dest="refine", action="store_false",
                   help="the solver's own roots, without the Gauss-Newton polish of the distances")
    _output_options(p)

    for name, dims in (("rigid3d", 3), ("rigid2d", 2)):
        p = method(name, f"the {dims}D rigid motion (R, t) with target = R source + t",
                   f"  posekit estimate {name} {name}.csv\n"
                   f"  posekit estimate {name} {name}.csv --robust --loss huber --json\n")
        p.add_argument("--scale", action="store_true", help="also estimate a scale s (Umeyama): "
                       "target = s R source + t")
        p.add_argument("--robust", action="store_true",
                       help="robust fit: IRLS with the MAD scale (thesis 4.1.3)")
        p.add_argument("--loss", default="tukey", help=f"the robust loss: {LOSSES} (default tukey)")
        _output_options(p)

    p = method("icp", "the pose aligning a source cloud to a target cloud, by ICP",
               "  posekit estimate icp icp_source.csv icp_target.csv --max-distance 0.5\n")
    p.add_argument("source", metavar="SOURCE", help="the source cloud (CSV, NPY, JSON or NPZ)")
    p.add_argument("target", metavar="TARGET", help="the target cloud; it may add normals nx,ny,nz")
    p.add_argument("--max-distance", type=float, default=float("inf"), metavar="D",
                   help="ignore pairs farther apart than D (default: no limit)")
    p.add_argument("--point-to-plane", action="store_true", help="point-to-plane ICP (with the "
                   "target's normals, or normals estimated from 30 neighbours)")
    p.add_argument("--max-iterations", type=int, default=30, metavar="N", help="at most N iterations "
                   "(default 30)")
    p.add_argument("--loss", help=f"a robust loss for the pairs: {LOSSES} (default none)")
    p.add_argument("--init", metavar="FILE", help="the start pose: a JSON file with R and t (such as "
                   "an earlier --output) or a 4x4 matrix")
    _output_options(p)


def _camera_options(p: argparse.ArgumentParser) -> None:
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--K", metavar="FX,FY,CX,CY", help="the intrinsics, in pixels")
    where.add_argument("--camera", metavar="FILE", help="a JSON camera: K and dist, or fx, fy, cx, cy")
    p.add_argument("--dist", metavar="K1,K2,P1,P2[,K3]", help="lens distortion (OpenCV's), with --K")


def _output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--output", metavar="FILE", help="write the result as JSON to FILE")
    p.add_argument("--digits", type=int, default=6, metavar="N",
                   help="significant digits of the printed table (default 6)")


# ------------------------------------------------------------------------------------- running
def run(args: argparse.Namespace) -> int:
    """``posekit estimate METHOD`` with parsed ``args``."""
    from posekit import DegenerateConfigurationError
    from posekit.cli import files

    solve = {"pnp": _pnp, "pnp-ransac": _pnp_ransac, "p3p": _p3p, "rigid3d": _rigid,
             "rigid2d": _rigid, "icp": _icp}[args.estimator]
    where = args.source if args.estimator == "icp" else args.file
    if args.digits < 1:
        raise CommandError(f"argument --digits: expected an integer >= 1, got {args.digits}")
    try:
        document = solve(args)
    except DegenerateConfigurationError as exc:
        raise CommandError(f"{_name(where)}: {args.estimator}: {exc}") from None
    if args.output is not None:
        files.write_json(args.output, document)
    if args.json:
        sys.stdout.write(files.dumps(document) + "\n")
    elif args.output is None:
        sys.stdout.write(_text(document, args.digits))
    return 0


def _name(path: str) -> str:
    from pathlib import Path

    return Path(path).name


def _api(call: Callable[[], Any], where: str) -> Any:
    """``call()``, its ValueError or TypeError (a bad option, bad values) as a CommandError."""
    from posekit import DegenerateConfigurationError

    try:
        return call()
    except DegenerateConfigurationError:
        raise
    except (ValueError, TypeError) as exc:
        raise CommandError(f"{where}: {exc}") from None


def _read(path: str, layout: str, method: str, optional: tuple[str, ...] = ()) -> Any:
    """The table of ``path`` in the named layout, with enough rows for ``method``."""
    from posekit.cli import files

    columns, groups = LAYOUTS[layout]
    table = files.read_table(path, columns, optional=optional, groups=groups, what=method)
    least = LEAST[method]
    if len(table) < least:
        raise CommandError(f"{_name(path)}: {method} needs at least {least} points, got {len(table)}")
    if method == "p3p" and len(table) != 3:
        raise CommandError(f"{_name(path)}: p3p takes exactly 3 points, got {len(table)} "
                           "(pnp takes more)")
    return table


def _camera(args: argparse.Namespace) -> Any:
    """The camera of ``--K``/``--dist`` or ``--camera``, through posekit.camera."""
    from posekit.camera import PinholeCamera
    from posekit.cli import files

    dist = None
    if args.dist is not None:
        if args.camera is not None:
            raise CommandError("argument --dist: give the distortion in the --camera file")
        dist = _list(args.dist, "--dist", (4, 5))
    if args.K is not None:
        fx, fy, cx, cy = _list(args.K, "--K", (4,))
        where = "argument --K" if dist is None else "arguments --K, --dist"
        return _api(lambda: PinholeCamera(fx, fy, cx, cy, distortion=dist), where)
    name = _name(args.camera)
    data = files.read_json(args.camera)
    if not isinstance(data, dict):
        raise CommandError(f"{name}: expected an object with \"K\" or \"fx\", got {type(data).__name__}")
    dist = data.get("dist", data.get("distortion"))
    if "K" in data:
        return _api(lambda: PinholeCamera.from_K(data["K"], dist), name)
    if "fx" in data:
        unknown = sorted(set(data) - {"fx", "fy", "cx", "cy", "skew", "dist", "distortion"})
        if unknown:
            raise CommandError(f"{name}: unknown key {unknown[0]!r} (expected fx, fy, cx, cy, skew, dist)")
        return _api(lambda: PinholeCamera(data["fx"], data.get("fy"), data.get("cx", 0.0),
                                          data.get("cy", 0.0), data.get("skew", 0.0), dist), name)
    raise CommandError(f"{name}: missing \"K\" or \"fx\" (expected {{\"K\": [[fx, s, cx], [0, fy, cy], "
                       "[0, 0, 1]], \"dist\": [...]} or {\"fx\": .., \"fy\": .., \"cx\": .., \"cy\": ..})")


def _list(text: str, option: str, sizes: tuple[int, ...]) -> list[float]:
    parts = [s.strip() for s in text.split(",")]
    if len(parts) not in sizes:
        want = " or ".join(map(str, sizes))
        raise CommandError(f"argument {option}: expected {want} comma-separated numbers, got {len(parts)}")
    out = []
    for k, part in enumerate(parts, 1):
        try:
            out.append(float(part))
        except ValueError:
            raise CommandError(f"argument {option}: number {k}: expected a number, got {part!r}") from None
    return out


def _pnp(args: argparse.Namespace) -> dict[str, Any]:
    from posekit.estimate import pnp

    table, camera = _read(args.file, "camera", "pnp"), _camera(args)
    world, pixels = table.group(WORLD), table.group(PIXELS)
    res = _api(lambda: pnp(pixels, world, camera, method=args.solver, refine=args.refine,
                           robust=args.robust, loss=args.loss, noise=args.noise), _name(args.file))
    doc = _head(args, table, camera)
    doc.update(_pose(res, args.file))
    doc.update(rms=float(res.rms), converged=bool(res.converged), iterations=int(res.iterations),
               planar=bool(res.planar), ambiguous=bool(res.ambiguous))
    if res.inliers is not None:
        doc.update(inliers=int(res.inliers.sum()))
    return doc


def _pnp_ransac(args: argparse.Namespace) -> dict[str, Any]:
    from posekit.estimate import pnp_ransac

    table, camera = _read(args.file, "camera", "pnp-ransac"), _camera(args)
    world, pixels = table.group(WORLD), table.group(PIXELS)
    res = _api(lambda: pnp_ransac(pixels, world, camera, threshold=args.threshold, rng=args.seed,
                                  confidence=args.confidence, method=args.solver, noise=args.noise),
               _name(args.file))
    doc = _head(args, table, camera)
    why = f"no sample gave a pose with enough points within {args.threshold:g} px"
    doc.update(_pose(res, args.file, why))
    doc.update(rms=float(res.rms), inliers=int(res.inliers.sum()), converged=bool(res.converged),
               iterations=int(res.iterations), seed=args.seed)
    return doc


def _p3p(args: argparse.Namespace) -> dict[str, Any]:
    from posekit.estimate import p3p

    table, camera = _read(args.file, "camera", "p3p"), _camera(args)
    world, pixels = table.group(WORLD), table.group(PIXELS)
    res = _api(lambda: p3p(pixels, world, method=args.solver, camera=camera, refine=args.refine),
               _name(args.file))
    doc = _head(args, table, camera)
    roots = []
    for k in range(int(res.count)):
        root = _pose(res.select(k), args.file)
        root["distances"] = res.distances[k].tolist()
        roots.append(root)
    doc.update(count=len(roots), roots=roots)
    return doc


def _rigid(args: argparse.Namespace) -> dict[str, Any]:
    from posekit import estimate

    d = 3 if args.estimator == "rigid3d" else 2
    table = _read(args.file, args.estimator, args.estimator)
    x, y = table.group((SOURCE3, SOURCE2)[3 - d]), table.group((TARGET3, TARGET2)[3 - d])
    name = _name(args.file)
    if args.robust and d == 2 and args.scale:
        raise CommandError("rigid2d: --scale is not available with --robust (the robust 2D fit has "
                           "no scale)")
    if args.robust and d == 3:
        res = _api(lambda: estimate.robust_rigid_3d(x, y, loss=args.loss, scale=args.scale), name)
    elif args.robust:
        res = _api(lambda: estimate.robust_rigid_2d(x, y, loss=args.loss), name)
    elif d == 3:
        res = _api(lambda: estimate.rigid_3d(x, y, scale=args.scale), name)
    else:
        res = _api(lambda: estimate.rigid_2d(x, y, scale=args.scale), name)
    doc = _head(args, table, None)
    doc.update(_pose(res, args.file))
    if res.scale is not None:
        doc.update(scale=float(res.scale))
    doc.update(rms=float(res.rms))
    if res.inliers is not None:
        doc.update(inliers=int(res.inliers.sum()), converged=bool(res.converged),
                   iterations=int(res.iterations))
    return doc


def _icp(args: argparse.Namespace) -> dict[str, Any]:
    from posekit.estimate import icp

    source = _read(args.source, "cloud", "icp")
    target = _read(args.target, "cloud", "icp", optional=NORMALS)
    normals = target.group(NORMALS) if NORMALS[0] in target.columns else None
    init = None if args.init is None else _init(args.init)
    method = "point_to_plane" if args.point_to_plane else "point_to_point"
    res = _api(lambda: icp(source.group(POINTS), target.group(POINTS), init=init,
                           max_correspondence_distance=args.max_distance, method=method,
                           target_normals=normals if args.point_to_plane else None, loss=args.loss,
                           max_iterations=args.max_iterations), _name(args.source))
    doc: dict[str, Any] = {"method": "icp", "variant": method, "source": _name(args.source),
                           "target": _name(args.target), "points": [len(source), len(target)]}
    doc.update(_pose(res, args.source))
    doc.update(fitness=float(res.fitness), inlier_rmse=float(res.inlier_rmse),
               iterations=int(res.iterations), converged=bool(res.converged))
    return doc


def _init(path: str) -> Any:
    """A start pose from JSON: {"R": .., "t": ..} (an earlier --output) or a 4x4 matrix."""
    import numpy as np

    from posekit.cli import files
    from posekit.estimate.results import as_pose

    name = _name(path)
    data = files.read_json(path)
    if isinstance(data, dict) and "R" in data and "t" in data:
        m = np.eye(4)
        try:
            m[:3, :3], m[:3, 3] = data["R"], data["t"]
        except (ValueError, TypeError):
            raise CommandError(f"{name}: expected \"R\" 3x3 and \"t\" 3 numbers") from None
        data = m
    elif isinstance(data, dict):
        raise CommandError(f"{name}: missing \"R\" or \"t\" (expected {{\"R\": [[...]], \"t\": [...]}} "
                           "or a 4x4 matrix)")
    return _api(lambda: as_pose(np.asarray(data, dtype=float) if isinstance(data, list) else data,
                                "init"), name)


def _head(args: argparse.Namespace, table: Any, camera: Any) -> dict[str, Any]:
    doc: dict[str, Any] = {"method": args.estimator, "file": _name(args.file), "points": len(table)}
    if hasattr(args, "solver"):
        doc["solver"] = args.solver
    if camera is not None:
        doc["camera"] = {"fx": camera.fx, "fy": camera.fy, "cx": camera.cx, "cy": camera.cy,
                         "skew": camera.skew, "dist": list(camera.distortion or ())}
    return doc


def _pose(res: Any, path: str, invalid: str = "the data do not determine one") -> dict[str, Any]:
    """R and t, and the rotation as a rotation vector and a quaternion (theta in 2D)."""
    import numpy as np

    if not bool(np.all(res.valid)):
        from posekit._core import status as codes

        names = {v: k for k, v in vars(codes).items() if isinstance(v, int) and k.isupper()}
        code = getattr(res, "status", None)
        why = "" if code is None else f" ({names.get(int(np.asarray(code).max()), 'status')})"
        raise CommandError(f"{_name(path)}: no valid pose: {invalid}{why}")
    doc: dict[str, Any] = {"R": res.R.tolist(), "t": res.t.tolist()}
    if res.R.shape[-1] == 3:
        rotation = res.rotation
        doc.update(rotvec=rotation.as_rotvec().tolist(), quat=rotation.as_quat(canonical=True).tolist())
    else:
        theta = float(res.pose.angle)
        doc.update(theta=theta, theta_deg=float(np.degrees(theta)))
    return doc


# -------------------------------------------------------------------------------- the table
_LABELS = {"R": "R", "t": "t", "rotvec": "rotvec", "quat": "quat (w,x,y,z)", "theta": "theta (rad)",
           "theta_deg": "theta (deg)", "distances": "distances"}


def _text(doc: dict[str, Any], digits: int) -> str:
    """The result as aligned text: a line a field, a matrix over several lines."""
    head = {k: v for k, v in doc.items() if k not in ("roots",)}
    lines = [_title(head)]
    lines += _fields(head, digits, " (px)" if "camera" in doc else "")
    if doc.get("count") == 0:
        lines.append("no real root: no pose puts the three points in front of the camera on their rays")
    for k, root in enumerate(doc.get("roots", []), 1):
        lines.append(f"root {k} of {doc['count']}")
        lines += ["  " + line for line in _fields(root, digits)]
    return "\n".join(lines) + "\n"


def _title(doc: dict[str, Any]) -> str:
    if doc["method"] == "icp":
        return (f"icp ({doc['variant'].replace('_', '-')}): {doc['source']} ({doc['points'][0]} points) "
                f"onto {doc['target']} ({doc['points'][1]} points)")
    solver = f" ({doc['solver']})" if doc.get("solver") else ""
    text = f"{doc['method']}{solver}: {doc['points']} points from {doc['file']}"
    cam = doc.get("camera")
    if cam is not None:
        text += f"; camera fx={cam['fx']:g} fy={cam['fy']:g} cx={cam['cx']:g} cy={cam['cy']:g}"
        if cam["dist"]:
            text += " dist=" + ",".join(f"{v:g}" for v in cam["dist"])
    return text


_SKIP = ("method", "file", "points", "camera", "solver", "variant", "source", "target", "count")


def _fields(doc: dict[str, Any], digits: int, unit: str = "") -> list[str]:
    rows: list[tuple[str, str]] = []
    for key, value in doc.items():
        if key in _SKIP:
            continue
        label = _LABELS.get(key, key.replace("_", " ")) + (unit if key == "rms" else "")
        if key == "R":
            cells = [[_fmt(v, digits) for v in row] for row in value]
            width = max(len(c) for row in cells for c in row)
            for i, row in enumerate(cells):
                rows.append((label if i == 0 else "", "  ".join(c.rjust(width) for c in row)))
        elif isinstance(value, list):
            rows.append((label, "  ".join(_fmt(v, digits) for v in value)))
        elif isinstance(value, bool):
            rows.append((label, "yes" if value else "no"))
        elif key == "inliers":
            rows.append((label, f"{value} of {doc['points']}"))
        elif isinstance(value, float):
            rows.append((label, _fmt(value, digits)))
        else:
            rows.append((label, str(value)))
    width = max((len(label) for label, _ in rows), default=0)
    return [f"{label.ljust(width)}  {text}" for label, text in rows]


def _fmt(value: float, digits: int) -> str:
    text = f"{value:.{digits}g}"
    return "0" if text == "-0" else text
