"""What a run produced, read back from its run file: named per-step arrays, fields on demand.

In the manner of PoreSpy's results objects: attributes with names, not
dataset paths.  Every reader of run files outside ``lsmpqs.io`` goes through
``Results.read``, so the committed-steps rule, the checksums and the file
layout are dealt with in one place.

    results = Results.read("runs/demo/drainage.h5")
    results.curvature, results.water_saturation, results.percolated
    results.capillary_pressure(length_unit_m=1e-6, gamma=0.05)   # Pa
    results.phi(3)           # phi after step 3, as stored (float32)
"""
from dataclasses import dataclass

import numpy as np

from .connectivity import parse_face
from .grid import Grid
from .io import RunFile, stored_settings, stored_trapping
from .packing import Packing
from .reservoirs import source_nodes
from .scene import Scene


@dataclass(frozen=True)
class Results:
    """The completed steps of one run file.

    Attributes
    ----------
    path : str
    process : {'drainage', 'imbibition'}
    schedule : ndarray
        The curvatures the run was asked to go through (1 / length unit).
    steps : dict of ndarray
        Every per-step array of the file by name (``io`` lists them): the
        ``StepRecord`` fields, and per grain ``centres`` (steps x N x d),
        ``forces``, ``gas_fraction``, ``moved`` and any extras of the grain model.
    packing : Packing
        The packing at the start of the run.
    grid : Grid
    attributes : dict
        The file's root attributes (``io`` lists them; a coupled case adds its own,
        such as ``effects`` and ``failure``).
    snapshot_steps : list of int
        The completed steps whose phi the file stored (every ``field_stride`` steps).
    """

    path: str
    process: str
    schedule: np.ndarray
    steps: dict
    packing: Packing
    grid: Grid
    attributes: dict
    snapshot_steps: list

    @classmethod
    def read(cls, path):
        """The results of the run file at ``path`` (its committed steps only)."""
        with RunFile.open(path, "r") as run:
            return cls(path=path, process=str(run.attrs["process"]), schedule=run.schedule, steps=run.steps(),
                       packing=run.packing(), grid=run.grid(), attributes=dict(run.attrs),
                       snapshot_steps=run.snapshot_steps())

    @property
    def curvature(self):
        return self.steps["curvature"]

    @property
    def water_saturation(self):
        return self.steps["water_saturation"]

    @property
    def percolated(self):
        return self.steps["percolated"].astype(bool)

    @property
    def converged(self):
        return self.steps["converged"].astype(bool)

    @property
    def interface_area(self):
        return self.steps["interface_area"]

    @property
    def completed(self):
        """Has the run gone through its whole schedule?"""
        return len(self.curvature) == len(self.schedule)

    @property
    def settings(self):
        """The run's ``SolverSettings`` (its numerics; trapping is ``trapping``)."""
        return stored_settings(self.attributes)

    @property
    def trapping(self):
        """Did the run trap water and gas?  Its scene's trapping, or what a file without a scene kept."""
        return stored_trapping(self.attributes)

    @property
    def scene(self):
        """The ``Scene`` the run simulated, or None for a run file written before scenes were stored."""
        text = self.attributes.get("scene")
        return None if text is None else Scene.from_json(text)

    @property
    def outlet(self):
        """The outlet face, (axis, side)."""
        return parse_face(self.attributes["outlet"], self.grid.dim)

    def source_nodes(self, gas_source=None):
        """The nodes the run's gas is connected to: its inlet face and the injection region ``gas_source``
        (the ``fields()`` entry of that name; None when the run has none)."""
        inlet = self.attributes["inlet"]
        return source_nodes(self.grid.shape, None if inlet == "none" else parse_face(inlet, self.grid.dim),
                            gas_source)

    def packing_at(self, step):
        """The packing at the end of completed ``step`` (the start packing if the file has no grain centres)."""
        centres = self.steps.get("centres")
        if centres is not None and len(centres) > step:
            return self.packing.moved(centres[step])
        return self.packing

    def capillary_pressure(self, length_unit_m, gamma):
        """Pc = gamma C / length unit per step, in Pa (``gamma`` in N/m, the length unit in m)."""
        return gamma * self.curvature / length_unit_m

    def phi(self, step):
        """phi after completed step ``step`` (a snapshot of the file, float32)."""
        with RunFile.open(self.path, "r") as run:
            return run.snapshot(step)

    def fields(self):
        """phi, psi, water_lock, gas_lock (and gas_source, if any) after the last completed step."""
        with RunFile.open(self.path, "r") as run:
            return run.fields()
