"""The shape of the invading gas: how far it reaches, how much there is, how it branches.

These are the measures the coupled cases compare between fixed and movable
grains: capillary invasion spreads as a ramified cluster, fracturing opens a
few long channels.
"""
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from skimage import morphology

from .connectivity import gas_connected_to_inlet


@dataclass(frozen=True)
class GasPattern:
    """Measures of the gas connected to the source, and of gas cut off from it.

    Attributes
    ----------
    reach : float
        Largest distance from the source of a gas node connected to it
        (packing length unit).
    volume : float
        Area (2D) or volume (3D) of the connected gas.
    branches : int
        Tips of the connected gas's skeleton (end points, one neighbour):
        1-2 for a single channel, more for a branching or ramified cluster.
    trapped_volume : float
        Gas not connected to the source (cut off, e.g. by moving grains).
    """

    reach: float
    volume: float
    branches: int
    trapped_volume: float


def gas_pattern(gas, source, spacing):
    """Measure ``gas`` (bool array) against the ``source`` nodes (bool array) at grid ``spacing``."""
    connected = gas_connected_to_inlet(gas, source)
    cell = spacing ** gas.ndim
    if not connected.any():
        return GasPattern(0.0, 0.0, 0, float(gas.sum()) * cell)
    distance = ndimage.distance_transform_edt(~source, sampling=spacing)
    return GasPattern(reach=float(distance[connected].max()), volume=float(connected.sum()) * cell,
                      branches=skeleton_tips(connected), trapped_volume=float((gas & ~connected).sum()) * cell)


def skeleton_tips(region):
    """Number of end points of the skeleton of a bool region (2D or 3D)."""
    if region.ndim == 2:
        skeleton = morphology.skeletonize(region)
    else:  # scikit-image < 0.20 has a separate 3D skeletonisation
        skeleton = getattr(morphology, "skeletonize_3d", morphology.skeletonize)(region) > 0
    neighbours = ndimage.convolve(skeleton.astype(np.int32), np.ones((3,) * region.ndim, dtype=np.int32),
                                  mode="constant") - 1
    return int(np.sum(skeleton & (neighbours == 1)))
