"""Point stencils shared by the level-set kernels (numba, inlined into callers).

All take a flat padded field, a flat index ``p`` and the stride ``s`` of one
axis (see ``padded``).  Differences are returned in field units per node
spacing; callers scale by ``1 / spacing``.
"""
import math

import numpy as np
from numba import njit

ENO2 = 2
WENO5 = 5
SCHEMES = {"eno2": ENO2, "weno5": WENO5}


@njit(cache=True, inline="always")
def _weno5(v1, v2, v3, v4, v5):
    """Jiang-Peng WENO5 combination of five consecutive one-sided differences."""
    eps = 1e-6 * max(v1 * v1, v2 * v2, v3 * v3, v4 * v4, v5 * v5) + 1e-99
    s1 = 13.0 / 12.0 * (v1 - 2.0 * v2 + v3) ** 2 + 0.25 * (v1 - 4.0 * v2 + 3.0 * v3) ** 2
    s2 = 13.0 / 12.0 * (v2 - 2.0 * v3 + v4) ** 2 + 0.25 * (v2 - v4) ** 2
    s3 = 13.0 / 12.0 * (v3 - 2.0 * v4 + v5) ** 2 + 0.25 * (3.0 * v3 - 4.0 * v4 + v5) ** 2
    a1 = 0.1 / (s1 + eps) ** 2
    a2 = 0.6 / (s2 + eps) ** 2
    a3 = 0.3 / (s3 + eps) ** 2
    total = a1 + a2 + a3
    return (a1 * (v1 / 3.0 - 7.0 * v2 / 6.0 + 11.0 * v3 / 6.0)
            + a2 * (-v2 / 6.0 + 5.0 * v3 / 6.0 + v4 / 3.0)
            + a3 * (v3 / 3.0 + 5.0 * v4 / 6.0 - v5 / 6.0)) / total


@njit(cache=True, inline="always")
def _smaller(a, b):
    return a if abs(a) <= abs(b) else b


@njit(cache=True, inline="always")
def one_sided_differences(phi, p, s, scheme):
    """Backward and forward differences (D-, D+) at ``p`` along one axis, ENO2 or WENO5."""
    s2 = s + s  # not 2 * s: p and s may be unsigned (see upwind_squares), and 2 is signed
    s3 = s2 + s
    if scheme == WENO5:
        d_m3 = phi[p - s2] - phi[p - s3]
        d_m2 = phi[p - s] - phi[p - s2]
        d_m1 = phi[p] - phi[p - s]
        d_p1 = phi[p + s] - phi[p]
        d_p2 = phi[p + s2] - phi[p + s]
        d_p3 = phi[p + s3] - phi[p + s2]
        return (_weno5(d_m3, d_m2, d_m1, d_p1, d_p2),
                _weno5(d_p3, d_p2, d_p1, d_m1, d_m2))
    second_m = phi[p] - 2.0 * phi[p - s] + phi[p - s2]
    second_c = phi[p + s] - 2.0 * phi[p] + phi[p - s]
    second_p = phi[p + s2] - 2.0 * phi[p + s] + phi[p]
    return (phi[p] - phi[p - s] + 0.5 * _smaller(second_m, second_c),
            phi[p + s] - phi[p] - 0.5 * _smaller(second_c, second_p))


@njit(cache=True, inline="always")
def godunov_term(backward, forward, speed_positive):
    """One axis' contribution to the Godunov upwind |grad phi|^2."""
    if speed_positive:
        return max(max(backward, 0.0) ** 2, min(forward, 0.0) ** 2)
    return max(min(backward, 0.0) ** 2, max(forward, 0.0) ** 2)


@njit(cache=True, inline="always")
def upwind_squares(phi, nodes, first, stop, strides, scheme, speed_positive, direction, acc):
    """Godunov upwind |grad phi|^2 (node units) at ``nodes[first:stop]``, into ``acc[:stop - first]``.

    With WENO5 the nodes are taken in runs of consecutive flat indices
    (neighbours along the last axis), each run one axis at a time by
    ``_add_weno5_upwind_squares``, whose loop LLVM vectorises: the WENO5 weights'
    divisions, most of a time step's work, then go four nodes at a time.
    Each node gets the same operations in the same order as one at a time
    (0 + x + y (+ z)), so the result is the same bit for bit.  The upwind
    side is that of a positive speed where ``speed_positive``, or, if
    ``direction`` is given (an array; None otherwise), where ``direction`` > 0
    at the node; runs then also break where that sign changes.
    """
    if scheme != WENO5:  # ENO2 is cheap per node: runs and calls would cost more than they save
        for j in range(first, stop):
            p = nodes[j]
            positive = speed_positive if direction is None else direction[p] > 0.0
            total = 0.0
            for k in range(strides.shape[0]):
                backward, forward = one_sided_differences(phi, p, strides[k], ENO2)
                total += godunov_term(backward, forward, positive)
            acc[j - first] = total
        return
    acc[:stop - first] = 0.0
    j = first
    while j < stop:
        start = nodes[j]
        positive = speed_positive if direction is None else direction[start] > 0.0
        end = j + 1
        while end < stop and nodes[end] == start + (end - j) and (
                direction is None or (direction[nodes[end]] > 0.0) == positive):
            end += 1
        for k in range(strides.shape[0]):
            _add_weno5_upwind_squares(phi, acc[j - first:end - first], np.uint64(start),
                                      np.uint64(strides[k]), positive)
        j = end


