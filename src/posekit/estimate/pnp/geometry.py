"""Which PnP problems are degenerate, and which are planar.

The pose is undetermined when the world points coincide or lie on one line (a rotation about the
line is free), and when the image points lie on one line: then the world points lie in a plane,
or on a line, through the camera centre, seen edge-on. Each test measures the largest distance
of a point from the best line through the centroid (the direction of the farthest point) against
the spread of the points, so that it is exact to rounding for exactly degenerate data, whatever
the coordinates' magnitude. The world points are planar when their largest distance from the
plane through that line and the point farthest from it is below ``planar_tol`` times their
spread (a distance that is zero to rounding for coplanar points). ``plane_frame`` gives the axes
of the least-squares plane.
"""

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posekit._core.status import COINCIDENT, COLLINEAR, IMAGE_COLLINEAR, NONFINITE, OK
from posekit._core.validate import FloatArray as Array
from posekit.estimate.pnp import reprojection as _rep
from posekit.linalg.eigen import eigh_jacobi

# Columns of the int64 ``info`` (n, 4) array every PnP kernel shares.
STATUS, ITERATIONS, FLAGS, COUNT = 0, 1, 2, 3
# Bits of info[:, FLAGS]; GLOBAL marks, between two kernels, a problem SQPnP's one-start case
# hands to its global search.
CONVERGED, PLANAR, AMBIGUOUS, GLOBAL = 1, 2, 4, 8


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _spread(x: Array, j: int) -> tuple[float, float, float, float]:
    """Line and plane tests of the points x[j] (N, 3): (spread, off-line, off-plane, big).

    The spread is the largest distance from the centroid c, reached in the direction u; off-line
    the largest distance from the line c + s u; off-plane the largest distance from the plane
    through that line and the point farthest from it; big the largest |coordinate|."""
    m = x.shape[1]
    c0 = c1 = c2 = 0.0
    big = 0.0
    for n in range(m):
        a, b, c = x[j, n, 0], x[j, n, 1], x[j, n, 2]
        c0 += a
        c1 += b
        c2 += c
        big = max(big, abs(a), abs(b), abs(c))
    c0, c1, c2 = c0 / m, c1 / m, c2 / m
    far = 0
    s2 = -1.0
    for n in range(m):
        d2 = (x[j, n, 0] - c0) ** 2 + (x[j, n, 1] - c1) ** 2 + (x[j, n, 2] - c2) ** 2
        if d2 > s2:
            s2 = d2
            far = n
    if not s2 > 0.0:
        return 0.0, 0.0, 0.0, big
    s = math.sqrt(s2)
    u0, u1, u2 = (x[j, far, 0] - c0) / s, (x[j, far, 1] - c1) / s, (x[j, far, 2] - c2) / s
    off2 = 0.0
    w0 = w1 = w2 = 0.0
    for n in range(m):
        d0, d1, d2 = x[j, n, 0] - c0, x[j, n, 1] - c1, x[j, n, 2] - c2
        along = d0 * u0 + d1 * u1 + d2 * u2
        e0, e1, e2 = d0 - along * u0, d1 - along * u1, d2 - along * u2
        e = e0 * e0 + e1 * e1 + e2 * e2
        if e > off2:
            off2 = e
            w0, w1, w2 = e0, e1, e2
    off = math.sqrt(off2)
    if not off > 0.0:
        return s, 0.0, 0.0, big
    # The normal of the plane spanned by u and the off-line direction w.
    n0, n1, n2 = (u1 * w2 - u2 * w1) / off, (u2 * w0 - u0 * w2) / off, (u0 * w1 - u1 * w0) / off
    flat = 0.0
    for n in range(m):
        d = (x[j, n, 0] - c0) * n0 + (x[j, n, 1] - c1) * n1 + (x[j, n, 2] - c2) * n2
        flat = max(flat, abs(d))
    return s, off, flat, big


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _image_line(xn: Array) -> tuple[float, float]:
    """(spread, off-line) of the 2D points xn (N, 2), as in :func:`_spread`."""
    m = xn.shape[0]
    c0 = c1 = 0.0
    for n in range(m):
        c0 += xn[n, 0]
        c1 += xn[n, 1]
    c0, c1 = c0 / m, c1 / m
    far = 0
    s2 = -1.0
    for n in range(m):
        d2 = (xn[n, 0] - c0) ** 2 + (xn[n, 1] - c1) ** 2
        if d2 > s2:
            s2 = d2
            far = n
    if not s2 > 0.0:
        return 0.0, 0.0
    s = math.sqrt(s2)
    u0, u1 = (xn[far, 0] - c0) / s, (xn[far, 1] - c1) / s
    off = 0.0
    for n in range(m):
        off = max(off, abs((xn[n, 0] - c0) * u1 - (xn[n, 1] - c1) * u0))
    return s, off


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def plane_frame(p: Array, j: int, frame: Array, centroid: Array) -> float:
    """Principal axes of the points p[j] (N, 3): rows e1, e2, e1 x e2 of ``frame`` (a rotation),
    in decreasing order of spread, and their ``centroid``. Returns the largest distance from the
    plane through the centroid spanned by e1, e2."""
    m = p.shape[1]
    for a in range(3):
        s = 0.0
        for n in range(m):
            s += p[j, n, a]
        centroid[a] = s / m
    cov = np.zeros((3, 3))
    for n in range(m):
        d0 = p[j, n, 0] - centroid[0]
        d1 = p[j, n, 1] - centroid[1]
        d2 = p[j, n, 2] - centroid[2]
        cov[0, 0] += d0 * d0
        cov[0, 1] += d0 * d1
        cov[0, 2] += d0 * d2
        cov[1, 1] += d1 * d1
        cov[1, 2] += d1 * d2
        cov[2, 2] += d2 * d2
    vec = np.empty((3, 3))
    eigh_jacobi(cov, vec)
    # The eigenvectors of the two largest eigenvalues span the plane.
    k0, k1, k2 = 0, 1, 2
    if cov[k0, k0] < cov[k1, k1]:
        k0, k1 = k1, k0
    if cov[k1, k1] < cov[k2, k2]:
        k1, k2 = k2, k1
    if cov[k0, k0] < cov[k1, k1]:
        k0, k1 = k1, k0
    for a in range(3):
        frame[0, a] = vec[a, k0]
        frame[1, a] = vec[a, k1]
    frame[2, 0] = frame[0, 1] * frame[1, 2] - frame[0, 2] * frame[1, 1]
    frame[2, 1] = frame[0, 2] * frame[1, 0] - frame[0, 0] * frame[1, 2]
    frame[2, 2] = frame[0, 0] * frame[1, 1] - frame[0, 1] * frame[1, 0]
    off = 0.0
    for n in range(m):
        d = ((p[j, n, 0] - centroid[0]) * frame[2, 0] + (p[j, n, 1] - centroid[1]) * frame[2, 1]
             + (p[j, n, 2] - centroid[2]) * frame[2, 2])
        off = max(off, abs(d))
    return off


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def classify_one(xn: Array, p: Array, j: int, rank_tol: float,
                 planar_tol: float) -> tuple[int, bool, float]:
    """(status, planar, largest |coordinate|) of the problem with normalised image points xn and
    world points p[j]."""
    m = xn.shape[0]
    for n in range(m):
        if not (math.isfinite(xn[n, 0]) and math.isfinite(xn[n, 1])
                and math.isfinite(p[j, n, 0]) and math.isfinite(p[j, n, 1])
                and math.isfinite(p[j, n, 2])):
            return NONFINITE, False, 1.0
    spread, off, flat, big = _spread(p, j)
    if not spread > rank_tol * big:
        return COINCIDENT, False, big
    if not off > rank_tol * spread:
        return COLLINEAR, False, big
    spread_i, off_i = _image_line(xn)
    if not off_i > rank_tol * spread_i:
        return IMAGE_COLLINEAR, False, big
    return OK, flat <= planar_tol * spread, big


