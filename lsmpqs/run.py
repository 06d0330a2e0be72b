"""Drainage and imbibition over a curvature schedule, with progress and run files."""
import sys
import time

from .grains import FixedGrains
from .io import RunFile
from .pqs import PQSSolver
from .resolution import check_schedule


def run_schedule(solver, schedule, run_file=None, progress=True, first_index=0, total=None, grains=None):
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
        ``FixedGrains`` (default), ``KinematicGrains``, or any object with the
        same ``settle`` method (see ``lsmpqs.grains``).

    Returns
    -------
    list of StepRecord
    """
    grains = grains or FixedGrains()
    check_schedule(solver, schedule)  # warns of curvatures above 1/spacing, where no meniscus can rest
    total = total or first_index + len(schedule)
    records = []
    started = time.perf_counter()
    for offset, curvature in enumerate(schedule):
        record, grain_step = grains.settle(solver, curvature, solver.equilibrate(curvature))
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


def drain(packing, schedule, voxels_per_radius, out=None, inlet="x-", outlet="x+", settings=None,
          progress=True, field_stride=1, grains=None, initial_gas=None):
    """Primary drainage of ``packing`` through ``schedule`` (rising curvatures).

    ``grains`` is the grain model (default fixed grains, see ``lsmpqs.grains``);
    ``initial_gas`` as for ``PQSSolver``.  Returns the solver at the end state
    and the list of StepRecord.
    """
    solver = PQSSolver(packing, voxels_per_radius, inlet=inlet, outlet=outlet, settings=settings,
                       initial_gas=initial_gas)
    run_file = RunFile.create(out, solver, "drainage", schedule, field_stride, grains) if out else None
    try:
        records = run_schedule(solver, schedule, run_file, progress, grains=grains)
    finally:
        if run_file is not None:
            run_file.close()
    return solver, records


def resume(path, progress=True):
    """Continue an interrupted run file from its last complete step."""
    with RunFile.open(path) as run_file:
        done = run_file.truncate_to_fields()
        schedule = run_file.schedule
        if done >= len(schedule):
            if progress:
                print(f"{path}: all {len(schedule)} steps are complete", file=sys.stderr)
            return run_file.solver(), []
        solver = run_file.solver()
        records = run_schedule(solver, schedule[done:], run_file, progress, first_index=done, total=len(schedule),
                               grains=run_file.grains())
    return solver, records


def imbibe(source, schedule, out, progress=True, field_stride=1):
    """Imbibition (falling curvatures) from the last state of the run file ``source``."""
    with RunFile.open(source, "r") as drained:
        solver = drained.solver()
        drainage_grains = drained.grains()
    grains = FixedGrains(drainage_grains.gamma, drainage_grains.contact_angle)  # grains rest where drainage left them
    run_file = RunFile.create(out, solver, "imbibition", schedule, field_stride, grains)
    try:
        records = run_schedule(solver, schedule, run_file, progress, grains=grains)
    finally:
        run_file.close()
    return solver, records
