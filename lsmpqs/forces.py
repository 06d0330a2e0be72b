"""Fluid forces on the grains: gas-contact fraction, gas-pressure force, surface-tension force.

For grain i with outward normal n_s, gas-covered surface G_i and contact
line L_i (docs/physics.md, "Fluid forces on a grain"):

    F_i = -Pc * int_{G_i} n_s dA + gamma * int_{L_i} t dl,
    t = cos(theta) nu + sin(theta) n_s,

nu being the surface tangent at L_i pointing away from G_i (t_away) and
theta the contact angle through water.  Uniform water pressure adds nothing
on a closed surface.  In 2D every quantity is per unit depth.

Method
------
Every integral is taken on the grain's exact circle or sphere by a fixed
quadrature (equal steps in angle in 2D; Gauss-Legendre in cos(polar angle)
times equal steps in azimuth in 3D) with points a fraction of a grid
spacing apart, never by counting voxels; the gas indicator g at each point
is smooth, so the integrals vary smoothly as grains and interface move and
converge under refinement.  g is read from phi off the surface:

1. The solver's phi is masked, phi = max(phi, psi), so on a grain surface
   it is >= 0 and says nothing.  The excess e = phi - psi (psi the grain
   level set on the nodes, as the solver masks with) is >= 0 and exactly 0
   wherever gas lies against a grain; there the interface level set that
   the mask replaced is lost, and e has a kink at the edge of the masked
   nodes.  ``unmasked_excess`` gives the first masked layers next to
   unmasked nodes the linear extrapolation of e along the grid lines, so e
   stays linear across a contact line instead of being kinked next to it.
2. e is read by multilinear interpolation at two distances outside the
   surface, d1 = 1 and d2 = 2 grid spacings (``SHELLS``), and extrapolated
   to the surface: A = (d2 e1 - d1 e2) / (d2 - d1) is the interface level
   set on the surface (< 0 gas, > 0 water) to second order.  One spacing is
   the least that keeps the inner sample a whole interpolation cell off the
   surface, two is as far as is safe in a throat four spacings wide (the
   narrowest the solver is meant to resolve) and keeps the error of the
   linear extrapolation on a meniscus of radius rho near
   d1 d2 sin^2(w) / (2 rho).
   Reading phi on a single shell instead (gas where phi(r + d) < 0) puts
   the contact line d cot(w) too far into the water for an interface
   meeting the grain at an angle w, and sqrt(2 d / curvature) for one
   tangent to it: some 10 degrees of arc at 20 nodes per radius.
3. The level set does not resolve water films much thinner than a grid
   spacing: at a contact line the solver's gas often stops a few tenths of
   a spacing short of the grain (e of 0.1 to 0.3 spacings where the gas in
   fact touches).  Such a film runs parallel to the grain, with little rise
   b d1 = d1 (e2 - e1) / (d2 - d1) of e along the normal, while an
   interface leaving the grain at an angle w has b = 1 - cos(w).  So the
   indicator variable is

       F = d1 (A - T) / (b d1 + floor),  T = film exp(-(b / (1 - cos w0))^2),

   water films flatter than w0 = ``FILM_ANGLE`` and thinner than ``FILM``
   count as gas.  The denominator makes F an arc length: its slope along
   the surface is about sin(w) / (1 - cos(w) + ``FLOOR``), between 0.8 and
   1.3 for interfaces at 30 to 120 degrees.  Where e falls outward
   (e2 < e1, which no interface shape gives) A = e2 is used.
4. g = 1 - S(F / ``SMOOTHING``), S a smoothed Heaviside rising from 0 at -1
   to 1 at +1 with a continuous derivative: symmetric about the contact
   line, so it moves no contact line.  Masked gas (F = -d1 film / floor =
   -1.6 spacings) is wholly gas.
5. Surface points inside another grain touch no fluid: the exposure
   x = 1 - S(2 depth / w), depth the penetration into the other grain and
   w = ``EXPOSURE_WIDTH`` spacings, takes them out, symmetric about the rim.
6. Box faces are mirror planes (``levelset.padded``): a sample outside the
   grid is folded back by reflection about the first and last node of each
   axis (scipy.ndimage's mode 'mirror'), and so is the extrapolation
   stencil of step 1.  A grain centred on a face thus sees the mirror image of the gas on
   its inner half, and a grain crossing a face off-centre has the part of
   its surface beyond the face hidden inside its own mirror image, like any
   overlap.

Then, with dA the quadrature weights,

- gas fraction r = int g x dA / |surface| (the hidden part counts in the
  surface); gas direction the unit vector of int g x (-n_s) dA;
- pressure = -Pc int g x n_s dA;
- the cos(theta) part of the tension by the identity for a sphere of radius
  R in d dimensions, int_{dG} nu dl = -((d - 1) / R) int_G n_s dA, applied to
  the exposed gas g x; the rim of a hidden patch is not contact line, so
  the term int g grad_s(x) dA that the identity counts there is taken out
  again (it is zero unless gas covers a grain contact);
- the sin(theta) part, int_L n_s dl = int x |grad_s g| n_s dA (coarea
  formula), with grad_s g by central differences over ``STEP`` spacings of
  arc.  Only this part is a line integral: it is skipped at theta = 0 and
  whenever surface tension is off.

A grain with no node closer than ``FAR`` spacings to gas around it is
skipped (its g is 0 at every point anyway).

Accuracy (tests/test_forces.py): against the closed forms of docs/physics.md on
gas caps cut by planes, the contact line lands within a few hundredths of a
spacing and the forces within 0.1 % at 20 nodes per radius in 2D and 0.6 %
at 12 in 3D.  On the solver's zero-contact-angle menisci the level set itself
puts the contact lines about a spacing into the water from where a circle of
radius 1/C tangent to the grains would touch them.
"""
from dataclasses import dataclass
from functools import lru_cache
import math

