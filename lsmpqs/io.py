"""HDF5 run files: written step by step, each step committed by one last write, readable, resumable.

Layout::

    /                attrs: format, version, process, inlet, outlet, voxels_per_radius,
                     settings (JSON, ``SolverSettings``), grains (JSON), scene (JSON,
                     ``lsmpqs.scene``; files written before it was stored have none),
                     spacing, origin, shape, schedule,
                     field_stride, io_seconds (time spent writing steps), and
                     committed_steps, written last: the number of completed steps
    /packing/        centres, radii, box
    /states/K/       the run after K completed steps (only K = committed_steps is kept):
      steps/         one row per completed step: curvature, water_saturation, percolated,
                     interface_area, time_steps, node_updates, converged, wall_seconds,
                     levelset_seconds, reinit_seconds, connectivity_seconds; per grain
                     centres (steps x N x d), forces (steps x N x d), gas_fraction
                     (steps x N); moved, forces_seconds, motion_seconds, and any
                     extras of the grain model (see ``grains.GrainStep``)
      fields/        phi, psi, water_lock, gas_lock after the last completed step
                     (attrs spacing, origin, step); what --resume and imbibition start
                     from; gas_source, the injection region, when the run has one
    /current         soft link to /states/K
    /steps, /fields  soft links to /current/steps and /current/fields
    /snapshots/NNNN  phi (float32, compressed) after step NNNN, every ``field_stride`` steps

Every dataset carries a fletcher32 checksum: a damaged one is reported, not used.

The run's trapping is its scene's.  A file without a scene keeps it in its
settings as ``trapping``, as every file did before trapping became part of
the scene (``RunFile.trapping``).

A step is written into a new group ``/states/K+1`` beside the committed one;
the commit moves its snapshot into ``/snapshots``, points ``/current`` at it,
sets ``committed_steps`` and flushes; only then is ``/states/K`` deleted.  A
write interrupted by an exception is rolled back before the file is closed;
a killed process leaves on disk what the last flush wrote.  Readers and
``--resume`` go by ``committed_steps`` and ignore anything written after it
(opening a file for appending deletes it).
"""
from dataclasses import asdict
import json
import time

import h5py
import numpy as np

from . import __version__
from .grid import Grid
from .packing import Packing
from .records import GRAIN_FIELDS, STEP_FIELDS
from .scene import Scene
from .settings import SolverSettings

FORMAT = "lsmpqs-run-2"
OLD_FORMAT = "lsmpqs-run-1"  # fields overwritten in place: read, not continued
STATE_FIELDS = ("phi", "water_lock", "gas_lock")
ROOT_ATTRS = ("process", "inlet", "outlet", "voxels_per_radius", "settings", "grains", "spacing", "origin",
              "shape", "schedule", "field_stride")


class RunFileError(ValueError):
    """A run file that cannot be continued or read as asked."""


