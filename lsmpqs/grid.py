"""Node-based Cartesian grid with cubic voxels.

Nodes sit at ``origin + i * spacing``; the first and last node of every axis
lie on the box faces, which act as mirror planes (see ``levelset.padded``).
A node on a face therefore stands for half a voxel, on an edge for a quarter:
``node_weights`` gives these trapezoid weights for volume and area sums.
"""
from dataclasses import dataclass
import logging

import numpy as np

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class Grid:
    """Shape, spacing and origin of the computational grid.

    Parameters
    ----------
    shape : tuple of int
        Number of nodes along each axis (2 or 3 axes).
    spacing : float
        Node spacing, the same along every axis.
    origin : tuple of float
        World coordinates of node (0, 0[, 0]).
    """

    shape: tuple
    spacing: float
    origin: tuple

    @classmethod
    def for_box(cls, box, spacing):
        """The grid whose nodes span ``box`` at ``spacing``.

        Each axis gets ``round(length / spacing) + 1`` nodes.  When a box length
        is not a whole number of spacings the last node, and with it the mirror
        plane, moves by less than half a spacing; this is logged, since a
        mirror plane meant to pass through grain centres then misses them.
        """
        box = np.asarray(box, dtype=float)
        length = box[1] - box[0]
        cells = np.maximum(np.rint(length / spacing).astype(int), 1)
        mismatch = np.abs(cells * spacing - length)
        if (mismatch > 1e-6 * length).any():
            k = int(np.argmax(mismatch))
            LOG.info(
                f"box length {length[k]:g} along {'xyz'[k]} is not a whole number of grid spacings "
                f"({spacing:g}); the grid ends {cells[k] * spacing - length[k]:+.3g} from the box face. "
                "Choose box lengths that are multiples of the spacing to keep the mirror planes exact.")
        return cls(tuple(int(c) + 1 for c in cells), float(spacing), tuple(float(o) for o in box[0]))

    @property
    def dim(self):
        return len(self.shape)

    @property
    def size(self):
        return int(np.prod(self.shape))

    @property
    def upper(self):
        """World coordinates of the last node."""
        return tuple(o + (n - 1) * self.spacing for o, n in zip(self.origin, self.shape))

    def axis_coordinates(self, axis):
        """World coordinates of the nodes along one axis."""
        return self.origin[axis] + self.spacing * np.arange(self.shape[axis])

    def to_voxel(self, points):
        """Continuous voxel coordinates of world points."""
        return (np.asarray(points, dtype=float) - np.asarray(self.origin)) / self.spacing

    def to_world(self, index):
        """World coordinates of (possibly fractional) voxel indices."""
        return np.asarray(self.origin) + self.spacing * np.asarray(index, dtype=float)

    def node_weights(self):
        """Trapezoid weight of each node (1 inside, 1/2 per box face it lies on)."""
        weights = np.ones(self.shape)
        for axis, n in enumerate(self.shape):
            if n == 1:
                continue
            index = [slice(None)] * self.dim
            for end in (0, n - 1):
                index[axis] = end
                weights[tuple(index)] *= 0.5
        return weights

    @property
    def voxel_volume(self):
        return self.spacing ** self.dim
