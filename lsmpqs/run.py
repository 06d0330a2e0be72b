"""Drainage and imbibition over a curvature schedule, with progress and run files."""
from dataclasses import fields, replace
import os
import sys
import time

import numpy as np

from .grains import FixedGrains, from_json
from .io import STATE_FIELDS, RunFile, RunFileError
from .memory import check_memory
from .pqs import PQSSolver
from .progress import Heartbeat, wanted
from .resolution import check_schedule
from .results import Results
from .scene import Scene, SceneError
from .step import curvature_step


def run_schedule(solver, schedule, run_file=None, progress=True, first_index=0, total=None, grains=None,
                 heartbeat=None):
    """Equilibrate ``solver`` at each curvature of ``schedule`` in turn, letting the grains respond.

    Parameters
    ----------
    solver : PQSSolver
    schedule : sequence of float
    run_file : RunFile, optional
        Receives every completed step (flushed at once).
    progress : bool
        Print one line per step to stderr: C, Sw, time steps, wall time.
    first_index, total : int
        Position of ``schedule[0]`` in the whole run and the run's length, for the progress display.
    grains : grain model, optional
        ``FixedGrains`` (default), ``KinematicGrains``, or any mover of
        ``lsmpqs.step.curvature_step`` (see ``lsmpqs.grains``).
    heartbeat : bool, optional
        Also print a line every half minute of a long step (``lsmpqs.progress``).
        Default: when ``progress`` is on and stderr is a terminal.

    Returns
    -------
    list of StepRecord
    """
    grains = grains or FixedGrains()
    check_schedule(solver, schedule)  # warns of curvatures above 1/spacing, where no meniscus can rest
    total = total or first_index + len(schedule)
    if progress and wanted(heartbeat):
        solver.heartbeat = Heartbeat()
    records = []
    started = time.perf_counter()
    for offset, curvature in enumerate(schedule):
        record, grain_step = curvature_step(solver, curvature, grains)
        if run_file is not None:
            run_file.append(record, solver, grain_step)
        records.append(record)
        if progress:
            note = f"  moved {grain_step.moved}" if grain_step.moved else ""
            note += "  percolated" if record.percolated else ""
            note += "" if record.converged else "  NOT CONVERGED"
            print(f"[{first_index + offset + 1:>3}/{total}] C = {curvature:9.4g}  Sw = {record.water_saturation:.4f}"
                  f"  steps = {record.time_steps:>6}  {record.wall_seconds:7.2f} s"
                  f"  (total {time.perf_counter() - started:7.1f} s){note}", file=sys.stderr, flush=True)
    return records


def drain(packing, schedule, voxels_per_radius, out, scene=None, numerics=None, inlet="x-", outlet="x+",
          progress=True, field_stride=1, initial_gas=None, max_memory=None, heartbeat=None):
    """Primary drainage of ``packing`` through ``schedule`` (rising curvatures), recorded in the run file ``out``.

    Parameters
    ----------
    packing : Packing
    schedule : sequence of float
    voxels_per_radius : float
    out : str
        The run file to write; it stores the scene.
    scene : Scene, optional
        What the run simulates: the grain model (``Scene.grain_model``), the
        force terms and trapping derive from it.  Default ``Scene("fixed",
        packing.dim)``: fixed grains, gas-pressure forces, trapping.
    numerics : dict, optional
        Numerical solver settings, the fields of ``SolverSettings`` (e.g.
        ``{"max_time_steps": 5000}``).
    inlet, outlet, initial_gas
        As for ``PQSSolver``.
    progress, heartbeat
        As for ``run_schedule``.

    The grid's memory is estimated first (``memory.check_memory``, against
    ``max_memory`` bytes or the memory available), and a box without pore
    space is refused, both before ``out`` is created.

    Returns
    -------
    Results
        What the run file holds; ``Results.read(out)`` gives the same later.
    """
    scene = scene or Scene("fixed", packing.dim)
    if scene.dimension != packing.dim:
        raise SceneError(f"the scene is {scene.dimension}D and the packing {packing.dim}D")
    grains, settings = scene.grain_model(), scene.solver_settings(**(numerics or {}))
    check_memory(packing, voxels_per_radius, max_memory)
    solver = PQSSolver(packing, voxels_per_radius, inlet=inlet, outlet=outlet, settings=settings,
                       trapping=scene.trapping, initial_gas=initial_gas, contact_angle=scene.contact_angle)
    check_pore_space(solver)
    return _recorded_run(out, solver, "drainage", schedule, grains, field_stride, scene, progress, heartbeat)


