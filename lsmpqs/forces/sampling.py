"""Numba kernels of the force integrals: the gas indicator on a grain's surface, read from phi off the surface.

The method is described in the docstring of ``lsmpqs.forces``.
"""
import math

import numpy as np
from numba import njit


@njit(cache=True)
def weighted_sum(weights, vectors):
    """sum_k weights[k] vectors[k] in index order: the same bits whatever BLAS and its thread count.

    Replaces ``weights @ vectors``: OpenBLAS splits a gemv of more than 9216
    elements over its threads and adds the partial sums in another order, so
    the last bits of a quadrature of 3072 or more points depended on
    OMP_NUM_THREADS / OPENBLAS_NUM_THREADS and on the machine's core count.
    """
    out = np.zeros(vectors.shape[1])
    for k in range(weights.shape[0]):
        w = weights[k]
        for a in range(vectors.shape[1]):
            out[a] += w * vectors[k, a]
    return out


@njit(cache=True, inline="always")
def _smooth_step(x):
    """C1 smoothed Heaviside on [-1, 1] and its derivative."""
    if x <= -1.0:
        return 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0
    return 0.5 * (1.0 + x + math.sin(math.pi * x) / math.pi), 0.5 * (1.0 + math.cos(math.pi * x))


@njit(cache=True)
def fold_into_grid(point, origin, spacing, shape, folded, sign):
    """Reflect a world point into the grid about the first and last node of every axis.

    Writes the folded voxel coordinates into ``folded`` and, into ``sign``,
    +1 or -1 per axis: the derivative of the fold (for carrying gradients back).
    """
    for a in range(point.shape[0]):
        last = shape[a] - 1.0
        period = 2.0 * last
        u = (point[a] - origin[a]) / spacing
        u = u - period * math.floor(u / period)
        if u > last:
            folded[a] = period - u
            sign[a] = -1.0
        else:
            folded[a] = u
            sign[a] = 1.0


@njit(cache=True)
def multilinear(values, shape, u):
    """Multilinear interpolation of a flat C-ordered node field at voxel coordinates ``u`` inside the grid."""
    dim = shape.shape[0]
    base = 0
    stride = 1
    # corner offsets and weights: axis a contributes index i_a or i_a + 1, weight 1 - t_a or t_a
    t0 = t1 = t2 = 0.0
    s0 = s1 = s2 = 0
    for a in range(dim - 1, -1, -1):
        i = min(max(int(math.floor(u[a])), 0), shape[a] - 2)
        t = min(max(u[a] - i, 0.0), 1.0)
        base += i * stride
        if a == 0:
            t0, s0 = t, stride
        elif a == 1:
            t1, s1 = t, stride
        else:
            t2, s2 = t, stride
        stride *= shape[a]
    if dim == 2:
        return ((1.0 - t0) * ((1.0 - t1) * values[base] + t1 * values[base + s1])
                + t0 * ((1.0 - t1) * values[base + s0] + t1 * values[base + s0 + s1]))
    low = ((1.0 - t1) * ((1.0 - t2) * values[base] + t2 * values[base + s2])
           + t1 * ((1.0 - t2) * values[base + s1] + t2 * values[base + s1 + s2]))
    high = ((1.0 - t1) * ((1.0 - t2) * values[base + s0] + t2 * values[base + s0 + s2])
            + t1 * ((1.0 - t2) * values[base + s0 + s1] + t2 * values[base + s0 + s1 + s2]))
    return (1.0 - t0) * low + t0 * high


