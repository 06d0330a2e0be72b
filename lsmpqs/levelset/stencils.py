"""Point stencils shared by the level-set kernels (numba, inlined into callers).

All take a flat padded field, a flat index ``p`` and the stride ``s`` of one
axis (see ``padded``).  Differences are returned in field units per node
spacing; callers scale by ``1 / spacing``.
"""
import math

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
    if scheme == WENO5:
        d_m3 = phi[p - 2 * s] - phi[p - 3 * s]
        d_m2 = phi[p - s] - phi[p - 2 * s]
        d_m1 = phi[p] - phi[p - s]
        d_p1 = phi[p + s] - phi[p]
        d_p2 = phi[p + 2 * s] - phi[p + s]
        d_p3 = phi[p + 3 * s] - phi[p + 2 * s]
        return (_weno5(d_m3, d_m2, d_m1, d_p1, d_p2),
                _weno5(d_p3, d_p2, d_p1, d_m1, d_m2))
    second_m = phi[p] - 2.0 * phi[p - s] + phi[p - 2 * s]
    second_c = phi[p + s] - 2.0 * phi[p] + phi[p - s]
    second_p = phi[p + 2 * s] - 2.0 * phi[p + s] + phi[p]
    return (phi[p] - phi[p - s] + 0.5 * _smaller(second_m, second_c),
            phi[p + s] - phi[p] - 0.5 * _smaller(second_c, second_p))


@njit(cache=True, inline="always")
def godunov_term(backward, forward, speed_positive):
    """One axis' contribution to the Godunov upwind |grad phi|^2."""
    if speed_positive:
        return max(max(backward, 0.0) ** 2, min(forward, 0.0) ** 2)
    return max(min(backward, 0.0) ** 2, max(forward, 0.0) ** 2)


@njit(cache=True, inline="always")
def curvature_and_gradient(phi, p, strides, gradient, hessian):
    """Mean curvature div(grad phi / |grad phi|) and |grad phi| by central differences.

    Both in units of one node spacing (curvature times spacing, gradient times
    spacing per field unit).  ``gradient`` (3,) and ``hessian`` (3, 3) are
    scratch arrays.  Where the central gradient vanishes (a kink) the
    curvature is taken as zero.
    """
    dim = strides.shape[0]
    centre = phi[p]
    for k in range(dim):
        s = strides[k]
        gradient[k] = 0.5 * (phi[p + s] - phi[p - s])
        hessian[k, k] = phi[p + s] - 2.0 * centre + phi[p - s]
        for m in range(k):
            t = strides[m]
            hessian[k, m] = 0.25 * (phi[p + s + t] - phi[p + s - t] - phi[p - s + t] + phi[p - s - t])
            hessian[m, k] = hessian[k, m]
    norm_sq = 0.0
    for k in range(dim):
        norm_sq += gradient[k] * gradient[k]
    if norm_sq < 1e-12:
        return 0.0, math.sqrt(norm_sq)
    numerator = 0.0
    for k in range(dim):
        for m in range(dim):
            numerator -= gradient[k] * gradient[m] * hessian[k, m]
        numerator += norm_sq * hessian[k, k]
    norm = math.sqrt(norm_sq)
    return numerator / (norm_sq * norm), norm
