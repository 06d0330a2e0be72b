"""How much a run will take before anything is allocated: grid memory and schedule length.

The solver keeps some 20 arrays of 8 bytes on its grid padded by ``GHOST``
nodes per side (level sets, bounds, Runge-Kutta buffers, trapping locks,
weights) and more while reinitialising and checking connectivity: the peak
measured over the construction and a first step was 185 bytes per padded
node in 3D and 198 in 2D (tracked with ``ru_maxrss`` on 0.6-0.8 million
nodes).  ``BYTES_PER_NODE`` adds a margin for the forces and the run file.
"""
import os
import warnings

import numpy as np

from .grid import Grid
from .levelset.padded import GHOST

BYTES_PER_NODE = 250        # peak bytes per padded grid node, measured 185-198 (module doc)
WARN_FRACTION = 0.5         # warn when the estimate exceeds this fraction of the memory allowed
MAX_SCHEDULE_STEPS = 100_000  # each step takes at least a few time steps of the whole band


class MemoryEstimateError(ValueError):
    """A run that would not fit in the memory allowed, or a schedule too long to run."""


class MemoryWarning(UserWarning):
    """A run that takes a large fraction of the memory allowed."""


def grid_shape(packing, voxels_per_radius):
    """Nodes along each axis of the solver's grid for ``packing`` at ``voxels_per_radius`` (no allocation)."""
    return Grid.for_box(packing.box, packing.radii.min() / voxels_per_radius).shape


def estimate_bytes(shape):
    """Peak memory (bytes) of a solver on a grid of ``shape`` nodes."""
    return BYTES_PER_NODE * float(np.prod([n + 2 * GHOST for n in shape], dtype=float))


def available_bytes():
    """Memory the system can give a new process now (MemAvailable), or the physical memory if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def check_memory(packing, voxels_per_radius, max_memory=None):
    """Refuse a grid that would not fit, warn of one that takes much of the memory; returns the estimate.

    Parameters
    ----------
    packing : Packing
    voxels_per_radius : float
        Finite, at least 2 (checked by the caller).
    max_memory : float, optional
        Bytes allowed; default the memory available now (``available_bytes``).

    Returns
    -------
    float
        The estimated peak bytes.

    Raises
    ------
    MemoryEstimateError
        If the estimate exceeds ``max_memory``; the message gives the grid,
        the estimate and the settings to change.
    """
    limit = available_bytes() if max_memory is None else float(max_memory)
    what = "available memory" if max_memory is None else "--max-memory"
    extent = packing.box[1] - packing.box[0]
    spacing = packing.radii.min() / voxels_per_radius
    nodes = extent / spacing + 1
    if np.prod(nodes) * BYTES_PER_NODE > 1e18:  # far too large to build even the grid's shape
        raise MemoryEstimateError(
            f"at {voxels_per_radius:g} voxels per radius the grid would have about {np.prod(nodes):.3g} nodes; "
            "lower --voxels-per-radius or shrink --box")
    shape = grid_shape(packing, voxels_per_radius)
    needed = estimate_bytes(shape)
    size = " x ".join(str(n) for n in shape)
    if needed > limit:
        raise MemoryEstimateError(
            f"the grid of {size} nodes ({voxels_per_radius:g} voxels per radius) needs about "
            f"{_gib(needed)} but the {what} is {_gib(limit)}; lower --voxels-per-radius "
            f"(memory scales with its {'square' if len(shape) == 2 else 'cube'}) or shrink --box"
            + ("" if max_memory is None else ", or raise --max-memory"))
    if needed > WARN_FRACTION * limit:
        warnings.warn(f"the grid of {size} nodes needs about {_gib(needed)}, {needed / limit:.0%} of the {what} "
                      f"({_gib(limit)})", MemoryWarning, stacklevel=2)
    return needed


def check_schedule_length(start, stop, step):
    """Refuse a curvature schedule of more than ``MAX_SCHEDULE_STEPS`` steps before it is built.

    Returns the number of steps (``start``, ``stop``, ``step`` finite, ``step`` not zero).
    """
    count = np.floor((stop - start) / step + 1e-9) + 1
    if count > MAX_SCHEDULE_STEPS:
        raise MemoryEstimateError(
            f"the curvature schedule {start:g}:{stop:g}:{step:g} has {count:.3g} steps, more than "
            f"{MAX_SCHEDULE_STEPS}; each takes at least seconds: use a larger STEP")
    return int(max(count, 0))


def _gib(n):
    return f"{n / 2 ** 30:.3g} GiB"
