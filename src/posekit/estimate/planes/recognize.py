"""Recognition of a polyhedral model among the planar patches of a scene (thesis 4.5.3).

The search of Faugeras & Hebert (1986, IJRR 5(3)) over an interpretation tree (Grimson &
Lozano-Perez 1984, IJRR 3(3)). A recognition sequence pairs scene patches with model planes,
R_n = ((M_1, S_i1), ..., (M_n, S_in)); the tree is searched depth first over the scene patches
in decreasing area, each paired with a compatible model plane or with none (the patch is clutter,
or a face the model does not have). Pairings must pass

- a unary test: a patch is not larger than its face (the patches of one face share its area);
- binary tests with every earlier pairing: the angle between the two scene normals equals the
  angle between the model normals, and each scene centroid lies at a signed distance from the
  other scene plane that the model face can give (the range of its vertices' distances);
- once two pairings fix the rotation (thesis 4.5.2): the predicted normal R n of the model plane
  is the scene normal, within the angle tolerance;
- once three independent normals fix the pose: the Mahalanobis gate of the extended Kalman filter
  (``ekf.py``), d_j <= chi2_3(confidence), and (for a model with a mesh) the patch must lie on its
  face, not only on its plane: its centroid, taken to the model frame, within ``face_margin`` of
  the face polygon (a box standing next to the part can have a top in the plane of a face). From
  there on the branch is a prediction-verification: each later patch takes the model plane of
  smallest d_j that passes (or none), and the filter updates a = [r, t] and its covariance P.

Each complete sequence i is scored by the thesis' error eps_n = (1/n) sum_j d_j, with d_j =
f(x_j, a) Lambda_j^-1 f(x_j, a)' at the sequence's final (a, P). The best sequence pairs the most
patches, then has the smallest eps_n. A branch is cut as soon as it cannot pair as many patches
as the best sequence found so far.

Normals are oriented: model normals point out of the object, scene normals towards the sensor,
so a visible face keeps its orientation (the signs eps_i of 4.5.2 are all +1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from posekit._core.lazy import LazyModule
from posekit._core.validate import FloatArray
from posekit.estimate.planes import maps as _maps
from posekit.estimate.planes.model import PlaneModel
from posekit.estimate.planes.pose import ones
from posekit.estimate.results import PoseResult

_ekf = LazyModule("posekit.estimate.planes.ekf")
_rot = LazyModule("posekit.estimate.planes.rotation")
_pose = LazyModule("posekit.estimate.planes.pose_kernels")

__all__ = ["Recognition", "recognize_planes"]

_INDEPENDENT = 0.2  # sine above which normals count as independent for the first pose


@dataclass(frozen=True)
class Recognition(PoseResult):
    """The best recognition sequence and the pose x_scene = R x_model + t it gives.

    Attributes
    ----------
    covariance : ndarray, shape (6, 6)
        The filter's P: the covariance of a = [r, t], r the rotation error in the chart
        R_true = exp(hat(r)) R (radians, in the scene frame), then t (model units).
    pairs : ndarray of int, shape (n, 2)
        The sequence: (model plane, scene patch) in the order of the search.
    scene_labels : ndarray of int, shape (k_scene,)
        The model plane of each scene patch, -1 for none.
    distances : ndarray, shape (n,)
        Mahalanobis distance d_j of each pairing at the final estimate.
    score : float
        eps_n = mean of ``distances`` (the thesis' error of the sequence); inf if not valid.
    hypotheses : int
        Complete sequences scored during the search.

    Notes
    -----
    ``valid`` is False when no sequence reached three pairings with independent normals (then
    R = I, t = 0, no pairs).
    """

    covariance: FloatArray = field(default_factory=lambda: np.full((6, 6), np.nan))
    pairs: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    scene_labels: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    distances: FloatArray = field(default_factory=lambda: np.zeros(0))
    score: float = math.inf
    hypotheses: int = 0


@dataclass
class _Problem:
    """Everything the search reads, precomputed once."""

    model: PlaneModel
    planes: FloatArray  # scene planes (L, 4)
    pm: FloatArray  # model map coordinates (K, 3), maps km, covariances um (K, 3, 3)
    km: NDArray[np.int64]
    um: FloatArray
    ps: FloatArray
    ks: NDArray[np.int64]
    us: FloatArray
    unary: NDArray[np.bool_]  # (L, K)
    binary: NDArray[np.bool_]  # (L, K, L, K)
    normal_sigma: FloatArray  # (L,)
    areas: FloatArray
    centroids: FloatArray  # (L, 3)
    faces: list[tuple[FloatArray, FloatArray]] | None  # per face: triangles (t, 3, 3), edges (s, 2, 3)
    face_margin: float
    area_limit: FloatArray  # (K,)
    angle_tolerance: float
    chi2: float
    k_sigma: float  # the one-dimensional gate of the same confidence, in standard deviations
    max_hypotheses: int


def recognize_planes(
    model: PlaneModel,
    scene_patches: Any,
    *,
    area_tolerance: float = 0.15,
    angle_tolerance: float = math.radians(2.0),
    confidence: float = 0.9999,
    angle_floor: float = math.radians(0.15),
    offset_floor: float | None = None,
    face_margin: float | None = None,
    max_hypotheses: int = 20000,
) -> Recognition:
    """Pair the planes of ``model`` with the scene patches, and locate the model (thesis 4.5.3).

    Parameters
    ----------
    model : PlaneModel
        Model planes (outward normals) and face areas; with a mesh, the binary tests also use the
        extent of each face.
    scene_patches : Patches
        From :func:`extract_patches` (normals towards the sensor, covariances of [n, d], areas,
        centroids).
    area_tolerance : float
        A patch may exceed its face's area by this fraction (boundary triangles).
    angle_tolerance : float
        Radians; the least tolerance of the angle tests (where larger, the normals' standard
        deviations times the one-dimensional quantile of ``confidence``, 3.9 for 0.9999).
    confidence : float
        Of the chi-square gate on d_j (3 degrees of freedom) and of the other tests.
    angle_floor, offset_floor : float
        Standard deviations added to every plane, for what the patch covariances do not model
        (bias of a fit, the model's accuracy); ``offset_floor`` is in the units of the model,
        default 0.12 percent of its size (or of the largest plane offset without a mesh).
    face_margin : float, optional
        How far (model units) a patch centroid may fall outside its face once the pose is known;
        default 2 percent of the model's size. Needs the model's mesh; ignored without one.
    max_hypotheses : int
        Stop after scoring this many complete sequences.

    Returns
    -------
    Recognition
        ``R``, ``t``, ``valid``, ``covariance``, ``pairs``, ``scene_labels``, ``distances``,
        ``score`` and ``hypotheses``.

    Raises
    ------
    ValueError
        For bad tolerances, or patches that do not carry planes, covariances, areas and
        centroids of matching lengths.

    Examples
    --------
    Four faces of the bundled part, moved by 10 mm along x, seen as exact patches:

    >>> import numpy as np
    >>> from posekit.estimate.planes import Patches, part_model
    >>> part = part_model()
    >>> faces = [1, 2, 8, 3]
    >>> planes = part.planes[faces] + np.outer(part.planes[faces, 0], [0, 0, 0, 10.0])
    >>> centres = [part.vertices[np.unique(part.triangles[part.triangle_faces == f])].mean(0)
    ...            + [10.0, 0, 0] for f in faces]
    >>> rec = recognize_planes(part, Patches.from_planes(planes, 0.8 * part.areas[faces], centres))
    >>> bool(rec.valid), rec.scene_labels.tolist(), (rec.t.round(9) + 0.0).tolist()
    (True, [1, 2, 8, 3], [10.0, 0.0, 0.0])
    """
    from scipy.stats import chi2

    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: expected a value in (0, 1), got {confidence!r}")
    for value, name in ((area_tolerance, "area_tolerance"), (angle_tolerance, "angle_tolerance"),
                        (angle_floor, "angle_floor")):
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f"{name}: expected a non-negative finite number, got {value!r}")
    if not isinstance(model, PlaneModel):
        raise TypeError(f"model: expected a PlaneModel, got {type(model).__name__}")
    if offset_floor is None:
        size = model.size or float(np.abs(model.planes[:, 3]).max(initial=1.0))
        offset_floor = 0.0012 * size
    margin = 0.02 * model.size if face_margin is None else float(face_margin)
    problem = _prepare(model, scene_patches, area_tolerance, angle_tolerance, angle_floor,
                       float(offset_floor), float(chi2.ppf(confidence, 3)), int(max_hypotheses),
                       margin, math.sqrt(float(chi2.ppf(confidence, 1))))
    search = _Search(problem)
    search.run()
    return search.result()


# ---------------------------------------------------------------------------- preparation
def _map_covariances(planes: FloatArray, cov: FloatArray, maps: NDArray[np.int64]) -> FloatArray:
    """J C J' of [n, d] covariances in map coordinates."""
    jac = _maps.map_jacobian(planes, maps)
    return np.einsum("kij,kjl,kml->kim", jac, cov, jac)


def _floor(planes: FloatArray, angle: float, offset: float) -> FloatArray:
    """Covariance of [n, d] for isotropic tilts of the normal (angle) and offset noise."""
    n = planes[:, :3]
    out = np.zeros((len(planes), 4, 4))
    out[:, :3, :3] = angle**2 * (np.eye(3) - np.einsum("ki,kj->kij", n, n))
    out[:, 3, 3] = offset**2
    return out


def _face_extents(model: PlaneModel) -> tuple[FloatArray, FloatArray] | None:
    """lo, hi (K, K): the range of the signed distances to plane a of the vertices of face b."""
    if model.vertices is None or model.triangles is None or model.triangle_faces is None:
        return None
    k = len(model.planes)
    lo = np.zeros((k, k))
    hi = np.zeros((k, k))
    dist = model.vertices @ model.planes[:, :3].T - model.planes[:, 3]  # (V, K)
    for b in range(k):
        idx = np.unique(model.triangles[model.triangle_faces == b].ravel())
        lo[:, b] = dist[idx].min(axis=0)
        hi[:, b] = dist[idx].max(axis=0)
    return lo, hi


def _faces(model: PlaneModel) -> list[tuple[FloatArray, FloatArray]] | None:
    """Per model face: its triangles (t, 3, 3) and its boundary edges (s, 2, 3)."""
    if model.vertices is None or model.triangles is None or model.triangle_faces is None:
        return None
    out = []
    for f in range(len(model.planes)):
        tris = model.triangles[model.triangle_faces == f]
        edges = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
        unique, counts = np.unique(edges, axis=0, return_counts=True)
        out.append((model.vertices[tris], model.vertices[unique[counts == 1]]))
    return out


def _face_distance(face: tuple[FloatArray, FloatArray], plane: FloatArray, point: FloatArray) -> float:
    """Distance from the projection of ``point`` on the face's plane to the face polygon."""
    tris, edges = face
    q = point - (plane[:3] @ point - plane[3]) * plane[:3]
    a = tris[:, 0]
    v0, v1, v2 = tris[:, 1] - a, tris[:, 2] - a, q - a
    d00, d01, d11 = (v0 * v0).sum(1), (v0 * v1).sum(1), (v1 * v1).sum(1)
    d20, d21 = (v2 * v0).sum(1), (v2 * v1).sum(1)
    den = d00 * d11 - d01 * d01
    u = (d11 * d20 - d01 * d21) / den
    v = (d00 * d21 - d01 * d20) / den
    if np.any((u >= 0) & (v >= 0) & (u + v <= 1)):
        return 0.0
    s0, e = edges[:, 0], edges[:, 1] - edges[:, 0]
    t = np.clip(((q - s0) * e).sum(1) / (e * e).sum(1), 0.0, 1.0)
    return float(np.linalg.norm(s0 + t[:, None] * e - q, axis=1).min())


def _prepare(model: PlaneModel, patches: Any, area_tolerance: float, angle_tolerance: float,
             angle_floor: float, offset_floor: float, chi2: float, max_hypotheses: int,
             face_margin: float, k_sigma: float) -> _Problem:
    try:
        planes = np.asarray(patches.planes, dtype=np.float64)
        cov = np.asarray(patches.covariances, dtype=np.float64)
        areas = np.asarray(patches.areas, dtype=np.float64)
        centroids = np.asarray(patches.centroids, dtype=np.float64)
    except AttributeError:
        raise TypeError("scene_patches: expected Patches (planes, covariances, areas, centroids), "
                        f"got {type(patches).__name__}") from None
    count = len(planes)
    if (planes.shape != (count, 4) or cov.shape != (count, 4, 4) or areas.shape != (count,)
            or centroids.shape != (count, 3)):
        raise ValueError("scene_patches: expected planes (k, 4), covariances (k, 4, 4), areas (k,) "
                         f"and centroids (k, 3), got {planes.shape}, {cov.shape}, {areas.shape}, "
                         f"{centroids.shape}")
    if not (np.isfinite(planes).all() and np.isfinite(cov).all() and np.isfinite(areas).all()
            and np.isfinite(centroids).all()):
        raise ValueError("scene_patches: expected finite planes, covariances, areas and "
                         "centroids, got NaN or infinity")
    mplanes = model.planes
    km = _maps.best_map(mplanes)
    ks = _maps.best_map(planes) if count else np.zeros(0, np.int64)
    pm, _ = _maps.to_map(mplanes, km)
    um = _map_covariances(mplanes, _floor(mplanes, angle_floor, offset_floor), km)
    if count:
        ps, _ = _maps.to_map(planes, ks)
        us = _map_covariances(planes, cov + _floor(planes, angle_floor, offset_floor), ks)
    else:
        ps, us = np.zeros((0, 3)), np.zeros((0, 3, 3))
    normal_sigma = np.sqrt(np.maximum(np.trace(cov[:, :3, :3], axis1=1, axis2=2), 0.0) / 2.0
                           + angle_floor**2)
    limit = (1.0 + area_tolerance) * model.areas
    unary = areas[:, None] <= limit[None, :]
    # Binary tests: angles between normals, and the extent of each face.
    nm, ns = mplanes[:, :3], planes[:, :3]
    ang_m = np.arccos(np.clip(nm @ nm.T, -1.0, 1.0))  # (K, K)
    ang_s = np.arccos(np.clip(ns @ ns.T, -1.0, 1.0))  # (L, L)
    tol = np.maximum(angle_tolerance, k_sigma * np.hypot(normal_sigma[:, None], normal_sigma[None, :]))
    binary = (np.abs(ang_s[:, None, :, None] - ang_m[None, :, None, :])
              <= tol[:, None, :, None])
    extents = _face_extents(model)
    if extents is not None and count:
        lo, hi = extents
        # s[x, y]: signed distance of centroid y to the plane of patch x.
        s = centroids @ ns.T - planes[:, 3]  # (L_y, L_x)
        s = s.T
        margin = k_sigma * np.sqrt(cov[:, 3, 3] + offset_floor**2) + k_sigma * offset_floor
        margin = margin[:, None] + margin[None, :]
        fits = ((s[:, None, :, None] >= lo[None, :, None, :] - margin[:, None, :, None])
                & (s[:, None, :, None] <= hi[None, :, None, :] + margin[:, None, :, None]))
        binary &= fits & fits.transpose(2, 3, 0, 1)
    return _Problem(model=model, planes=planes, pm=pm, km=km - 1, um=um, ps=ps, ks=ks - 1,
                    us=us, unary=unary, binary=binary, normal_sigma=normal_sigma, areas=areas,
                    centroids=centroids, faces=_faces(model), face_margin=face_margin,
                    area_limit=limit, angle_tolerance=angle_tolerance, chi2=chi2, k_sigma=k_sigma,
                    max_hypotheses=max_hypotheses)


# ---------------------------------------------------------------------------- the search
class _Search:
    """Depth-first search of the interpretation tree (module docstring)."""

    def __init__(self, problem: _Problem) -> None:
        self.p = problem
        self.levels = len(problem.areas)
        # Levels that can pair with some face at all, counted from each level to the end.
        useful: NDArray[np.bool_] = np.asarray(problem.unary.any(axis=1))
        self.reachable = np.concatenate([np.cumsum(useful[::-1])[::-1], [0]])
        self.best: tuple[int, float] = (3, math.inf)  # a sequence needs three pairings
        self.best_state: dict[str, Any] | None = None
        self.hypotheses = 0

    def run(self) -> None:
        if self.levels:
            self._descend(0, [], np.zeros(len(self.p.area_limit)), None)

    # Rotation from the normals of the pairs (2 pairs or more, one non-parallel pair).
    def _rotation(self, pairs: list[tuple[int, int]]) -> FloatArray | None:
        """R from the normals of the pairs (thesis 4.5.2), if two of them are not parallel."""
        model = np.ascontiguousarray(self.p.model.planes[[a for a, _ in pairs], :3])
        scene = np.ascontiguousarray(self.p.planes[[x for _, x in pairs], :3])
        if np.linalg.norm(np.cross(model[0], model[1:]), axis=1).max() < _INDEPENDENT:
            return None
        one = ones((1, len(pairs)))[0]  # read-only, as pose_from_planes passes them: no new compile
        r = np.empty((3, 3))
        _rot.rotation_from_normals(model, scene, one, one, np.empty((4, 4)), np.empty((4, 4)),
                                   np.empty((4, 4)), r)
        return r

    def _pose(self, pairs: list[tuple[int, int]]) -> tuple[FloatArray, FloatArray] | None:
        """(pose (12,), P) from three or more pairings with independent normals, else None."""
        k = len(pairs)
        model = self.p.model.planes[[a for a, _ in pairs]][None]
        scene = self.p.planes[[x for _, x in pairs]][None]
        sv = np.linalg.svd(model[0, :, :3], compute_uv=False)
        if sv[2] < _INDEPENDENT * sv[0]:
            return None  # the normals are (nearly) in one plane: the translation is ill-posed
        out = np.empty((1, 14))
        res = np.empty((1, k, 2))
        status = np.empty(1, np.int64)
        _pose.solve(model, scene, ones((1, k)), ones((1, k)), 1e-12, out, res, status)
        if status[0] != 0:
            return None
        pose = out[0, :12].copy()
        cov = np.empty((6, 6))
        idx = np.array(pairs, dtype=np.int64)
        p = self.p
        if not _ekf.batch_fit(p.pm, p.km, p.um, p.ps, p.ks, p.us, idx, pose, cov, 2):
            return None
        return pose, cov

    def _on_face(self, face: int, patch: int, pose: FloatArray) -> bool:
        """Whether the patch's centroid, taken to the model frame by the pose, lies on the face."""
        p = self.p
        if p.faces is None:
            return True
        c = pose[:9].reshape(3, 3).T @ (p.centroids[patch] - pose[9:])
        return _face_distance(p.faces[face], p.model.planes[face], c) <= p.face_margin

    def _candidates(self, level: int, pairs: list[tuple[int, int]], used: FloatArray) -> NDArray[np.int64]:
        p = self.p
        ok = p.unary[level] & (used + p.areas[level] <= p.area_limit)
        for a, x in pairs:
            ok &= p.binary[level, :, x, a]
        return np.flatnonzero(ok)

    def _descend(self, level: int, pairs: list[tuple[int, int]], used: FloatArray,
                 rotation: FloatArray | None) -> None:
        if self.hypotheses >= self.p.max_hypotheses:
            return
        if len(pairs) + self.reachable[level] < self.best[0]:
            return  # cannot pair as many patches as the best sequence
        if level == self.levels:
            return
        p = self.p
        cand = self._candidates(level, pairs, used)
        if rotation is not None and cand.size:
            pred = p.model.planes[cand, :3] @ rotation.T
            err = np.arccos(np.clip(pred @ p.planes[level, :3], -1.0, 1.0))
            keep = err <= max(p.angle_tolerance, p.k_sigma * p.normal_sigma[level])
            cand = cand[keep][np.argsort(err[keep], kind="stable")]
        else:
            cand = cand[np.argsort(p.area_limit[cand], kind="stable")]
        for a in cand:
            new = [*pairs, (int(a), level)]
            grown = used.copy()
            grown[a] += p.areas[level]
            rot = rotation if rotation is not None else (self._rotation(new) if len(new) >= 2 else None)
            if rot is not None and len(new) >= 3:
                state = self._pose(new)
                if state is not None:
                    if all(self._on_face(f, x, state[0]) for f, x in new):
                        self._verify(level + 1, new, grown, *state)
                    continue
            self._descend(level + 1, new, grown, rot)
        self._descend(level + 1, pairs, used, rotation)

    def _verify(self, level: int, pairs: list[tuple[int, int]], used: FloatArray, pose: FloatArray,
                cov: FloatArray) -> None:
        """Prediction-verification once the pose is known: each later patch takes the model plane
        of smallest d under the gate, or none; then the sequence is scored."""
        p = self.p
        for x in range(level, self.levels):
            if len(pairs) + self.reachable[x] < self.best[0]:
                return
            cand = self._candidates(x, pairs, used)
            if not cand.size:
                continue
            idx = np.column_stack([cand, np.full(len(cand), x)]).astype(np.int64)
            d = np.empty(len(cand))
            _ekf.distances(p.pm, p.km, p.um, p.ps, p.ks, p.us, idx, pose, cov, d)
            for j in np.argsort(d, kind="stable"):
                if d[j] > p.chi2:
                    break
                if not self._on_face(int(cand[j]), x, pose):
                    continue
                if _ekf.update(p.pm, p.km, p.um, p.ps, p.ks, p.us, int(cand[j]), x, pose, cov):
                    pairs = [*pairs, (int(cand[j]), x)]
                    used = used.copy()
                    used[cand[j]] += p.areas[x]
                break
        self.hypotheses += 1
        idx = np.array(pairs, dtype=np.int64)
        d = np.empty(len(pairs))
        _ekf.distances(p.pm, p.km, p.um, p.ps, p.ks, p.us, idx, pose, cov, d)
        score = float(d.mean())
        if (len(pairs), -score) > (self.best[0], -self.best[1]):
            self.best = (len(pairs), score)
            self.best_state = {"pairs": idx, "pose": pose.copy(), "cov": cov.copy(), "d": d}

    def result(self) -> Recognition:
        labels = np.full(self.levels, -1, np.int64)
        s = self.best_state
        if s is None:
            return Recognition._build(
                R=np.eye(3), t=np.zeros(3), valid=np.bool_(False), covariance=np.full((6, 6), np.nan),
                pairs=np.zeros((0, 2), np.int64), scene_labels=labels, distances=np.zeros(0),
                score=math.inf, hypotheses=self.hypotheses)
        labels[s["pairs"][:, 1]] = s["pairs"][:, 0]
        pose = s["pose"]
        return Recognition._build(
            R=pose[:9].reshape(3, 3).copy(), t=pose[9:].copy(), valid=np.bool_(True),
            covariance=s["cov"], pairs=s["pairs"], scene_labels=labels, distances=s["d"],
            score=float(s["d"].mean()), hypotheses=self.hypotheses)
