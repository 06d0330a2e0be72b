"""HDF5 run files: written and flushed after every curvature step, readable, resumable.

Layout::

    /                attrs: format, version, process, inlet, outlet, voxels_per_radius,
                     settings (JSON), spacing, origin, shape, schedule
    /packing/        centres, radii, box
    /steps/          one row per completed step: curvature, water_saturation, percolated,
                     interface_area, time_steps, node_updates, converged, wall_seconds,
                     levelset_seconds, reinit_seconds, connectivity_seconds
    /fields/         phi, psi, water_lock, gas_lock of the last completed step
                     (attrs spacing, origin); what --resume and imbibition start from
    /snapshots/NNNN  phi (float32, compressed) every ``field_stride`` steps

A run stopped at any point loses at most the step in progress.
"""
from dataclasses import asdict, fields
import json

import h5py
import numpy as np

from . import __version__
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
    def create(cls, path, solver, process, schedule, field_stride=1):
        """A new run file for ``solver`` (overwrites ``path``)."""
        h5 = h5py.File(path, "w")
        grid = solver.grid
        h5.attrs.update({
            "format": FORMAT, "version": __version__, "process": process,
            "inlet": _face_name(solver.inlet), "outlet": _face_name(solver.outlet),
            "voxels_per_radius": solver.voxels_per_radius,
            "settings": json.dumps(solver.settings.to_dict()),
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
        group = h5.create_group("fields")
        group.attrs.update({"spacing": grid.spacing, "origin": np.array(grid.origin)})
        group.create_dataset("psi", data=solver.psi, compression="gzip")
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
        """The completed steps as a dict of arrays."""
        return {name: self._h5["steps"][name][...] for name in STEP_FIELDS}

    def packing(self):
        group = self._h5["packing"]
        return Packing(group["centres"][...], group["radii"][...], group["box"][...])

    def solver(self, settings=None):
        """A solver standing at the last completed step of this run."""
        attrs = self._h5.attrs
        settings = settings or SolverSettings.from_dict(json.loads(attrs["settings"]))
        solver = PQSSolver(self.packing(), float(attrs["voxels_per_radius"]), inlet=attrs["inlet"],
                           outlet=attrs["outlet"], settings=settings)
        solver.restore({name: self._h5["fields"][name][...] for name in STATE_FIELDS})
        return solver

    # --- writing --------------------------------------------------------------------------
    def append(self, record, solver):
        """Add one completed step and the field state after it, then flush."""
        index = self.completed_steps
        for name, value in solver.state().items():
            self._h5["fields"][name][...] = value
        self._h5["fields"].attrs["step"] = index
        if index % self.field_stride == 0:
            name = f"{index:04d}"
            if name in self._h5["snapshots"]:
                del self._h5["snapshots"][name]
            self._h5["snapshots"].create_dataset(name, data=solver.phi.astype(np.float32), compression="gzip")
        row = asdict(record)
        for name in STEP_FIELDS:
            dataset = self._h5["steps"][name]
            dataset.resize((index + 1,))
            dataset[index] = row[name]
        self._h5.flush()

    def truncate_to_fields(self):
        """Drop step rows written after the saved fields (a run killed inside ``append``)."""
        keep = int(self._h5["fields"].attrs.get("step", -1)) + 1
        if keep < self.completed_steps:
            for name in STEP_FIELDS:
                self._h5["steps"][name].resize((keep,))
        return keep


def _face_name(face):
    axis, side = face
    return "xyz"[axis] + ("-" if side < 0 else "+")
