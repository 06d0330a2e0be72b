"""Grid fields stored with mirror ghost layers, addressed by flat index.

Every level-set kernel works on a flat view of a padded array: the interior
nodes of a 2D or 3D grid surrounded by ``GHOST`` layers on each side.  A
kernel reaches the neighbour of node ``p`` along axis ``k`` as
``p + strides[k]``, so one kernel serves both dimensions.

The ghost layers hold the mirror image of the interior about the first and
last node (``[.. c b | a b c ..]``): every box face is a symmetry plane with a
zero normal gradient, and a box cut through grain centres stands for the
mirrored, periodic packing.
"""
import numpy as np

GHOST = 3  # WENO5 reaches three nodes to each side


class PaddedLayout:
    """Index arithmetic for fields padded with mirror ghost layers.

    Parameters
    ----------
    shape : tuple of int
        Interior shape (nodes per axis); every axis needs at least GHOST + 1 nodes.
    """

    def __init__(self, shape):
        shape = tuple(int(n) for n in shape)
        if min(shape) < GHOST + 1:
            raise ValueError(
                f"grid shape {shape} is too small: every axis needs at least {GHOST + 1} nodes; "
                "use more voxels per radius or a larger box")
        self.shape = shape
        self.padded_shape = tuple(n + 2 * GHOST for n in shape)
        self.strides = np.array(
            [int(np.prod(self.padded_shape[k + 1:])) for k in range(len(shape))], dtype=np.int64)
        flat = np.arange(int(np.prod(self.padded_shape)), dtype=np.int64).reshape(self.padded_shape)
        self.interior_index = np.ascontiguousarray(self.interior(flat)).ravel()

    @property
    def inner(self):
        """Slices selecting the interior of a padded array."""
        return tuple(slice(GHOST, GHOST + n) for n in self.shape)

    def interior(self, padded):
        """View of the interior nodes of a padded array."""
        return padded[self.inner]

    def pad(self, values, dtype=np.float64):
        """A new padded array holding ``values`` inside and their mirror images outside."""
        padded = np.empty(self.padded_shape, dtype=dtype)
        padded[self.inner] = values
        self.fill_ghosts(padded)
        return padded

    def fill_ghosts(self, padded):
        """Overwrite the ghost layers with the mirror image of the interior (in place).

        Axes are filled one after another, so edge and corner ghosts are the
        mirror images across both (all three) faces.
        """
        for axis, n in enumerate(self.shape):
            last = GHOST + n - 1
            for g in range(1, GHOST + 1):
                _copy_plane(padded, axis, GHOST + g, GHOST - g)
                _copy_plane(padded, axis, last - g, last + g)

    def face_ghosts(self, axis, side):
        """Slices of the ghost layers beyond one face (side -1: low, +1: high)."""
        index = [slice(None)] * len(self.shape)
        n = self.shape[axis]
        index[axis] = slice(0, GHOST) if side < 0 else slice(GHOST + n, GHOST + n + GHOST)
        return tuple(index)


def _copy_plane(padded, axis, source, target):
    index = [slice(None)] * padded.ndim
    index[axis] = source
    source_plane = padded[tuple(index)]
    index[axis] = target
    padded[tuple(index)] = source_plane
