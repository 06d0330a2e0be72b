"""Throats with known entry curvatures: the geometries the solver is checked on, and the analytic values.

2D: two disks across a throat of half-gap h enter at C = 1/h (docs/physics.md).  3D: the throat
between three equal spheres, whose entry curvature Mayer-Stowe-Princen gives:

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

from .packing import Packing


# --- 2D: two disks ----------------------------------------------------------------------------

def throat_2d(radius_low=1.0, radius_high=1.0, half_gap=0.2, length=1.5):
    """Two disks across a throat of half-gap ``half_gap`` on the line x = 0.

    The box runs through both centres, so the mirror planes repeat the throat
    into a column of identical throats; gas enters at x = -length.
    """
    y_low, y_high = -(radius_low + half_gap), radius_high + half_gap
    return Packing([[0.0, y_low], [0.0, y_high]], [radius_low, radius_high],
                   [[-length, y_low], [length, y_high]])


def half_throat_2d(radius=1.0, half_gap=0.2, length=1.5):
    """The equal-disk throat cut along its axis: one disk, mirror plane y = 0 through the throat."""
    return Packing([[0.0, radius + half_gap]], [radius], [[-length, 0.0], [length, radius + half_gap]])


def walled_throat_2d(radius=1.0, half_gap=0.2, length=1.5, inset=0.3):
    """Two disks across a throat of half-gap ``half_gap`` on the line x = 0, clear of the mirror planes.

    Unlike ``throat_2d`` the box faces y = -/+ (radius + half_gap + inset) do
    not pass through the disk centres: each disk and its mirror image overlap
    (their centres are 2 ``inset`` apart), closing the pore space along the
    faces, so the throat is the only way from the inlet (x = -length) to the
    outlet.  The disks can then be shifted across the grid by fractions of a
    spacing in any direction (``shifted``) without opening a gap against a
    mirror plane.  Entry curvature 1/h (docs/physics.md).
    """
    y = radius + half_gap
    return Packing([[0.0, -y], [0.0, y]], [radius, radius], [[-length, -y - inset], [length, y + inset]])


def two_disk_critical_curvature(radius_low, radius_high, half_gap, contact_angle=0.0):
    """Entry curvature of the throat of ``throat_2d``: a circular meniscus meeting both disks at theta.

    A circle of radius r meets a disk of radius R at the angle theta (through
    water) when their centres are d = sqrt(r^2 + R^2 + 2 r R cos(theta)) apart.
    The meniscus of least radius that spans the throat has its centre on the
    line of the disk centres, so d_low + d_high = R_low + R_high + 2 h, solved
    for r (d grows with r); the entry curvature is 1/r.  Equal disks:
    C = 1 / (sqrt((R + h)^2 - R^2 sin^2(theta)) - R cos(theta)), 1/h at theta = 0.
    Contact angle in degrees, in [0, 90).
    """
    if not 0.0 <= contact_angle < 90.0:
        raise ValueError(f"contact_angle is theta through water in degrees, in [0, 90); got {contact_angle}")
    c = math.cos(math.radians(contact_angle))
    span = radius_low + radius_high + 2.0 * half_gap

    def excess(r):
        return sum(math.sqrt(r * r + R * R + 2.0 * r * R * c) for R in (radius_low, radius_high)) - span

    return 1.0 / _bisect(excess, 0.0, span, 1e-14 * span)


def tangent_meniscus_apex(radius, half_gap, curvature):
    """x of the apex of a meniscus of radius 1/C tangent to both disks of ``half_throat_2d`` (zero contact angle)."""
    rho = 1.0 / curvature
    centre = -np.sqrt((radius + rho) ** 2 - (radius + half_gap) ** 2)
    return centre + rho


# --- 3D: three equal spheres, Mayer-Stowe-Princen -----------------------------------------------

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


def triangle_centres(a):
    """Triangle of centres, counter-clockwise."""
    return np.array([[0.0, 0.0], [a, 0.0], [0.5 * a, 0.5 * math.sqrt(3.0) * a]])


def throat_plane(R, gap, r, contact_angle=0.0):
    """Area and arc lengths of the gas region for meniscus radius r (see module doc); contact angle in degrees."""
    return _plane(R, gap, r, math.radians(contact_angle))


def _plane(R, gap, r, theta):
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
    c = triangle_centres(a)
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
    t = _plane(R, gap, r, theta)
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


def msp_radius_range(R, gap, contact_angle=0.0):
    """Meniscus radii for which the three arc menisci exist (contact angle in degrees).

    Below r_lo the arcs spanning a gap reach the edge midpoint (d_m < r) and
    the gas would pass straight through the gap; above r_hi the arcs meet
    and no solid is left gas-covered (phi_s < 0).
    """
    return _radius_range(R, gap, math.radians(contact_angle))


def _radius_range(R, gap, theta):
    a = side(R, gap)
    c = math.cos(theta)
    r_lo = ((0.5 * a) ** 2 - R * R) / (2.0 * R * c)
    r_lo = max(r_lo, 1e-9 * R) * (1.0 + 1e-9)
    r_hi = _bisect(lambda r: _plane(R, gap, r, theta).phi_s, r_lo, 2.0 * R, 1e-14 * R)
    return r_lo, r_hi


def msp_critical_curvature(R, gap, contact_angle=0.0):
    """MS-P entry curvature C_c = 1/r of the throat of three equal spheres.

    Parameters
    ----------
    R : float
        Sphere radius.
    gap : float
        Gap between adjacent spheres (>= 0); the centres form an equilateral
        triangle of side 2R + gap.
    contact_angle : float
        theta through water, degrees, in [0, 90).

    Bisection on the force balance A_nw(r) - r (L_nw + L_ns cos theta), which is
    positive for small r (the pore area dominates) and negative at r_hi.
    """
    if not 0.0 <= contact_angle < 90.0:
        raise ValueError(f"contact_angle is theta through water in degrees, in [0, 90); got {contact_angle}")
    theta = math.radians(contact_angle)
    r_lo, r_hi = _radius_range(R, gap, theta)
    f_lo, f_hi = _balance(R, gap, r_lo, theta), _balance(R, gap, r_hi, theta)
    if not (f_lo > 0 > f_hi):
        raise ValueError(f"no MS-P root between r = {r_lo:g} and {r_hi:g} "
                         f"(balance {f_lo:g}, {f_hi:g}): gap too wide for an arc meniscus?")
    r = _bisect(lambda r: _balance(R, gap, r, theta), r_lo, r_hi, 1e-13 * R)
    return 1.0 / r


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
