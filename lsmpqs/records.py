"""What one curvature step produced: the solver's record and the grains' results, as run files store them."""
from dataclasses import dataclass, field, fields

import numpy as np


@dataclass
class StepRecord:
    """What one converged (or capped) curvature step produced."""

    curvature: float
    water_saturation: float
    interface_area: float
    percolated: bool
    time_steps: int
    node_updates: int
    converged: bool
    wall_seconds: float
    levelset_seconds: float
    reinit_seconds: float
    connectivity_seconds: float


@dataclass(frozen=True)
class GrainStep:
    """Per-grain results of one curvature step.

    Attributes
    ----------
    centres : ndarray, shape (N, d)
        Grain centres at the end of the step.
    forces : ndarray, shape (N, d)
        Gas-pressure plus surface-tension force on each grain (packing units;
        per unit depth in 2D) at the step's converged interface.
    gas_fraction : ndarray, shape (N,)
        Gas-covered fraction of each grain's surface.
    moved : int
        Grain moves made during the step (summed over re-equilibrations).
    forces_seconds, motion_seconds : float
        Time spent integrating forces and moving grains (rule or DEM).
    extras : dict of str to float
        Further per-step numbers a grain model reports (the DEM's steps and
        wall stresses, say); each becomes a ``/steps/<name>`` dataset.
    """

    centres: np.ndarray
    forces: np.ndarray
    gas_fraction: np.ndarray
    moved: int
    forces_seconds: float = 0.0
    motion_seconds: float = 0.0
    extras: dict = field(default_factory=dict)


STEP_FIELDS = [f.name for f in fields(StepRecord)]
GRAIN_FIELDS = [f.name for f in fields(GrainStep) if f.name != "extras"]
