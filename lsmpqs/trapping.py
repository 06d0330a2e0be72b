"""Trapping: water cut off from the outlet and gas cut off from the source keep their place.

The water lock holds the level set of water that lost its connection to
the outlet, as a lower bound of phi: trapped water cannot shrink, though
water reaching it may merge with it.  The gas lock does the same, as an
upper bound, for gas cut off from the source.  A lock covers the trapped
region and one node around it, so the interface bounding it is held too.
"""
import numpy as np

from .connectivity import dilate, gas_connected_to_inlet, water_connected_to_outlet


def newly_trapped(phases, psi, outlet, source_nodes, water_lock, gas_lock):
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

    Returns
    -------
    new_water, new_gas : ndarray of bool
    """
    gas, positive = phases
    water = positive & (psi < 0)
    new_water = water & ~water_connected_to_outlet(water, outlet, psi < 0) & (water_lock == -np.inf)
    new_gas = gas & ~gas_connected_to_inlet(gas, source_nodes) & (gas_lock == np.inf)
    return new_water, new_gas


def lock(phi, new_water, new_gas, water_lock, gas_lock):
    """Tighten the locks (in place) to phi over the newly trapped nodes and one node around them."""
    if new_water.any():
        region = dilate(new_water)
        water_lock[region] = np.maximum(water_lock[region], phi[region])
    if new_gas.any():
        region = dilate(new_gas)
        gas_lock[region] = np.minimum(gas_lock[region], phi[region])
