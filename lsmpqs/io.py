"""HDF5 run files: written and flushed after every curvature step, readable, resumable.

Layout::

    /                attrs: format, version, process, inlet, outlet, voxels_per_radius,
                     settings (JSON), grains (JSON), spacing, origin, shape, schedule
    /packing/        centres, radii, box
    /steps/          one row per completed step: curvature, water_saturation, percolated,
                     interface_area, time_steps, node_updates, converged, wall_seconds,
                     levelset_seconds, reinit_seconds, connectivity_seconds; per grain
                     centres (steps x N x d), forces (steps x N x d), gas_fraction
                     (steps x N); moved, forces_seconds, motion_seconds, and any
                     extras of the grain model (see ``grains.GrainStep``)
    /                attrs io_seconds: time spent writing steps
    /fields/         phi, psi, water_lock, gas_lock of the last completed step
                     (attrs spacing, origin); what --resume and imbibition start from;
                     gas_source, the injection region, when the run has one
    /snapshots/NNNN  phi (float32, compressed) every ``field_stride`` steps

A run stopped at any point loses at most the step in progress.
"""
from dataclasses import asdict, fields
import json
import time

import h5py
import numpy as np

from . import __version__
from .grains import GRAIN_FIELDS, FixedGrains, from_json
from .packing import Packing
from .pqs import PQSSolver, StepRecord
from .settings import SolverSettings

FORMAT = "lsmpqs-run-1"
STEP_FIELDS = [f.name for f in fields(StepRecord)]
STATE_FIELDS = ("phi", "water_lock", "gas_lock")


class RunFileError(ValueError):
    """A run file that cannot be continued or read as asked."""