def resume(path, progress=True, heartbeat=None):
    """Continue an interrupted run file from its last complete step; returns its ``Results``.

    ``progress`` and ``heartbeat`` as for ``run_schedule``.
    """
    with RunFile.open(path) as run_file:
        done = run_file.completed_steps
        schedule = run_file.schedule
        if done >= len(schedule):
            if progress:
                print(f"{path}: all {len(schedule)} steps are complete", file=sys.stderr)
        else:
            run_schedule(solver_at_end(run_file), schedule[done:], run_file, progress, first_index=done,
                         total=len(schedule), grains=grain_model(run_file), heartbeat=heartbeat)
    return Results.read(path)


def imbibe(source, schedule, out, progress=True, field_stride=1, heartbeat=None):
    """Imbibition (falling curvatures) from the last state of the run file ``source``, recorded in ``out``.

    ``progress`` and ``heartbeat`` as for ``run_schedule``.  Returns the
    ``Results`` of ``out``.

    Raises
    ------
    RunFileError
        If ``out`` is ``source``, or ``source`` has no completed step or
        ended below ``schedule[0]`` (imbibition starts at or below the
        drainage's last curvature), before ``out`` is touched.
    """
    if os.path.exists(out) and os.path.samefile(source, out):
        raise RunFileError(f"--out {out} is the drainage run imbibition starts from; give another --out")
    with RunFile.open(source, "r") as drained:
        done = drained.completed_steps
        if done == 0:
            raise RunFileError(f"{source} has no completed step to start imbibition from")
        last = float(drained.steps()["curvature"][-1])
        if schedule[0] > last:
            raise RunFileError(f"imbibition must start at or below the last curvature of {source}, "
                               f"C = {last:g} (step {done}); the schedule starts at {schedule[0]:g}")
        solver = solver_at_end(drained)
        drainage_grains = grain_model(drained)
        scene = drained.attrs.get("scene")
    # the grains rest where drainage left them
    grains = FixedGrains(*(getattr(drainage_grains, f.name) for f in fields(FixedGrains)))
    scene = None if scene is None else replace(Scene.from_json(scene), mobility="fixed")
    return _recorded_run(out, solver, "imbibition", schedule, grains, field_stride, scene, progress, heartbeat)


def _recorded_run(out, solver, process, schedule, grains, field_stride, scene, progress, heartbeat):
    """Run ``schedule`` into the new run file ``out`` (closed whatever happens); returns its ``Results``."""
    run_file = RunFile.create(out, solver, process, schedule, grains, field_stride, scene)
    try:
        run_schedule(solver, schedule, run_file, progress, grains=grains, heartbeat=heartbeat)
    finally:
        run_file.close()
    return Results.read(out)


def solver_at_end(run_file, settings=None):
    """A solver standing at the last completed step of ``run_file``: what resume and imbibition continue.

    ``settings`` replaces the run's own solver settings (a case resumed with
    its current ones); trapping is the run's own (``RunFile.trapping``), and
    so is the contact angle (``stored_contact_angle``).
    """
    attrs = run_file.attrs
    packing = run_file.packing(-1 if run_file.completed_steps else None)
    inlet = None if attrs["inlet"] == "none" else attrs["inlet"]
    saved = run_file.fields()
    try:
        solver = PQSSolver(packing, float(attrs["voxels_per_radius"]), inlet=inlet, outlet=attrs["outlet"],
                           settings=settings or run_file.settings(), trapping=run_file.trapping(),
                           gas_source=saved.get("gas_source"), contact_angle=stored_contact_angle(run_file))
        solver.restore({name: saved[name] for name in STATE_FIELDS})
    except (ValueError, KeyError) as error:
        raise RunFileError(f"{run_file.path}: the stored run cannot be continued: {error}") from None
    return solver


def stored_contact_angle(run_file):
    """The contact angle (degrees) ``run_file`` ran at: its scene's, or for a run file without one its grain model's."""
    scene = run_file.attrs.get("scene")
    return Scene.from_json(scene).contact_angle if scene is not None else grain_model(run_file).contact_angle


def grain_model(run_file):
    """The grain model of ``run_file`` (fixed or kinematic), or a RunFileError that says why not."""
    try:
        return from_json(run_file.grains_spec())
    except (ValueError, TypeError, KeyError) as error:
        raise RunFileError(f"{run_file.path}: the attribute 'grains' is not a grain model lsmpqs can continue "
                           f"({type(error).__name__}: {error})") from None


def check_pore_space(solver):
    """Refuse a grid whose pore space is empty (every node inside a grain or a reservoir face)."""
    if not solver.pore_volume > 0:
        lower, upper = np.asarray(solver.packing.box)
        raise ValueError(f"the box {lower.tolist()} to {upper.tolist()} holds no pore space: every grid node "
                         f"lies inside one of the {solver.packing.n_grains} grains; enlarge the box or move it "
                         "off the grains")