@njit(cache=True, error_model="numpy")
def _add_weno5_upwind_squares(phi, acc, start, stride, speed_positive):
    """acc[i] += one axis' Godunov term (WENO5) at node start + i, for every i of ``acc``.

    Kept a function of its own (not inlined into a bigger loop), with unsigned
    indices (numba's wraparound test for negative ones is a branch) and IEEE
    division (``error_model='numpy'``: no zero-division test; no divisor here
    is zero), so that this loop is vectorised.
    """
    for i in range(acc.shape[0]):
        backward, forward = one_sided_differences(phi, start + np.uint64(i), stride, WENO5)
        acc[i] += godunov_term(backward, forward, speed_positive)


@njit(cache=True, inline="always")
def curvature_and_gradient(phi, p, strides):
    """Mean curvature div(grad phi / |grad phi|) and |grad phi| by central differences.

    Both in units of one node spacing (curvature times spacing, gradient times
    spacing per field unit).  Where the central gradient vanishes (a kink) the
    curvature is taken as zero.  The strides are unrolled for each dimension
    (the kernels' largest share of work), with one formula for both.
    """
    if strides.shape[0] == 3:
        return _curvature_3d(phi, p, strides[0], strides[1], strides[2])
    return _curvature_2d(phi, p, strides[0], strides[1])


@njit(cache=True, inline="always")
def _curvature_from_derivatives(gx, gy, gz, hxx, hyy, hzz, hxy, hxz, hyz):
    """Curvature and |grad phi| from the central first and second derivatives (z terms zero in 2D)."""
    norm_sq = 0.0 + gx * gx + gy * gy + gz * gz
    if norm_sq < 1e-12:
        return 0.0, math.sqrt(norm_sq)
    numerator = 0.0
    numerator -= gx * gx * hxx
    numerator -= gx * gy * hxy
    numerator -= gx * gz * hxz
    numerator += norm_sq * hxx
    numerator -= gy * gx * hxy
    numerator -= gy * gy * hyy
    numerator -= gy * gz * hyz
    numerator += norm_sq * hyy
    numerator -= gz * gx * hxz
    numerator -= gz * gy * hyz
    numerator -= gz * gz * hzz
    numerator += norm_sq * hzz
    norm = math.sqrt(norm_sq)
    return numerator / (norm_sq * norm), norm


@njit(cache=True, inline="always")
def _curvature_3d(phi, p, sx, sy, sz):
    centre = phi[p]
    xp, xm, yp, ym, zp, zm = phi[p + sx], phi[p - sx], phi[p + sy], phi[p - sy], phi[p + sz], phi[p - sz]
    return _curvature_from_derivatives(
        0.5 * (xp - xm), 0.5 * (yp - ym), 0.5 * (zp - zm),
        xp - 2.0 * centre + xm, yp - 2.0 * centre + ym, zp - 2.0 * centre + zm,
        0.25 * (phi[p + sy + sx] - phi[p + sy - sx] - phi[p - sy + sx] + phi[p - sy - sx]),
        0.25 * (phi[p + sz + sx] - phi[p + sz - sx] - phi[p - sz + sx] + phi[p - sz - sx]),
        0.25 * (phi[p + sz + sy] - phi[p + sz - sy] - phi[p - sz + sy] + phi[p - sz - sy]))


@njit(cache=True, inline="always")
def _curvature_2d(phi, p, sx, sy):
    centre = phi[p]
    xp, xm, yp, ym = phi[p + sx], phi[p - sx], phi[p + sy], phi[p - sy]
    return _curvature_from_derivatives(
        0.5 * (xp - xm), 0.5 * (yp - ym), 0.0,
        xp - 2.0 * centre + xm, yp - 2.0 * centre + ym, 0.0,
        0.25 * (phi[p + sy + sx] - phi[p + sy - sx] - phi[p - sy + sx] + phi[p - sy - sx]), 0.0, 0.0)