@njit(cache=True)
def nearest_gas_beyond(phi, shape, origin, spacing, centre, reach, level):
    """True if phi > ``level`` at every node within ``reach`` of ``centre`` (folded into the grid) in its box."""
    dim = shape.shape[0]
    lo = np.empty(dim, dtype=np.int64)
    hi = np.empty(dim, dtype=np.int64)
    u = np.empty(dim)
    sign = np.empty(dim)
    fold_into_grid(centre, origin, spacing, shape, u, sign)
    for a in range(dim):
        lo[a] = max(int(math.floor(u[a] - reach / spacing)), 0)
        hi[a] = min(int(math.ceil(u[a] + reach / spacing)), shape[a] - 1)
    index = np.empty(dim, dtype=np.int64)
    for a in range(dim):
        index[a] = lo[a]
    while True:
        p = 0
        for a in range(dim):
            p = p * shape[a] + index[a]
        if phi[p] <= level:
            return False
        a = dim - 1
        while a >= 0:
            index[a] += 1
            if index[a] <= hi[a]:
                break
            index[a] = lo[a]
            a -= 1
        if a < 0:
            return True


@njit(cache=True)
def _penetration(x, centres, radii, members, skip, gradient):
    """max over grains j in ``members`` (except ``skip``) of r_j - |x - c_j|, and its gradient in ``gradient``."""
    dim = x.shape[0]
    best = -np.inf
    for a in range(dim):
        gradient[a] = 0.0
    for m in range(members.shape[0]):
        j = members[m]
        if j == skip:
            continue
        distance = 0.0
        for a in range(dim):
            distance += (x[a] - centres[j, a]) ** 2
        distance = math.sqrt(distance)
        depth = radii[j] - distance
        if depth > best:
            best = depth
            for a in range(dim):
                gradient[a] = -(x[a] - centres[j, a]) / distance if distance > 0.0 else 0.0
    return best


@njit(cache=True)
def unmasked_excess(phi, psi, shape, tolerance, layers):
    """e = phi - psi on the nodes, with the mask undone next to its edge.

    Where gas lies against a grain the solver's phi equals psi (e = 0), and
    the interface level set it replaced is lost.  Near a contact line that
    loses the linear growth of e across the edge of the masked nodes, and
    interpolating the kink would bias the contact line.  So each masked node
    (|e| <= ``tolerance``) next to unmasked ones gets the linear extrapolation
    2 e(n1) - e(n2) from the two nodes beyond it along each grid axis where
    both are known, averaged over the axes that allow it and kept <= 0 (a
    masked node is gas).  Repeated for ``layers`` layers; deeper masked nodes
    stay 0.  Box faces reflect, as everywhere.
    """
    dim = shape.shape[0]
    size = phi.shape[0]
    strides = np.empty(dim, dtype=np.int64)
    stride = 1
    for a in range(dim - 1, -1, -1):
        strides[a] = stride
        stride *= shape[a]
    excess = phi - psi
    known = np.abs(excess) > tolerance
    index = np.empty(dim, dtype=np.int64)
    for _ in range(layers):
        update = excess.copy()
        changed = known.copy()
        for p in range(size):
            if known[p]:
                continue
            rest = p
            for a in range(dim - 1, -1, -1):
                index[a] = rest % shape[a]
                rest //= shape[a]
            total = 0.0
            count = 0
            for a in range(dim):
                for side in (-1, 1):
                    q1 = index[a] + side
                    q2 = index[a] + 2 * side
                    last = shape[a] - 1
                    q1 = -q1 if q1 < 0 else (2 * last - q1 if q1 > last else q1)
                    q2 = -q2 if q2 < 0 else (2 * last - q2 if q2 > last else q2)
                    n1 = p + (q1 - index[a]) * strides[a]
                    n2 = p + (q2 - index[a]) * strides[a]
                    if known[n1] and known[n2]:
                        total += 2.0 * excess[n1] - excess[n2]
                        count += 1
            if count > 0:
                update[p] = min(total / count, 0.0)
                changed[p] = True
        excess = update
        known = changed
    return excess


