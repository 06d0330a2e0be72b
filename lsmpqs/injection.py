"""Gas put into chosen pores: the injection region of a run (``PQSSolver(gas_source=...)``).

A pore is a local maximum of the distance to the grains (the centre of the
largest disk or ball that fits there).  The report's coupled case puts gas
into three pores at the inlet; ``pore_injection`` picks the pores nearest a
point and fills a ball in each.
"""
import numpy as np
from scipy import ndimage

from .geometry import mask_level_set


def pore_centres(packing, grid):
    """Centres and inscribed radii of the pores resolved on ``grid``.

    Returns
    -------
    centres : ndarray, shape (M, d)
    radii : ndarray, shape (M,)
        Distance from each centre to the nearest grain surface.
    """
    depth = -mask_level_set(packing, grid, reach=2.0 * packing.radii.max())
    peaks = (depth == ndimage.maximum_filter(depth, size=3, mode="nearest")) & (depth > 2.0 * grid.spacing)
    labels, count = ndimage.label(peaks, structure=np.ones((3,) * grid.dim))
    if count == 0:
        return np.empty((0, grid.dim)), np.empty(0)
    index = np.arange(1, count + 1)
    centres = grid.to_world(np.array(ndimage.center_of_mass(peaks, labels, index)))
    radii = np.array(ndimage.maximum(depth, labels, index))
    # one pore can hold several grid maxima; keep the deepest of those within a pore radius of each other
    kept = []
    for k in np.argsort(-radii, kind="stable"):
        if all(np.linalg.norm(centres[k] - centres[j]) > radii[j] for j in kept):
            kept.append(k)
    return centres[kept], radii[kept]


def pore_injection(packing, grid, near, count=3, fill=0.8):
    """Level set (negative inside) of gas in the ``count`` pores nearest the point ``near``.

    Only pores whose inscribed disk or ball lies wholly inside the box count:
    gas against a box face would push on a wall that the solver does not
    see, so the forces on the grains would not balance.

    Parameters
    ----------
    packing : Packing
    grid : Grid
        The solver's grid.
    near : sequence of float
        World point the chosen pores are nearest to.
    count : int
        Number of pores.
    fill : float
        Each pore gets a ball of ``fill`` times its inscribed radius.

    Returns
    -------
    level_set : ndarray
        On the grid nodes.
    centres : ndarray, shape (count, d)
        The chosen pores' centres.
    """
    if not 0 < fill <= 1:
        raise ValueError(f"fill must lie in (0, 1], got {fill}")
    centres, radii = pore_centres(packing, grid)
    inside = np.all((centres - radii[:, None] > packing.box[0]) & (centres + radii[:, None] < packing.box[1]), axis=1)
    centres, radii = centres[inside], radii[inside]
    if len(radii) < count:
        raise ValueError(f"asked for gas in {count} pores, but the grid resolves only {len(radii)} inside the box: "
                         "raise the resolution or ask for fewer pores")
    order = np.argsort(np.linalg.norm(centres - np.asarray(near, dtype=float), axis=1), kind="stable")[:count]
    axes = np.meshgrid(*(grid.axis_coordinates(k) for k in range(grid.dim)), indexing="ij")
    nodes = np.stack(axes, axis=-1)
    level_set = np.full(grid.shape, np.inf)
    for k in order:
        level_set = np.minimum(level_set, np.linalg.norm(nodes - centres[k], axis=-1) - fill * radii[k])
    return level_set, centres[order]
