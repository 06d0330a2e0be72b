"""Analytic entry curvatures of the throat between three equal spheres, and test helpers.

Mayer-Stowe-Princen (MS-P): the throat is treated as a prism whose cross-section
is the throat plane (the plane of the three sphere centres).  A meniscus of
radius r invades it when the force balance

    A_nw(r) = r (L_nw(r) + L_ns(r) cos theta)

holds, A_nw the gas area in the cross-section, L_nw the length of the
gas/water arcs, L_ns the length of the gas/solid arcs; the entry curvature
(sum of principal curvatures; the prismatic meniscus has one, 1/r) is 1/r.

Throat-plane geometry, centres c_i on an equilateral triangle of side
a = 2R + gap: each arc meniscus sits between two adjacent circles with its
centre M on the edge's perpendicular bisector, at distance d from both
centres (d = R + r for theta = 0) and d_m = sqrt(d^2 - (a/2)^2) from the edge
midpoint toward the centroid.  The gas lies inside the meniscus circles.  The
gas area is computed as the polygon c1 P M P' c2 P ... (P the contact points)
minus the solid sectors at the c_i plus the meniscus sectors at the M, by the
shoelace formula, so the same code serves theta > 0.  For theta = 0 this
reduces to

    A_nw = [sqrt(3)/4 a^2 - 3 (a/2) d_m] - 3 (R^2/2) phi_s + 3 (r^2/2) beta,
    beta = 2 asin(a / (2 (R + r))),  phi_s = pi/3 - 2 atan(2 d_m / a),
    L_nw = 3 r beta,  L_ns = 3 R phi_s,

and ``opening_area`` checks it independently: at theta = 0 the gas region is
the morphological opening of the pore cross-section by a disk of radius r,
rasterised on a fine grid.  For theta > 0 the meniscus meets the grain at
angle theta, so d^2 = R^2 + r^2 + 2 R r cos(theta) and the contact points turn
away from the line c-M by asin(R sin(theta)/d) at M and asin(r sin(theta)/d)
at c; that branch is checked only for reducing to theta = 0 and for lowering
C as theta grows.

Values (R = 1): MS-P C R = 11.320 for touching spheres (Haines 12.928),
8.196 for gap 0.1 (Haines 9.415), 6.406 for gap 0.2 (Haines 7.403).
"""
from dataclasses import dataclass
import math

import numpy as np

from lsmpqs import Packing


@dataclass(frozen=True)
class ThroatPlane:
    """Gas region in the throat plane for meniscus radius r."""

    area: float        # A_nw
    l_nw: float        # total length of the three meniscus arcs
    l_ns: float        # total length of the three gas-covered solid arcs
    beta: float        # angle of one meniscus arc
    phi_s: float       # angle of one gas-covered solid arc
    d_m: float         # distance of a meniscus centre from its edge midpoint


def side(R, gap):
    """Side a of the triangle of centres."""
    if R <= 0 or gap < 0:
        raise ValueError(f"need R > 0 and gap >= 0, got R={R}, gap={gap}")
    return 2.0 * R + gap


def inscribed_radius(R, gap):
    """Radius of the largest circle through the throat plane: r_t = a/sqrt(3) - R."""
    return side(R, gap) / math.sqrt(3.0) - R


def haines_curvature(R, gap):
    """Haines (inscribed sphere) entry curvature 2 / r_t."""
    return 2.0 / inscribed_radius(R, gap)


