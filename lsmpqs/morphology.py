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
    inside_gas = ndimage.distance_transform_edt(gas, sampling=spacing) >= radius
    inside_gas[inlet] = True
    start = labels[centres & inside_gas]
    if start.size == 0:
        return None
    reached = (labels > 0) & np.isin(labels, np.unique(start))
    return ndimage.distance_transform_edt(~reached, sampling=spacing) - radius