import numpy as np
from numba import njit

from .geometry import mask_level_set

SHELLS = (1.0, 2.0)        # sampling distances outside the surface, grid spacings
FILM = 0.4                 # water films parallel to a grain and thinner than this (grid spacings) count as gas
FILM_ANGLE = 18.0          # degrees: an interface within about this angle of the surface is film-like
FLOOR = 0.25               # grid spacings added to the denominator of F: bounds its slope
SMOOTHING = 0.5            # half-width of the smoothed Heaviside, grid spacings of arc length
STEP = 0.1                 # arc length of the central differences of g, grid spacings
MASK_TOLERANCE = 1e-6      # |phi - psi| below this (grid spacings) marks a node masked by a grain
UNMASK_LAYERS = 2          # layers of masked nodes given back an extrapolated interface level set
EXPOSURE_WIDTH = 0.5       # depth in grid spacings over which a surface point inside another grain fades out
FAR = 6.0                  # grid spacings of water around a grain that prove it touches no gas
DEFAULT_QUADRATURE = {2: 8.0, 3: 3.0}   # quadrature points per grid spacing of arc on the largest grain


@dataclass(frozen=True)
class GrainForces:
    """Per-grain fluid loads from one interface state (see module doc for definitions).

    Attributes
    ----------
    gas_fraction : (N,) ndarray
        r_i = |G_i| / |surface of grain i|, in [0, 1].
    gas_direction : (N, d) ndarray
        Unit vector of the integral of -n_s over G_i (away from the gas);
        zero where a grain touches no gas or is covered uniformly.
    pressure : (N, d) ndarray
        Gas-pressure force -Pc * int_{G_i} n_s dA; zero when not simulated.
    tension : (N, d) ndarray
        Surface-tension force gamma * int_{L_i} t dl; zero when not simulated.
    total : (N, d) ndarray
        pressure + tension.
    """

    gas_fraction: np.ndarray
    gas_direction: np.ndarray
    pressure: np.ndarray
    tension: np.ndarray
    total: np.ndarray


