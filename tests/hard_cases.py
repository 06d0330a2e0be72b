"""What the hard-case tests share: a generous step cap, node coordinates, bounds on phi, the axis apex.

The hard cases are ``test_hard_grids.py`` (contacts, unresolved throats) and
``test_hard_runs.py`` (curvature jumps, long runs, trapped volumes, creeping
menisci, degenerate input).  Every test states the reason for its tolerance.
Cases the solver fails today are ``xfail(strict=True)``: they assert what the
solver should do, so they turn into failures (XPASS) the day it does, and
the marker can go.

Grid limits used throughout: the curvature kernel clamps kappa at one per
node spacing, so no meniscus of curvature above about 1/dx can be held.
Schedules here stay at or below 2/dx, and "the grid's curvature range" is
C <= 1/dx.
"""
import warnings

import numpy as np

from lsmpqs import PQSSolver, SolverSettings
from lsmpqs.pqs import BUFFER
from lsmpqs.resolution import ResolutionWarning

THROAT_VOXELS = 20  # walled_throat_2d, h = 0.2 R is 4 spacings: "at least 4 voxels across the half-gap"
CAP = 30_000   # time steps per curvature: every converging case here needs < 8000; a stuck one fails fast


def settings(**changes):
    return SolverSettings(**{"max_time_steps": CAP, **changes})


def node_x(solver):
    """x of every node, broadcast to the grid shape."""
    return np.broadcast_to(solver.grid.axis_coordinates(0)[(slice(None),) + (None,) * (solver.grid.dim - 1)],
                           solver.grid.shape)


def field_is_bounded(solver):
    """phi finite and no larger than a grain's depth or the band's far value (one spacing of slack)."""
    phi = solver.phi
    bound = max(solver.packing.radii.max(), (solver.settings.band_width + BUFFER) * solver.grid.spacing)
    return bool(np.isfinite(phi).all() and np.abs(phi).max() <= bound + solver.grid.spacing)


def axis_apex(solver):
    """x of the meniscus on the row y = 0 (the mirror plane of ``half_throat_2d``), by linear interpolation."""
    x, dx = solver.grid.axis_coordinates(0), solver.grid.spacing
    row = solver.phi[:, 0]
    i = np.nonzero((row[:-1] < 0) & (row[1:] >= 0))[0][-1]
    return x[i] + dx * row[i] / (row[i] - row[i + 1])


def quiet_solver(*args, **kwargs):
    """A solver built with ResolutionWarning turned into an error: the geometry must be resolved."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResolutionWarning)
        return PQSSolver(*args, **kwargs)