@njit(cache=True)
def contact_variable(e1, e2, d1, d2, contact):
    """The indicator variable F(e1, e2) of the module doc (a length; < 0 gas, > 0 water).

    ``e1``, ``e2`` are the excesses phi - psi at distances ``d1`` < ``d2``
    outside the surface; ``contact`` = (film, film_slope, floor, ...) as
    built by ``_contact_parameters``.
    """
    film, film_slope, floor = contact[0], contact[1], contact[2]
    if e2 >= e1:
        surface = (d2 * e1 - d1 * e2) / (d2 - d1)    # A: e extrapolated to the surface
        rise = d1 * (e2 - e1) / (d2 - d1)            # b d1: growth of e over the inner distance
    else:
        # e falling outward fits no interface (a level-set defect): trust the outer, smaller excess
        surface, rise = e2, 0.0
    ratio = rise / (film_slope * d1)
    return d1 * (surface - film * math.exp(-ratio * ratio)) / (rise + floor)


@njit(cache=True)
def _gas_indicator(excess, shape, origin, spacing, centre, radius, normal, shells, contact, point, u, sign):
    """Smoothed gas indicator g and indicator variable F at the surface point of a grain with unit normal ``normal``.

    ``excess`` is the unmasked excess field (``unmasked_excess``), flat;
    ``point``, ``u``, ``sign`` are scratch arrays of length d.
    """
    dim = shape.shape[0]
    e1 = 0.0
    e2 = 0.0
    for s in range(2):
        for a in range(dim):
            point[a] = centre[a] + (radius + shells[s]) * normal[a]
        fold_into_grid(point, origin, spacing, shape, u, sign)
        if s == 0:
            e1 = multilinear(excess, shape, u)
        else:
            e2 = multilinear(excess, shape, u)
    f = contact_variable(e1, e2, shells[0], shells[1], contact)
    water, _ = _smooth_step(f / contact[3])
    return 1.0 - water, f


@njit(cache=True)
def _difference(excess, shape, origin, spacing, centre, radius, normal, tangent, step, shells, contact, point, u,
                sign, moved):
    """Central difference of g along the surface, per unit arc, at ``normal`` in the direction ``tangent``."""
    dim = shape.shape[0]
    difference = 0.0
    for side in (1.0, -1.0):
        norm = 0.0
        for a in range(dim):
            moved[a] = normal[a] + side * step / radius * tangent[a]
            norm += moved[a] ** 2
        norm = math.sqrt(norm)
        for a in range(dim):
            moved[a] /= norm
        g, _ = _gas_indicator(excess, shape, origin, spacing, centre, radius, moved, shells, contact, point, u, sign)
        difference += side * g
    # the two points are an angle 2 atan(step / R) apart
    return difference / (2.0 * radius * math.atan(step / radius))


@njit(cache=True)
def sample_surface(excess, shape, origin, spacing, centres, radii, grain, members, normals, shells, contact,
                   exposure_width, step, want_rim, want_line, gas, exposure, line_density, exposure_gradient):
    """Gas indicator g and exposure x at the quadrature points of one grain (see the module doc).

    Parameters
    ----------
    excess : 1D array
        ``unmasked_excess`` of phi, C order, on a grid of ``shape``, ``origin``, ``spacing``.
    centres, radii : arrays
        All grains; ``grain`` is the one sampled, ``members`` the grains near
        it (itself included) that may hide part of its surface.
    normals : (M, d) array
        Unit outward normals of the quadrature points.
    shells : (2,) array
        Sampling distances outside the surface.
    contact : array
        Parameters of the indicator, from ``_contact_parameters``.
    exposure_width : float
        Penetration depth into another grain over which x falls from 1 to 0.
    step : float
        Arc length of the central differences that give |grad_s g|.
    want_rim, want_line : bool
        Also fill ``exposure_gradient`` = grad_s x and ``line_density`` =
        |grad_s g| (otherwise they are left zero).

    Outputs, per quadrature point: ``gas`` (M,), ``exposure`` (M,),
    ``line_density`` (M,), ``exposure_gradient`` (M, d).
    """
    dim = shape.shape[0]
    point = np.empty(dim)
    u = np.empty(dim)
    sign = np.empty(dim)
    gradient = np.empty(dim)
    moved = np.empty(dim)
    basis = np.empty((dim - 1, dim))
    centre = centres[grain]
    radius = radii[grain]
    for k in range(normals.shape[0]):
        n = normals[k]
        gas[k] = 0.0
        line_density[k] = 0.0
        for a in range(dim):
            exposure_gradient[k, a] = 0.0
        exposure[k], slope = _exposure(centres, radii, grain, members, n, origin, spacing, shape, exposure_width,
                                       point, u, sign, gradient)
        if exposure[k] <= 0.0:
            continue
        if want_rim and slope > 0.0:
            dot = 0.0
            for a in range(dim):
                exposure_gradient[k, a] = -slope * 2.0 / exposure_width * sign[a] * gradient[a]
                dot += exposure_gradient[k, a] * n[a]
            for a in range(dim):
                exposure_gradient[k, a] -= dot * n[a]
        gas[k], f = _gas_indicator(excess, shape, origin, spacing, centre, radius, n, shells, contact, point, u,
                                   sign)
        if not want_line or abs(f) > contact[3] + 4.0 * step:
            continue   # F changes by less than 4 spacings per spacing of arc: no transition within reach
        # |grad_s g| by central differences along an orthonormal basis of the tangent plane
        _tangent_basis(n, basis)
        total = 0.0
        for count in range(dim - 1):
            total += _difference(excess, shape, origin, spacing, centre, radius, n, basis[count], step, shells,
                                 contact, point, u, sign, moved) ** 2
        line_density[k] = math.sqrt(total)