def grain_forces(phi, grid, packing, pc, gamma, contact_angle=0.0, gas_pressure=True, surface_tension=True,
                 quadrature=None):
    """Gas-contact fraction and gas-pressure and surface-tension forces on every grain.

    Parameters
    ----------
    phi : ndarray of ``grid.shape``
        Interface level set on the grid nodes, < 0 in gas, close to a signed
        distance near the grains (as ``PQSSolver.phi``, masked by the grains
        or not).
    grid : Grid
    packing : Packing
        Same dimension as the grid; forces are in its units (2D: per unit depth).
    pc : float
        Capillary pressure p_gas - p_water (gamma * C).
    gamma : float
        Gas/water interfacial tension, >= 0.
    contact_angle : float
        Contact angle through water, radians, in [0, pi].
    gas_pressure, surface_tension : bool
        Which forces to compute; a term not asked for is zero and is not computed.
    quadrature : float, optional
        Quadrature points per grid spacing of arc length on the largest grain
        (default 8 in 2D, 3 in 3D).  Smaller grains get the same points, so
        more per spacing.

    Returns
    -------
    GrainForces

    Notes
    -----
    The method (two-shell sampling outside the masked surface, smoothed gas
    indicator, mirror faces) is described in the module docstring.
    """
    phi, dim = _check(phi, grid, packing, pc, gamma, contact_angle, quadrature)
    want_tension = bool(surface_tension) and gamma > 0
    want_line = want_tension and math.sin(contact_angle) > 1e-12     # the sin(theta) part
    area, gas_normal, rim, line_normal = _surface_integrals(
        phi, grid, packing, DEFAULT_QUADRATURE[dim] if quadrature is None else float(quadrature),
        want_tension, want_line)
    n = packing.n_grains
    surface = (2.0 * np.pi if dim == 2 else 4.0 * np.pi) * packing.radii ** (dim - 1)
    length = np.linalg.norm(gas_normal, axis=1)
    uniform = length <= 1e-9 * surface
    direction = np.where(uniform[:, None], 0.0, -gas_normal / np.where(uniform, 1.0, length)[:, None])
    pressure = -pc * gas_normal if gas_pressure else np.zeros((n, dim))
    tension = np.zeros((n, dim))
    if want_tension:
        tension = gamma * math.cos(contact_angle) * (-(dim - 1) / packing.radii[:, None] * gas_normal + rim)
        if want_line:
            tension = tension + gamma * math.sin(contact_angle) * line_normal
    return GrainForces(gas_fraction=np.clip(area / surface, 0.0, 1.0), gas_direction=direction,
                       pressure=pressure, tension=tension, total=pressure + tension)