class RunFile:
    """One run's HDF5 file, open for appending steps or for reading."""

    def __init__(self, handle, field_stride=1):
        self._h5 = handle
        self.field_stride = int(field_stride)

    @property
    def path(self):
        """The file's name."""
        return self._h5.filename

    @classmethod
    def create(cls, path, solver, process, schedule, grains, field_stride=1, scene=None):
        """A new run file for ``solver``, a grain model (``lsmpqs.grains``) and the ``Scene``; overwrites ``path``.

        The solver's trapping is stored as the scene's, or, with no scene, in
        the settings (see the module's docstring).

        Raises
        ------
        ValueError
            If the scene's trapping is not the solver's (the file would
            describe another run than the one it records), before ``path`` is touched.
        """
        if scene is not None and scene.trapping != solver.trapping:
            raise ValueError(f"the scene has trapping={scene.trapping} and the solver trapping={solver.trapping}")
        settings = solver.settings.to_dict()
        if scene is None:
            settings["trapping"] = solver.trapping
        h5 = h5py.File(path, "w")
        grid = solver.grid
        h5.attrs.update({
            "format": FORMAT, "version": __version__, "process": process,
            "inlet": _face_name(solver.inlet), "outlet": _face_name(solver.outlet),
            "voxels_per_radius": solver.voxels_per_radius,
            "settings": json.dumps(settings), "grains": grains.to_json(),
            "spacing": grid.spacing, "origin": np.array(grid.origin), "shape": np.array(grid.shape),
            "schedule": np.asarray(schedule, dtype=float), "field_stride": int(field_stride),
        })
        if scene is not None:
            h5.attrs["scene"] = scene.to_json()
        packing = h5.create_group("packing")
        for name in ("centres", "radii", "box"):
            _write(packing, name, getattr(solver.packing, name))
        state = h5.create_group("states/0")
        steps = state.create_group("steps")
        for name in STEP_FIELDS:
            dtype = bool if name in ("percolated", "converged") else (
                np.int64 if name in ("time_steps", "node_updates") else float)
            _write(steps, name, np.empty((0,), dtype=dtype))
        n, dim = solver.packing.centres.shape
        per_grain = {"centres": (n, dim), "forces": (n, dim), "gas_fraction": (n,)}
        for name in GRAIN_FIELDS:
            dtype = np.int64 if name == "moved" else float
            _write(steps, name, np.empty((0,) + per_grain.get(name, ()), dtype=dtype))
        _write_fields(state, solver, -1)
        h5.create_group("snapshots")
        h5["current"] = h5py.SoftLink("/states/0")
        h5["steps"] = h5py.SoftLink("/current/steps")
        h5["fields"] = h5py.SoftLink("/current/fields")
        h5.attrs["committed_steps"] = 0
        h5.flush()
        return cls(h5, field_stride)

    @classmethod
    def open(cls, path, mode="r+"):
        """An existing run file (``mode='r'`` to read only).

        Raises
        ------
        RunFileError
            If ``path`` cannot be opened, is not an lsmpqs run file, misses
            part of what a run file holds, or (``mode='r+'``) was written in
            the earlier format, which cannot be continued.  Opening for
            appending deletes whatever was written after the last committed step.
        """
        try:
            h5 = h5py.File(path, mode)
        except OSError as error:
            raise RunFileError(f"cannot open run file {path}: {error}") from None
        run = cls(h5)
        try:
            run._check(mode)
            run.field_stride = int(h5.attrs["field_stride"])
            if mode != "r":
                run._discard_uncommitted()
        except BaseException:
            h5.close()
            raise
        return run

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
        """Steps committed to the file (anything written after them is ignored)."""
        if self._legacy:
            rows = self._h5["steps/curvature"].shape[0]
            return min(rows, int(self._h5["fields"].attrs.get("step", -1)) + 1)
        return int(self._h5.attrs["committed_steps"])

    @property
    def schedule(self):
        return np.asarray(self._h5.attrs["schedule"])

    @property
    def _legacy(self):
        return self._h5.attrs.get("format") == OLD_FORMAT

    def _state(self, part):
        """Path of ``part`` ('steps' or 'fields') of the committed state."""
        return part if self._legacy else f"states/{self.completed_steps}/{part}"

    def _read(self, path, rows=None):
        """The data of dataset ``path``, checked; a missing or damaged one raises RunFileError."""
        try:
            dataset = self._h5[path]
            return dataset[...] if rows is None else dataset[:rows]
        except KeyError:
            raise RunFileError(f"{self.path}: /{path} is missing; the file is damaged or not a run file") from None
        except OSError as error:
            raise RunFileError(f"{self.path}: /{path} cannot be read, the file is damaged ({error})") from None

    def steps(self):
        """The completed steps as a dict of arrays (grain fields and extras included)."""
        path, rows = self._state("steps"), (self.completed_steps if self._legacy else None)
        return {name: self._read(f"{path}/{name}", rows) for name in self._h5[path]}

    def fields(self):
        """The fields after the last completed step (phi, psi, water_lock, gas_lock[, gas_source]) as a dict."""
        path = self._state("fields")
        return {name: self._read(f"{path}/{name}") for name in self._h5[path]}

    def snapshot_steps(self):
        """Indices of the completed steps whose phi is stored in /snapshots, rising."""
        done = self.completed_steps
        return sorted(int(name) for name in self._h5["snapshots"] if name.isdigit() and int(name) < done)

    def snapshot(self, step):
        """phi (float32) after completed step ``step``."""
        if step not in self.snapshot_steps():
            raise RunFileError(f"{self.path}: no snapshot of step {step}")
        return self._read(f"snapshots/{step:04d}")

    def packing(self, step=None):
        """The packing at the start (``step=None``) or at the end of a completed step (-1: the last)."""
        packing = Packing(*(self._read(f"packing/{name}") for name in ("centres", "radii", "box")))
        if step is None:
            return packing
        return packing.moved(self.steps()["centres"][step])

    def grid(self):
        """The solver's grid, from the attributes shape, spacing and origin."""
        attrs = self._h5.attrs
        return Grid(tuple(int(n) for n in attrs["shape"]), float(attrs["spacing"]),
                    tuple(float(o) for o in attrs["origin"]))

    def settings(self):
        """The solver settings of this run (``stored_settings``)."""
        try:
            return stored_settings(self._h5.attrs)
        except (ValueError, TypeError) as error:
            raise RunFileError(f"{self.path}: the attribute 'settings' is not valid solver settings: {error}") \
                from None

    def trapping(self):
        """Does this run trap water and gas? (``stored_trapping``)."""
        try:
            return stored_trapping(self._h5.attrs)
        except (ValueError, TypeError) as error:
            raise RunFileError(f"{self.path}: the run's trapping cannot be read: {error}") from None

    def grains_spec(self):
        """The grain model of this run as stored: its JSON text (``lsmpqs.grains.from_json`` builds it)."""
        return self._h5.attrs["grains"]

    def _check(self, mode):
        """Refuse what is not a complete run file of a known format (messages name the file)."""
        attrs = self._h5.attrs
        found = attrs.get("format")
        if found not in (FORMAT, OLD_FORMAT):
            raise RunFileError(f"{self.path} is not an lsmpqs run file (format attribute {found!r}, "
                               f"expected {FORMAT!r})")
        if self._legacy and mode != "r":
            raise RunFileError(f"{self.path} was written in the earlier format {OLD_FORMAT}, which cannot be "
                               "continued safely; start the run afresh with --overwrite (the file can still be read)")
        missing = [name for name in ROOT_ATTRS + (() if self._legacy else ("committed_steps",))
                   if name not in attrs]
        if missing:
            raise RunFileError(f"{self.path}: attribute(s) {', '.join(missing)} missing; the file was not "
                               "completely written or is not a run file")
        if self._legacy and not ("steps/curvature" in self._h5 and "fields" in self._h5):
            raise RunFileError(f"{self.path}: /steps/curvature or /fields missing; the file is damaged")
        done = self.completed_steps
        needed = [f"packing/{name}" for name in ("centres", "radii", "box")] + ["snapshots"] + \
            [f"{self._state('fields')}/{name}" for name in STATE_FIELDS + ("psi",)] + \
            [f"{self._state('steps')}/{name}" for name in STEP_FIELDS + GRAIN_FIELDS]
        missing = [name for name in needed if name not in self._h5]
        if missing:
            raise RunFileError(f"{self.path}: /{', /'.join(missing)} missing; the file is damaged or not a run file")
        rows = {name: dataset.shape[0] for name, dataset in self._h5[self._state("steps")].items()}
        wrong = [name for name, n in rows.items() if n < done or (n != done and not self._legacy)]
        if wrong:
            raise RunFileError(f"{self.path}: {done} completed steps but /steps/{', /steps/'.join(wrong)} "
                               f"has {rows[wrong[0]]} rows; the file is damaged")
        shape = tuple(int(n) for n in attrs["shape"])
        wrong = [name for name in STATE_FIELDS + ("psi",) if self._h5[f"{self._state('fields')}/{name}"].shape != shape]
        if wrong:
            raise RunFileError(f"{self.path}: /fields/{', /fields/'.join(wrong)} not of the grid's shape {shape}")

    # --- writing --------------------------------------------------------------------------
    def append(self, record, solver, grain_step):
        """Add one completed step (StepRecord, GrainStep) and the field state after it, then commit.

        The step is written beside the committed state and becomes part of
        the file by the last write, ``committed_steps``, and a flush.  If
        anything raises before that, what was written is removed again.  The
        time spent here accumulates in the root attribute ``io_seconds``.
        """
        started = time.perf_counter()
        h5 = self._h5
        index = self.completed_steps
        old, new = f"states/{index}", f"states/{index + 1}"
        try:
            committed = h5[f"{old}/steps"]
            state = h5.create_group(new)
            row = asdict(record) | asdict(grain_step)
            row |= row.pop("extras")
            steps = state.create_group("steps")
            for name in sorted(set(committed) | set(row)):
                if name not in row:
                    raise RunFileError(f"{self.path}: this step has no {name}, which earlier steps have")
                value = np.asarray(row[name])
                earlier = self._read(f"{old}/steps/{name}") if name in committed else \
                    np.zeros((index,) + value.shape, dtype=value.dtype)  # an extra first given now
                _write(steps, name, np.concatenate([earlier, value.astype(earlier.dtype)[None]]))
            _write_fields(state, solver, index)
            if index % self.field_stride == 0:
                _write(state, "snapshot", solver.phi.astype(np.float32), compress=True)
                h5.move(f"{new}/snapshot", f"snapshots/{index:04d}")
            del h5["current"]
            h5["current"] = h5py.SoftLink(f"/{new}")
            h5.attrs["io_seconds"] = h5.attrs.get("io_seconds", 0.0) + time.perf_counter() - started
            h5.attrs["committed_steps"] = index + 1
            h5.flush()
        except BaseException:
            self._discard_uncommitted(flush=False)
            raise
        del h5[old]

    def _discard_uncommitted(self, flush=True):
        """Delete whatever was written after the last committed step; point /current at that step."""
        h5, done = self._h5, self.completed_steps
        try:
            for name in list(h5["states"]):
                if name != str(done):
                    del h5["states"][name]
            for name in list(h5["snapshots"]):
                if not name.isdigit() or int(name) >= done:
                    del h5["snapshots"][name]
            link = h5.get("current", getlink=True)
            if not (isinstance(link, h5py.SoftLink) and link.path == f"/states/{done}"):
                if link is not None:
                    del h5["current"]
                h5["current"] = h5py.SoftLink(f"/states/{done}")
            if flush:
                h5.flush()
        except Exception:
            if flush:
                raise  # on the way out of a failed append the original error matters more

    def truncate_to_fields(self):
        """The number of completed steps (opening for appending has dropped anything after them)."""
        return self.completed_steps


