"""Scenes shared by the force tests: the gas level set masked by the grains, a unit grain cut by a gas cap."""
import math

import numpy as np

from lsmpqs import Grid, Packing
from lsmpqs.geometry import mask_level_set

from msp import node_coordinates


def masked(packing, grid, gas_level_set):
    """phi = max(phi, psi) as the solver keeps it."""
    return np.maximum(gas_level_set, mask_level_set(packing, grid, reach=1.0))


def unit_vector(dim, seed):
    v = np.random.default_rng(seed).normal(size=dim)
    return v / np.linalg.norm(v)


def cap_scene(dim, alpha, spacing, centre=None, e=None):
    """A unit grain off the grid nodes; gas beyond the plane cutting its surface at half-angle alpha around e."""
    centre = np.array([0.0137, -0.0211, 0.0071][:dim]) if centre is None else np.asarray(centre)
    e = unit_vector(dim, 0) if e is None else np.asarray(e)
    box = np.array([[-1.3] * dim, [1.3] * dim])
    packing = Packing([centre], [1.0], box)
    grid = Grid.for_box(box, spacing)
    plane = math.cos(alpha) - (node_coordinates(grid) - centre) @ e
    return masked(packing, grid, plane), grid, packing, e
