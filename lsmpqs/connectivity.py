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
from numba import njit, prange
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


class ConnectedPart:
    """The nodes of a phase connected to seed nodes, followed from one trapping check to the next.

    ``connected_to`` labels the whole grid; between two checks a phase
    changes only near the interface, and the connected part can be updated
    there instead, with the same answer node for node (``update``):

    - a node that joined the phase and touches the connected part is added,
      with every node of the phase it reaches;
    - a node that left the phase is dropped from the part when a short
      search finds its neighbours in the part connected to one another
      without it, so that every path through it has a way round.

    Where a node cannot be dropped so (the search ends first: a split, or a
    long way round; or the node is a seed), or when more than
    ``1 / RELABEL_FRACTION`` of the grid changed, the phase is labelled as
    before.

    Parameters
    ----------
    seeds : ndarray of bool
        The nodes the part must reach (a face, the injection region); fixed.
    full_connectivity : bool
        Connected through faces, edges and corners (True) or faces only.
    """

    RELABEL_FRACTION = 50

    def __init__(self, seeds, full_connectivity):
        self.seeds = np.asarray(seeds, dtype=bool)
        self.full_connectivity = full_connectivity
        self._phase = None
        self._part = None
        self.labellings = 0  # how many updates labelled the grid (the rest were followed)

    def update(self, phase):
        """The nodes of ``phase`` connected to the seeds: ``connected_to(phase, seeds, full_connectivity)``."""
        phase = np.asarray(phase, dtype=bool)
        followed = False
        if self._phase is not None and phase.shape == self._phase.shape:
            joined = np.flatnonzero(phase & ~self._phase)
            left = np.flatnonzero(self._part & ~phase)
            if (joined.size + left.size) * self.RELABEL_FRACTION <= phase.size:
                shape = phase.shape + (1,) * (3 - phase.ndim)
                followed = _follow(self._part.view(np.uint8).ravel(), phase.ravel(), self.seeds.ravel(),
                                   joined, left, shape, self.full_connectivity)
        if not followed:
            self._part = connected_to(phase, self.seeds, self.full_connectivity)
            self.labellings += 1
        self._phase = phase.copy()
        return self._part.copy()


@njit(cache=True)
def _follow(part, phase, seeds, joined, left, shape, full):
    """Update ``part`` (flat, 0/1, in place) to the new ``phase``; False if a node of ``left`` cannot be dropped.

    On False ``part`` is left half-updated: the caller labels the phase.
    """
    queue = np.empty(4 * joined.size + DETOUR_NODES + 32, dtype=np.int64)
    tail = 0
    for q in joined:
        if part[q] == 0 and (seeds[q] or _touches(part, q, shape, full)):
            part[q] = 1
            queue, tail = _push(queue, tail, q)
    head = 0
    while head < tail:                      # everything of the phase the added nodes reach
        p = queue[head]
        head += 1
        for r in _neighbours(p, shape, full):
            if r >= 0 and phase[r] and part[r] == 0:
                part[r] = 1
                queue, tail = _push(queue, tail, r)
    budget = part.size // DETOUR_BUDGET_FRACTION
    for p in left:
        if seeds[p]:
            return False
        visited = _detour(part, p, shape, full, queue, min(budget, DETOUR_NODES))
        if visited < 0:
            return False
        budget -= visited
    return True


DETOUR_NODES = 2048           # nodes a search for a way round one dropped node may visit
DETOUR_BUDGET_FRACTION = 4    # ... and all the searches of one update, as a fraction of the grid


@njit(cache=True)
def _push(queue, tail, node):
    """Append ``node`` to the queue, doubling it when full; (queue, new tail)."""
    if tail == queue.size:
        grown = np.empty(2 * queue.size, dtype=queue.dtype)
        grown[:tail] = queue
        queue = grown
    queue[tail] = node
    return queue, tail + 1