def stored_settings(attrs):
    """The ``SolverSettings`` of a run file's root attributes ``attrs``.

    A ``trapping`` among the stored settings is left out (it is the run's
    trapping, ``stored_trapping``); any other unknown key is an error.
    """
    values = _stored_settings_dict(attrs)
    values.pop("trapping", None)
    return SolverSettings.from_dict(values)


def stored_trapping(attrs):
    """The trapping of the run of a run file's root attributes ``attrs``.

    The scene's when the file stores one; else the ``trapping`` its settings
    keep; else True, the solver's default.
    """
    if "scene" in attrs:
        return Scene.from_json(attrs["scene"]).trapping
    return _stored_settings_dict(attrs).get("trapping", True)


def _stored_settings_dict(attrs):
    """The JSON attribute ``settings`` as a dict (TypeError if it is not a mapping)."""
    values = json.loads(attrs["settings"])
    if not isinstance(values, dict):
        raise TypeError(f"settings must be a JSON object, got {type(values).__name__}")
    return values


def _write(group, name, data, compress=False):
    """A new dataset with a fletcher32 checksum (and gzip compression)."""
    return group.create_dataset(name, data=data, fletcher32=True, compression="gzip" if compress else None)


def _write_fields(state, solver, step):
    """The solver's state after completed step ``step`` (-1: none) into ``state/fields``."""
    group = state.create_group("fields")
    grid = solver.grid
    group.attrs.update({"spacing": grid.spacing, "origin": np.array(grid.origin), "step": step})
    for name, value in (solver.state() | {"psi": solver.psi}).items():
        _write(group, name, value, compress=True)
    if solver.gas_source is not None:
        _write(group, "gas_source", solver.gas_source, compress=True)


def _face_name(face):
    if face is None:
        return "none"
    axis, side = face
    return "xyz"[axis] + ("-" if side < 0 else "+")
