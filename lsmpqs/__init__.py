"""LSMPQS: level-set progressive quasi-static drainage and imbibition in grain packings."""
import os

import numba


def _prefer_openmp_threads():
    """Numba's parallel kernels run on OpenMP threads, unless the user chose a threading layer.

    Numba prefers TBB where it finds it, and YADE's Debian packages bring
    it.  The level-set kernels launch a parallel region for every
    Runge-Kutta stage, thousands a curvature step, each on a few thousand
    band nodes; on a 2-core machine TBB's launches made the test suite
    several times slower than one thread, and OpenMP's did not
    (``docs/solver.md``, Speed).
    """
    if "NUMBA_THREADING_LAYER" not in os.environ and "NUMBA_THREADING_LAYER_PRIORITY" not in os.environ:
        numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]


_prefer_openmp_threads()

from .packing import Packing, PackingError, read_text, write_text  # noqa: E402
from .grid import Grid  # noqa: E402
from .settings import SolverSettings  # noqa: E402
from .pqs import PQSSolver  # noqa: E402
from .records import GrainStep, StepRecord  # noqa: E402
from .schedule import curvature_schedule, parse_schedule  # noqa: E402
from .resolution import ResolutionWarning  # noqa: E402

__version__ = "0.1.0"