@njit(cache=True)
def _neighbours(p, shape, full):
    """Flat indices of node p's neighbours (26 or 6), -1 for those outside the grid."""
    ny, nz = shape[1], shape[2]
    x, y, z = p // (ny * nz), (p // nz) % ny, p % nz
    out = np.full(26 if full else 6, -1, dtype=np.int64)
    k = 0
    for dx in range(-1, 2):
        for dy in range(-1, 2):
            for dz in range(-1, 2):
                steps = abs(dx) + abs(dy) + abs(dz)
                if steps == 0 or (steps > 1 and not full):
                    continue
                a, b, c = x + dx, y + dy, z + dz
                if 0 <= a < shape[0] and 0 <= b < ny and 0 <= c < nz:
                    out[k] = (a * ny + b) * nz + c
                k += 1
    return out


@njit(cache=True)
def _touches(part, q, shape, full):
    """Has node q a neighbour in the part?"""
    for r in _neighbours(q, shape, full):
        if r >= 0 and part[r]:
            return True
    return False


@njit(cache=True)
def _detour(part, p, shape, full, queue, limit):
    """Drop node p from the part if its neighbours there stay connected without it: nodes visited, or -1.

    A breadth-first search from one neighbour through the part, p excluded,
    until every other neighbour is reached, or ``limit`` nodes are visited
    (then -1: a labelling decides).  The nodes visited are marked 2 in
    ``part`` while it runs and put back to 1.  ``queue`` holds at least
    ``limit`` + 26 nodes.
    """
    part[p] = 0
    around = _neighbours(p, shape, full)
    targets = 0
    first = -1
    for r in around:
        if r >= 0 and part[r]:
            targets += 1
            if first < 0:
                first = r
    if targets <= 1:
        return 0
    part[first] = 2
    queue[0] = first
    head, tail, found = 0, 1, 1
    while head < tail and found < targets and tail < limit:
        for r in _neighbours(queue[head], shape, full):
            if r >= 0 and part[r] == 1:
                part[r] = 2
                queue[tail] = r
                tail += 1
        head += 1
        found = 0
        for r in around:
            if r >= 0 and part[r] == 2:
                found += 1
    for k in range(tail):
        part[queue[k]] = 1
    return tail if found == targets else -1


def gas_connected_to_inlet(gas, source):
    """Gas nodes connected to the source nodes (the inlet face and/or an injection region)."""
    return connected_to(gas, source, full_connectivity=False)


def bridged_water(water, pore):
    """The water grown by one node within ``pore``: what is labelled, with full connectivity, for the water."""
    return dilate(water) & pore


def water_connected_to_outlet(water, outlet, pore):
    """Water nodes connected to the outlet, bridging gaps of one node within ``pore``."""
    return water & connected_to(bridged_water(water, pore), face_mask(water.shape, outlet), full_connectivity=True)


def percolates(gas, source, outlet):
    """True when gas connected to the source nodes reaches the outlet.

    The outlet's own node plane is the water reservoir, so gas arriving in the
    plane next to it has crossed the sample.
    """
    spanning = gas_connected_to_inlet(gas, source)
    return bool(spanning[face_slice(gas.shape, outlet, depth=1)].any())


def dilate(region):
    """Grow a region by one node in every direction (faces, edges, corners).

    The 3^d cube is one node along each axis in turn: the same nodes as a
    binary dilation by the cube, computed in three passes.
    """
    region = np.ascontiguousarray(region, dtype=bool)
    return _dilate(region.reshape(region.shape + (1,) * (3 - region.ndim))).reshape(region.shape)


@njit(cache=True, parallel=True)
def _dilate(a):
    """The 3D boolean array ``a`` grown by one node along z, then y, then x."""
    nx, ny, nz = a.shape
    b, c = np.empty_like(a), np.empty_like(a)
    for i in prange(nx):
        for j in range(ny):
            for k in range(nz):
                b[i, j, k] = a[i, j, max(k - 1, 0)] | a[i, j, k] | a[i, j, min(k + 1, nz - 1)]
    for i in prange(nx):
        for j in range(ny):
            below, above = max(j - 1, 0), min(j + 1, ny - 1)
            for k in range(nz):
                c[i, j, k] = b[i, below, k] | b[i, j, k] | b[i, above, k]
    for i in prange(nx):
        below, above = max(i - 1, 0), min(i + 1, nx - 1)
        for j in range(ny):
            for k in range(nz):
                b[i, j, k] = c[below, j, k] | c[i, j, k] | c[above, j, k]
    return b
