"""The mask level set psi: signed distance to the grain surfaces, positive in solid.

psi(x) = max_i (r_i - |x - c_i|) is the exact signed distance outside the
grains and the depth below the nearest surface inside them.  Each grain
writes only the nodes within ``reach`` of its surface, so the cost grows with
the number of grains times the nodes around one grain, not with their
product; beyond ``reach`` from every grain psi is clamped to ``-reach``.
"""
import math

import numpy as np
from numba import njit


def mask_level_set(packing, grid, reach):
    """psi on the nodes of ``grid``, exact within ``reach`` of a grain surface.

    Parameters
    ----------
    packing : Packing
    grid : Grid
        Same dimension as the packing.
    reach : float
        Distance from the grain surfaces within which psi is exact.

    Returns
    -------
    psi : ndarray of ``grid.shape``
    """
    if packing.dim != grid.dim:
        raise ValueError(f"a {packing.dim}D packing on a {grid.dim}D grid")
    shape3 = tuple(grid.shape) + (1,) * (3 - grid.dim)
    centres3 = np.zeros((packing.n_grains, 3))
    centres3[:, :grid.dim] = (packing.centres - np.asarray(grid.origin)) / grid.spacing
    psi = np.full(shape3, -reach / grid.spacing)
    _grain_depths(psi, centres3, packing.radii / grid.spacing, reach / grid.spacing)
    return (psi * grid.spacing).reshape(grid.shape)


@njit(cache=True)
def _grain_depths(psi, centres, radii, reach):
    """psi = max(psi, r - |x - c|) over the nodes within r + reach of each centre (node units)."""
    nx, ny, nz = psi.shape
    for g in range(radii.shape[0]):
        cx, cy, cz = centres[g, 0], centres[g, 1], centres[g, 2]
        extent = radii[g] + reach
        x0, x1 = max(int(math.ceil(cx - extent)), 0), min(int(math.floor(cx + extent)), nx - 1)
        y0, y1 = max(int(math.ceil(cy - extent)), 0), min(int(math.floor(cy + extent)), ny - 1)
        z0, z1 = max(int(math.ceil(cz - extent)), 0), min(int(math.floor(cz + extent)), nz - 1)
        for i in range(x0, x1 + 1):
            for j in range(y0, y1 + 1):
                for k in range(z0, z1 + 1):
                    depth = radii[g] - math.sqrt((i - cx) ** 2 + (j - cy) ** 2 + (k - cz) ** 2)
                    if depth > psi[i, j, k]:
                        psi[i, j, k] = depth