@njit(cache=True)
def _exposure(centres, radii, grain, members, n, origin, spacing, shape, exposure_width, point, u, sign, gradient):
    """Exposure x of the surface point of ``grain`` with normal ``n``, and the slope of its smooth step.

    Is the point inside another grain (or, beyond a face, inside this
    grain's image)?  Leaves the point folded into the grid in ``point``
    (its grid coordinates in ``u``, the fold's signs in ``sign``) and the
    penetration gradient in ``gradient``.
    """
    dim = shape.shape[0]
    centre = centres[grain]
    radius = radii[grain]
    for a in range(dim):
        point[a] = centre[a] + radius * n[a]
    fold_into_grid(point, origin, spacing, shape, u, sign)
    folded = False
    for a in range(dim):
        x = origin[a] + spacing * u[a]
        if abs(x - point[a]) > 1e-9 * spacing:
            folded = True
        point[a] = x
    # other grains: x falls from 1 to 0 over penetration depths -w/2 to w/2, centred on the rim;
    # this grain's own mirror image: over 0 to w, so that a grain centred on a face (its image
    # coincides with it, depth 0) keeps its whole surface
    depth = _penetration(point, centres, radii, members, grain, gradient)
    hidden, slope = _smooth_step(2.0 * depth / exposure_width)
    if folded:
        distance = 0.0
        for a in range(dim):
            distance += (point[a] - centre[a]) ** 2
        distance = math.sqrt(distance)
        own, own_slope = _smooth_step(2.0 * (radius - distance) / exposure_width - 1.0)
        if own > hidden:
            hidden, slope = own, own_slope
            for a in range(dim):
                gradient[a] = -(point[a] - centre[a]) / distance if distance > 0.0 else 0.0
    return 1.0 - hidden, slope


@njit(cache=True)
def _tangent_basis(n, basis):
    """Orthonormal basis (rows of ``basis``) of the plane normal to ``n``, by Gram-Schmidt from the
    coordinate axes other than the one closest to ``n``."""
    dim = n.shape[0]
    closest = 0
    for a in range(dim):
        if abs(n[a]) > abs(n[closest]):
            closest = a
    count = 0
    for axis in range(dim):
        if axis == closest:
            continue
        for a in range(dim):
            basis[count, a] = (1.0 if a == axis else 0.0) - n[axis] * n[a]
        for b in range(count):
            dot = 0.0
            for a in range(dim):
                dot += basis[count, a] * basis[b, a]
            for a in range(dim):
                basis[count, a] -= dot * basis[b, a]
        norm = 0.0
        for a in range(dim):
            norm += basis[count, a] ** 2
        norm = math.sqrt(norm)
        for a in range(dim):
            basis[count, a] /= norm
        count += 1
