"""LSMPQS: level-set progressive quasi-static drainage and imbibition in grain packings."""
from .packing import Packing, PackingError, read_text, write_text
from .grid import Grid
from .settings import SolverSettings
from .pqs import PQSSolver
from .records import GrainStep, StepRecord
from .schedule import curvature_schedule, parse_schedule
from .resolution import ResolutionWarning

__version__ = "0.1.0"
