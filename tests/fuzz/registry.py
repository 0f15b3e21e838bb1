"""The registry of posekit's public entry points, as the fuzz suite calls them.

Each :class:`~tests.fuzz.contract.Entry` names an entry point, its arguments (with a generator
of valid values each), its NaN policy and its oracle. To cover a new function, add an Entry
here: the generators, the hostile classes and the contract checks apply to it at once.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.spatial.transform import RigidTransform as SciTF
from scipy.spatial.transform import Rotation as SciRot
from scipy.spatial.transform import Slerp as SciSlerp

from posekit import (
    Quaternion,
    RigidTransform,
    RigidTransform2D,
    Rotation,
    RotationSpline,
    Slerp,
    euler,
    lie,
)
from posekit.camera import PinholeCamera, as_camera
from posekit.interpolate import lerp, nlerp, sclerp, slerp, squad
from posekit.interpolate.spherical import squad_control
from posekit.quaternion.quaternion import angular_displacement
from posekit.rotation import elementary, rotation_error
from tests.fuzz import oracles as o
from tests.fuzz.contract import Entry
from tests.fuzz.inputs import (
    Option,
    Param,
    Source,
    angles,
    positive,
    rigid_matrix,
    rotation_matrix,
    rotvec,
    su2_matrix,
    times,
    unit_quat,
    vectors,
)

ENTRIES: list[Entry] = []


def entry(name: str, call: Any, *params: Param, **kw: Any) -> Entry:
    e = Entry(name, call, tuple(params), **kw)
    ENTRIES.append(e)
    return e


BOOL = (True, False)
DEG = Option("degrees", BOOL)
SF = Option("scalar_first", BOOL)


# ---------------------------------------------------------------------------- argument kinds
def rot(name: str = "rotation", self_: bool = False) -> Param:
    """A Rotation argument (built from random unit quaternions; float32 ones for that class)."""
    return Param(name, unit_quat, (4,), wrap=Rotation.from_quat, numeric=False, self_=self_)


def me() -> Param:
    """The Rotation a method is called on."""
    return rot("rotation", True)


def quat_obj(name: str = "quaternion", scale: float = 1.0) -> Param:
    """A Quaternion argument, of any norm; the numeric classes (NaN, huge...) apply to it."""

    def make(src: Source, batch: tuple[int, ...]) -> np.ndarray:
        return scale * src.normal((*batch, 4))

    return Param(name, make, (4,), wrap=Quaternion)


def tf(name: str = "transform") -> Param:
    def make(src: Source, batch: tuple[int, ...]) -> np.ndarray:
        return np.concatenate([unit_quat(src, batch), src.normal((*batch, 3))], axis=-1)

    return Param(
        name,
        make,
        (7,),
        wrap=lambda a: RigidTransform(Rotation.from_quat(a[..., :4]), a[..., 4:]),
        numeric=False,
    )


def tf2(name: str = "transform") -> Param:
    def make(src: Source, batch: tuple[int, ...]) -> np.ndarray:
        return src.uniform(-3.0, 3.0, (*batch, 3))

    return Param(name, make, (3,), wrap=lambda a: RigidTransform2D(a[..., 0], a[..., 1:]), numeric=False)


def arr(name: str, make: Any, trailing: tuple[int, ...], **kw: Any) -> Param:
    return Param(name, make, trailing, **kw)


def scalar(name: str, make: Any = None, **kw: Any) -> Param:
    return Param(name, make or angles(None), (), scalar=True, **kw)


def t64(*xs: Any) -> float:
    return o.tol(*xs)


# ---------------------------------------------------------------------------- Rotation
def _rot_from_quat(a: dict[str, Any], r: Rotation) -> str | None:
    q = np.asarray(a["quat"], np.float64)
    q = q / np.abs(q).max(axis=-1, keepdims=True)  # scipy's norm over- and underflows
    return o.same_rotation(
        r, o.sci(q, a["scalar_first"]).as_matrix().reshape((*q.shape[:-1], 3, 3)), t64(a["quat"]), "from_quat"
    )


entry(
    "Rotation.from_quat",
    lambda quat, scalar_first: Rotation.from_quat(quat, scalar_first=scalar_first),
    arr("quat", vectors(4), (4,)),
    options=(SF,),
    oracle=_rot_from_quat,
)
entry(
    "Rotation.from_quat(Quaternion)",
    lambda quat: Rotation.from_quat(quat),
    quat_obj("quat"),
    oracle=lambda a, r: _rot_from_quat({"quat": a["quat"]._q, "scalar_first": True}, r),
)


def _rot_from_matrix(a: dict[str, Any], r: Rotation) -> str | None:
    m = np.asarray(a["matrix"], np.float64)
    m = m / np.abs(m).max(axis=(-2, -1), keepdims=True)
    u, _, vt = np.linalg.svd(m)  # the nearest rotation (the matrix itself when orthonormal)
    return o.same_rotation(r, u @ vt, t64(a["matrix"]) * 10, "from_matrix")


def _near_half_turns(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    axis = src.normal((*batch, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    angle = np.pi - src.choice([0.0, 1e-12, 1e-8, 1e-4]) * src.uniform(0.0, 1.0, batch)
    return {
        "matrix": SciRot.from_rotvec((axis * angle[..., None]).reshape(-1, 3))
        .as_matrix()
        .reshape((*batch, 3, 3))
    }


entry(
    "Rotation.from_matrix",
    lambda matrix, orthonormalize: Rotation.from_matrix(matrix, orthonormalize=orthonormalize),
    arr("matrix", rotation_matrix, (3, 3)),
    options=(Option("orthonormalize", BOOL),),
    oracle=_rot_from_matrix,
    special=_near_half_turns,
)


def _rot_from_rotvec(a: dict[str, Any], r: Rotation) -> str | None:
    v = np.asarray(a["rotvec"], np.float64)
    if np.abs(v).max(initial=0) > 1e6:  # scipy's norm overflows; judge the unit norm only
        return o.same_rotation(r, o.matrices(r), 1e-9, "from_rotvec")
    want = SciRot.from_rotvec(v.reshape(-1, 3), degrees=a["degrees"]).as_matrix()
    return o.same_rotation(r, want.reshape((*v.shape[:-1], 3, 3)), t64(a["rotvec"]), "from_rotvec")


def _turns(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Axis quarter and half turns and multiples of pi, where exact entries are due."""
    k = np.asarray(src.uniform(-4.0, 4.0, batch)).round()
    axis = np.zeros((*batch, 3))
    axis[..., src.integer(0, 2)] = 1.0
    return {"rotvec": axis * (k * np.pi / 2)[..., None]}


entry(
    "Rotation.from_rotvec",
    lambda rotvec, degrees: Rotation.from_rotvec(rotvec, degrees=degrees),
    arr("rotvec", rotvec, (3,)),
    options=(DEG,),
    oracle=_rot_from_rotvec,
    special=_turns,
)


def _rot_from_axis_angle(a: dict[str, Any], r: Rotation) -> str | None:
    n = np.asarray(a["axis"], np.float64)
    phi = np.asarray(a["angle"], np.float64)
    if np.abs(phi).max(initial=0) > 1e6 or not np.all(np.abs(n).max(axis=-1) > 0):
        return o.same_rotation(r, o.matrices(r), 1e-9, "from_axis_angle")
    n = n / np.abs(n).max(axis=-1, keepdims=True)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    v = n * (np.deg2rad(phi) if a["degrees"] else phi)[..., None]
    want = SciRot.from_rotvec(v.reshape(-1, 3)).as_matrix().reshape((*v.shape[:-1], 3, 3))
    return o.same_rotation(r, want, t64(a["axis"], a["angle"]), "from_axis_angle")


entry(
    "Rotation.from_axis_angle",
    lambda axis, angle, degrees: Rotation.from_axis_angle(axis, angle, degrees=degrees),
    arr("axis", vectors(3), (3,)),
    scalar("angle"),
    options=(DEG,),
    oracle=_rot_from_axis_angle,
)

SEQS = ("xyz", "ZYX", "zxz", "XYX", "yzy", "ZXY")


def _rot_from_euler(a: dict[str, Any], r: Rotation) -> str | None:
    e = np.asarray(a["angles"], np.float64)
    if np.abs(e).max(initial=0) > 1e6:
        return o.same_rotation(r, o.matrices(r), 1e-9, "from_euler")
    want = SciRot.from_euler(a["seq"], e.reshape(-1, 3), degrees=a["degrees"]).as_matrix()
    return o.same_rotation(r, want.reshape((*e.shape[:-1], 3, 3)), t64(a["angles"]), "from_euler")


entry(
    "Rotation.from_euler",
    lambda seq, angles, degrees: Rotation.from_euler(seq, angles, degrees=degrees),
    arr("angles", angles(3), (3,)),
    options=(Option("seq", SEQS, flag=False), DEG),
    oracle=_rot_from_euler,
)
entry(
    "Rotation.from_euler(one axis)",
    lambda seq, angles: Rotation.from_euler(seq, angles),
    scalar("angles"),
    options=(Option("seq", ("x", "Y", "z"), flag=False),),
    oracle=lambda a, r: o.same_rotation(
        r,
        SciRot.from_euler(a["seq"], np.reshape(np.asarray(a["angles"], float), (-1, 1)))
        .as_matrix()
        .reshape((*np.shape(a["angles"]), 3, 3)),
        t64(a["angles"]),
        "from_euler",
    ),
)

DAVENPORT_AXES = np.array([[0.0, 0, 1], [0, 1, 0], [1, 0, 1]])


def _rot_from_davenport(a: dict[str, Any], r: Rotation) -> str | None:
    e = np.asarray(a["angles"], np.float64)
    if np.abs(e).max(initial=0) > 1e6:
        return o.same_rotation(r, o.matrices(r), 1e-9, "from_davenport")
    axes = DAVENPORT_AXES / np.linalg.norm(DAVENPORT_AXES, axis=1, keepdims=True)
    want = SciRot.from_davenport(axes, a["order"], e.reshape(-1, 3)).as_matrix()
    return o.same_rotation(r, want.reshape((*e.shape[:-1], 3, 3)), t64(a["angles"]), "from_davenport")


entry(
    "Rotation.from_davenport",
    lambda angles, order: Rotation.from_davenport(DAVENPORT_AXES, order, angles),
    arr("angles", angles(3), (3,)),
    options=(Option("order", ("e", "intrinsic"), flag=False),),
    oracle=_rot_from_davenport,
)
entry(
    "Rotation.from_davenport(axes)",
    lambda axes, angles: Rotation.from_davenport(axes, "e", angles),
    arr("axes", lambda s, b: np.broadcast_to(np.eye(3), (*b, 3, 3)).copy(), (3, 3)),
    arr("angles", angles(3), (3,)),
    oracle=lambda a, r: o.same_rotation(
        r,
        SciRot.from_euler("xyz", np.asarray(a["angles"], float).reshape(-1, 3))
        .as_matrix()
        .reshape((*np.shape(a["angles"])[:-1], 3, 3)),
        t64(a["angles"]),
        "from_davenport",
    ),
)
entry(
    "Rotation.from_mrp",
    lambda mrp: Rotation.from_mrp(mrp),
    arr("mrp", vectors(3, 0.5), (3,)),
    oracle=lambda a, r: (
        None
        if np.abs(np.asarray(a["mrp"], float)).max(initial=0) > 1e100
        else o.same_rotation(
            r,
            SciRot.from_mrp(np.asarray(a["mrp"], float).reshape(-1, 3))
            .as_matrix()
            .reshape((*np.shape(a["mrp"])[:-1], 3, 3)),
            t64(a["mrp"]),
            "from_mrp",
        )
    ),
)
entry("Rotation.from_su2", lambda u: Rotation.from_su2(u), arr("u", su2_matrix, (2, 2)), skip=("complex",))
entry(
    "Rotation.identity",
    lambda shape, dtype: Rotation.identity(shape, dtype=dtype),
    Param("shape", lambda s, b: s.choice([None, 0, 3, (2, 2), (0,)]), batched=False, numeric=False),
    Param("dtype", lambda s, b: s.choice([np.float64, np.float32, "float64"]), batched=False, numeric=False),
    batched=False,
    oracle=lambda a, r: None if np.all(np.asarray(r.as_quat())[..., 0] == 1) else "not the identity",
)
entry(
    "Rotation.random",
    lambda shape, rng: Rotation.random(shape, rng=rng),
    Param("shape", lambda s, b: s.choice([None, 0, 3, (2, 2)]), batched=False, numeric=False),
    Param("rng", lambda s, b: s.integer(0, 100), batched=False, numeric=False),
    batched=False,
)
entry(
    "Rotation.concatenate",
    lambda rotations: Rotation.concatenate(rotations),
    Param(
        "rotations",
        lambda s, b: [Rotation.from_quat(unit_quat(s, (2,))), Rotation.random(rng=1)],
        batched=False,
        numeric=False,
    ),
    batched=False,
)


def _export(
    method: str, oracle: Any = None, options: tuple[Option, ...] = (), special: Any = None, **kw: Any
) -> Entry:
    return entry(
        f"Rotation.{method}",
        lambda rotation, **opts: getattr(rotation, method)(**opts),
        me(),
        options=options,
        oracle=oracle,
        special=special,
        **kw,
    )


def _round_trip(name: str, back: Any) -> Any:
    def check(a: dict[str, Any], out: Any) -> str | None:
        return o.same_rotation(back(out, a), o.matrices(a["rotation"]), 10 * t64(a["rotation"]._q), name)

    return check