def _surface_integrals(phi, grid, packing, per_spacing, want_rim, want_line):
    """Per grain: int g x dA, int g x n dA, int g grad_s(x) dA, int x |grad_s g| n dA (module doc).

    The last two are computed only when asked for (zero otherwise).
    """
    dim = packing.dim
    dx = float(grid.spacing)
    n = packing.n_grains
    area, gas_normal = np.zeros(n), np.zeros((n, dim))
    rim, line_normal = np.zeros((n, dim)), np.zeros((n, dim))
    normals, weights = unit_sphere_quadrature(dim, _quadrature_size(dim, packing.radii.max() / dx * per_spacing))
    shape = np.array(grid.shape, dtype=np.int64)
    origin = np.array(grid.origin, dtype=np.float64)
    flat = np.ascontiguousarray(phi, dtype=np.float64).ravel()
    # a grain with no node within FAR spacings of gas anywhere near it touches no gas: g = 0 exactly
    near_gas = [not nearest_gas_beyond(flat, shape, origin, dx, packing.centres[i],
                                       packing.radii[i] + (SHELLS[1] + 2.0) * dx, FAR * dx) for i in range(n)]
    if not any(near_gas):
        return area, gas_normal, rim, line_normal
    psi = mask_level_set(packing, grid, reach=(SHELLS[1] + 3.0) * dx)
    excess = unmasked_excess(flat, psi.ravel(), shape, MASK_TOLERANCE * dx, UNMASK_LAYERS)
    start, neighbours = _neighbours(grid, packing, dx)
    shells = np.array(SHELLS) * dx
    contact = _contact_parameters(dx)
    m = len(weights)
    gas, exposure, density, exposure_gradient = np.empty(m), np.empty(m), np.empty(m), np.empty((m, dim))
    for i in np.flatnonzero(near_gas):
        sample_surface(excess, shape, origin, dx, packing.centres, packing.radii, i, neighbours[start[i]:start[i + 1]],
                       normals, shells, contact, EXPOSURE_WIDTH * dx, STEP * dx, want_rim, want_line, gas,
                       exposure, density, exposure_gradient)
        w = weights * packing.radii[i] ** (dim - 1)
        covered = w * gas * exposure
        # fixed-order sums (not BLAS gemv, whose rounding depends on its thread count: OMP_NUM_THREADS)
        area[i] = covered.sum()
        gas_normal[i] = weighted_sum(covered, normals)
        if want_rim:
            rim[i] = weighted_sum(w * gas, exposure_gradient)
        if want_line:
            line_normal[i] = weighted_sum(w * exposure * density, normals)
    return area, gas_normal, rim, line_normal


def _check(phi, grid, packing, pc, gamma, contact_angle, quadrature):
    dim = packing.dim
    if grid.dim != dim:
        raise ValueError(f"a {dim}D packing on a {grid.dim}D grid")
    phi = np.asarray(phi)
    if phi.shape != tuple(grid.shape):
        raise ValueError(f"phi has shape {phi.shape}, the grid has {tuple(grid.shape)} nodes")
    if not np.issubdtype(phi.dtype, np.number) or np.issubdtype(phi.dtype, np.complexfloating):
        raise ValueError(f"phi must hold real numbers, got dtype {phi.dtype}")
    if min(grid.shape) < 2:
        raise ValueError(f"the grid needs at least 2 nodes along every axis, got shape {tuple(grid.shape)}")
    if not (np.isfinite(grid.spacing) and grid.spacing > 0):
        raise ValueError(f"grid spacing must be positive, got {grid.spacing}")
    bad = ~np.isfinite(phi)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"phi is not finite at node {where} ({phi[where]}); {int(bad.sum())} such nodes")
    for name, value in (("pc", pc), ("gamma", gamma), ("contact_angle", contact_angle)):
        if not (isinstance(value, (int, float, np.integer, np.floating)) and np.isfinite(value)):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    if gamma < 0:
        raise ValueError(f"gamma (interfacial tension) must be >= 0, got {gamma}")
    if not 0.0 <= contact_angle <= math.pi:
        raise ValueError(f"contact_angle must be in [0, pi] radians, got {contact_angle}"
                         + (" (degrees? convert with math.radians)" if contact_angle > math.pi else ""))
    if quadrature is not None and not (isinstance(quadrature, (int, float, np.integer, np.floating))
                                       and np.isfinite(quadrature) and quadrature > 0):
        raise ValueError(f"quadrature (points per grid spacing of arc) must be a positive number, got {quadrature!r}")
    return phi, dim


def _contact_parameters(spacing):
    """The ``contact`` array of ``sample_surface`` for a grid spacing."""
    return np.array([FILM * spacing, 1.0 - math.cos(math.radians(FILM_ANGLE)), FLOOR * spacing, SMOOTHING * spacing])


