"""The runs of a kinematic case (report section 3): fixed against movable grains on one packing, read back.

A case script builds its packing and chooses the grid, the curvature
schedule and k0; ``drain_fixed_and_movable`` drains the packing once with
fixed grains and once per k0 with the kinematic rule
(``lsmpqs.grains.KinematicGrains``) and reads each run file back into a
``Run``, which holds the measures the report describes, defined once here:

entry C
    The first curvature at which Sw has fallen ``ENTRY_DRAINED`` (0.05) below
    the reference: Sw after the first equilibration on the original packing
    (the fixed run's first step, the same for every run).  Drainage starts
    there, past the pockets at the inlet face that the first curvature
    already fills.
percolation C
    The first curvature at which the gas spans inlet to outlet.
largest drop
    The largest fall of Sw between two consecutive steps, the first step
    counted from the reference (so the inlet pockets do not count, and what
    the first grain moves drain does), and the curvature it ends at: one
    big drop is the fixed lattice's single jump; a more gradual curve has a
    smaller one.
final Sw
    Sw at the last curvature of the schedule, the same for every run: the
    irreducible water saturation the run reaches.
interface area
    Gas/water interface area (2D: length per unit depth) at percolation.
branches
    Tips of the skeleton (``lsmpqs.patterns``) of the inlet-connected gas
    at percolation, the planes next to the inlet left out
    (``SKELETON_SKIP``): one straight channel has one tip, a ramified,
    branching gas many.  Junctions are the clusters of skeleton nodes with
    three or more neighbours.
gas volume
    Volume of the inlet-connected gas at percolation (the body the skeleton
    is taken from).
specific interface area, branch density
    Interface area and skeleton tips at percolation per unit gas volume:
    measures of the gas's shape, not of its size.  Movable grains drain
    earlier, so at percolation their gas is larger, and a larger body has
    more area and more tips whatever its shape; a channel has little area
    and few tips for its volume, a ramified gas of thin branches much.

The pathways and openings of the gas are defined in ``lsmpqs.patterns``,
the crack plane of the openings in ``_cracks``.
"""
from dataclasses import dataclass, field
from functools import cached_property
import os
import time

import numpy as np

from lsmpqs import patterns
from lsmpqs.connectivity import gas_connected_to_inlet
from lsmpqs.grid import Grid
from lsmpqs.outputs import GAMMA, UNIT_RADIUS_M, write_case_outputs
from lsmpqs.io import RunFileError
from lsmpqs.packing import Packing
from lsmpqs.results import Results
from lsmpqs.scene import Scene
from lsmpqs.run import drain

ENTRY_DRAINED = 0.05      # entry curvature: first C at which Sw has fallen this much below the first step's
SKELETON_SKIP = 2         # node planes next to the inlet left out of the skeleton (the reservoir's gas sheet)
SKELETON_METHOD = "lee"   # Lee's thinning in 2D as in 3D (scikit-image's 2D default is Zhang's)


@dataclass
class Run:
    """One drainage run read back from its run file, with the measures of the module doc."""

    label: str
    k0: float
    path: str
    curvature: np.ndarray
    saturation: np.ndarray
    percolated: np.ndarray
    area: np.ndarray
    converged: np.ndarray
    moved: np.ndarray
    centres: np.ndarray            # (steps, N, d) at the end of each step
    packing: Packing               # the packing at the start
    grid: Grid
    source: np.ndarray             # the nodes gas enters by: the run's inlet face
    wall_seconds: float = np.nan
    reference: float = None        # Sw of the first equilibration on the original packing (module doc)
    branches: int = None
    junctions: int = None
    gas_volume: float = None       # inlet-connected gas at percolation (module doc)
    extra: dict = field(default_factory=dict)

    @property
    def movable(self):
        return self.k0 is not None

    @property
    def entry(self):
        drained = np.flatnonzero(self.saturation <= self._reference - ENTRY_DRAINED)
        return float(self.curvature[drained[0]]) if drained.size else None

    @property
    def percolation_index(self):
        return int(np.argmax(self.percolated)) if self.percolated.any() else None

    @property
    def percolation(self):
        i = self.percolation_index
        return None if i is None else float(self.curvature[i])

    @property
    def shown_index(self):
        """The percolation step, or the last one if the gas never spans."""
        i = self.percolation_index
        return len(self.curvature) - 1 if i is None else i

    @property
    def mid_index(self):
        """A step before percolation (or the last step) where Sw is nearest half-way from the first to that one."""
        last = self.shown_index
        if last == 0:
            return 0
        target = 0.5 * (self.saturation[0] + self.saturation[last])
        return int(np.argmin(np.abs(self.saturation[:last] - target)))

    @property
    def drops(self):
        return -np.diff(np.concatenate([[self._reference], self.saturation]))

    @property
    def _reference(self):
        return self.saturation[0] if self.reference is None else self.reference

    @property
    def largest_drop(self):
        return float(self.drops.max())

    @property
    def largest_drop_at(self):
        return float(self.curvature[int(np.argmax(self.drops))])

    @property
    def final_saturation(self):
        return float(self.saturation[-1])

    @property
    def area_at_percolation(self):
        i = self.percolation_index
        return None if i is None else float(self.area[i])

    @property
    def specific_area_at_percolation(self):
        """Interface area at percolation per unit gas volume (None if the gas never spans)."""
        area = self.area_at_percolation
        return None if area is None else area / self.gas_volume

    @property
    def branch_density(self):
        """Skeleton tips at percolation (or the last step) per unit gas volume."""
        return self.branches / self.gas_volume

    @cached_property
    def results(self):
        """The run file read back (once)."""
        return Results.read(self.path)

    def snapshot(self, index):
        """phi after step ``index`` (the run must store every step: field_stride 1)."""
        return self.results.phi(index).astype(float)

    def gas(self, index):
        """Gas connected to the inlet after step ``index``."""
        return gas_connected_to_inlet(self.snapshot(index) < 0, self.source)

    def openings(self, index=None):
        """The openings (``lsmpqs.patterns``) after step ``index``, by default ``shown_index``: (n, 2) grain indices."""
        index = self.shown_index if index is None else index
        return patterns.openings(self.packing.centres, self.centres[index], self.gas(index), self.grid)


