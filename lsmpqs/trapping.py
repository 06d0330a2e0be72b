"""Trapping: water cut off from the outlet and gas cut off from the source keep their place.

The water lock holds the level set of water that lost its connection to
the outlet, as a lower bound of phi: trapped water cannot shrink, though
water reaching it may merge with it.  The gas lock does the same, as an
upper bound, for gas cut off from the source.  A lock covers the trapped
region and one node around it, so the interface bounding it is held too.
"""
import numpy as np

from .connectivity import bridged_water, dilate


def newly_trapped(phases, psi, water_part, gas_part, water_lock, gas_lock):
    """Nodes of water cut off from the outlet and of gas cut off from the source that are not locked yet.

    Parameters
    ----------
    phases : (ndarray of bool, ndarray of bool)
        Gas (phi < 0) and not-gas (phi > 0) nodes.
    psi : ndarray
        Grain level set, positive inside the grains.
    water_part, gas_part : connectivity.ConnectedPart
        The bridged water's part connected to the outlet (full connectivity)
        and the gas's part connected to the source (faces), followed from
        the last check.
    water_lock, gas_lock : ndarray
        Current locks: -inf and +inf where nothing is locked.

    Returns
    -------
    new_water, new_gas : ndarray of bool
    """
    gas, positive = phases
    pore = psi < 0
    water = positive & pore
    new_water = water & ~water_part.update(bridged_water(water, pore)) & (water_lock == -np.inf)
    new_gas = gas & ~gas_part.update(gas) & (gas_lock == np.inf)
    return new_water, new_gas


def lock(phi, new_water, new_gas, water_lock, gas_lock):
    """Tighten the locks (in place) to phi over the newly trapped nodes and one node around them."""
    if new_water.any():
        region = dilate(new_water)
        water_lock[region] = np.maximum(water_lock[region], phi[region])
    if new_gas.any():
        region = dilate(new_gas)
        gas_lock[region] = np.minimum(gas_lock[region], phi[region])
