"""Trapping: water cut off from the outlet and gas cut off from the source keep their place.

The water lock holds the level set of water that lost its connection to
the outlet, as a lower bound of phi: trapped water cannot shrink, though
water reaching it may merge with it.  The gas lock does the same, as an
upper bound, for gas cut off from the source.  A lock covers the trapped
region and one node around it, so the interface bounding it is held too.
"""
import numpy as np

from .connectivity import dilate, gas_connected_to_inlet, water_connected_to_outlet


def newly_trapped(phases, psi, outlet, source_nodes, water_lock, gas_lock, label_gas=True):
    """Nodes of water cut off from the outlet and of gas cut off from the source that are not locked yet.

    Parameters
    ----------
    phases : (ndarray of bool, ndarray of bool)
        Gas (phi < 0) and not-gas (phi > 0) nodes.
    psi : ndarray
        Grain level set, positive inside the grains.
    outlet : (axis, side)
        Face of the water reservoir.
    source_nodes : ndarray of bool
        Nodes the gas source holds (inlet face, injection region).
    water_lock, gas_lock : ndarray
        Current locks: -inf and +inf where nothing is locked.
    label_gas : bool
        False when the gas is known to be connected (``gas_stays_connected``):
        no gas is newly trapped, and the gas is not labelled.

    Returns
    -------
    new_water, new_gas : ndarray of bool
    """
    gas, positive = phases
    water = positive & (psi < 0)
    new_water = water & ~water_connected_to_outlet(water, outlet, psi < 0) & (water_lock == -np.inf)
    if not label_gas:
        return new_water, np.zeros_like(gas)
    new_gas = gas & ~gas_connected_to_inlet(gas, source_nodes) & (gas_lock == np.inf)
    return new_water, new_gas


def gas_stays_connected(gas, labelled, gas_lock):
    """Is every unlocked node of ``gas`` connected to the source, known without labelling?

    ``labelled`` is a gas whose unlocked nodes were all connected to the
    source (what a labelling that found no new trapped gas leaves).  When no
    node has left it and every node added since has a face neighbour among
    its unlocked nodes, the paths to the source are all still there: True.
    Otherwise (gas retreated, or gas appeared apart from the connected gas)
    only a labelling can tell: False.  In drainage the gas only grows from
    its front, and its labelling is skipped.
    """
    if (labelled & ~gas).any():
        return False
    added = np.flatnonzero(gas & ~labelled)
    if added.size == 0:
        return True
    anchored = (labelled & (gas_lock == np.inf)).ravel()
    coordinates = np.unravel_index(added, gas.shape)
    touching = np.zeros(added.size, dtype=bool)
    stride = 1
    for axis in reversed(range(gas.ndim)):
        position = coordinates[axis]
        for step in (-1, 1):
            inside = (position + step >= 0) & (position + step < gas.shape[axis])
            touching[inside] |= anchored[added[inside] + step * stride]
        stride *= gas.shape[axis]
    return bool(touching.all())


def lock(phi, new_water, new_gas, water_lock, gas_lock):
    """Tighten the locks (in place) to phi over the newly trapped nodes and one node around them."""
    if new_water.any():
        region = dilate(new_water)
        water_lock[region] = np.maximum(water_lock[region], phi[region])
    if new_gas.any():
        region = dilate(new_gas)
        gas_lock[region] = np.minimum(gas_lock[region], phi[region])
