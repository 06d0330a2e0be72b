"""Where on a grain the force integrals are taken: quadrature on the unit circle or sphere, folded points, neighbours.

Plain Python and numpy; the per-point sampling is in ``sampling``.
"""
from functools import lru_cache
import math

import numpy as np


def quadrature_size(dim, points_per_radius):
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


def fold_points(points, grid):
    """World points reflected into the grid (numpy twin of the kernel's fold)."""
    origin = np.asarray(grid.origin, dtype=float)
    last = np.array(grid.shape, dtype=float) - 1.0
    u = (np.asarray(points, dtype=float) - origin) / grid.spacing
    u = np.mod(u, 2.0 * last)
    u = np.where(u > last, 2.0 * last - u, u)
    return origin + grid.spacing * u


def hiding_neighbours(grid, packing, reach):
    """For each grain, the grains that may hide part of its surface (itself included), as CSR arrays.

    Those are the grains within ``reach`` of its surface as folded into the
    grid.  Folding is a reflection per axis and moves no two points apart, so
    the folded surface lies within its radius of the folded centre.
    """
    from scipy.spatial import cKDTree

    centres, radii = packing.centres, packing.radii
    folded = fold_points(centres, grid)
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