# World points whose largest |coordinate| lies beyond 2^+-UNIT_RANGE are scaled into that range;
# subnormal ones (binary exponent <= MIN_NORMAL) carry too few digits for a pose and are not.
UNIT_RANGE = 8
MIN_NORMAL = int(np.finfo(np.float64).minexp)  # frexp's exponent of the smallest normal is one more


@njit(cache=True)
def classify(u: Array, p: Array, cam: Array, rank_tol: float, planar_tol: float,
             info: NDArray[np.int64]) -> bool:
    """info[i, STATUS] and the PLANAR bit of info[i, FLAGS] for each problem (pixels u (n, N, 2),
    world points p (n or 1, N, 3), camera (fx, fy, cx, cy, skew)). Returns whether the largest
    |world coordinate| of some problem lies beyond 2^+-UNIT_RANGE (and is not subnormal)."""
    m = u.shape[1]
    xn = np.empty((m, 2))
    one = p.shape[0] == 1
    beyond = False
    for i in range(u.shape[0]):
        _rep.normalise(u, i, cam, xn)
        status, planar, big = classify_one(xn, p, 0 if one else i, rank_tol, planar_tol)
        info[i, STATUS] = status
        info[i, ITERATIONS] = 0
        info[i, FLAGS] = PLANAR if planar else 0
        info[i, COUNT] = 0
        e = math.frexp(big)[1]
        beyond |= big > 0.0 and (e > UNIT_RANGE or MIN_NORMAL < e < -UNIT_RANGE)
    return beyond


def classify_scaled(u: Array, p: Array, cam: Array, rank_tol: float, planar_tol: float,
                    info: NDArray[np.int64]) -> tuple[Array, Array | None]:
    """``classify``, with the world points of each problem whose largest |coordinate| lies beyond
    2^+-8 scaled by a power of two (exactly) into that range, so that every solver is
    scale-invariant: the degeneracy tests would otherwise over- or underflow beyond about
    1e+-154, and Levenberg-Marquardt's damping (one mu for rotation and translation) and
    Haralick's iterations meet the world's unit.

    Returns the points (a scaled copy, or p itself) and the scale of each row of p (None when
    nothing was scaled): the pose of the scaled points has its translation times that scale."""
    if not classify(u, p, cam, rank_tol, planar_tol, info):
        return p, None
    with np.errstate(invalid="ignore"):
        exponent = np.frexp(np.abs(p).max(axis=(1, 2)))[1].astype(np.int64)
    shift = np.where(exponent > MIN_NORMAL, exponent - np.clip(exponent, -UNIT_RANGE, UNIT_RANGE), 0)
    scaled = np.ldexp(p, -shift[:, None, None])
    if (info[:, STATUS] != OK).any():  # the tests may have over- or underflowed
        classify(u, scaled, cam, rank_tol, planar_tol, info)
    return scaled, np.ldexp(1.0, shift)
