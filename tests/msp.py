"""Test helpers for the throat tests: a rasterised check of the MS-P geometry, volumes, pictures.

The analytic values and the throat geometries are in ``lsmpqs.throats``.
"""
import numpy as np

from lsmpqs.throats import side, triangle_centres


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
    c = triangle_centres(a)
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