def _rotate(v, angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _centres(a):
    """Triangle of centres, counter-clockwise."""
    return np.array([[0.0, 0.0], [a, 0.0], [0.5 * a, 0.5 * math.sqrt(3.0) * a]])


def throat_plane(R, gap, r, theta=0.0):
    """Area and arc lengths of the gas region for meniscus radius r (see module doc)."""
    a = side(R, gap)
    d = math.sqrt(R * R + r * r + 2.0 * R * r * math.cos(theta))
    if d < 0.5 * a:
        raise ValueError(f"r = {r:g}: the meniscus passes through the gap (no arc meniscus)")
    d_m = math.sqrt(d * d - 0.25 * a * a)
    gamma_m = math.asin(R * math.sin(theta) / d)   # at M, between M->c and M->contact point
    gamma_c = math.asin(r * math.sin(theta) / d)   # at c, between c->M and c->contact point
    half = math.asin(0.5 * a / d)                  # at M, between M->edge midpoint and M->c
    beta = 2.0 * (half - gamma_m)
    phi_s = math.pi / 3.0 - 2.0 * (math.atan(2.0 * d_m / a) - gamma_c)
    c = _centres(a)
    centroid = c.mean(axis=0)
    polygon = []
    for i in range(3):
        ci, cj = c[i], c[(i + 1) % 3]
        mid = 0.5 * (ci + cj)
        inward = centroid - mid
        inward /= np.linalg.norm(inward)
        m = mid + d_m * inward
        # contact points: rotate c->M toward the edge (toward the other centre) by gamma_c
        u_i = (m - ci) / d
        u_j = (m - cj) / d
        p_i = ci + R * _rotate(u_i, -gamma_c)   # counter-clockwise triangle: edge i->j is turned clockwise
        p_j = cj + R * _rotate(u_j, +gamma_c)
        polygon += [ci, p_i, m, p_j]
    polygon = np.array(polygon)
    x, y = polygon[:, 0], polygon[:, 1]
    shoelace = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    area = shoelace - 3.0 * 0.5 * R * R * phi_s + 3.0 * 0.5 * r * r * beta
    return ThroatPlane(area=area, l_nw=3.0 * r * beta, l_ns=3.0 * R * phi_s, beta=beta, phi_s=phi_s, d_m=d_m)


def _balance(R, gap, r, theta):
    t = throat_plane(R, gap, r, theta)
    return t.area - r * (t.l_nw + t.l_ns * math.cos(theta))


def _bisect(f, lo, hi, tol):
    f_lo = f(lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if hi - lo < tol:
            break
        f_mid = f(mid)
        if (f_mid > 0) == (f_lo > 0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def msp_radius_range(R, gap, theta=0.0):
    """Meniscus radii for which the three arc menisci exist.

    Below r_lo the arcs spanning a gap reach the edge midpoint (d_m < r) and
    the gas would pass straight through the gap; above r_hi the arcs meet
    and no solid is left gas-covered (phi_s < 0).
    """
    a = side(R, gap)
    c = math.cos(theta)
    r_lo = ((0.5 * a) ** 2 - R * R) / (2.0 * R * c)
    r_lo = max(r_lo, 1e-9 * R) * (1.0 + 1e-9)
    r_hi = _bisect(lambda r: throat_plane(R, gap, r, theta).phi_s, r_lo, 2.0 * R, 1e-14 * R)
    return r_lo, r_hi


def msp_critical_curvature(R, gap, theta=0.0):
    """MS-P entry curvature C_c = 1/r of the throat of three equal spheres.

    Parameters
    ----------
    R : float
        Sphere radius.
    gap : float
        Gap between adjacent spheres (>= 0); the centres form an equilateral
        triangle of side 2R + gap.
    theta : float
        Contact angle through water, radians, in [0, pi/2).

    Bisection on the force balance A_nw(r) - r (L_nw + L_ns cos theta), which is
    positive for small r (the pore area dominates) and negative at r_hi.
    """
    if not 0.0 <= theta < 0.5 * math.pi:
        raise ValueError(f"theta must be in [0, pi/2), got {theta}")
    r_lo, r_hi = msp_radius_range(R, gap, theta)
    f_lo, f_hi = _balance(R, gap, r_lo, theta), _balance(R, gap, r_hi, theta)
    if not (f_lo > 0 > f_hi):
        raise ValueError(f"no MS-P root between r = {r_lo:g} and {r_hi:g} "
                         f"(balance {f_lo:g}, {f_hi:g}): gap too wide for an arc meniscus?")
    r = _bisect(lambda r: _balance(R, gap, r, theta), r_lo, r_hi, 1e-13 * R)
    return 1.0 / r


def opening_area(R, gap, r, pixels=1500):
    """Rasterised check of ``throat_plane`` at theta = 0.

    The gas region is the morphological opening of the pore cross-section by
    a disk of radius r: the union of disks of radius r lying in the pore space,
    centred in the component of admissible centres that holds the triangle's
    centroid.  Returns (area, perimeter) measured on a grid of ``pixels``
    per side length a (perimeter by Crofton's formula, about 1 % accurate).
    The admissible pixel centres lie on average half a pixel inside the set of
    admissible centres, so the disks are grown by half a pixel to compensate
    (without it the area comes out low by about half a pixel times the
    perimeter).
    """
    from scipy import ndimage
    from skimage.measure import perimeter_crofton

    a = side(R, gap)
    h = a / pixels
    c = _centres(a)
    # every lattice circle near the triangle: its vertices and their images across the edges
    images = [c[k] + 2.0 * (0.5 * (c[(k + 1) % 3] + c[(k + 2) % 3]) - c[k]) for k in range(3)]
    circles = np.vstack([c, images])
    lo = np.array([-0.1 * a, -0.3 * a])
    hi = np.array([1.1 * a, 1.0 * a])
    xs = np.arange(lo[0], hi[0], h)
    ys = np.arange(lo[1], hi[1], h)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    clearance = np.min([np.hypot(X - cx, Y - cy) for cx, cy in circles], axis=0) - R
    admissible = clearance >= r
    labels, _ = ndimage.label(admissible)
    centroid = np.rint((c.mean(axis=0) - lo) / h).astype(int)
    keep = labels == labels[tuple(centroid)]
    gas = ndimage.distance_transform_edt(~keep, sampling=h) <= r + 0.5 * h
    return float(gas.sum()) * h * h, float(perimeter_crofton(gas, directions=4)) * h


# --- helpers for the solver tests -------------------------------------------------------------

def drain_until_percolation(solver, curvatures, log=None):
    """Equilibrate at each curvature in turn until gas percolates.

    Returns (records, first percolating curvature or None).
    """
    records = []
    for C in curvatures:
        rec = solver.equilibrate(C)
        records.append(rec)
        if log is not None:
            log(f"  C = {rec.curvature:7.4f}  Sw = {rec.water_saturation:.4f}  percolated = {rec.percolated}  "
                f"steps = {rec.time_steps}  converged = {rec.converged}  {rec.wall_seconds:.1f} s")
        if rec.percolated:
            return records, rec.curvature
    return records, None


def ascii_picture(solver, stride=1):
    """A 2D solver state as text, y up: '#' grain, '.' gas, 'o' water under a trapping lock, ' ' free water."""
    gas = solver.gas()
    solid = solver.psi > 0
    trapped = solver.water_lock > -np.inf
    chars = np.full(gas.shape, " ")
    chars[trapped & ~gas] = "o"
    chars[gas] = "."
    chars[solid] = "#"
    chars = chars[::stride, ::stride].T[::-1]
    return "\n".join("".join(row) for row in chars)


def inside_convex_polygon(points, vertices):
    """Which of the (..., 2) points lie inside the convex polygon (vertices counter-clockwise)."""
    points = np.asarray(points, dtype=float)
    inside = np.ones(points.shape[:-1], dtype=bool)
    for k in range(len(vertices)):
        p, q = np.asarray(vertices[k], float), np.asarray(vertices[(k + 1) % len(vertices)], float)
        cross = (q[0] - p[0]) * (points[..., 1] - p[1]) - (q[1] - p[1]) * (points[..., 0] - p[0])
        inside &= cross >= -1e-9 * np.hypot(*(q - p))   # points on an edge count as inside
    return inside


def node_coordinates(grid):
    """(shape..., dim) array of the world coordinates of the grid nodes."""
    axes = [grid.axis_coordinates(k) for k in range(grid.dim)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


def _sample_weights(solver):
    """Trapezoid node weights, zero on the inlet and outlet planes (reservoirs, not sample), as the solver counts."""
    weights = solver.grid.node_weights()
    for axis, side in (solver.inlet, solver.outlet):
        index = [slice(None)] * solver.grid.dim
        index[axis] = 0 if side < 0 else solver.grid.shape[axis] - 1
        weights[tuple(index)] = 0.0
    return weights


def water_volume(solver, mask=None):
    """Water volume (2D: area) within a node mask: pore minus gas, with the solver's sub-voxel fractions.

    The same measure as the solver's water saturation (phi >= psi, so gas
    never counts inside a grain).
    """
    dx = solver.grid.spacing
    water = np.clip(0.5 - solver.psi / dx, 0.0, 1.0) - np.clip(0.5 - solver.phi / dx, 0.0, 1.0)
    weighted = water * _sample_weights(solver)
    if mask is not None:
        weighted = weighted[mask]
    return float(np.sum(weighted)) * solver.grid.voxel_volume


def pore_volume(solver, mask=None):
    """Pore volume (2D: area), sub-voxel fractions of the grain mask, optionally within a node mask."""
    dx = solver.grid.spacing
    weighted = np.clip(0.5 - solver.psi / dx, 0.0, 1.0) * _sample_weights(solver)
    if mask is not None:
        weighted = weighted[mask]
    return float(np.sum(weighted)) * solver.grid.voxel_volume


def three_sphere_throat(R, gap, voxels_per_radius, half_length=1.5):
    """Packing of the smallest mirror cell of a triangular lattice of throats between equal spheres.

    The sphere centres lie in the plane x = 0 on a triangular lattice of side
    a = 2R + gap.  The box x in [-L, L], y in [0, a/2], z in [0, a sqrt(3)/2]
    holds sphere 1 at the origin and sphere 3 at (0, a/2, a sqrt(3)/2); the
    mirror plane y = a/2 makes sphere 2 at (0, a, 0), and the four mirror
    planes repeat the cell into the whole lattice, so gas entering at x = -L
    meets one kind of throat only.  This is half of the cell y in [0, a]
    (which holds one whole throat and two halves): the same lattice at half
    the cost.

    L is rounded to whole grid spacings.  a/2 and a sqrt(3)/2 cannot both be
    whole multiples of the spacing (their ratio is irrational); choose
    voxels_per_radius so that both nearly are (``mirror_mismatch``).
    """
    a = side(R, gap)
    dx = R / voxels_per_radius
    L = dx * round(half_length * R / dx)
    height = 0.5 * math.sqrt(3.0) * a
    centres = np.array([[0.0, 0.0, 0.0], [0.0, 0.5 * a, height]])
    return Packing(centres, [R, R], [[-L, 0.0, 0.0], [L, 0.5 * a, height]])


def mirror_mismatch(solver):
    """Distances of the grid's last node planes from the box faces, per axis, in node spacings.

    A mirror plane meant to pass through grain centres that misses them by
    delta joins each such grain with its image 2 delta away.
    """
    box = solver.packing.box
    upper = np.asarray(solver.grid.upper)
    return (upper - box[1]) / solver.grid.spacing