def _quadrature_size(dim, points_per_radius):
    """Points around the circle (2D) or Gauss-Legendre rings (3D) for a point spacing of 1 / points_per_radius."""
    if dim == 2:
        return max(16, int(math.ceil(2.0 * math.pi * points_per_radius)))
    return max(8, int(math.ceil(math.pi * points_per_radius)))


@lru_cache(maxsize=16)
def unit_sphere_quadrature(dim, size):
    """Quadrature on the unit circle (2D) or sphere (3D): unit normals (M, d) and weights (M,).

    2D: ``size`` equal steps in angle, offset by half a step (the periodic
    trapezoid rule).  3D: ``size`` Gauss-Legendre nodes in cos(polar angle)
    times ``2 * size`` equal steps in azimuth.  The weights sum to the
    circumference 2 pi or the area 4 pi.  The arrays are shared: do not modify them.
    """
    if dim == 2:
        angle = 2.0 * np.pi * (np.arange(size) + 0.5) / size
        normals = np.column_stack([np.cos(angle), np.sin(angle)])
        weights = np.full(size, 2.0 * np.pi / size)
    elif dim == 3:
        z, w = np.polynomial.legendre.leggauss(size)
        azimuth = 2.0 * np.pi * (np.arange(2 * size) + 0.5) / (2 * size)
        zz, aa = np.meshgrid(z, azimuth, indexing="ij")
        ring = np.sqrt(1.0 - zz ** 2)
        normals = np.column_stack([(ring * np.cos(aa)).ravel(), (ring * np.sin(aa)).ravel(), zz.ravel()])
        weights = np.repeat(w * (np.pi / size), 2 * size)
    else:
        raise ValueError(f"dim must be 2 or 3, got {dim}")
    normals.setflags(write=False)
    weights.setflags(write=False)
    return normals, weights


def _fold_points(points, grid):
    """World points reflected into the grid (numpy twin of the kernel's fold)."""
    origin = np.asarray(grid.origin, dtype=float)
    last = np.array(grid.shape, dtype=float) - 1.0
    u = (np.asarray(points, dtype=float) - origin) / grid.spacing
    u = np.mod(u, 2.0 * last)
    u = np.where(u > last, 2.0 * last - u, u)
    return origin + grid.spacing * u


def _neighbours(grid, packing, reach):
    """For each grain, the grains that may hide part of its surface (itself included), as CSR arrays.

    Those are the grains within ``reach`` of its surface as folded into the
    grid.  Folding is a reflection per axis and moves no two points apart, so
    the folded surface lies within its radius of the folded centre.
    """
    from scipy.spatial import cKDTree

    centres, radii = packing.centres, packing.radii
    folded = _fold_points(centres, grid)
    tree = cKDTree(centres)
    found = tree.query_ball_point(folded, radii + reach + radii.max())
    lists = []
    for i, candidates in enumerate(found):
        candidates = np.array(sorted(set(candidates) | {i}), dtype=np.int64)
        distance = np.linalg.norm(centres[candidates] - folded[i], axis=1)
        lists.append(candidates[(distance < radii[i] + reach + radii[candidates]) | (candidates == i)])
    start = np.zeros(len(lists) + 1, dtype=np.int64)
    start[1:] = np.cumsum([len(item) for item in lists])
    return start, np.concatenate(lists)


# --- kernels ---------------------------------------------------------------------------------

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
        # exposure: is the surface point inside another grain (or, beyond a face, inside this grain's image)?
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
        exposure[k] = 1.0 - hidden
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
        # |grad_s g| by central differences along an orthonormal basis of the tangent plane,
        # built by Gram-Schmidt from the coordinate axes other than the one closest to n
        closest = 0
        for a in range(dim):
            if abs(n[a]) > abs(n[closest]):
                closest = a
        count = 0
        total = 0.0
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
            total += _difference(excess, shape, origin, spacing, centre, radius, n, basis[count], step, shells,
                                 contact, point, u, sign, moved) ** 2
            count += 1
        line_density[k] = math.sqrt(total)
