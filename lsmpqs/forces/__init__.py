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

Accuracy: tests/test_forces_accuracy.py holds the forces on gas caps cut by
planes to the closed forms of docs/physics.md within 1 %.  What the forces
on the solver's own menisci are worth depends on how the level set places
the contact line, which sits about a spacing into the water from where a
circle of radius 1/C tangent to the grains would touch them.
"""
from dataclasses import dataclass
import math

import numpy as np

from ..geometry import mask_level_set
from .quadrature import hiding_neighbours, quadrature_size, unit_sphere_quadrature
from .sampling import nearest_gas_beyond, sample_surface, unmasked_excess, weighted_sum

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
        Contact angle through water, degrees, in [0, 180].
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
    theta = math.radians(contact_angle)
    want_line = want_tension and math.sin(theta) > 1e-12     # the sin(theta) part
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
        tension = gamma * math.cos(theta) * (-(dim - 1) / packing.radii[:, None] * gas_normal + rim)
        if want_line:
            tension = tension + gamma * math.sin(theta) * line_normal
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
    normals, weights = unit_sphere_quadrature(dim, quadrature_size(dim, packing.radii.max() / dx * per_spacing))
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
    start, neighbours = hiding_neighbours(grid, packing, dx)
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
    if not 0.0 <= contact_angle <= 180.0:
        raise ValueError(f"contact_angle is theta through water in degrees, in [0, 180]; got {contact_angle}")
    if quadrature is not None and not (isinstance(quadrature, (int, float, np.integer, np.floating))
                                       and np.isfinite(quadrature) and quadrature > 0):
        raise ValueError(f"quadrature (points per grid spacing of arc) must be a positive number, got {quadrature!r}")
    return phi, dim


def _contact_parameters(spacing):
    """The ``contact`` array of ``sample_surface`` for a grid spacing."""
    return np.array([FILM * spacing, 1.0 - math.cos(math.radians(FILM_ANGLE)), FLOOR * spacing, SMOOTHING * spacing])