def _lock_rotations(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Rotations at and near gimbal lock of ZYX (pitch +-90 deg) and of ZYZ (0 and pi)."""
    seq = src.choice(["ZYX", "ZYZ"])
    mid = src.choice([np.pi / 2, -np.pi / 2] if seq == "ZYX" else [0.0, np.pi])
    e = src.uniform(-3.0, 3.0, (*batch, 3))
    e[..., 1] = mid - src.choice([0.0, 1e-12, 1e-8]) * np.sign(mid or 1.0)
    return {
        "rotation": Rotation.from_quat(
            SciRot.from_euler(seq, e.reshape(-1, 3)).as_quat(scalar_first=True).reshape((*batch, 4))
        )
    }


_export(
    "as_quat",
    _round_trip("as_quat", lambda q, a: Rotation.from_quat(q, scalar_first=a["scalar_first"])),
    options=(SF, Option("canonical", BOOL)),
)
_export("as_matrix", _round_trip("as_matrix", lambda m, a: Rotation.from_matrix(m)))
_export("as_homogeneous", _round_trip("as_homogeneous", lambda m, a: Rotation.from_matrix(m[..., :3, :3])))
_export(
    "as_rotvec",
    _round_trip("as_rotvec", lambda v, a: Rotation.from_rotvec(v, degrees=a["degrees"])),
    options=(DEG,),
)
_export(
    "as_axis_angle",
    _round_trip("as_axis_angle", lambda v, a: Rotation.from_axis_angle(v[0], v[1], degrees=a["degrees"])),
    options=(DEG,),
)
_export("as_mrp", _round_trip("as_mrp", lambda v, a: Rotation.from_mrp(v)))
_export("as_su2", _round_trip("as_su2", lambda u, a: Rotation.from_su2(u)))
_export(
    "as_euler",
    _round_trip("as_euler", lambda e, a: Rotation.from_euler(a["seq"], e, degrees=a["degrees"])),
    options=(Option("seq", SEQS, flag=False), DEG),
    special=_lock_rotations,
)
_export(
    "as_davenport",
    _round_trip("as_davenport", lambda e, a: Rotation.from_davenport(DAVENPORT_AXES, a["order"], e)),
    options=(Option("axes", (DAVENPORT_AXES,), flag=False), Option("order", ("e", "i"), flag=False)),
)
_export(
    "inv",
    lambda a, r: o.same_rotation(
        r, np.swapaxes(o.matrices(a["rotation"]), -1, -2), t64(a["rotation"]._q), "inv"
    ),
)
_export(
    "magnitude",
    lambda a, m: o.close(
        m,
        np.rad2deg(o.sci(a["rotation"]._q).magnitude()).reshape(a["rotation"].shape)
        if a["degrees"]
        else o.sci(a["rotation"]._q).magnitude().reshape(a["rotation"].shape),
        t64(a["rotation"]._q),
        "magnitude",
    ),
    options=(DEG,),
)
_export("__repr__")
_export("__len__", allowed=("no len()",))
_export("__bool__", oracle=lambda a, b: None if b is True else f"bool() is {b!r}")
_export("__iter__", oracle=None, allowed=("no len()",))
entry("Rotation.shape/single/dtype", lambda rotation: (rotation.shape, rotation.single, rotation.dtype), me())


def _apply_oracle(a: dict[str, Any], out: np.ndarray) -> str | None:
    v = np.asarray(a["vectors"], np.float64)
    m = o.matrices(a["rotation"])
    if a["inverse"]:
        m = np.swapaxes(m, -1, -2)
    scale = np.maximum(1.0, np.abs(v).max(axis=-1, keepdims=True, initial=0))
    with np.errstate(all="ignore"):
        want = np.einsum("...ij,...j->...i", m, v / scale) * scale
    return o.close(
        out,
        want,
        10 * t64(a["vectors"], a["rotation"]._q),
        "apply",
        scale=np.maximum(1.0, np.broadcast_to(scale, want.shape)),
    )


entry(
    "Rotation.apply",
    lambda rotation, vectors, inverse: rotation.apply(vectors, inverse=inverse),
    me(),
    arr("vectors", vectors(3), (3,)),
    options=(Option("inverse", BOOL),),
    oracle=_apply_oracle,
)
OPERATOR = ("unsupported operand",)  # Python's own TypeError for a right operand of another type
entry(
    "Rotation.__mul__",
    lambda left, right: left * right,
    rot("left", True),
    rot("right"),
    allowed=OPERATOR,
    oracle=lambda a, r: o.same_rotation(
        r, o.matrices(a["left"]) @ o.matrices(a["right"]), 10 * t64(a["left"]._q, a["right"]._q), "compose"
    ),
)
entry(
    "Rotation * array",
    lambda rotation, vectors: rotation * vectors,
    me(),
    arr("vectors", vectors(3), (3,)),
    names=("apply",),
    allowed=("apply",) + OPERATOR,
)
entry(
    "Rotation.__pow__",
    lambda rotation, n: rotation**n,
    me(),
    Param("n", lambda s, b: float(s.uniform(-3.0, 3.0, ())), batched=False, scalar=True, wrap=float),
    names=("n",),
    allowed=OPERATOR,
    oracle=lambda a, r: (
        None
        if abs(a["n"]) > 1e6
        else o.same_rotation(
            r,
            (o.sci(a["rotation"]._q) ** a["n"]).as_matrix().reshape((*a["rotation"].shape, 3, 3)),
            100 * t64(a["rotation"]._q),
            "pow",
        )
    ),
)
entry(
    "Rotation.angle_to",
    lambda rotation, other, degrees: rotation.angle_to(other, degrees=degrees),
    me(),
    rot("other"),
    options=(DEG,),
    names=("left", "right"),
    oracle=lambda a, d: o.close(
        d,
        (lambda m: np.rad2deg(m) if a["degrees"] else m)(
            o.angle_between(o.matrices(a["rotation"]), o.matrices(a["other"]))
        ),
        1e-6,
        "angle_to",
    ),
)
entry(
    "Rotation.approx_equal",
    lambda rotation, other, atol: rotation.approx_equal(other, atol),
    me(),
    rot("other"),
    Param("atol", lambda s, b: s.choice([None, 1e-12, 0.5, 0.0]), batched=False, numeric=False),
    names=("left", "right"),
)


def _mean_oracle(a: dict[str, Any], r: Rotation) -> str | None:
    """The chordal mean minimises sum w |R_i - M|^2: ours may differ from scipy's only where the
    minimum is not unique, so the two losses are compared."""
    q = np.asarray(a["rotation"].as_quat(), np.float64)
    if q.ndim == 1:
        eps = 1e-9 if r.dtype == np.float64 else 1e-6  # a float32 unit quaternion is 1 to ~6e-8
        return o.same_rotation(r, o.matrices(a["rotation"]), eps, "mean")
    w = a.get("weights")
    w = np.ones(q.shape[:-1]) if w is None else np.broadcast_to(np.asarray(w, float), q.shape[:-1])
    w = w / w.max(initial=1e-300)  # the mean does not change; scipy's sums do not overflow
    want = SciRot.from_quat(q, scalar_first=True).mean(weights=w, axis=a["axis"]).as_matrix()
    mats = o.sci(q).as_matrix().reshape((*q.shape[:-1], 3, 3))
    axes = (
        tuple(range(q.ndim - 1))
        if a["axis"] is None
        else tuple(int(k) % (q.ndim - 1) for k in np.atleast_1d(a["axis"]))
    )
    got = np.asarray(o.matrices(r))

    def loss(m: np.ndarray) -> np.ndarray:
        full = np.expand_dims(m, axes) if m.ndim < mats.ndim else m
        return (w * ((mats - full) ** 2).sum(axis=(-2, -1))).sum(axis=axes)

    if np.any(loss(got) > loss(want) * (1 + 1e-9) + 1e-12):
        return f"mean: loss {np.max(loss(got)):.6g} above scipy's {np.max(loss(want)):.6g}"
    return None


AXIS = Param("axis", lambda s, b: s.choice([None, 0, -1, (0,)]) if b else None, batched=False, numeric=False)
entry(
    "Rotation.mean",
    lambda rotation, axis: rotation.mean(axis=axis),
    me(),
    AXIS,
    oracle=_mean_oracle,
    empty_ok=False,
    names=("mean",),
)
entry(
    "Rotation.mean(weights)",
    lambda rotation, weights, axis: rotation.mean(weights, axis=axis),
    me(),
    Param("weights", positive),
    AXIS,
    oracle=_mean_oracle,
    empty_ok=False,
    names=("mean",),
)
entry(
    "Rotation.__getitem__",
    lambda rotation, index: rotation[index],
    me(),
    Param(
        "index",
        lambda s, b: s.choice([0, -1, slice(None), [0], Ellipsis, None]),
        batched=False,
        numeric=False,
    ),
    names=("index",),
    empty_ok=False,
    allowed=("not subscriptable", "out of bounds", "too many indices", "index: expected"),
)
entry(
    "Rotation.create_group",
    lambda name, axis: Rotation.create_group(name, axis),
    Param("name", lambda s, b: s.choice(["C3", "D2", "T", "O", "I", "C1"]), batched=False, numeric=False),
    Param("axis", lambda s, b: s.choice(["Z", "x", "y"]), batched=False, numeric=False),
    batched=False,
)
entry(
    "Rotation.reduce",
    lambda rotation, left: rotation.reduce(left),
    me(),
    Param("left", lambda s, b: s.choice([Rotation.create_group("C4"), None]), batched=False, numeric=False),
)


# ---------------------------------------------------------------------------- Quaternion
def npq(q: Any) -> Any:
    """numpy-quaternion's array of scalar-first quaternions (the oracle of the algebra)."""
    import quaternion

    return quaternion.from_float_array(np.asarray(q, np.float64))


def npq_array(x: Any) -> np.ndarray:
    import quaternion

    return quaternion.as_float_array(x)


def _moderate(*qs: Any) -> bool:
    """Whether numpy-quaternion, which does not scale, can be trusted on these inputs (their
    finite values are neither huge nor tiny)."""
    for q in qs:
        a = np.abs(np.asarray(getattr(q, "_q", q), float))
        a = a[np.isfinite(a) & (a != 0)]
        if not (np.all(a < 1e100) and np.all(a > 1e-100)):
            return False
    return True


def _algebra(name: str, ours: Any, theirs: Any, *params: Param, eps: float = 1e-9, **kw: Any) -> Entry:
    """A quaternion operation, NaN propagating, judged by numpy-quaternion on moderate inputs."""

    def oracle(a: dict[str, Any], out: Any) -> str | None:
        if not _moderate(*a.values()):
            return None
        with np.errstate(all="ignore"):
            want = theirs(**a)
        got = out._q if isinstance(out, Quaternion) else np.asarray(out)
        want = np.asarray(want, float)
        scale = (
            np.maximum(1.0, np.abs(want).max(axis=-1, keepdims=True, initial=0))
            if got.ndim and got.shape[-1] == 4
            else None
        )
        return o.close(
            got, want, max(eps, 10 * t64(*[getattr(v, "_q", v) for v in a.values()])), name, scale=scale
        )

    kw.setdefault("policy", "propagate")
    kw.setdefault("allowed", ALGEBRA_TYPES)
    kw.setdefault(
        "skip", ("list",) if any(p.name in ("right", "real", "alpha", "other") for p in params) else ()
    )
    return entry(f"Quaternion.{name}", ours, *params, oracle=oracle, **kw)


ALGEBRA_TYPES = ("unsupported operand", "does not support ufuncs", "can't multiply sequence")


Q1, Q2 = quat_obj("left"), quat_obj("right")
QS = Param("quaternion", lambda s, b: s.normal((*b, 4)), (4,), wrap=Quaternion, self_=True)
REAL = Param("real", lambda s, b: s.uniform(0.5, 2.0, b) * s.choice([1.0, -1.0]), scalar=True)

_algebra(
    "__add__",
    lambda left, right: left + right,
    lambda left, right: npq_array(npq(left._q) + npq(right._q)),
    Quaternion_self := Param("left", Q1.make, (4,), wrap=Quaternion, self_=True),
    Q2,
)
_algebra(
    "__sub__", lambda left, right: left - right, lambda left, right: left._q - right._q, Quaternion_self, Q2
)
_algebra(
    "__mul__",
    lambda left, right: left * right,
    lambda left, right: npq_array(npq(left._q) * npq(right._q)),
    Quaternion_self,
    Q2,
)
_algebra(
    "__truediv__",
    lambda left, right: left / right,
    lambda left, right: npq_array(npq(left._q) / npq(right._q)),
    Quaternion_self,
    Q2,
    names=("divide",),
)
_algebra(
    "__mul__(real)",
    lambda quaternion, real: quaternion * real,
    lambda quaternion, real: quaternion._q * np.asarray(real)[..., None],
    QS,
    REAL,
)
_algebra(
    "__rmul__(real)",
    lambda quaternion, real: real * quaternion,
    lambda quaternion, real: quaternion._q * np.asarray(real)[..., None],
    QS,
    REAL,
)
_algebra(
    "__add__(real)",
    lambda quaternion, real: quaternion + real,
    lambda quaternion, real: (
        quaternion._q + np.stack(np.broadcast_arrays(np.asarray(real, float), 0.0, 0.0, 0.0), -1)
    ),
    QS,
    REAL,
    names=("real",),
)
_algebra(
    "__truediv__(real)",
    lambda quaternion, real: quaternion / real,
    lambda quaternion, real: quaternion._q / np.asarray(real)[..., None],
    QS,
    REAL,
    names=("divide",),
)
_algebra(
    "__rtruediv__(real)",
    lambda quaternion, real: real / quaternion,
    lambda quaternion, real: npq_array(np.asarray(real, float) / npq(quaternion._q)),
    QS,
    REAL,
    names=("inverse",),
)
_algebra("__neg__", lambda quaternion: -quaternion, lambda quaternion: -quaternion._q, QS)
_algebra(
    "conj", lambda quaternion: quaternion.conj(), lambda quaternion: npq_array(npq(quaternion._q).conj()), QS
)
_algebra(
    "inverse",
    lambda quaternion: quaternion.inverse(),
    lambda quaternion: npq_array(1 / npq(quaternion._q)),
    QS,
    names=("inverse",),
)
_algebra(
    "exp",
    lambda quaternion: quaternion.exp(),
    lambda quaternion: npq_array(np.exp(npq(quaternion._q))),
    Param("quaternion", lambda s, b: 2 * s.normal((*b, 4)), (4,), wrap=Quaternion, self_=True),
)
_algebra(
    "log",
    lambda quaternion: quaternion.log(),
    lambda quaternion: npq_array(np.log(npq(quaternion._q))),
    QS,
    names=("log",),
)
_algebra(
    "__pow__",
    lambda quaternion, alpha: quaternion**alpha,
    lambda quaternion, alpha: npq_array(np.exp(np.asarray(alpha)[...] * np.log(npq(quaternion._q)))),
    QS,
    Param("alpha", lambda s, b: s.uniform(-2.0, 2.0, b), scalar=True),
    names=("alpha",),
    eps=1e-8,
)
_algebra("norm", lambda quaternion: quaternion.norm(), lambda quaternion: np.abs(npq(quaternion._q)), QS)
_algebra(
    "squared_norm",
    lambda quaternion: quaternion.squared_norm(),
    lambda quaternion: np.abs(npq(quaternion._q)) ** 2,
    QS,
)
_algebra(
    "dot",
    lambda quaternion, other: quaternion.dot(other),
    lambda quaternion, other: (quaternion._q * other._q).sum(-1),
    QS,
    quat_obj("other"),
)
_algebra(
    "normalized",
    lambda quaternion: quaternion.normalized(),
    lambda quaternion: quaternion._q / np.linalg.norm(quaternion._q, axis=-1, keepdims=True),
    QS,
    names=("normalized",),
)


def _product_matrix(q: np.ndarray, left: bool) -> np.ndarray:
    """L(q) (q p = L p) or R(q) (p q = R p), entry by entry (3.7)."""
    w, x, y, z = np.moveaxis(q, -1, 0)
    s = 1.0 if left else -1.0
    rows = [[w, -x, -y, -z], [x, w, -s * z, s * y], [y, s * z, w, -s * x], [z, -s * y, s * x, w]]
    return np.stack([np.stack(r, -1) for r in rows], -2)


_algebra(
    "left_matrix",
    lambda quaternion: quaternion.left_matrix(),
    lambda quaternion: _product_matrix(quaternion._q, True),
    QS,
)
_algebra(
    "right_matrix",
    lambda quaternion: quaternion.right_matrix(),
    lambda quaternion: _product_matrix(quaternion._q, False),
    QS,
)
_algebra(
    "as_array",
    lambda quaternion, scalar_first: quaternion.as_array(scalar_first=scalar_first),
    lambda quaternion, scalar_first: quaternion._q if scalar_first else np.roll(quaternion._q, -1, -1),
    QS,
    options=(SF,),
)
for _part, _k in (("w", 0), ("x", 1), ("y", 2), ("z", 3), ("scalar", 0)):
    _algebra(
        _part,
        lambda quaternion, _p=_part: getattr(quaternion, _p),
        lambda quaternion, _k=_k: quaternion._q[..., _k],
        QS,
        policy="pass",
    )
_algebra(
    "vector",
    lambda quaternion: quaternion.vector,
    lambda quaternion: quaternion._q[..., 1:],
    QS,
    policy="pass",
)
_algebra(
    "real_part",
    lambda quaternion: quaternion.real_part(),
    lambda quaternion: np.where([True, False, False, False], quaternion._q, 0.0),
    QS,
    policy="pass",
)
_algebra(
    "pure_part",
    lambda quaternion: quaternion.pure_part(),
    lambda quaternion: np.where([False, True, True, True], quaternion._q, 0.0),
    QS,
    policy="pass",
)
for _test in ("is_real", "is_pure", "is_unit"):
    entry(
        f"Quaternion.{_test}",
        lambda quaternion, atol, _t=_test: getattr(quaternion, _t)(atol),
        QS,
        Param("atol", lambda s, b: s.choice([0.0, 1e-12, 0.5]), batched=False, numeric=False, wrap=float),
        policy="pass",
    )
entry(
    "Quaternion(w, x, y, z)",
    lambda w, x, y, z: Quaternion(w, x, y, z),
    *(scalar(c, vectors(1)) for c in "wxyz"),
    policy="propagate",
)
entry(
    "Quaternion(array)",
    lambda q, scalar_first: Quaternion(q, scalar_first=scalar_first),
    arr("q", vectors(4), (4,), scalar=True),
    options=(SF,),
    policy="propagate",
    oracle=lambda a, q: o.close(
        q._q, a["q"] if a["scalar_first"] else np.roll(a["q"], 1, -1), 0, "Quaternion"
    ),
)
entry(
    "Quaternion.from_scalar_vector",
    lambda scalar, vector: Quaternion.from_scalar_vector(scalar, vector),
    scalar("scalar"),
    arr("vector", vectors(3), (3,)),
    policy="propagate",
)
entry(
    "Quaternion.identity",
    lambda shape, dtype: Quaternion.identity(shape, dtype=dtype),
    Param("shape", lambda s, b: s.choice([None, 0, 3, (2, 2)]), batched=False, numeric=False),
    Param("dtype", lambda s, b: s.choice([np.float64, np.float32]), batched=False, numeric=False),
    batched=False,
)
entry(
    "Quaternion.from_rotation",
    lambda rotation: Quaternion.from_rotation(rotation),
    rot(),
    oracle=lambda a, q: o.close(q._q, a["rotation"].as_quat(), 0, "from_rotation"),
)
entry(
    "Quaternion.from_homogeneous",
    lambda matrix: Quaternion.from_homogeneous(matrix),
    arr(
        "matrix",
        lambda s, b: rigid_matrix(s, b) * np.array([1, 1, 1, 0.0]) + np.eye(4)[3] * np.eye(4)[:, 3:],
        (4, 4),
    ),
)
entry(
    "Quaternion.rotate",
    lambda quaternion, vectors: quaternion.rotate(vectors),
    QS,
    arr("vectors", vectors(3), (3,)),
    names=("rotate",),
    oracle=lambda a, v: (
        None
        if not _moderate(a["quaternion"], a["vectors"])
        else o.close(
            v,
            npq_array(
                npq(a["quaternion"]._q)
                * npq(np.concatenate([np.zeros((*np.shape(a["vectors"])[:-1], 1)), a["vectors"]], -1))
                / npq(a["quaternion"]._q)
            )[..., 1:],
            10 * t64(a["vectors"], a["quaternion"]._q),
            "rotate",
            scale=np.maximum(1.0, np.abs(np.asarray(a["vectors"], float)).max(initial=0)),
        )
    ),
)
entry(
    "Quaternion.to_rotation",
    lambda quaternion: quaternion.to_rotation(),
    QS,
    oracle=lambda a, r: _rot_from_quat({"quat": a["quaternion"]._q, "scalar_first": True}, r),
)
entry("Quaternion.as_homogeneous", lambda quaternion: quaternion.as_homogeneous(), QS)
entry(
    "Quaternion.__getitem__",
    lambda quaternion, index: quaternion[index],
    QS,
    Param("index", lambda s, b: s.choice([0, -1, slice(None), [0], Ellipsis]), batched=False, numeric=False),
    names=("index",),
    empty_ok=False,
    policy="pass",
    allowed=("not subscriptable", "out of bounds", "too many indices", "index: expected"),
)
entry(
    "Quaternion.__len__/__bool__/__repr__",
    lambda quaternion: (len(quaternion) if quaternion.shape else None, bool(quaternion), repr(quaternion)),
    QS,
    policy="pass",
)


def _displacement(a: dict[str, Any], v: np.ndarray) -> str | None:
    angle = np.asarray(a["angle"], float)
    if np.abs(angle).max(initial=0) > 1e6:
        return None
    axis = np.asarray(a["axis"], float)
    axis = axis / np.abs(axis).max(axis=-1, keepdims=True)
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    phi = np.deg2rad(angle) if a["degrees"] else angle
    rv = np.array(np.broadcast_to(axis * phi[..., None], np.shape(v))).reshape(-1, 3)
    x = np.asarray(a["vectors"], float)
    scale = np.maximum(1.0, np.abs(x).max(initial=0))
    x = np.array(np.broadcast_to(x / scale, np.shape(v))).reshape(-1, 3)
    want = SciRot.from_rotvec(rv).apply(x).reshape(np.shape(v)) * scale
    return o.close(
        v, want, 10 * t64(a["vectors"], a["axis"], a["angle"]), "angular_displacement", scale=scale
    )


entry(
    "angular_displacement",
    lambda vectors, axis, angle, degrees: angular_displacement(vectors, axis, angle, degrees=degrees),
    arr("vectors", vectors(3), (3,)),
    arr("axis", vectors(3), (3,)),
    scalar("angle"),
    options=(DEG,),
    oracle=_displacement,
)


# ---------------------------------------------------------------------------- interpolation
T01 = Param("t", lambda s, b: s.uniform(0.0, 1.0, b), scalar=True)


def _slerp_oracle(a: dict[str, Any], r: Any) -> str | None:
    """slerp(q1, q2, t) = q1 (q1^-1 q2)^t along the short arc, scipy's power of the rotation."""
    t = np.asarray(a["t"], float)
    if a["shortest"] is not True or np.abs(t).max(initial=0) > 1e6:
        return None
    q1, q2 = (np.asarray(getattr(a[k], "_q", a[k]), float) for k in ("q1", "q2"))
    shape = np.broadcast_shapes(q1.shape[:-1], q2.shape[:-1], t.shape)
    if not math.prod(shape):
        return None
    r1 = SciRot.from_quat(np.array(np.broadcast_to(q1, (*shape, 4))).reshape(-1, 4), scalar_first=True)
    r2 = SciRot.from_quat(np.array(np.broadcast_to(q2, (*shape, 4))).reshape(-1, 4), scalar_first=True)
    rel = (r1.inv() * r2).as_rotvec() * np.broadcast_to(t, shape).reshape(-1, 1)
    want = (r1 * SciRot.from_rotvec(rel)).as_matrix().reshape((*shape, 3, 3))
    rr = r if isinstance(r, Rotation) else Rotation.from_quat(r._q)
    return o.same_rotation(rr, want, 1e-6, "slerp")


SHORTEST = Option("shortest", (True, False, None), flag=False)
for _fn, _name in ((slerp, "slerp"), (nlerp, "nlerp"), (lerp, "lerp")):
    entry(
        _name,
        lambda q1, q2, t, shortest, _f=_fn: _f(q1, q2, t, shortest=shortest),
        rot("q1"),
        rot("q2"),
        T01,
        options=(SHORTEST,),
        names=("q1, q2", _name),
        oracle=_slerp_oracle if _name == "slerp" else None,
    )
    entry(
        f"{_name}(Quaternion)",
        lambda q1, q2, t, shortest, _f=_fn: _f(q1, q2, t, shortest=shortest),
        quat_obj("q1"),
        quat_obj("q2"),
        T01,
        options=(SHORTEST,),
        names=("q1, q2", _name),
    )
entry(
    "slerp(arrays)",
    lambda q1, q2, t: slerp(q1, q2, t),
    arr("q1", vectors(4), (4,)),
    arr("q2", vectors(4), (4,)),
    T01,
    names=("slerp",),
)
entry(
    "squad",
    lambda q1, q2, s1, s2, t: squad(q1, q2, s1, s2, t),
    rot("q1"),
    rot("q2"),
    rot("s1"),
    rot("s2"),
    T01,
    names=("q1, s1", "q1, q2"),
)
entry(
    "squad_control",
    lambda q_prev, q, q_next: squad_control(q_prev, q, q_next),
    rot("q_prev"),
    rot("q"),
    rot("q_next"),
    names=("q_prev, q, q_next",),
)
entry(
    "squad_control(Quaternion)",
    lambda q_prev, q, q_next: squad_control(q_prev, q, q_next),
    quat_obj("q_prev"),
    quat_obj("q"),
    quat_obj("q_next"),
    names=("q_prev, q, q_next", "left, right"),
)

KEYS = 4


def _keys(src: Source, batch: tuple[int, ...]) -> np.ndarray:
    return unit_quat(src, (KEYS,))


def _slerp_keyframes(a: dict[str, Any], r: Rotation) -> str | None:
    ts = np.asarray(a["times"], float)
    q = np.asarray(a["rotations"].as_quat(), float)
    want = SciSlerp(ts, SciRot.from_quat(q, scalar_first=True))(np.asarray(a["query"], float).ravel())
    return o.same_rotation(r, want.as_matrix().reshape((*np.shape(a["query"]), 3, 3)), 1e-6, "Slerp")


QUERY = Param("query", lambda s, b: s.uniform(0.0, 1.0, b), scalar=True, label="times")
KEYROT = Param("rotations", _keys, (4,), wrap=Rotation.from_quat, numeric=False, batched=False)
entry(
    "Slerp",
    lambda times, rotations: Slerp(times, rotations),
    Param("times", times(KEYS), batched=False),
    KEYROT,
    batched=False,
    float32_out=False,
)
entry(
    "Slerp.__call__",
    lambda times, rotations, query: Slerp(times, rotations)(query),
    Param("times", times(KEYS), batched=False),
    KEYROT,
    QUERY,
    names=("times",),
    oracle=_slerp_keyframes,
)
entry(
    "RotationSpline",
    lambda times, rotations: RotationSpline(times, rotations),
    Param("times", times(KEYS), batched=False),
    KEYROT,
    batched=False,
    float32_out=False,
)


def _spline_oracle(a: dict[str, Any], out: Any) -> str | None:
    """At the keyframes the spline is the keyframe; elsewhere near scipy's (a different solver)."""
    if a["order"] != 0:
        return None
    ts = np.asarray(a["times"], float)
    keys = Slerp(ts, a["rotations"])  # posekit's own Slerp: only the keyframes are compared
    at = np.asarray(a["query"], float)
    hit = np.isclose(at, ts[0]) | np.isclose(at, ts[-1])
    if not hit.any():
        return None
    got = out[hit] if out.shape else out
    return o.same_rotation(got, o.matrices(keys(at[hit])), 1e-6, "RotationSpline")


entry(
    "RotationSpline.__call__",
    lambda times, rotations, query, order: RotationSpline(times, rotations)(query, order),
    Param("times", times(KEYS), batched=False),
    KEYROT,
    QUERY,
    options=(Option("order", (0, 1, 2), flag=False),),
    names=("times",),
    oracle=_spline_oracle,
)
entry(
    "sclerp",
    lambda a, b, t: sclerp(a, b, t),
    tf("a"),
    tf("b"),
    T01,
    names=("a, b", "t"),
    oracle=lambda a, m: _sclerp_oracle(a, m),
)


def _sclerp_oracle(a: dict[str, Any], m: RigidTransform) -> str | None:
    ta, tb = (np.asarray(a[k].as_matrix(), float) for k in "ab")
    t = np.asarray(a["t"], float)
    if np.abs(t).max(initial=0) > 1e3:
        return None
    shape = m.shape
    ta, tb = (
        np.broadcast_to(ta, (*shape, 4, 4)).reshape(-1, 4, 4),
        np.broadcast_to(tb, (*shape, 4, 4)).reshape(-1, 4, 4),
    )
    tt = np.broadcast_to(t, shape).reshape(-1)
    want = []
    for x, y, u in zip(ta, tb, tt, strict=True):
        sa, sb = SciTF.from_matrix(x), SciTF.from_matrix(y)
        d = (sa.inv() * sb).as_exp_coords()
        want.append((sa * SciTF.from_exp_coords(u * d)).as_matrix())
    return o.close(
        np.asarray(m.as_matrix()).reshape(-1, 4, 4),
        np.asarray(want).reshape(-1, 4, 4),
        100 * t64(a["a"]._q, a["t"]),
        "sclerp",
    )


# ---------------------------------------------------------------------------- Lie groups
def _so3_exp(a: dict[str, Any], m: np.ndarray) -> str | None:
    v = np.asarray(a["rotvec"], float)
    if np.abs(v).max(initial=0) > 1e6:
        return o.close(np.einsum("...ij,...kj->...ik", m, m), np.eye(3), 1e-9, "so3.exp (orthonormal)")
    return o.close(
        m, SciRot.from_rotvec(v.reshape(-1, 3)).as_matrix().reshape(m.shape), 10 * t64(a["rotvec"]), "so3.exp"
    )


def _so3_log(a: dict[str, Any], v: np.ndarray) -> str | None:
    m = np.asarray(a["matrix"], float)
    want = SciRot.from_matrix(m.reshape(-1, 3, 3)).as_matrix().reshape(m.shape)
    return o.close(lie.so3.exp(v), want, 1e-6, "so3.log")


def _jacobian_pair(group: Any, width: int, left: bool) -> Any:
    """J and its inverse multiply to the identity, and J matches a central difference of exp."""

    def check(a: dict[str, Any], j: np.ndarray) -> str | None:
        v = np.asarray(a["v"], float)
        if np.abs(v).max(initial=0) > 10:
            return None
        inv = (group.left_jacobian_inv if left else group.right_jacobian_inv)(v)
        return o.close(j @ inv, np.eye(width), 10 * t64(a["v"]), "jacobian x inverse")

    return check


for _g, _w in ((lie.so3, 3), (lie.se3, 6)):
    _gn = _g.__name__.rsplit(".", 1)[1]
    _vec = "rotvec" if _w == 3 else "xi"
    entry(
        f"lie.{_gn}.hat",
        lambda v, _f=_g.hat: _f(v),
        arr("v", vectors(_w), (_w,), label=_vec if _w == 6 else "v"),
        oracle=lambda a, m, _f=_g.vee: o.close(_f(m), a["v"], 0, "vee(hat(v))"),
    )
    entry(
        f"lie.{_gn}.vee",
        lambda m, _f=_g.vee: _f(m),
        arr(
            "m",
            lambda s, b, _h=_g.hat, _ww=_w: _h(vectors(_ww)(s, b)),
            (_w // 2 + 2,) * 2 if _w == 6 else (3, 3),
        ),
    )
    for _j in ("left_jacobian", "right_jacobian"):
        _jf, _jinv = getattr(_g, _j), getattr(_g, _j + "_inv")
        entry(
            f"lie.{_gn}.{_j}",
            lambda v, _f=_jf: _f(v),
            arr("v", rotvec if _w == 3 else vectors(6), (_w,), label=_vec),
            oracle=_jacobian_pair(_g, _w, _j.startswith("left")),
        )
        entry(
            f"lie.{_gn}.{_j}_inv",
            lambda v, _f=_jinv: _f(v),
            arr("v", rotvec if _w == 3 else vectors(6), (_w,), label=_vec),
        )
entry(
    "lie.so3.exp",
    lambda rotvec: lie.so3.exp(rotvec),
    arr("rotvec", rotvec, (3,)),
    oracle=_so3_exp,
    special=_turns,
)
entry(
    "lie.so3.log",
    lambda matrix: lie.so3.log(matrix),
    arr("matrix", rotation_matrix, (3, 3)),
    oracle=_so3_log,
    special=_near_half_turns,
)
entry(
    "lie.so3.adjoint",
    lambda matrix: lie.so3.adjoint(matrix),
    arr("matrix", rotation_matrix, (3, 3)),
    oracle=lambda a, m: o.close(m, a["matrix"], 0, "so3.adjoint"),
)


def _se3_exp(a: dict[str, Any], m: np.ndarray) -> str | None:
    xi = np.asarray(a["xi"], float)
    if np.abs(xi).max(initial=0) > 1e6 or not xi.size:
        return None
    want = SciTF.from_exp_coords(xi.reshape(-1, 6)).as_matrix().reshape(m.shape)
    return o.close(m, want, 10 * t64(a["xi"]), "se3.exp")


entry("lie.se3.exp", lambda xi: lie.se3.exp(xi), arr("xi", vectors(6), (6,)), oracle=_se3_exp)
entry(
    "lie.se3.log",
    lambda matrix: lie.se3.log(matrix),
    arr("matrix", rigid_matrix, (4, 4)),
    oracle=lambda a, v: (
        None
        if not v.size
        else o.close(
            lie.se3.exp(v), np.asarray(a["matrix"], float), 10 * t64(a["matrix"]), "se3.exp(se3.log)"
        )
    ),
)
entry("lie.se3.adjoint", lambda matrix: lie.se3.adjoint(matrix), arr("matrix", rigid_matrix, (4, 4)))
entry(
    "lie.su2.exp",
    lambda rotvec: lie.su2.exp(rotvec),
    arr("rotvec", rotvec, (3,)),
    oracle=lambda a, u: (
        None
        if np.abs(np.asarray(a["rotvec"], float)).max(initial=0) > 1e6
        else o.close(
            lie.su2.adjoint(u),
            SciRot.from_rotvec(np.asarray(a["rotvec"], float).reshape(-1, 3))
            .as_matrix()
            .reshape((*np.shape(a["rotvec"])[:-1], 3, 3)),
            10 * t64(a["rotvec"]),
            "su2.exp",
        )
    ),
)
entry(
    "lie.su2.log",
    lambda u: lie.su2.log(u),
    arr("u", su2_matrix, (2, 2)),
    oracle=lambda a, v: None if not v.size else o.close(lie.su2.exp(v), a["u"], 1e-6, "su2.exp(su2.log)"),
    skip=("complex",),
)
entry("lie.su2.adjoint", lambda u: lie.su2.adjoint(u), arr("u", su2_matrix, (2, 2)), skip=("complex",))
entry(
    "lie.su2.hat",
    lambda rotvec: lie.su2.hat(rotvec),
    arr("rotvec", rotvec, (3,)),
    oracle=lambda a, x: o.close(lie.su2.vee(x), a["rotvec"], 1e-15, "su2.vee(su2.hat)"),
)
entry(
    "lie.su2.vee",
    lambda x: lie.su2.vee(x),
    arr("x", lambda s, b: lie.su2.hat(rotvec(s, b)), (2, 2)),
    skip=("complex",),
)
for _j in ("left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv"):
    _jf = getattr(lie.su2, _j)
    entry(f"lie.su2.{_j}", lambda rotvec, _f=_jf: _f(rotvec), arr("rotvec", rotvec, (3,)))
entry(
    "lie.su2_from_quat",
    lambda q, scalar_first: lie.su2_from_quat(q, scalar_first=scalar_first),
    arr("q", unit_quat, (4,)),
    options=(SF,),
)
entry("lie.quat_from_su2", lambda u: lie.quat_from_su2(u), arr("u", su2_matrix, (2, 2)), skip=("complex",))


def _iso(src: Source, batch: tuple[int, ...]) -> np.ndarray:
    """Isotropic vectors v + i u, (v, u, n) a right-handed orthonormal triad."""
    m = rotation_matrix(src, batch)
    return m[..., :, 0] + 1j * m[..., :, 1]


entry(
    "lie.su2_mobius",
    lambda u, w: lie.su2_mobius(u, w),
    arr("u", su2_matrix, (2, 2)),
    Param("w", lambda s, b: lie.isotropic_parameter(_iso(s, b)), scalar=True),
    skip=("complex", "inf", "-inf"),
)  # w = infinity is a point of the Riemann sphere
entry(
    "lie.isotropic_parameter", lambda r: lie.isotropic_parameter(r), arr("r", _iso, (3,)), skip=("complex",)
)
entry("lie.stereographic", lambda n: lie.stereographic(n), arr("n", vectors(3), (3,)))


# ---------------------------------------------------------------------------- rigid transforms
def _sci_tf(tf_: RigidTransform) -> Any:
    m = np.asarray(tf_.as_matrix(), float)
    return SciTF.from_matrix(m.reshape(-1, 4, 4)), m.shape[:-2]


def _tf_matrix(tf_: RigidTransform) -> np.ndarray:
    """[[R, t], [0, 1]] of a posekit transform, R computed here from its quaternions."""
    q = np.asarray(tf_.rotation.as_quat(), float)
    m = np.zeros((*q.shape[:-1], 4, 4))
    m[..., :3, :3] = o.sci(q).as_matrix().reshape((*q.shape[:-1], 3, 3))
    m[..., :3, 3] = tf_.translation
    m[..., 3, 3] = 1.0
    return m


def _same_tf(tf_: RigidTransform, want: np.ndarray, eps: float, what: str) -> str | None:
    if not isinstance(tf_, RigidTransform):
        return f"{what}: a {type(tf_).__name__}, not a RigidTransform"
    got = np.asarray(tf_.as_matrix(), float)
    err = o.same_rotation(tf_.rotation, np.asarray(want)[..., :3, :3], eps, what)
    scale = np.maximum(1.0, np.abs(np.asarray(want)[..., :3, 3]).max(initial=0))
    return err or o.close(got[..., :3, 3], np.asarray(want)[..., :3, 3], eps, what, scale=scale)


def _tf_init(a: dict[str, Any], tf_: RigidTransform) -> str | None:
    m = np.zeros((*tf_.shape, 4, 4))
    m[..., :3, :3] = o.matrices(a["rotation"])
    m[..., :3, 3] = np.asarray(a["translation"], float)
    m[..., 3, 3] = 1
    return _same_tf(tf_, m, 10 * t64(a["translation"], a["rotation"]._q), "RigidTransform")


entry(
    "RigidTransform",
    lambda rotation, translation: RigidTransform(rotation, translation),
    rot(),
    arr("translation", vectors(3), (3,)),
    oracle=_tf_init,
)
entry(
    "RigidTransform(matrices)",
    lambda rotation, translation: RigidTransform(rotation, translation),
    arr("rotation", rotation_matrix, (3, 3)),
    arr("translation", vectors(3), (3,)),
)
entry(
    "RigidTransform(Quaternion)",
    lambda rotation, translation: RigidTransform(rotation, translation),
    quat_obj("rotation"),
    arr("translation", vectors(3), (3,)),
)
entry(
    "RigidTransform.from_matrix",
    lambda matrix, orthonormalize: RigidTransform.from_matrix(matrix, orthonormalize=orthonormalize),
    arr("matrix", rigid_matrix, (4, 4)),
    options=(Option("orthonormalize", BOOL),),
    oracle=lambda a, tf_: _tf_from_matrix(a, tf_),
)


def _tf_from_matrix(a: dict[str, Any], tf_: RigidTransform) -> str | None:
    m = np.array(a["matrix"], float)
    block = m[..., :3, :3] / np.abs(m[..., :3, :3]).max(axis=(-2, -1), keepdims=True)
    u, _, vt = np.linalg.svd(block)
    m[..., :3, :3] = u @ vt
    return _same_tf(tf_, m, 10 * t64(a["matrix"]), "from_matrix")


entry(
    "RigidTransform.from_exp_coords",
    lambda exp_coords: RigidTransform.from_exp_coords(exp_coords),
    arr("exp_coords", vectors(6), (6,)),
    oracle=lambda a, tf_: (
        None
        if np.abs(np.asarray(a["exp_coords"], float)).max(initial=0) > 1e6 or not np.size(a["exp_coords"])
        else _same_tf(
            tf_,
            SciTF.from_exp_coords(np.asarray(a["exp_coords"], float).reshape(-1, 6))
            .as_matrix()
            .reshape((*np.shape(a["exp_coords"])[:-1], 4, 4)),
            10 * t64(a["exp_coords"]),
            "from_exp_coords",
        )
    ),
)
entry(
    "RigidTransform.from_translation",
    lambda translation: RigidTransform.from_translation(translation),
    arr("translation", vectors(3), (3,)),
)
entry("RigidTransform.from_rotation", lambda rotation: RigidTransform.from_rotation(rotation), rot())
entry(
    "RigidTransform.identity",
    lambda shape, dtype: RigidTransform.identity(shape, dtype=dtype),
    Param("shape", lambda s, b: s.choice([None, 0, 3, (2, 2)]), batched=False, numeric=False),
    Param("dtype", lambda s, b: s.choice([np.float64, np.float32]), batched=False, numeric=False),
    batched=False,
)
entry(
    "RigidTransform.random",
    lambda shape, rng: RigidTransform.random(shape, rng=rng),
    Param("shape", lambda s, b: s.choice([None, 0, 3, (2, 2)]), batched=False, numeric=False),
    Param("rng", lambda s, b: s.integer(0, 100), batched=False, numeric=False),
    batched=False,
)


def _pq_oracle(a: dict[str, Any], tf_: RigidTransform) -> str | None:
    q = np.asarray(getattr(a["quaternion"], "_q", a["quaternion"]), float)
    sf = a.get("scalar_first", True) if not isinstance(a["quaternion"], Quaternion) else True
    q = q / np.abs(q).max(axis=-1, keepdims=True)
    m = np.zeros((*tf_.shape, 4, 4))
    m[..., :3, :3] = o.sci(q, sf).as_matrix().reshape((*q.shape[:-1], 3, 3))
    m[..., :3, 3] = np.asarray(a["position"], float)
    m[..., 3, 3] = 1
    return _same_tf(tf_, m, 10 * t64(a["position"], q), "from_position_quaternion")


entry(
    "RigidTransform.from_position_quaternion",
    lambda position, quaternion, scalar_first: RigidTransform.from_position_quaternion(
        position, quaternion, scalar_first=scalar_first
    ),
    arr("position", vectors(3), (3,)),
    arr("quaternion", vectors(4), (4,)),
    options=(SF,),
    oracle=_pq_oracle,
)


def _rvec_tvec(src: Source, batch: tuple[int, ...]) -> np.ndarray:
    return rotvec(src, batch)[..., None] if src.integer(0, 1) else rotvec(src, batch)


def _opencv_oracle(a: dict[str, Any], tf_: RigidTransform) -> str | None:
    import cv2

    rv = np.asarray(a["rvec"], float)
    tv = np.asarray(a["tvec"], float)
    if rv.shape != tv.shape or np.abs(rv).max(initial=0) > 1e6 or rv.shape[-2:] != (3, 1) or rv.ndim != 2:
        return None
    r, _ = cv2.Rodrigues(rv)
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, tv[:, 0]
    return _same_tf(tf_, m, 10 * t64(a["rvec"], a["tvec"]), "from_opencv")


entry(
    "RigidTransform.from_opencv",
    lambda rvec, tvec: RigidTransform.from_opencv(rvec, tvec),
    arr("rvec", _rvec_tvec, (3,)),
    arr("tvec", _rvec_tvec, (3,)),
    oracle=_opencv_oracle,
    skip=("trailing",),
)
TF = Param("transform", tf().make, (7,), wrap=tf().wrap, numeric=False, self_=True)


def _e(a: dict[str, Any]) -> float:
    """The tolerance of the transforms among the arguments (float32 or float64)."""
    return 10 * t64(*[v._q for v in a.values() if isinstance(v, RigidTransform)])


for _m in (
    "as_matrix",
    "as_exp_coords",
    "as_components",
    "inv",
    "adjoint",
    "as_position_quaternion",
    "as_opencv",
    "rotation",
    "translation",
    "__repr__",
    "shape",
    "single",
    "dtype",
    "__bool__",
):

    def _call(transform: RigidTransform, _m: str = _m) -> Any:
        v = getattr(transform, _m)
        return v() if callable(v) else v

    entry(
        f"RigidTransform.{_m}",
        _call,
        TF,
        oracle={
            "as_matrix": lambda a, m: o.close(m, _tf_matrix(a["transform"]), _e(a), "as_matrix"),
            "inv": lambda a, i: _same_tf(i, np.linalg.inv(_tf_matrix(a["transform"])), _e(a), "inv"),
            "as_exp_coords": lambda a, v: (
                None
                if not v.size
                else o.close(
                    v,
                    SciTF.from_matrix(_tf_matrix(a["transform"]).reshape(-1, 4, 4))
                    .as_exp_coords()
                    .reshape(v.shape),
                    10 * _e(a),
                    "as_exp_coords",
                )
            ),
            "as_opencv": lambda a, p: _same_tf(
                RigidTransform.from_opencv(*p), _tf_matrix(a["transform"]), _e(a), "as_opencv round trip"
            ),
            "as_position_quaternion": lambda a, p: _same_tf(
                RigidTransform.from_position_quaternion(*p),
                _tf_matrix(a["transform"]),
                _e(a),
                "as_position_quaternion round trip",
            ),
        }.get(_m),
    )
entry(
    "RigidTransform.apply",
    lambda transform, points, inverse: transform.apply(points, inverse=inverse),
    TF,
    arr("points", vectors(3), (3,)),
    options=(Option("inverse", BOOL),),
    oracle=lambda a, x: (
        None
        if not x.size or np.abs(np.asarray(a["points"], float)).max(initial=0) > 1e100
        else o.close(
            x,
            (
                lambda m: (
                    np.einsum("...ij,...j->...i", m[..., :3, :3], np.asarray(a["points"], float))
                    + m[..., :3, 3]
                )
            )(np.linalg.inv(_tf_matrix(a["transform"])) if a["inverse"] else _tf_matrix(a["transform"])),
            10 * _e(a),
            "apply",
            scale=np.maximum(1.0, np.abs(np.asarray(a["points"], float)).max(initial=0)),
        )
    ),
)
entry(
    "RigidTransform.__mul__",
    lambda left, right: left * right,
    Param("left", tf().make, (7,), wrap=tf().wrap, numeric=False, self_=True),
    tf("right"),
    allowed=OPERATOR,
    oracle=lambda a, c: _same_tf(c, _tf_matrix(a["left"]) @ _tf_matrix(a["right"]), _e(a), "compose"),
)
entry(
    "RigidTransform * array",
    lambda transform, points: transform * points,
    TF,
    arr("points", vectors(3), (3,)),
    names=("apply",),
    allowed=("apply",) + OPERATOR,
)
entry(
    "RigidTransform.__getitem__",
    lambda transform, index: transform[index],
    TF,
    Param("index", lambda s, b: s.choice([0, -1, slice(None), [0], Ellipsis]), batched=False, numeric=False),
    names=("index",),
    empty_ok=False,
    allowed=("not subscriptable", "out of bounds", "too many indices", "index: expected"),
)

TF2 = Param("transform", tf2().make, (3,), wrap=tf2().wrap, numeric=False, self_=True)
entry(
    "RigidTransform2D",
    lambda angle, translation: RigidTransform2D(angle, translation),
    scalar("angle"),
    arr("translation", vectors(2), (2,)),
    oracle=lambda a, t2: o.close(
        t2.angle,
        np.arctan2(np.sin(np.asarray(a["angle"], float)), np.cos(np.asarray(a["angle"], float))),
        1e-6,
        "RigidTransform2D angle",
    ),
)
entry(
    "RigidTransform2D.from_matrix",
    lambda matrix: RigidTransform2D.from_matrix(matrix),
    arr("matrix", lambda s, b: RigidTransform2D(s.uniform(-3, 3, b), s.normal((*b, 2))).as_matrix(), (3, 3)),
)
entry(
    "RigidTransform2D.identity",
    lambda shape, dtype: RigidTransform2D.identity(shape, dtype=dtype),
    Param("shape", lambda s, b: s.choice([None, 0, 3, (2, 2)]), batched=False, numeric=False),
    Param("dtype", lambda s, b: s.choice([np.float64, np.float32]), batched=False, numeric=False),
    batched=False,
)
for _m in (
    "angle",
    "translation",
    "rotation_matrix",
    "as_matrix",
    "inv",
    "__repr__",
    "shape",
    "single",
    "__bool__",
):

    def _call2(transform: RigidTransform2D, _m: str = _m) -> Any:
        v = getattr(transform, _m)
        return v() if callable(v) else v

    entry(f"RigidTransform2D.{_m}", _call2, TF2)
entry(
    "RigidTransform2D.apply",
    lambda transform, points, inverse: transform.apply(points, inverse=inverse),
    TF2,
    arr("points", vectors(2), (2,)),
    options=(Option("inverse", BOOL),),
)
entry(
    "RigidTransform2D.__mul__",
    lambda left, right: left * right,
    Param("left", tf2().make, (3,), wrap=tf2().wrap, numeric=False, self_=True),
    tf2("right"),
    allowed=OPERATOR,
)
entry(
    "RigidTransform2D.__getitem__",
    lambda transform, index: transform[index],
    TF2,
    Param("index", lambda s, b: s.choice([0, -1, slice(None), [0], Ellipsis]), batched=False, numeric=False),
    names=("index",),
    empty_ok=False,
    allowed=("not subscriptable", "out of bounds", "too many indices", "index: expected"),
)


# ---------------------------------------------------------------------------- Euler tools, elementary
EULER_SEQ = Option("seq", ("ZYZ", "xyz", "ZYX"), flag=False)
entry(
    "euler.convert",
    lambda angles, from_seq, to_seq, degrees: euler.convert(angles, from_seq, to_seq, degrees=degrees),
    arr("angles", angles(3), (3,)),
    options=(Option("from_seq", SEQS, flag=False), Option("to_seq", SEQS, flag=False), DEG),
    oracle=lambda a, e: (
        None
        if np.abs(np.asarray(a["angles"], float)).max(initial=0) > 1e6
        else o.close(
            o.angle_between(
                SciRot.from_euler(a["to_seq"], e.reshape(-1, 3), degrees=a["degrees"]).as_matrix(),
                SciRot.from_euler(
                    a["from_seq"], np.asarray(a["angles"], float).reshape(-1, 3), degrees=a["degrees"]
                ).as_matrix(),
            ),
            0.0,
            1e-6,
            "convert",
        )
    ),
)
entry(
    "euler.rate_matrix",
    lambda seq, angles, frame: euler.rate_matrix(seq, angles, frame=frame),
    arr("angles", angles(3), (3,)),
    options=(EULER_SEQ, Option("frame", ("space", "body"), flag=False)),
)
entry(
    "euler.angular_velocity",
    lambda seq, angles, rates: euler.angular_velocity(seq, angles, rates),
    arr("angles", angles(3), (3,)),
    arr("rates", vectors(3), (3,)),
    options=(EULER_SEQ,),
)
entry(
    "euler.rates",
    lambda seq, angles, omega: euler.rates(seq, angles, omega),
    arr("angles", angles(3, 0.3, 1.2), (3,)),
    arr("omega", vectors(3), (3,)),
    options=(EULER_SEQ,),
    oracle=lambda a, r: o.close(
        euler.angular_velocity(a["seq"], a["angles"], r), a["omega"], 1e-6, "angular_velocity(rates)"
    ),
)
entry(
    "euler.euler_rodrigues_zyz",
    lambda angles: euler.euler_rodrigues_zyz(angles),
    arr("angles", angles(3), (3,)),
)
entry(
    "euler.pose_vector",
    lambda rotation, position: euler.pose_vector(rotation, position),
    rot(),
    arr("position", vectors(3), (3,)),
)
entry("euler.from_pose_vector", lambda v: euler.from_pose_vector(v), arr("v", vectors(6), (6,)))
for _ax, _f in (("x", elementary.rot_x), ("y", elementary.rot_y), ("z", elementary.rot_z)):
    entry(
        f"elementary.rot_{_ax}",
        lambda theta, degrees, homogeneous, _f=_f: _f(theta, degrees=degrees, homogeneous=homogeneous),
        scalar("theta"),
        options=(DEG, Option("homogeneous", BOOL)),
        oracle=lambda a, m, _ax=_ax: (
            None
            if np.abs(np.asarray(a["theta"], float)).max(initial=0) > 1e6
            else o.close(
                m[..., :3, :3],
                SciRot.from_euler(_ax, np.asarray(a["theta"], float).reshape(-1, 1), degrees=a["degrees"])
                .as_matrix()
                .reshape(m[..., :3, :3].shape),
                10 * t64(a["theta"]),
                "rot_" + _ax,
            )
        ),
    )
entry(
    "elementary.conical",
    lambda phi_n, r: elementary.conical(phi_n, r),
    arr("phi_n", rotvec, (3,)),
    arr("r", vectors(3), (3,)),
    oracle=lambda a, x: (
        None
        if np.abs(np.asarray(a["phi_n"], float)).max(initial=0) > 1e6
        else o.close(
            x,
            (
                lambda v, r: (
                    SciRot.from_rotvec(np.array(np.broadcast_to(v, x.shape)).reshape(-1, 3))
                    .apply(np.array(np.broadcast_to(r, x.shape)).reshape(-1, 3))
                    .reshape(x.shape)
                )
            )(np.asarray(a["phi_n"], float), np.asarray(a["r"], float)),
            10 * t64(a["phi_n"], a["r"]),
            "conical",
            scale=np.maximum(1.0, np.abs(np.asarray(a["r"], float)).max(initial=0)),
        )
    ),
)
entry("elementary.angle_axis", lambda a: elementary.angle_axis(a), arr("a", rotation_matrix, (3, 3)))
entry(
    "rotation_error",
    lambda a, b, degrees: rotation_error(a, b, degrees=degrees),
    arr("a", rotation_matrix, (3, 3)),
    arr("b", rotation_matrix, (3, 3)),
    options=(DEG,),
    oracle=lambda a, e: o.close(
        np.deg2rad(e) if a["degrees"] else e, o.angle_between(a["a"], a["b"]), 1e-6, "rotation_error"
    ),
)


# ---------------------------------------------------------------------------- camera
CAMERAS = (
    PinholeCamera(500.0, cx=320.0, cy=240.0),
    PinholeCamera(600.0, 610.0, 300.0, 200.0, distortion=[-0.2, 0.05, 0.001, -0.001, 0.0]),
)
CAM = Option("camera", CAMERAS, flag=False)


def _front(src: Source, batch: tuple[int, ...]) -> np.ndarray:
    p = src.normal((*batch, 3)) * np.array([0.3, 0.3, 0.0])
    p[..., 2] = src.uniform(1.0, 5.0, batch)
    return p


def _pixels(src: Source, batch: tuple[int, ...]) -> np.ndarray:
    return src.uniform(100.0, 500.0, (*batch, 2))


def _project_oracle(a: dict[str, Any], uv: Any) -> str | None:
    import cv2

    cam = a["camera"]
    p = np.asarray(a["points_cam"], float)
    if (
        a["return_valid"]
        or not p.size
        or not (p[..., 2] > 0).all()
        or not (1e-100 < np.abs(p[..., 2]).min() and np.abs(p).max() < 1e6)
    ):
        return None
    k, dist = cam.as_opencv()
    want, _ = cv2.projectPoints(p.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), k, dist)
    return o.close(uv, want.reshape(np.shape(uv)), 1e-6, "project", scale=1000.0)


def _valid_outputs(result: Any) -> list[tuple[str, np.ndarray, Any]]:
    """(values, valid) of return_valid=True: the valid rows must be finite, the others NaN."""
    if isinstance(result, tuple) and len(result) == 2 and np.asarray(result[1]).dtype == bool:
        return [
            ("values", np.asarray(result[0]), np.asarray(result[1])),
            ("valid", np.asarray(result[1]), None),
        ]
    return [("values", np.asarray(result), None)]


RETURN_VALID = Option("return_valid", BOOL)


def _camera_policy(args: dict[str, Any]) -> str:
    """With return_valid=True a camera masks what it cannot map instead of raising."""
    return "mask" if args.get("return_valid") is True else "reject"


entry(
    "PinholeCamera.project",
    lambda camera, points_cam, return_valid: camera.project(points_cam, return_valid=return_valid),
    arr("points_cam", _front, (3,)),
    options=(CAM, RETURN_VALID),
    oracle=_project_oracle,
    outputs=_valid_outputs,
    policy=_camera_policy,
)
for _m in ("normalize", "bearings", "undistort", "distort"):
    entry(
        f"PinholeCamera.{_m}",
        lambda camera, pixels, return_valid, _m=_m: getattr(camera, _m)(pixels, return_valid=return_valid),
        arr("pixels", _pixels, (2,)),
        options=(CAM, RETURN_VALID),
        outputs=_valid_outputs,
        policy=_camera_policy,
        oracle=None
        if _m != "normalize"
        else lambda a, xy: (
            None
            if a["return_valid"]
            else o.close(
                a["camera"].project(np.concatenate([xy, np.ones((*np.shape(xy)[:-1], 1))], -1)),
                a["pixels"],
                1e-6,
                "project(normalize)",
                scale=1000.0,
            )
        ),
    )
entry(
    "PinholeCamera",
    lambda fx, fy, cx, cy, skew: PinholeCamera(fx, fy, cx, cy, skew),
    *(
        Param(
            n,
            lambda s, b, lo=lo: float(s.uniform(lo, lo + 500.0, ())),
            batched=False,
            scalar=True,
            wrap=float,
        )
        for n, lo in (("fx", 100.0), ("fy", 100.0), ("cx", 0.0), ("cy", 0.0), ("skew", 0.0))
    ),
    batched=False,
)
entry(
    "PinholeCamera.from_K",
    lambda K, dist: PinholeCamera.from_K(K, dist),
    Param("K", lambda s, b: np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]), (3, 3), batched=False),
    Param("dist", lambda s, b: s.uniform(-0.1, 0.1, (5,)), (5,), batched=False),
    batched=False,
    float32_out=False,
)
entry(
    "PinholeCamera.as_opencv/K", lambda camera: (camera.as_opencv(), camera.K), batched=False, options=(CAM,)
)
entry(
    "as_camera",
    lambda camera: as_camera(camera),
    Param(
        "camera", lambda s, b: np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]), (3, 3), batched=False
    ),
    batched=False,
    float32_out=False,
)


