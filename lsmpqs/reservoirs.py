"""The reservoirs a drainage runs between: gas at the inlet face (or an injection region), water at the outlet.

Each reservoir is a signed distance on the padded grid (negative inside for
gas, positive inside for water, see ``lsmpqs.pqs``): the face's node plane
thickened by half a node spacing, so the interface starts half a spacing
inside the sample.  In the ghost layers beyond a reservoir face the bounds
of phi are the reservoir itself, so the reservoir's phase is held there
whatever the mirror condition of the other faces would give.
"""
import numpy as np

from .connectivity import face_mask
from .levelset import GHOST


def source_nodes(shape, inlet, gas_source):
    """Nodes gas can be connected to: the inlet face's node plane (``inlet`` (axis, side) or None) and
    the injection region (``gas_source`` < 0, or None)."""
    nodes = np.zeros(shape, dtype=bool)
    if inlet is not None:
        nodes |= face_mask(shape, inlet)
    if gas_source is not None:
        nodes |= gas_source < 0
    return nodes


class Reservoirs:
    """Gas and water reservoirs of one solver grid.

    Parameters
    ----------
    grid : Grid
    layout : PaddedLayout
    inlet, outlet : (axis, side) or None
        Faces of the gas and of the water reservoir (``inlet=None``: the
        injection region is the only gas source).
    gas_source : ndarray or None
        Level set (negative inside) of an injection region on the grid.

    Attributes
    ----------
    gas : ndarray
        Padded signed distance to the gas source (face reservoir and/or injection region).
    water : ndarray
        Padded signed distance to the water reservoir, positive inside it.
    source_nodes : ndarray of bool
        Nodes gas can be connected to: the inlet face's node plane and the injection region.
    faces : list
        The reservoir faces; the sample's closed mirror faces are the others.
    """

    def __init__(self, grid, layout, inlet, outlet, gas_source):
        self._grid, self._layout = grid, layout
        self.faces = [face for face in (inlet, outlet) if face is not None]
        self._inlet, self._outlet = inlet, outlet
        if gas_source is not None and gas_source.shape != grid.shape:
            raise ValueError(f"gas_source has shape {gas_source.shape}, the grid is {grid.shape}")
        self.gas = np.full(layout.padded_shape, np.inf)
        if inlet is not None:
            self.gas = self._face_distance(inlet)
        if gas_source is not None:
            self.gas = np.minimum(self.gas, layout.pad(gas_source))
        self.source_nodes = source_nodes(grid.shape, inlet, gas_source)
        self.water = -self._face_distance(outlet)

    def _face_distance(self, face):
        """Signed distance to a face reservoir: the face's node plane thickened by half a node spacing."""
        axis, side = face
        grid = self._grid
        index = np.arange(-GHOST, grid.shape[axis] + GHOST) * grid.spacing
        distance = (index if side < 0 else index[-1 - GHOST] - index) - 0.5 * grid.spacing
        shape = [1] * grid.dim
        shape[axis] = -1
        return np.broadcast_to(distance.reshape(shape), self._layout.padded_shape).copy()

    def hold_in_ghosts(self, lower, upper):
        """Set the padded bounds to the reservoirs in the ghost layers beyond their faces (in place)."""
        for face, bound, reservoir in ((self._outlet, lower, self.water), (self._inlet, upper, self.gas)):
            if face is None:
                continue
            ghosts = self._layout.face_ghosts(*face)
            bound[ghosts] = reservoir[ghosts]

    def clamp_ghosts(self, field, lower, upper):
        """Clamp ``field`` to the bounds in the ghost layers of the reservoir faces (in place)."""
        for face in self.faces:
            ghosts = self._layout.face_ghosts(*face)
            field[ghosts] = np.maximum(np.minimum(field[ghosts], upper[ghosts]), lower[ghosts])
