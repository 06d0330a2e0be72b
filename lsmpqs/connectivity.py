"""Which gas is connected to the gas source (inlet face or injection region), which water to the outlet.

Gas is connected through shared voxel faces only: a gas path must be open
through a whole voxel face.  Water is connected through faces, edges and
corners, and also across a single gas node lying in the pore space: a water
film thinner than one node spacing (between a gas bulge and a grain, say)
is not resolved by the grid, and counting it as a break would trap water
that the continuum model keeps connected.  Water counts as trapped only when
at least two nodes of gas separate it from the outlet.
"""
import numpy as np
from scipy import ndimage

FACE_NAMES = {"x-": (0, -1), "x+": (0, 1), "y-": (1, -1), "y+": (1, 1), "z-": (2, -1), "z+": (2, 1)}


def parse_face(name, dim):
    """'x-' -> (axis 0, side -1), checked against the dimension."""
    if name not in FACE_NAMES:
        raise ValueError(f"unknown face '{name}': use one of {', '.join(FACE_NAMES)}")
    axis, side = FACE_NAMES[name]
    if axis >= dim:
        raise ValueError(f"face '{name}' does not exist in {dim}D")
    return axis, side


def face_slice(shape, face, depth=0):
    """Index of the nodes on one box face, face = (axis, side), or ``depth`` planes in from it."""
    axis, side = face
    index = [slice(None)] * len(shape)
    index[axis] = depth if side < 0 else shape[axis] - 1 - depth
    return tuple(index)


def face_mask(shape, face):
    """Boolean mask of the nodes on one box face."""
    mask = np.zeros(shape, dtype=bool)
    mask[face_slice(shape, face)] = True
    return mask


def connected_to(phase, seeds, full_connectivity):
    """Nodes of ``phase`` (bool array) in a component that contains a node of ``seeds`` (bool array)."""
    seeds = np.asarray(seeds)
    if seeds.dtype != bool or seeds.shape != phase.shape:
        raise TypeError(f"seeds must be a bool array of the phase's shape {phase.shape}, got {seeds.dtype} "
                        f"{seeds.shape} (a face is given as face_mask(shape, face))")
    structure = ndimage.generate_binary_structure(phase.ndim, phase.ndim if full_connectivity else 1)
    labels, count = ndimage.label(phase, structure=structure)
    touching = np.zeros(count + 1, dtype=bool)  # a table by label: faster than np.isin, which sorts
    touching[labels[seeds]] = True
    touching[0] = False
    return touching[labels]


def gas_connected_to_inlet(gas, source):
    """Gas nodes connected to the source nodes (the inlet face and/or an injection region)."""
    return connected_to(gas, source, full_connectivity=False)


def water_connected_to_outlet(water, outlet, pore):
    """Water nodes connected to the outlet, bridging gaps of one node within ``pore``."""
    bridged = dilate(water) & pore
    return water & connected_to(bridged, face_mask(water.shape, outlet), full_connectivity=True)


def percolates(gas, source, outlet):
    """True when gas connected to the source nodes reaches the outlet.

    The outlet's own node plane is the water reservoir, so gas arriving in the
    plane next to it has crossed the sample.
    """
    spanning = gas_connected_to_inlet(gas, source)
    return bool(spanning[face_slice(gas.shape, outlet, depth=1)].any())


def dilate(region):
    """Grow a region by one node in every direction (faces, edges, corners).

    The 3^d cube is one node along each axis in turn, so this is d
    one-dimensional maximum filters: the same nodes as a binary dilation by
    the cube, computed more cheaply.
    """
    grown = np.asarray(region, dtype=bool).view(np.uint8)
    for axis in range(grown.ndim):
        grown = ndimage.maximum_filter1d(grown, 3, axis=axis, mode="constant", cval=0)
    return grown.view(bool)
