"""Compile and cache every numba kernel once, so that a user's first run starts at once.

numba compiles a kernel on its first call and, with ``cache=True``, stores
the machine code beside the source (or under ``NUMBA_CACHE_DIR``).  The
parallel level-set kernels take tens of seconds to compile; ``make setup``
(``docker/install.sh``) runs this module so that the set-up pays for it,
not the first drainage::

    python3 -m lsmpqs.warmup

Before a SLURM array or any set of processes sharing a file system, run it
once on one node: processes then only read the cache.
"""
import time
import warnings

import numpy as np

from .connectivity import ConnectedPart
from .forces import grain_forces
from .packing import Packing
from .pqs import PQSSolver
from .settings import SolverSettings


def _tiny_packings():
    """A two-disk throat and a three-sphere throat: every kernel, in both dimensions, in a second or so."""
    disks = Packing([[0.0, -1.3], [0.0, 1.3]], [1.0, 1.0], [[-1.5, -1.3], [1.5, 1.3]])
    a = 2.2
    spheres = Packing([[0.0, 0.0, 0.0], [0.0, a / 2, a * np.sqrt(3) / 2]], [1.0, 1.0],
                      [[-1.5, 0.0, 0.0], [1.5, a / 2, a * np.sqrt(3) / 2]])
    return disks, spheres


def compile_kernels():
    """Run a few time steps, a reinitialisation, a trapping check, a curvature sample and the forces in 2D and 3D.

    The time steps run at zero contact angle and at 30 degrees, which adds
    the continuation into the grains (``lsmpqs.levelset.wetting``).

    The kernels take the scheme and the dimension as arguments, not as
    types, so one call per dimension compiles every variant.

    Returns the seconds it took (the compilation, on a cold cache).
    """
    started = time.perf_counter()
    settings = SolverSettings(max_time_steps=8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a capped step and coarse-grid warnings are expected here
        for packing in _tiny_packings():
            solver = PQSSolver(packing, 4, settings=settings)
            solver.equilibrate(2.0)
            solver.free_interface_curvature(clearance=0.0)
            grain_forces(solver.phi, solver.grid, solver.packing, pc=2.0, gamma=1.0)
            PQSSolver(packing, 4, settings=settings, contact_angle=30.0).equilibrate(2.0)
    _follow_a_connected_part()
    return time.perf_counter() - started


def _follow_a_connected_part():
    """Two trapping checks' worth of ``ConnectedPart``, the second followed from the first: its kernels compiled."""
    phase = np.zeros((8, 8, 8), dtype=bool)
    phase[:3] = True
    seeds = np.zeros_like(phase)
    seeds[0] = True
    part = ConnectedPart(seeds, full_connectivity=True)
    part.update(phase)
    phase[3, 4, 4], phase[2, 2, 2] = True, False
    part.update(phase)


if __name__ == "__main__":
    print(f"lsmpqs: numba kernels compiled and cached in {compile_kernels():.1f} s")