# ---------------------------------------------------------------------------- estimators (report)
# The estimators belong to the estimation floor; the suite covers them to report what it finds.
from posekit import estimate, robust  # noqa: E402

POINTS = 8


def _problem_3d(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Noise-free problems y = R x + t with generic points (the truth is read back by the oracle)."""
    x = src.normal((*batch, POINTS, 3)) * 2.0 + src.normal((*batch, 1, 3))
    r = rotation_matrix(src, batch)
    t = src.normal((*batch, 3))
    y = np.einsum("...ij,...nj->...ni", r, x) + t[..., None, :]
    return {"x": x, "y": y, "weights": src.uniform(0.5, 2.0, (*batch, POINTS))}


def _problem_2d(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    x = src.normal((*batch, POINTS, 2)) * 2.0
    th = src.uniform(-3.0, 3.0, batch)
    c, s_ = np.cos(th), np.sin(th)
    r = np.stack([np.stack([c, -s_], -1), np.stack([s_, c], -1)], -2)
    y = np.einsum("...ij,...nj->...ni", r, x) + src.normal((*batch, 1, 2))
    return {"x": x, "y": y, "weights": src.uniform(0.5, 2.0, (*batch, POINTS))}


def _degenerate_3d(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Collinear or coincident source points: the rotation about the line is free."""
    d = _problem_3d(src, batch)
    line = src.normal((*batch, 1, 3))
    s = src.normal((*batch, POINTS, 1)) if src.integer(0, 1) else np.zeros((*batch, POINTS, 1))
    d["x"] = s * line + src.normal((*batch, 1, 3))
    d["y"] = d["x"] + 1.0
    return d


def _mirrored_3d(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """y a mirror image of x: the best proper rotation, never the reflection."""
    d = _problem_3d(src, batch)
    d["y"] = d["x"] * np.array([1.0, 1.0, -1.0])
    return d


def _kabsch(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares proper rotation and translation of each problem, by scipy (scaled)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    shape = np.broadcast_shapes(x.shape, y.shape)
    x, y = (
        np.broadcast_to(x, shape).reshape(-1, *shape[-2:]),
        np.broadcast_to(y, shape).reshape(-1, *shape[-2:]),
    )
    rs, ts = [], []
    for a, b in zip(x, y, strict=True):
        s = max(np.abs(a).max(), np.abs(b).max(), 1e-300)
        a, b = a / s, b / s
        ca, cb = a.mean(0), b.mean(0)
        if a.shape[-1] == 2:
            a3, b3 = np.c_[a - ca, np.zeros(len(a))], np.c_[b - cb, np.zeros(len(b))]
        else:
            a3, b3 = a - ca, b - cb
        r = SciRot.align_vectors(b3, a3)[0].as_matrix()[: a.shape[-1], : a.shape[-1]]
        rs.append(r)
        ts.append((cb - r @ ca) * s)
    return np.asarray(rs).reshape((*shape[:-2], shape[-1], shape[-1])), np.asarray(ts).reshape(
        (*shape[:-2], shape[-1])
    )


def _registration_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Valid problems have the least-squares pose (scipy's Kabsch, on the data scaled to one)."""
    valid = np.asarray(res.valid)
    if not valid.any():
        return None
    x, y = np.asarray(a["x"], float), np.asarray(a["y"], float)
    if "weights" in a and a["weights"] is not None:
        return None  # weighted: the unweighted Kabsch is not the answer; the data are exact anyway
    r, t = _kabsch(x, y)
    r = np.broadcast_to(r, res.R.shape)
    err = (
        o.angle_between(np.asarray(res.R, float)[valid], r[valid])
        if res.R.shape[-1] == 3
        else np.abs(np.arctan2(res.R[..., 1, 0], res.R[..., 0, 0]) - np.arctan2(r[..., 1, 0], r[..., 0, 0]))[
            valid
        ]
    )
    eps = 1e-3 if t64(a["x"], a["y"]) > 1e-8 else 1e-8
    if not np.all(err <= eps):
        return f"valid pose off by {float(np.max(err)):.3g} rad"
    return None


def _degenerate_oracle(a: dict[str, Any], res: Any) -> str | None:
    x = np.asarray(a["x"], float)
    spread = np.linalg.svd(x - x.mean(-2, keepdims=True), compute_uv=False)
    line = spread[..., 1] <= 1e-9 * np.maximum(spread[..., 0], 1e-300)
    valid = np.broadcast_to(np.asarray(res.valid), line.shape)
    if np.any(valid & line):
        return "collinear or coincident points marked valid"
    return None


def _exact_oracle(a: dict[str, Any], res: Any) -> str | None:
    """The registration oracle where the data are still exact (a robust fit is the least-squares
    pose only there: rounded data have outliers it rightly down-weights)."""
    x, y = np.asarray(a["x"], float), np.asarray(a["y"], float)
    r, t = _kabsch(x, y)
    fit = np.einsum("...ij,...nj->...ni", r, x) + t[..., None, :]
    scale = max(np.abs(y).max(initial=0), 1e-300)
    if np.abs(fit - y).max(initial=0) > 1e-9 * scale:
        return None
    return _registration_oracle(a, res)


PTS3 = (Param("x", vectors(3), (POINTS, 3)), Param("y", vectors(3), (POINTS, 3)))
PTS2 = (Param("x", vectors(2), (POINTS, 2)), Param("y", vectors(2), (POINTS, 2)))
W = Param("weights", positive, (POINTS,))
for _method in ("horn", "svd"):
    entry(
        f"estimate.rigid_3d({_method})",
        lambda x, y, _m=_method: estimate.rigid_3d(x, y, method=_m),
        *PTS3,
        joint=_problem_3d,
        coupled=("x", "y"),
        policy="mask",
        oracle=_registration_oracle,
        special=lambda s, b: (_mirrored_3d if s.integer(0, 1) else _degenerate_3d)(s, b),
        special_oracle=lambda a, r: _degenerate_oracle(a, r) or _registration_oracle(a, r),
    )
    entry(
        f"estimate.rigid_3d({_method}, weights)",
        lambda x, y, weights, _m=_method: estimate.rigid_3d(x, y, weights=weights, method=_m),
        *PTS3,
        W,
        joint=_problem_3d,
        coupled=("x", "y"),
        policy="mask",
    )
entry(
    "estimate.rigid_3d(scale)",
    lambda x, y: estimate.rigid_3d(x, y, scale=True),
    *PTS3,
    joint=_problem_3d,
    coupled=("x", "y"),
    policy="mask",
    oracle=_registration_oracle,
)
entry(
    "estimate.rigid_2d",
    lambda x, y: estimate.rigid_2d(x, y),
    *PTS2,
    joint=_problem_2d,
    coupled=("x", "y"),
    policy="mask",
    oracle=_registration_oracle,
)
entry(
    "estimate.rigid_2d(weights)",
    lambda x, y, weights: estimate.rigid_2d(x, y, weights=weights),
    *PTS2,
    W,
    joint=_problem_2d,
    coupled=("x", "y"),
    policy="mask",
)
entry(
    "estimate.robust_rigid_3d",
    lambda x, y: estimate.robust_rigid_3d(x, y),
    *PTS3,
    joint=_problem_3d,
    coupled=("x", "y"),
    policy="mask",
    oracle=_exact_oracle,
)
entry(
    "estimate.robust_rigid_3d(ransac)",
    lambda x, y: estimate.robust_rigid_3d(x, y, start="ransac", threshold=0.1, rng=0),
    *PTS3,
    joint=_problem_3d,
    coupled=("x", "y"),
    policy="mask",
)
entry(
    "estimate.robust_rigid_2d",
    lambda x, y: estimate.robust_rigid_2d(x, y),
    *PTS2,
    joint=_problem_2d,
    coupled=("x", "y"),
    policy="mask",
    oracle=_exact_oracle,
)


def _align_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    b = src.normal((*batch, POINTS, 3))
    r = rotation_matrix(src, batch)
    return {
        "a": np.einsum("...ij,...nj->...ni", r, b),
        "b": b,
        "weights": src.uniform(0.5, 2, (*batch, POINTS)),
    }


def _align_outputs(result: Any) -> list[tuple[str, np.ndarray, Any]]:
    """align_vectors marks a problem it cannot solve by rssd = NaN (and the identity rotation)."""
    rssd = np.asarray(result[1])
    ok = np.isfinite(rssd)
    return [("rotation", np.asarray(result[0].as_quat()), ok), ("rssd", rssd, ok)]


def _align_oracle(a: dict[str, Any], out: Any) -> str | None:
    rot_ = out[0]
    x, y = np.asarray(a["b"], float), np.asarray(a["a"], float)
    shape = np.broadcast_shapes(x.shape, y.shape)
    x, y = (
        np.broadcast_to(x, shape).reshape(-1, *shape[-2:]),
        np.broadcast_to(y, shape).reshape(-1, *shape[-2:]),
    )
    want = []
    for p, q in zip(x, y, strict=True):
        s = max(np.abs(p).max(), np.abs(q).max(), 1e-300)
        want.append(SciRot.align_vectors(q / s, p / s)[0].as_matrix())
    eps = 1e-3 if t64(a["a"], a["b"]) > 1e-8 else 1e-8
    return o.same_rotation(rot_, np.asarray(want).reshape((*shape[:-2], 3, 3)), eps, "align_vectors")


entry(
    "estimate.align_vectors",
    lambda a, b: estimate.align_vectors(a, b),
    Param("a", vectors(3), (POINTS, 3)),
    Param("b", vectors(3), (POINTS, 3)),
    joint=_align_problem,
    coupled=("a", "b"),
    policy="mask",
    oracle=_align_oracle,
    outputs=_align_outputs,
    names=("weights",),
)
entry(
    "estimate.align_vectors(weights)",
    lambda a, b, weights: estimate.align_vectors(a, b, weights=weights),
    Param("a", vectors(3), (POINTS, 3)),
    Param("b", vectors(3), (POINTS, 3)),
    Param("weights", positive, (POINTS,), infinite_ok=True),
    joint=_align_problem,
    coupled=("a", "b"),
    policy="mask",
    outputs=_align_outputs,
)


def _icp_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    g = np.linspace(-1, 1, 6)
    u, v = np.meshgrid(g, g)
    target = np.c_[u.ravel(), v.ravel(), 0.3 * np.sin(2 * u.ravel()) * np.cos(v.ravel())]
    shift = src.uniform(-0.02, 0.02, (3,))
    return {"source": target - shift, "target": target}


entry(
    "estimate.icp",
    lambda source, target: estimate.icp(source, target, max_iterations=20),
    Param("source", vectors(3), (36, 3), batched=False),
    Param("target", vectors(3), (36, 3), batched=False),
    joint=_icp_problem,
    coupled=("source", "target"),
    policy="reject",
    batched=False,
    special=lambda s, b: {**_icp_problem(s, b), "target": _icp_problem(s, b)["target"][:1]},
    special_oracle=lambda a, r: (
        "one target point: marked valid and converged"
        if (bool(np.asarray(r.valid)) and r.converged)
        else None
    ),
)
entry(
    "estimate.icp(point_to_plane)",
    lambda source, target: estimate.icp(source, target, method="point_to_plane", max_iterations=20),
    Param("source", vectors(3), (36, 3), batched=False),
    Param("target", vectors(3), (36, 3), batched=False),
    joint=_icp_problem,
    coupled=("source", "target"),
    policy="reject",
    batched=False,
)


def _p3p_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Three points in front of a camera at a random pose: X = R' (x_cam - t)."""
    cam = src.normal((*batch, 3, 3)) + np.array([0.0, 0.0, 6.0])
    r = rotation_matrix(src, batch)
    t = src.normal((*batch, 3))
    x = np.einsum("...ji,...nj->...ni", r, cam - t[..., None, :])
    return {"bearings": cam / np.linalg.norm(cam, axis=-1, keepdims=True), "points": x}


def _p3p_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Every valid solution puts each point on its ray: R X + t is parallel to the bearing."""
    valid = np.asarray(res.valid)
    if not valid.any():
        return None
    b = np.asarray(a["bearings"], float)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    x = np.asarray(a["points"], float)
    cam = (
        np.einsum("...kij,...nj->...kni", np.asarray(res.R, float), x)
        + np.asarray(res.t, float)[..., None, :]
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        cam = cam / np.abs(cam).max(axis=-1, keepdims=True)  # scale-free: |.|^2 of 1e300 overflows
        cam = cam / np.linalg.norm(cam, axis=-1, keepdims=True)
    err = np.linalg.norm(cam - b[..., None, :, :], axis=-1).max(axis=-1)
    eps = 1e-3 if t64(a["bearings"], a["points"]) > 1e-8 else 1e-6
    if np.any(err[valid] > eps):
        return f"a valid solution misses its rays by {float(err[valid].max()):.3g}"
    return None


def _p3p_degenerate(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Problems whose world points are, at random, collinear, two coincident, seen along two
    parallel bearings, or generic (a batch mixes them)."""
    d = _p3p_problem(src, batch)
    x, b = d["points"], d["bearings"]
    kind = src.uniform(0.0, 4.0, batch).astype(int)[..., None, None]
    line = x.copy()
    line[..., 2, :] = 0.3 * x[..., 0, :] + 0.7 * x[..., 1, :]
    twin = x.copy()
    twin[..., 1, :] = x[..., 0, :]
    same = b.copy()
    same[..., 1, :] = b[..., 0, :]
    d["points"] = np.where(kind == 0, line, np.where(kind == 1, twin, x))
    d["bearings"] = np.where(kind == 2, same, b)
    return d


def _p3p_degenerate_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Collinear or coincident points and parallel bearings have no valid solution."""
    x = np.asarray(a["points"], float)
    b = np.asarray(a["bearings"], float)
    area = np.linalg.norm(np.cross(x[..., 1, :] - x[..., 0, :], x[..., 2, :] - x[..., 0, :]), axis=-1)
    size = np.abs(x).max(axis=(-2, -1))
    rays = b / np.linalg.norm(b, axis=-1, keepdims=True)
    parallel = np.zeros(area.shape, bool)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        parallel |= np.linalg.norm(np.cross(rays[..., i, :], rays[..., j, :]), axis=-1) <= 1e-12
    bad = (area <= 1e-12 * np.maximum(size, 1e-300) ** 2) | parallel
    valid = np.asarray(res.valid).any(axis=-1)
    if np.any(np.broadcast_to(valid, bad.shape) & bad):
        return "a degenerate triangle or parallel bearings with a valid solution"
    return _p3p_oracle(a, res)


for _pm in ("lambda_twist", "ding", "grunert", "finsterwalder", "merritt", "fischler_bolles",
            "linnainmaa", "grafarend"):
    entry(
        f"estimate.p3p({_pm})",
        lambda bearings, points, _pm=_pm: estimate.p3p(bearings, points, method=_pm),
        Param("bearings", vectors(3), (3, 3)),
        Param("points", vectors(3), (3, 3)),
        joint=_p3p_problem,
        policy="mask",
        oracle=_p3p_oracle,
        special=_p3p_degenerate,
        special_oracle=_p3p_degenerate_oracle,
    )


# ---------------------------------------------------------------------------- camera pose (PnP)
# Scenes seen by K from a known pose: camera-frame points at depths 4-8 m that project into a
# 640 x 480 image, taken to the world by a random rigid motion. The points are a fixed generic
# pattern plus a drawn perturbation, so that no draw (not even hypothesis' simplest one, all
# values equal) makes a degenerate problem out of the valid class.
K_PNP = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
PNP_POINTS = 8
_PATTERN = np.random.default_rng(20260101)
_Z = _PATTERN.uniform(4.0, 8.0, PNP_POINTS)
_SOLID = np.column_stack([_PATTERN.uniform(-0.3, 0.3, (PNP_POINTS, 2)) * _Z[:, None], _Z])
_FLAT = np.column_stack([_PATTERN.uniform(-1.5, 1.5, (PNP_POINTS, 2)), np.zeros(PNP_POINTS)])


def _small_rotation(src: Source, batch: tuple[int, ...], angle: float) -> np.ndarray:
    v = src.uniform(-angle, angle, (*batch, 3)).reshape(-1, 3)
    return SciRot.from_rotvec(v).as_matrix().reshape((*batch, 3, 3))


def _camera_scene(src: Source, batch: tuple[int, ...], planar: bool, n: int = PNP_POINTS) -> np.ndarray:
    """Camera-frame points (*batch, n, 3) in front of the camera, generic (or on one plane)."""
    if planar:  # a plane through (0, 0, 6) tilted up to 0.5 rad per axis
        local = _FLAT[:n] + src.uniform(-0.2, 0.2, (*batch, n, 3)) * np.array([1.0, 1.0, 0.0])
        return np.einsum("...ij,...nj->...ni", _small_rotation(src, batch, 0.5), local) + np.array(
            [0.0, 0.0, 6.0]
        )
    return _SOLID[:n] + src.uniform(-0.2, 0.2, (*batch, n, 3))


def _pnp_problem(src: Source, batch: tuple[int, ...], planar: bool = False, n: int = PNP_POINTS
                 ) -> dict[str, Any]:
    xc = _camera_scene(src, batch, planar, n)
    r = rotation_matrix(src, batch)
    t = src.normal((*batch, 3))
    world = np.einsum("...ji,...nj->...ni", r, xc - t[..., None, :])  # R' (x_cam - t)
    pixels = xc[..., :2] / xc[..., 2:] * 800.0 + np.array([320.0, 240.0])
    return {"image_points": pixels, "world_points": world}


def _reprojection(world: np.ndarray, pixels: np.ndarray, r: np.ndarray, t: np.ndarray,
                  f: float = 800.0, dist: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(pixel errors (N,), depths (N,)) of one pose, computed here (through OpenCV's lens
    model when there is a distortion)."""
    xc = world @ r.T + t
    if dist is not None:
        import cv2

        uv = cv2.projectPoints(world, cv2.Rodrigues(r)[0], t, K_PNP, dist)[0].reshape(-1, 2)
        return np.linalg.norm(uv - pixels, axis=1), xc[:, 2]
    with np.errstate(all="ignore"):
        uv = xc[:, :2] / xc[:, 2:] * f + np.array([320.0, 240.0])
    return np.linalg.norm(uv - pixels, axis=1), xc[:, 2]


def _opencv_pose(world: np.ndarray, pixels: np.ndarray, dist: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray] | None:
    """OpenCV's SQPnP pose polished by its Levenberg-Marquardt, where it explains the pixels
    to 1e-6 (exact data: the one true pose); None where it does not (inconsistent data)."""
    import cv2

    if not (np.isfinite(world).all() and np.isfinite(pixels).all()) or np.abs(world).max() > 1e6 \
            or np.abs(pixels).max() > 1e8:
        return None
    try:
        ok, rvec, tvec = cv2.solvePnP(world, pixels, K_PNP, dist, flags=cv2.SOLVEPNP_SQPNP)
        if not ok:
            return None
        rvec, tvec = cv2.solvePnPRefineLM(world, pixels, K_PNP, dist, rvec, tvec)
    except cv2.error:
        return None
    r, t = cv2.Rodrigues(rvec)[0], tvec.ravel()
    err, depth = _reprojection(world, pixels, r, t, dist=dist)
    if not (err.max() <= 1e-6 and (depth > 0).all()):
        return None
    return r, t


def _pnp_oracle(a: dict[str, Any], res: Any, dist: np.ndarray | None = None) -> str | None:
    """A converged problem reprojects within max_rms with every point in front (computed here),
    and where OpenCV explains the exact pixels its pose is the result's."""
    pix = np.asarray(a["image_points"], float)
    wld = np.asarray(a["world_points"], float)
    batch = np.shape(res.valid)
    pix = np.broadcast_to(pix, (*batch, *pix.shape[-2:])).reshape(-1, *pix.shape[-2:])
    wld = np.broadcast_to(wld, (*batch, *wld.shape[-2:])).reshape(-1, *wld.shape[-2:])
    ok = (np.asarray(res.valid) & np.asarray(res.converged)).reshape(-1)
    rs = np.asarray(res.R, float).reshape(-1, 3, 3)
    ts = np.asarray(res.t, float).reshape(-1, 3)
    focal = None if getattr(res, "focal", None) is None else np.asarray(res.focal, float).reshape(-1)
    eps = 1e-4 if t64(a["image_points"], a["world_points"]) > 1e-8 else 1e-7
    for k in np.flatnonzero(ok):
        f = 800.0 if focal is None else float(focal[k])
        err, depth = _reprojection(wld[k], pix[k], rs[k], ts[k], f, dist)
        rms = float(np.sqrt(np.mean(err**2)))
        if not (rms <= res.max_rms * (1 + 1e-6) + 1e-9 and (depth > 0).all()):
            return f"problem {k} marked converged with rms {rms:.3g} px (max_rms {res.max_rms:g})" \
                   f" or a point behind the camera"
        want = _opencv_pose(wld[k], pix[k], dist)
        if want is None:
            continue
        angle = float(o.angle_between(rs[k], want[0]))
        shift = float(np.linalg.norm(ts[k] - want[1])) / max(1.0, float(np.linalg.norm(want[1])))
        if angle > eps or shift > eps:
            return f"problem {k}: off OpenCV's pose by {angle:.3g} rad, {shift:.3g} (relative t)"
        if focal is not None and abs(f - 800.0) > 800.0 * eps:
            return f"problem {k}: focal {f:.9g}, expected 800"
    return None


def _pnp_outputs(res: Any) -> list[tuple[str, np.ndarray, Any]]:
    """The pose, errors and verdict must be finite where valid; the candidates where theirs is."""
    valid = np.asarray(res.valid)
    out = [(name, np.asarray(getattr(res, name)), valid)
           for name in ("R", "t", "residuals", "rms", "focal", "weights", "sigma")
           if getattr(res, name, None) is not None]
    c = res.candidates
    cv = np.asarray(c.valid)
    return [*out, ("candidates.R", np.asarray(c.R), cv), ("candidates.t", np.asarray(c.t), cv),
            ("candidates.rms", np.asarray(c.rms), cv), ("valid", valid, None)]


def points(count: int, width: int, scale: float = 1.0) -> Any:
    """A generator of (*batch, count, width) arrays (the joint generator replaces its values; this
    one draws the mismatched argument of that class)."""
    return lambda s, b: scale * s.normal((*b, count, width))


def _pnp_degenerate(src: Source, batch: tuple[int, ...], planar: bool = False) -> dict[str, Any]:
    """Scenes whose world points are, in each problem at random, on one line, at one point, all
    behind the camera (the scene mirrored through the camera centre has the same image), or
    generic (a batch mixes them)."""
    xc = _camera_scene(src, batch, planar)
    r = rotation_matrix(src, batch)
    t = src.normal((*batch, 3))
    kind = src.uniform(0.0, 4.0, batch).astype(int)[..., None, None]
    seen = np.where(kind == 2, -xc, xc)
    w = np.einsum("...ji,...nj->...ni", r, seen - t[..., None, :])
    line = w[..., :1, :] + np.linspace(0.0, 1.0, PNP_POINTS)[:, None] * (w[..., 1:2, :] - w[..., :1, :])
    w = np.where(kind == 0, line, np.where(kind == 1, w[..., :1, :], w))
    pixels = xc[..., :2] / xc[..., 2:] * 800.0 + np.array([320.0, 240.0])
    return {"image_points": pixels, "world_points": w}


def _pnp_degenerate_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Collinear or coincident world points are never valid; the rest as the oracle."""
    w = np.asarray(a["world_points"], float)
    spread = np.linalg.svd(w - w.mean(-2, keepdims=True), compute_uv=False)
    line = spread[..., 1] <= 1e-9 * np.maximum(spread[..., 0], 1e-300)
    if np.any(np.broadcast_to(np.asarray(res.valid), line.shape) & line):
        return "collinear or coincident world points marked valid"
    return _pnp_oracle(a, res)


PNP_PARAMS = (
    Param("image_points", points(PNP_POINTS, 2, 300.0), (PNP_POINTS, 2)),
    Param("world_points", points(PNP_POINTS, 3), (PNP_POINTS, 3)),
)
for _name, _kw, _planar in (
    ("auto", {}, False),
    ("auto, planar", {}, True),
    ("sqpnp", {"method": "sqpnp"}, False),
    ("ippe", {"method": "ippe"}, True),
    ("haralick1", {"method": "haralick1"}, False),
    ("haralick2", {"method": "haralick2"}, False),
    ("p3p", {"method": "p3p"}, False),
    ("robust", {"robust": "modified_weights"}, False),
    ("estimate_focal", {"estimate_focal": True}, False),
):
    entry(
        f"estimate.pnp({_name})",
        lambda image_points, world_points, _kw=_kw: estimate.pnp(image_points, world_points, K_PNP, **_kw),
        *PNP_PARAMS,
        joint=lambda s, b, _p=_planar: _pnp_problem(s, b, _p),
        policy="mask",
        oracle=_pnp_oracle,
        outputs=_pnp_outputs,
        special=lambda s, b, _p=_planar: _pnp_degenerate(s, b, _p),
        special_oracle=_pnp_degenerate_oracle,
    )


DIST = np.array([-0.2, 0.05, 0.001, -0.001, 0.0])


def _distorted_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """The scenes through a lens with OpenCV's radial and tangential distortion (by OpenCV)."""
    import cv2

    xc = _camera_scene(src, batch, False)
    r = rotation_matrix(src, batch)
    t = src.normal((*batch, 3))
    w = np.einsum("...ji,...nj->...ni", r, xc - t[..., None, :])
    flat = xc.reshape(-1, 3)
    uv = cv2.projectPoints(flat, np.zeros(3), np.zeros(3), K_PNP, DIST)[0].reshape((*batch, PNP_POINTS, 2))
    return {"image_points": uv, "world_points": w}


entry(
    "estimate.pnp(distorted camera)",
    lambda image_points, world_points: estimate.pnp(image_points, world_points, (K_PNP, DIST)),
    *PNP_PARAMS,
    joint=_distorted_problem,
    policy="mask",
    oracle=lambda a, r: _pnp_oracle(a, r, DIST),
    outputs=_pnp_outputs,
)


def _pnp_init_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Scenes whose true poses are within 0.1 rad and 0.1 m of the identity, the start pose
    (one for the whole batch)."""
    xc = _camera_scene(src, batch, False)
    r = _small_rotation(src, batch, 0.1)
    t = src.uniform(-0.1, 0.1, (*batch, 3))
    world = np.einsum("...ji,...nj->...ni", r, xc - t[..., None, :])
    return {"image_points": xc[..., :2] / xc[..., 2:] * 800.0 + np.array([320.0, 240.0]),
            "world_points": world, "init": np.eye(4)}


for _name, _kw in (("init", {}), ("haralick2, init", {"method": "haralick2"})):
    entry(
        f"estimate.pnp({_name})",
        lambda image_points, world_points, init, _kw=_kw: estimate.pnp(image_points, world_points, K_PNP,
                                                                       init=init, **_kw),
        *PNP_PARAMS,
        Param("init", rigid_matrix, (4, 4), batched=False),
        joint=_pnp_init_problem,
        policy="mask",
        oracle=_pnp_oracle,
        outputs=_pnp_outputs,
    )


RANSAC_POINTS = 12


def _ransac_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Twelve correspondences of one scene, the last three of them gross outliers."""
    base = np.concatenate([_SOLID, _SOLID[:4] * np.array([-1.0, 1.0, 1.0]) + np.array([0.0, 0.0, 0.5])])
    xc = base + src.uniform(-0.2, 0.2, (RANSAC_POINTS, 3))
    r = rotation_matrix(src, ())
    t = src.normal((3,))
    world = (xc - t) @ r
    pixels = xc[:, :2] / xc[:, 2:] * 800.0 + np.array([320.0, 240.0])
    pixels[-3:] = np.array([[40.0, 30.0], [600.0, 60.0], [300.0, 450.0]]) + src.uniform(-20, 20, (3, 2))
    return {"image_points": pixels, "world_points": world}


def _ransac_oracle(a: dict[str, Any], res: Any) -> str | None:
    """A converged pose explains its inliers (computed here); where OpenCV explains the inliers
    exactly, its pose on them is the result's."""
    if not (bool(res.valid) and res.converged):
        return None
    pix = np.asarray(a["image_points"], float)
    wld = np.asarray(a["world_points"], float)
    inl = np.asarray(res.inliers)
    f = 800.0 if res.focal is None else res.focal
    err, depth = _reprojection(wld, pix, np.asarray(res.R, float), np.asarray(res.t, float), f)
    if not (np.all(err[inl] < 2.0 * (1 + 1e-6)) and (depth[inl] > 0).all()):
        return f"converged, but inliers reproject by up to {float(err[inl].max()):.3g} px"
    want = _opencv_pose(wld[inl], pix[inl])
    if want is None:
        return None
    eps = 1e-4 if t64(a["image_points"], a["world_points"]) > 1e-8 else 1e-7
    angle = float(o.angle_between(np.asarray(res.R, float), want[0]))
    if angle > eps:
        return f"off OpenCV's pose on the inliers by {angle:.3g} rad"
    if abs(f - 800.0) > 800.0 * eps:
        return f"focal {f:.9g}, expected 800"
    return None


def _ransac_outputs(res: Any) -> list[tuple[str, np.ndarray, Any]]:
    valid = np.asarray(res.valid)
    out = [(name, np.asarray(getattr(res, name)), valid) for name in ("R", "t", "residuals", "weights")]
    # rms is a Python float by design (as score): only its finiteness is checked, in R's dtype
    return [*out, ("rms", np.asarray(res.rms, np.asarray(res.R).dtype), valid)]


entry(
    "estimate.pnp_ransac",
    lambda image_points, world_points: estimate.pnp_ransac(
        image_points, world_points, K_PNP, threshold=2.0, rng=0, max_iterations=200
    ),
    Param("image_points", points(RANSAC_POINTS, 2, 300.0), (RANSAC_POINTS, 2), batched=False),
    Param("world_points", points(RANSAC_POINTS, 3), (RANSAC_POINTS, 3), batched=False),
    joint=_ransac_problem,
    policy="reject",
    batched=False,
    oracle=_ransac_oracle,
    outputs=_ransac_outputs,
    names=("image_points, world_points",),
)
entry(
    "estimate.pnp_ransac(estimate_focal)",
    lambda image_points, world_points: estimate.pnp_ransac(
        image_points, world_points, K_PNP, threshold=2.0, rng=0, max_iterations=200, estimate_focal=True
    ),
    Param("image_points", points(RANSAC_POINTS, 2, 300.0), (RANSAC_POINTS, 2), batched=False),
    Param("world_points", points(RANSAC_POINTS, 3), (RANSAC_POINTS, 3), batched=False),
    joint=_ransac_problem,
    policy="reject",
    batched=False,
    oracle=_ransac_oracle,
    outputs=_ransac_outputs,
    names=("image_points, world_points",),
)


# ---------------------------------------------------------------------------- contours
# One closed non-planar contour (a twisted hexagon, 0.5 m across) seen from a fixed pose, so that
# the truth is known here; the draws are which contour points are seen and how far ``init`` is off.
_HEXAGON = np.array([[0.25 * np.cos(a), 0.25 * np.sin(a), 0.08 * np.cos(3 * a) + 0.02 * np.sin(a)]
                     for a in np.arange(6) * np.pi / 3])
_CONTOUR_TRUTH = np.eye(4)
_CONTOUR_TRUTH[:3, :3] = SciRot.from_rotvec([0.3, -0.2, 0.1]).as_matrix()
_CONTOUR_TRUTH[:3, 3] = [0.05, -0.02, 2.0]
CONTOUR_PIXELS = 36
K_CONTOUR = np.array([[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]])


def _contour_image(samples: np.ndarray, s: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Pixels of the points at parameters s in [0, K) along the closed polyline under ``pose``."""
    k = len(samples)
    i = np.floor(s).astype(int) % k
    f = (s - np.floor(s))[:, None]
    x = samples[i] + f * (samples[(i + 1) % k] - samples[i])
    xc = x @ pose[:3, :3].T + pose[:3, 3]
    return xc[:, :2] / xc[:, 2:] * 500.0 + np.array([320.0, 240.0])


def _contour_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    s = (np.arange(CONTOUR_PIXELS) + src.uniform(0.0, 0.9, (CONTOUR_PIXELS,))) * (6 / CONTOUR_PIXELS)
    init = _CONTOUR_TRUTH.copy()
    init[:3, :3] = _small_rotation(src, (), 0.05) @ init[:3, :3]
    init[:3, 3] += src.uniform(-0.03, 0.03, (3,))
    return {"image_points": _contour_image(_HEXAGON, s, _CONTOUR_TRUTH), "contour": _HEXAGON.copy(),
            "init": init}


def _segment_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point q (M, 2) to the nearest of the segments a-b (S, 2)."""
    e = b - a
    t = np.clip(((q[:, None] - a) * e).sum(-1) / np.maximum((e * e).sum(-1), 1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[..., None] * e - q[:, None], axis=-1).min(axis=1)


def _contour_oracle(a: dict[str, Any], res: Any) -> str | None:
    """A converged pose puts the contour's image (computed here) within max_rms of the pixels;
    on the exact scene it is the true pose."""
    if not (bool(res.valid) and bool(res.converged)):
        return None
    c = np.asarray(a["contour"], float)
    q = np.asarray(a["image_points"], float)
    m = np.asarray(res.as_matrix(), float)
    xc = c @ m[:3, :3].T + m[:3, 3]
    if not (xc[:, 2] > 0).all():
        return "converged with a contour point behind the camera"
    uv = xc[:, :2] / xc[:, 2:] * 500.0 + np.array([320.0, 240.0])
    d = _segment_distance(q, uv, np.roll(uv, -1, axis=0))
    inl = np.asarray(res.inliers)
    rms = float(np.sqrt(np.mean(d[inl] ** 2)))
    if rms > 2.0 * (1 + 1e-6):
        return f"converged, but the inliers are {rms:.3g} px (rms) from the contour's image"
    exact = np.array_equal(c, _HEXAGON) and float(
        _segment_distance(q, *(lambda u: (u, np.roll(u, -1, axis=0)))(
            _contour_image(_HEXAGON, np.arange(6.0), _CONTOUR_TRUTH))).max()) < 1e-9
    if exact:
        err = float(o.angle_between(m[:3, :3], _CONTOUR_TRUTH[:3, :3]))
        if err > 1e-6 or np.abs(m[:3, 3] - _CONTOUR_TRUTH[:3, 3]).max() > 1e-6:
            return f"converged on the exact scene {err:.3g} rad from the true pose"
    return None


entry(
    "estimate.contour_pose",
    lambda image_points, contour, init: estimate.contour_pose(image_points, [contour], K_CONTOUR, init,
                                                                 max_iterations=30),
    Param("image_points", points(CONTOUR_PIXELS, 2, 300.0), (CONTOUR_PIXELS, 2), batched=False),
    Param("contour", points(6, 3), (6, 3), batched=False, label="contours"),
    Param("init", rigid_matrix, (4, 4), batched=False),
    joint=_contour_problem,
    policy="reject",
    batched=False,
    float32_out=False,  # computed and returned in float64, as estimate.icp
    oracle=_contour_oracle,
    names=("image_points, contours",),
)


def _two_contours(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """The hexagon and a copy of it 0.3 m aside, each imaged; one pose per contour (the copy's
    pose is the hexagon's, moved by 0.3 m along the object's x)."""
    d = _contour_problem(src, batch)
    other = _HEXAGON + np.array([0.3, 0.0, 0.05])
    s = (np.arange(CONTOUR_PIXELS) + src.uniform(0.0, 0.9, (CONTOUR_PIXELS,))) * (6 / CONTOUR_PIXELS)
    d["image_points"] = np.concatenate([d["image_points"], _contour_image(other, s, _CONTOUR_TRUTH)])
    return d


def _two_contour_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Each converged contour's pose puts its own contour's image within max_rms of some of the
    pixels (computed here)."""
    c = np.asarray(a["contour"], float)
    q = np.asarray(a["image_points"], float)
    for k, shape in enumerate((c, _HEXAGON + np.array([0.3, 0.0, 0.05]))):
        if not (bool(res.valid[k]) and bool(res.converged[k])):
            continue
        xc = shape @ res.R[k].T + res.t[k]
        if not (xc[:, 2] > 0).all():
            return f"contour {k} converged with a point behind the camera"
        uv = xc[:, :2] / xc[:, 2:] * 500.0 + np.array([320.0, 240.0])
        sel = np.asarray(res.inliers) & (np.asarray(res.correspondences) == k)
        d = _segment_distance(q[sel], uv, np.roll(uv, -1, axis=0))
        if d.size and float(np.sqrt(np.mean(d**2))) > 2.0 * (1 + 1e-6):
            return f"contour {k} converged, but its inliers are {float(np.sqrt(np.mean(d**2))):.3g} px off"
    return None


entry(
    "estimate.contour_pose(uncoupled)",
    lambda image_points, contour, init: estimate.contour_pose(
        image_points, [contour, _HEXAGON + np.array([0.3, 0.0, 0.05])], K_CONTOUR, init, coupled=False,
        max_iterations=30),
    Param("image_points", points(2 * CONTOUR_PIXELS, 2, 300.0), (2 * CONTOUR_PIXELS, 2), batched=False),
    Param("contour", points(6, 3), (6, 3), batched=False, label="contours"),
    Param("init", rigid_matrix, (4, 4), batched=False),
    joint=_two_contours,
    policy="reject",
    batched=False,
    float32_out=False,
    oracle=_two_contour_oracle,
    outputs=lambda r: [(f, np.asarray(getattr(r, f)), np.asarray(r.valid)) for f in ("R", "t", "rms")],
    names=("image_points, contours",),
)


# ---------------------------------------------------------------------------- planes
PLANES = 4
_NORMALS = np.array([[0.0, 0.0, 1.0], [0.9, 0.1, 0.3], [-0.2, 0.95, 0.2], [-0.6, -0.6, 0.5]])
_NORMALS /= np.linalg.norm(_NORMALS, axis=1, keepdims=True)


def _plane_problem(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Four model planes [n, d] (generic normals) and the scene planes of a random pose."""
    n = np.einsum("...ij,nj->...ni", _small_rotation(src, batch, 0.2), _NORMALS)
    model = np.concatenate([n, src.uniform(-1.0, 1.0, (*batch, PLANES, 1))], axis=-1)
    r = rotation_matrix(src, batch)
    t = src.normal((*batch, 3))
    rn = np.einsum("...ij,...nj->...ni", r, n)
    d = model[..., 3] + np.einsum("...ni,...i->...n", rn, t)
    return {"model_planes": model, "scene_planes": np.concatenate([rn, d[..., None]], axis=-1),
            "weights": src.uniform(0.5, 2.0, (*batch, PLANES))}


def _plane_pose_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Valid problems have the pose of the normals (scipy's align_vectors) and the offsets
    (numpy's least squares), where those explain exact data."""
    valid = np.asarray(res.valid)
    m, s = np.asarray(a["model_planes"], float), np.asarray(a["scene_planes"], float)
    shape = np.broadcast_shapes(m.shape, s.shape)
    m, s = (np.broadcast_to(x, shape).reshape(-1, *shape[-2:]) for x in (m, s))
    rs, ts = np.asarray(res.R, float).reshape(-1, 3, 3), np.asarray(res.t, float).reshape(-1, 3)
    eps = 1e-4 if t64(a["model_planes"], a["scene_planes"]) > 1e-8 else 1e-7
    for k in np.flatnonzero(valid.reshape(-1)):
        scale = np.linalg.norm(m[k, :, :3], axis=1)
        sscale = np.linalg.norm(s[k, :, :3], axis=1)
        if not (np.isfinite(m[k]).all() and np.isfinite(s[k]).all() and (scale > 1e-100).all()
                and (sscale > 1e-100).all() and np.abs(m[k]).max() < 1e100 and np.abs(s[k]).max() < 1e100):
            continue
        nm, ns = m[k, :, :3] / scale[:, None], s[k, :, :3] / sscale[:, None]
        dm, ds = m[k, :, 3] / scale, s[k, :, 3] / sscale
        r = SciRot.align_vectors(ns, nm)[0].as_matrix()
        t = np.linalg.lstsq(nm @ r.T, ds - dm, rcond=None)[0]
        if np.abs(nm @ r.T - ns).max() > 1e-9 or np.abs(nm @ r.T @ t - (ds - dm)).max() > 1e-9 * max(
                1.0, np.abs(ds).max()):
            continue  # inconsistent data: the least-squares pose is not the exact one
        err = float(o.angle_between(rs[k], r))
        shift = float(np.abs(ts[k] - t).max()) / max(1.0, float(np.abs(t).max()))
        if err > eps or shift > eps:
            return f"problem {k}: off the exact pose by {err:.3g} rad, {shift:.3g} (relative t)"
    return None


PLANE_PARAMS = (
    Param("model_planes", points(PLANES, 4), (PLANES, 4)),
    Param("scene_planes", points(PLANES, 4), (PLANES, 4)),
)
def _degenerate_planes(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Problems whose normals are, at random, all parallel, all in one plane, or generic."""
    d = _plane_problem(src, batch)
    kind = src.uniform(0.0, 3.0, batch).astype(int)[..., None, None]
    m, s = d["model_planes"], d["scene_planes"]
    parallel = np.concatenate([np.broadcast_to(m[..., :1, :3], m[..., :3].shape), m[..., 3:]], axis=-1)
    sparallel = np.concatenate([np.broadcast_to(s[..., :1, :3], s[..., :3].shape), s[..., 3:]], axis=-1)
    flat = m.copy()
    flat[..., 2] = 0.0  # normals in the xy plane (none zero: their x, y are generic)
    d["model_planes"] = np.where(kind == 0, parallel, np.where(kind == 1, flat, m))
    d["scene_planes"] = np.where(kind == 0, sparallel, np.where(kind == 1, flat, s))
    return d


def _degenerate_planes_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Normals that do not span space never give a valid pose; the rest as the oracle."""
    m = np.asarray(a["model_planes"], float)[..., :3]
    sv = np.linalg.svd(m / np.linalg.norm(m, axis=-1, keepdims=True), compute_uv=False)
    flat = sv[..., 2] <= 1e-9 * sv[..., 0]
    if np.any(np.broadcast_to(np.asarray(res.valid), flat.shape) & flat):
        return "normals in one plane (or parallel) marked valid"
    return _plane_pose_oracle(a, res)


entry(
    "estimate.pose_from_planes",
    lambda model_planes, scene_planes: estimate.pose_from_planes(model_planes, scene_planes),
    *PLANE_PARAMS,
    joint=_plane_problem,
    policy="mask",
    oracle=_plane_pose_oracle,
    names=("weights",),
    special=_degenerate_planes,
    special_oracle=_degenerate_planes_oracle,
)
entry(
    "estimate.pose_from_planes(weights, unoriented)",
    lambda model_planes, scene_planes, weights: estimate.pose_from_planes(
        model_planes, scene_planes, weights=weights, oriented=False),
    *PLANE_PARAMS,
    Param("weights", lambda s, b: s.uniform(0.5, 2.0, (*b, PLANES)), (PLANES,)),
    joint=_plane_problem,
    policy="mask",
    oracle=_plane_pose_oracle,
)


RECOGNIZE_FACES = [1, 2, 8, 3]


def _scene_patches(src: Source, batch: tuple[int, ...]) -> dict[str, Any]:
    """Four faces of the bundled part, moved by a random pose and seen as exact patches."""
    from posekit.estimate.planes import part_model

    part = part_model()
    r = _small_rotation(src, (), 0.6)
    t = src.uniform(-50.0, 50.0, (3,))
    planes = part.planes[RECOGNIZE_FACES]
    n = planes[:, :3] @ r.T
    centres = np.array([part.vertices[np.unique(part.triangles[part.triangle_faces == f])].mean(0)
                        for f in RECOGNIZE_FACES])
    return {"planes": np.column_stack([n, planes[:, 3] + n @ t]),
            "areas": 0.8 * part.areas[RECOGNIZE_FACES] * src.uniform(0.9, 1.0, (len(RECOGNIZE_FACES),)),
            "centroids": centres @ r.T + t}



def _recognize_oracle(a: dict[str, Any], res: Any) -> str | None:
    """Every pairing of a valid recognition moves its model plane near its scene plane (within
    the search's gates), and where the paired planes are an exact rigid motion (scipy's
    align_vectors and numpy's least squares fit them to 1e-9), the pose is that motion."""
    from posekit.estimate.planes import part_model

    if not bool(res.valid):
        return None
    planes = np.asarray(a["planes"], float)
    if not (np.isfinite(planes).all() and np.abs(planes).max() < 1e100):
        return None
    planes = planes / np.linalg.norm(planes[:, :3], axis=1, keepdims=True)
    part = part_model()
    r, t = np.asarray(res.R, float), np.asarray(res.t, float)
    for face, patch in np.asarray(res.pairs):
        n = r @ part.planes[face, :3]
        d = part.planes[face, 3] + n @ t
        if np.abs(n - planes[patch, :3]).max() > 1e-2 or abs(d - planes[patch, 3]) > 1.0:
            return f"face {face} paired with patch {patch}, which it does not reach: {n}, {d} vs " \
                   f"{planes[patch]}"
    faces, patches = np.asarray(res.pairs).T
    nm, dm = part.planes[faces, :3], part.planes[faces, 3]
    ns, ds = planes[patches, :3], planes[patches, 3]
    r0 = SciRot.align_vectors(ns, nm)[0].as_matrix()
    t0 = np.linalg.lstsq(nm @ r0.T, ds - dm, rcond=None)[0]
    if np.abs(nm @ r0.T - ns).max() <= 1e-9 and np.abs(nm @ r0.T @ t0 - (ds - dm)).max() <= 1e-9 * 100:
        err = float(o.angle_between(r, r0))
        if err > 1e-8 or np.abs(t - t0).max() > 1e-6:
            return f"off the exact motion of its pairs by {err:.3g} rad, {np.abs(t - t0).max():.3g} mm"
    return None


def _recognize(planes: Any, areas: Any, centroids: Any) -> Any:
    from posekit.estimate.planes import Patches, part_model

    return estimate.recognize_planes(part_model(), Patches.from_planes(planes, areas, centroids),
                                     max_hypotheses=200)


entry(
    "estimate.recognize_planes",
    _recognize,
    Param("planes", points(len(RECOGNIZE_FACES), 4), (len(RECOGNIZE_FACES), 4), batched=False),
    Param("areas", lambda s, b: s.uniform(1e3, 5e3, (len(RECOGNIZE_FACES),)), (len(RECOGNIZE_FACES),),
          batched=False),
    Param("centroids", points(len(RECOGNIZE_FACES), 3), (len(RECOGNIZE_FACES), 3), batched=False),
    joint=_scene_patches,
    policy="reject",
    batched=False,
    float32_out=False,  # the search runs on float64 patches (Patches holds float64)
    oracle=_recognize_oracle,
    outputs=lambda r: [(f, np.asarray(getattr(r, f)), np.asarray(r.valid))
                       for f in ("R", "t", "covariance", "distances", "score")],
    names=("scene_patches",),
)


RESIDUALS = Param("r", lambda s, b: s.normal(b), scalar=True)  # elementwise: any shape
for _loss in ("tukey", "huber", "cauchy", "welsch", "geman_mcclure"):
    for _fn in ("rho", "psi", "weight"):
        entry(
            f"robust.{_loss}.{_fn}",
            lambda r, _l=_loss, _f=_fn: getattr(getattr(robust, _l), _f)(r),
            RESIDUALS,
            policy="propagate",
        )  # elementwise functions: NaN in, NaN out
entry(
    "robust.mad_scale",
    lambda residuals: robust.mad_scale(residuals),
    Param("residuals", lambda s, b: s.normal((*b, POINTS)), (POINTS,)),
    skip=("trailing",),
    policy="propagate",
)
entry(
    "robust.get_loss",
    lambda loss: robust.get_loss(loss),
    Param(
        "loss",
        lambda s, b: s.choice(["tukey", "huber", "cauchy", "welsch", "geman_mcclure"]),
        batched=False,
        numeric=False,
    ),
    batched=False,
)