def read_run(path, label, k0=None, wall_seconds=None):
    """A ``Run`` from a run file written by ``drain``.

    ``wall_seconds`` defaults to the time the file's steps record
    (equilibrations, forces, grain moves).
    """
    results = Results.read(path)
    steps, grid = results.steps, results.grid
    if wall_seconds is None:
        wall_seconds = float(sum(steps[name].sum() for name in ("wall_seconds", "forces_seconds", "motion_seconds")))
    return Run(label=label, k0=k0, path=path, curvature=results.curvature, saturation=results.water_saturation,
               percolated=results.percolated, area=results.interface_area, converged=results.converged,
               moved=steps["moved"], centres=steps["centres"], packing=results.packing, grid=grid,
               source=results.source_nodes(), wall_seconds=wall_seconds)


def run_name(k0, vacated_space="touching"):
    """``fixed``, ``k0_<k0>``, or ``k0_<k0>_water`` (fixed runs serve both vacated-space rules)."""
    if k0 is None:
        return "fixed"
    return f"k0_{k0:g}" if vacated_space == "touching" else f"k0_{k0:g}_{vacated_space}"


def _complete(path, schedule):
    """Does ``path`` hold a finished run of ``schedule``?"""
    if not os.path.exists(path):
        return False
    try:
        results = Results.read(path)
    except (OSError, RunFileError):
        return False
    return results.schedule.shape == np.shape(schedule) and np.allclose(results.schedule, schedule) \
        and results.completed


def drain_fixed_and_movable(packing, schedule, voxels_per_radius, out, k0s, rigid_fraction=0.8, numerics=None,
                            pinned=(), progress=True, initial_gas=None, reuse=False, vacated_space="touching",
                            units=(UNIT_RADIUS_M, GAMMA)):
    """Drain ``packing`` with fixed grains, then with the kinematic rule for each k0; the Runs.

    Run files go to ``out/fixed.h5`` and ``out/<run_name>.h5``, with phi stored
    after every step (the figures and the branch counts read them).  With
    ``reuse``, a run file that already holds the whole schedule is read
    back instead of run again (the caller vouches that it was made with the
    same packing and settings).  The scenes ask for the gas-pressure force
    only: the kinematic rule moves grains by their gas contact, not by
    forces.  ``numerics`` as for ``lsmpqs.run.drain``.  Then ``out/pc_sw.csv`` and the ParaView
    files of every run are written (``lsmpqs.outputs``), with the unit
    radius and gamma ``units`` (metres, N/m; ``lsmpqs.outputs.add_units_arguments``).
    """
    os.makedirs(out, exist_ok=True)
    runs = []
    for k0 in [None] + list(k0s):
        if k0 is None:
            scene, label = Scene("fixed", packing.dim), "fixed grains"
        else:
            scene = Scene("kinematic", packing.dim, k0=k0, rigid_fraction=rigid_fraction, pinned=pinned,
                          vacated_space=vacated_space)
            label = f"movable, k0 = {k0:g}" + ("" if vacated_space == "touching" else f", vacated: {vacated_space}")
        path = os.path.join(out, run_name(k0, vacated_space) + ".h5")
        if progress:
            print(f"--- {label}: {path}", flush=True)
        if reuse and _complete(path, schedule):
            runs.append(read_run(path, label, k0))
            if progress:
                print("    complete: read back, not run again", flush=True)
            continue
        tick = time.perf_counter()
        drain(packing, schedule, voxels_per_radius, path, scene, numerics, progress=progress, field_stride=1,
              initial_gas=initial_gas)
        runs.append(read_run(path, label, k0, time.perf_counter() - tick))
    for run in runs:
        run.reference = float(runs[0].saturation[0])
    for path in write_case_outputs({run_name(run.k0, vacated_space): run.results for run in runs}, out, *units):
        if progress:
            print(f"    written: {path}", flush=True)
    return runs


def add_shape_measures(runs):
    """Skeleton tips, junctions and gas volume at percolation (or the last step) for each run."""
    for run in runs:
        gas = run.snapshot(run.shown_index) < 0
        pattern = patterns.gas_pattern(gas, run.source, run.grid.spacing, skip=SKELETON_SKIP, method=SKELETON_METHOD)
        run.branches, run.junctions, run.gas_volume = pattern.branches, pattern.junctions, pattern.volume