class RunFile:
    """One run's HDF5 file, open for appending steps."""

    def __init__(self, handle, field_stride=1):
        self._h5 = handle
        self.field_stride = int(field_stride)

    @classmethod
    def create(cls, path, solver, process, schedule, field_stride=1, grains=None):
        """A new run file for ``solver`` and a grain model (default ``FixedGrains()``); overwrites ``path``."""
        grains = grains or FixedGrains()
        h5 = h5py.File(path, "w")
        grid = solver.grid
        h5.attrs.update({
            "format": FORMAT, "version": __version__, "process": process,
            "inlet": _face_name(solver.inlet), "outlet": _face_name(solver.outlet),
            "voxels_per_radius": solver.voxels_per_radius,
            "settings": json.dumps(solver.settings.to_dict()), "grains": grains.to_json(),
            "spacing": grid.spacing, "origin": np.array(grid.origin), "shape": np.array(grid.shape),
            "schedule": np.asarray(schedule, dtype=float), "field_stride": int(field_stride),
        })
        packing = h5.create_group("packing")
        for name in ("centres", "radii", "box"):
            packing[name] = getattr(solver.packing, name)
        steps = h5.create_group("steps")
        for name in STEP_FIELDS:
            dtype = bool if name in ("percolated", "converged") else (
                np.int64 if name in ("time_steps", "node_updates") else float)
            steps.create_dataset(name, shape=(0,), maxshape=(None,), dtype=dtype)
        n, dim = solver.packing.centres.shape
        per_grain = {"centres": (n, dim), "forces": (n, dim), "gas_fraction": (n,)}
        for name in GRAIN_FIELDS:
            shape = per_grain.get(name, ())
            dtype = np.int64 if name == "moved" else float
            steps.create_dataset(name, shape=(0,) + shape, maxshape=(None,) + shape, dtype=dtype)
        group = h5.create_group("fields")
        group.attrs.update({"spacing": grid.spacing, "origin": np.array(grid.origin)})
        group.create_dataset("psi", data=solver.psi, compression="gzip")
        if solver.gas_source is not None:
            group.create_dataset("gas_source", data=solver.gas_source, compression="gzip")
        for name, value in solver.state().items():
            group.create_dataset(name, data=value, compression="gzip")
        h5.create_group("snapshots")
        h5.flush()
        return cls(h5, field_stride)

    @classmethod
    def open(cls, path, mode="r+"):
        """An existing run file (``mode='r'`` to read only)."""
        try:
            h5 = h5py.File(path, mode)
        except OSError as error:
            raise RunFileError(f"cannot open run file {path}: {error}") from None
        if h5.attrs.get("format") != FORMAT:
            h5.close()
            raise RunFileError(f"{path} is not an lsmpqs run file (format {h5.attrs.get('format')!r})")
        return cls(h5, int(h5.attrs["field_stride"]))

    def close(self):
        self._h5.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- reading --------------------------------------------------------------------------
    @property
    def attrs(self):
        return self._h5.attrs

    @property
    def completed_steps(self):
        return int(self._h5["steps/curvature"].shape[0])

    @property
    def schedule(self):
        return np.asarray(self._h5.attrs["schedule"])

    def steps(self):
        """The completed steps as a dict of arrays (grain fields and extras included)."""
        return {name: dataset[...] for name, dataset in self._h5["steps"].items()}

    def packing(self, step=None):
        """The packing at the start (``step=None``) or at the end of a completed step (-1: the last)."""
        group = self._h5["packing"]
        packing = Packing(group["centres"][...], group["radii"][...], group["box"][...])
        if step is None:
            return packing
        return packing.moved(self._h5["steps/centres"][step])

    def grains(self):
        """The grain model of this run (fixed or kinematic)."""
        return from_json(self._h5.attrs["grains"])

    def solver(self, settings=None):
        """A solver standing at the last completed step of this run."""
        attrs = self._h5.attrs
        settings = settings or SolverSettings.from_dict(json.loads(attrs["settings"]))
        packing = self.packing(-1 if self.completed_steps else None)
        inlet = None if attrs["inlet"] == "none" else attrs["inlet"]
        source = self._h5["fields"]["gas_source"][...] if "gas_source" in self._h5["fields"] else None
        solver = PQSSolver(packing, float(attrs["voxels_per_radius"]), inlet=inlet,
                           outlet=attrs["outlet"], settings=settings, gas_source=source)
        solver.restore({name: self._h5["fields"][name][...] for name in STATE_FIELDS})
        return solver

    # --- writing --------------------------------------------------------------------------
    def append(self, record, solver, grain_step):
        """Add one completed step (StepRecord, GrainStep) and the field state after it, then flush.

        The time spent here accumulates in the root attribute ``io_seconds``.
        """
        started = time.perf_counter()
        index = self.completed_steps
        for name, value in (solver.state() | {"psi": solver.psi}).items():
            self._h5["fields"][name][...] = value
        self._h5["fields"].attrs["step"] = index
        if index % self.field_stride == 0:
            name = f"{index:04d}"
            if name in self._h5["snapshots"]:
                del self._h5["snapshots"][name]
            self._h5["snapshots"].create_dataset(name, data=solver.phi.astype(np.float32), compression="gzip")
        row = asdict(record) | asdict(grain_step)
        row |= row.pop("extras")
        steps = self._h5["steps"]
        for name, value in row.items():
            if name not in steps:
                steps.create_dataset(name, shape=(0,), maxshape=(None,), dtype=type(value))
            dataset = steps[name]
            dataset.resize(index + 1, axis=0)
            dataset[index] = row[name]
        self._h5.flush()
        self._h5.attrs["io_seconds"] = self._h5.attrs.get("io_seconds", 0.0) + time.perf_counter() - started
        self._h5.flush()

    def truncate_to_fields(self):
        """Drop step rows written after the saved fields (a run killed inside ``append``)."""
        keep = int(self._h5["fields"].attrs.get("step", -1)) + 1
        if keep < self.completed_steps:
            for dataset in self._h5["steps"].values():
                dataset.resize(keep, axis=0)
        return keep


def _face_name(face):
    if face is None:
        return "none"
    axis, side = face
    return "xyz"[axis] + ("-" if side < 0 else "+")
