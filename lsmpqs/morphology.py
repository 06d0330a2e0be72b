"""Morphological drainage: where spheres of the meniscus radius can go from the gas.

A ball of radius rho = (d - 1) / C has mean curvature C.  Every ball of that
radius that fits in the pore space and can be slid there from the gas lies in
the gas region of drainage at curvature C: in 2D the ball passes a throat of
half-gap h exactly when C >= 1/h, the throat's entry curvature; in 3D it needs
more than the Mayer-Stowe-Princen entry curvature, so it reaches less far
than the level set will.  Starting each drainage step from the union of the
gas and these balls lets the level set skip the long explicit march of a
Haines jump through a pore and only relax the menisci at the edges
(PQSSolver.equilibrate; SolverSettings.morphological_start).
"""
import numpy as np
from numba import njit
from scipy import ndimage


def sphere_invasion(psi, gas, inlet, curvature, spacing):
    """Signed distance to the union of balls of radius (d - 1) / C that slide in from the gas, or None.

    A ball starts where it lies wholly in the current gas, or is centred on
    a source node (the inlet face, beyond which the reservoir is gas, or an
    injection region), and moves through the
    nodes where it fits between the grains.

    Parameters
    ----------
    psi : ndarray
        Mask level set (signed distance to the grains, positive in solid).
    gas : ndarray of bool
        The current gas.
    inlet : ndarray of bool
        The gas source nodes.
    curvature : float
    spacing : float
        Grid spacing.
    """
    radius = (psi.ndim - 1) / curvature
    centres = psi <= -radius
    labels, _ = ndimage.label(centres, structure=ndimage.generate_binary_structure(psi.ndim, 1))
    inside_gas = distance_to_zeros(gas, spacing) >= radius
    inside_gas[inlet] = True
    start = labels[centres & inside_gas]
    if start.size == 0:
        return None
    reached = (labels > 0) & np.isin(labels, np.unique(start))
    del labels, centres, inside_gas
    distance = distance_to_zeros(~reached, spacing)
    distance -= radius
    return distance


def distance_to_zeros(mask, spacing):
    """``scipy.ndimage.distance_transform_edt(mask, sampling=spacing)``, the same values bit for bit.

    scipy turns the feature transform into distances through four
    temporaries of the grid's size per axis, about 60 bytes per node in 3D;
    here the distances are summed node by node from the feature transform
    in the same order of operations.
    """
    features = ndimage.distance_transform_edt(mask, sampling=spacing, return_distances=False, return_indices=True)
    distance = np.empty(mask.shape)
    _feature_distances(features.reshape(mask.ndim, -1), np.array(mask.shape, dtype=np.int64), float(spacing),
                       distance.reshape(-1))
    return distance


@njit(cache=True)
def _feature_distances(features, shape, spacing, out):
    """Distance from every node (flat index) to its feature node, as scipy sums it: axes in order."""
    ndim = shape.shape[0]
    offsets = np.empty(ndim)
    for n in range(out.shape[0]):
        rest = n
        for axis in range(ndim - 1, -1, -1):
            coordinate = rest % shape[axis]
            rest //= shape[axis]
            offsets[axis] = float(features[axis, n] - coordinate) * spacing
        total = offsets[0] * offsets[0]
        for axis in range(1, ndim):
            total += offsets[axis] * offsets[axis]
        out[n] = np.sqrt(total)

