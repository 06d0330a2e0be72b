"""Small helpers shared by the tests (the throat geometries are in ``lsmpqs.throats``)."""
import numpy as np

from lsmpqs import Packing


def first_percolating(records):
    """Curvature of the first step whose gas spans inlet to outlet (None if none)."""
    return next((r.curvature for r in records if r.percolated), None)


def shifted(packing, offset):
    """The same grains moved by ``offset`` inside the same box (a sub-voxel shift moves them against the grid)."""
    return Packing(packing.centres + np.asarray(offset, dtype=float), packing.radii, packing.box)
