"""Fixed against movable grains on one prepared sample: the loop, the table, the outcome.

The case scripts keep only their parameters; this module runs both
variants through the same curvature schedule, step by step, prints one row
per step and writes one run file per variant; :mod:`yade_bridge.outcome`
measures the outcome that separates capillary invasion from fracturing.

The fixed variant never touches the DEM: it is plain lsmpqs on the
prepared grain positions (checked: O.iter does not change while it runs).
The figures of both variants are drawn by :mod:`yade_bridge.comparison_figures`.
"""
from dataclasses import dataclass
import json
import os
import sys
import time

from lsmpqs.io import RunFile
from lsmpqs.packing import PackingError
from lsmpqs.patterns import gas_pattern
from lsmpqs.pqs import PQSSolver
from lsmpqs.results import Results
from lsmpqs.run import solver_at_end
from lsmpqs.step import curvature_step
from lsmpqs.progress import Heartbeat, wanted

from .build import O
from .coupling import DemGrains
from .dem_state import DEMBlowUp
from .outcome import FAILURE, yes_no
from .sample_cache import partial_path

VARIANTS = ("fixed", "movable")
DEM_STATE = "movable-dem.yade.gz"   # the DEM after the movable variant's last completed step
COMPLETED_TAG = "lsmpqs_completed"  # O.tags: steps the saved DEM state has completed


@dataclass
class Variant:
    """One variant's solver, grain model and open run file."""

    name: str
    path: str
    solver: PQSSolver
    grains: object
    run_file: RunFile

    def step(self, curvature):
        record, grain_step = curvature_step(self.solver, curvature, self.grains)
        self.run_file.append(record, self.solver, grain_step)
        return record, grain_step

    def pattern(self):
        return gas_pattern(self.solver.gas(), self.solver.source_nodes(), self.solver.grid.spacing)


def compare(packing, scene, schedule, voxels_per_radius, gas_source, length_unit, out, coupling,
            settings=None, outlet="y+", resume=False, until_percolation=True, log=print, progress=None):
    """Run fixed and movable grains through ``schedule``; returns the ``Results`` of each variant's run file.

    Parameters
    ----------
    packing : lsmpqs.Packing
        The prepared sample in lsmpqs units (``length_unit`` metres).
    scene : lsmpqs.scene.Scene
        The movable (mobility 'dem') scene; the fixed variant uses its gamma and contact angle.
    schedule : sequence of float
        Curvatures in 1/length_unit.
    gas_source : ndarray
        Injection region on the solver grid (``lsmpqs.injection``).
    out : str
        Folder of the run files ``fixed.h5``, ``movable.h5`` and of the DEM state.
    coupling : CouplingSettings
    settings : SolverSettings
        The numerical options; trapping is the scene's.
    until_percolation : bool
        Stop after the first step at which the gas of both variants spans to the outlet.
        When the movable variant stops early (a grain leaves the flow
        domain, the DEM fails), the fixed one goes on alone, to its own
        percolation: its entry curvature is part of every run's outcome.
    resume : bool
        Continue the run files in ``out`` from their last complete step: the
        DEM state saved after that step is loaded and its permanent forces
        (which O.save does not keep) are applied again.
    progress : bool, optional
        Print a heartbeat during long interface steps and a line per DEM round
        as it ends; default: when standard output is a terminal.
    """
    os.makedirs(out, exist_ok=True)
    state = os.path.join(out, DEM_STATE)
    done = {name: 0 for name in VARIANTS}
    if resume and all(os.path.exists(os.path.join(out, f"{name}.h5")) for name in VARIANTS):
        done = _load_dem_state(out, state)
    models = {"fixed": scene.fixed_grains(), "movable": DemGrains(scene, length_unit, coupling)}
    variants = {}
    for name in VARIANTS:
        path = os.path.join(out, f"{name}.h5")
        if done[name]:
            solver, run_file = _reopen(path, settings)
        else:
            solver = PQSSolver(packing, voxels_per_radius, inlet=None, outlet=outlet, settings=settings,
                               trapping=scene.trapping, gas_source=gas_source, contact_angle=scene.contact_angle)
            run_file = _create_run_file(path, solver, schedule, models[name], scene, length_unit)
        variants[name] = Variant(name, path, solver, models[name], run_file)
        if wanted(progress, sys.stdout):
            solver.heartbeat = Heartbeat(stream=sys.stdout, prefix=f"{name:>7}")
    if wanted(progress, sys.stdout):
        models["movable"].log = log
    fixed, movable = variants["fixed"], variants["movable"]
    if done["movable"]:
        models["movable"].apply(movable.run_file.steps()["forces"][-1])  # O.save does not keep them
        log(f"resumed after step {done['movable']} (fixed: {done['fixed']}) from {out}")
    log(TABLE_HEADER)
    started = time.perf_counter()
    first = min(done.values())
    if until_percolation and first and all(v.run_file.steps()["percolated"][-1] for v in variants.values()):
        first = len(schedule)  # a resumed run that had already stopped at percolation
    moving = True  # False once the movable variant has stopped
    for index in range(first, len(schedule)):
        curvature = schedule[index]
        if moving and index >= done["movable"]:
            stepped = _movable_step(movable, curvature, out, log)
            if stepped is None:
                moving = False
                log("the fixed variant goes on" + (" to its percolation" if until_percolation else ""))
            else:
                rec_m, step_m = stepped
                _checkpoint(state, index + 1, models["movable"], step_m.forces)
        if index >= done["fixed"]:
            rec_f = _fixed_step(fixed, curvature)
        if index < max(done.values()):
            continue  # a variant was already past this step: nothing new to show for both
        shown_m, reach_m, extras_m = (rec_m, movable.pattern().reach, step_m.extras) if moving else (None, None, None)
        log(_table_row(f"[{index + 1:>3}/{len(schedule)}]", curvature, scene.gamma * curvature / length_unit / 1e3,
                       (rec_f, shown_m), (fixed.pattern().reach, reach_m), extras_m, time.perf_counter() - started))
        sys.stdout.flush()
        if until_percolation and rec_f.percolated and (not moving or rec_m.percolated):
            log("both variants percolated: the schedule stops here" if moving else
                "the fixed variant percolated: the schedule stops here")
            break
    for variant in variants.values():
        variant.run_file.close()
    return {name: Results.read(variant.path) for name, variant in variants.items()}


def _movable_step(movable, curvature, out, log):
    """The movable variant's (record, grain step) at ``curvature``, or None when the grains end the run.

    A grain leaving the flow domain ends it with every completed step kept; a
    DEM blow-up too, and it is recorded in the run file as the variant's failure.
    """
    try:
        return movable.step(curvature)
    except (PackingError, DEMBlowUp) as error:
        log(f"stopped at C r = {curvature:g}: {error}\n"
            f"every completed step is in the run files in {out}")
        if isinstance(error, DEMBlowUp):
            movable.run_file.attrs[FAILURE] = f"at C r = {curvature:g}: {error}"
        return None


def _fixed_step(fixed, curvature):
    """The fixed variant's record at ``curvature``; checks that it did not step the DEM."""
    dem_iterations = O.iter
    record, _ = fixed.step(curvature)
    if O.iter != dem_iterations:
        raise RuntimeError("the fixed-grain variant stepped the DEM")
    return record


def _reopen(path, settings):
    """The solver and the open run file of a variant resumed from ``path``; a recorded failure is cleared."""
    run_file = RunFile.open(path)
    solver = solver_at_end(run_file, settings)
    if FAILURE in run_file.attrs:
        del run_file.attrs[FAILURE]  # the failed step is tried again
    return solver, run_file


def _create_run_file(path, solver, schedule, model, scene, length_unit):
    """A new run file for ``solver`` and the grain ``model``, with the scene and the effects the variant simulates.

    Grains the DEM does not move simulate the scene's effects less the DEM's
    (dem, friction, cohesion, gravity).
    """
    run_file = RunFile.create(path, solver, "drainage", schedule, model, scene=scene)
    effects = scene.effects() if model.name == "dem" else [e for e in scene.effects() if e not in
                                                            ("dem", "friction", "cohesion", "gravity")]
    run_file.attrs.update({"effects": json.dumps(effects), "length_unit_m": length_unit})
    return run_file


TABLE_HEADER = (f"{'step':>9} {'C r':>6} {'Pc kPa':>8} {'Sw fix':>7} {'Sw mov':>7} {'DEM steps':>9} {'max d':>6} "
                f"{'med d':>6} {'perc f/m':>8} {'reach f/m (r)':>14} {'sv kPa':>7} {'sh kPa':>7} {'time s':>7}")


def _table_row(step, curvature, pc, records, reaches, extras, seconds):
    """The row of ``TABLE_HEADER`` for one step: the (fixed, movable) records and gas reaches, the DEM's extras.

    Once the movable variant has stopped, its record, reach and extras are
    None and its columns show '-'.
    """
    (rec_f, rec_m), (reach_f, reach_m) = records, reaches
    if rec_m is None:
        return (f"{step} {curvature:6.2f} {pc:8.1f} {rec_f.water_saturation:7.4f} {'-':>7} {'-':>9} {'-':>6} "
                f"{'-':>6} {yes_no(rec_f.percolated):>4}/{'-':<3} {reach_f:6.1f}/{'-':<7} {'-':>7} {'-':>7} "
                f"{seconds:7.1f}" + ("" if rec_f.converged else "  INTERFACE NOT AT REST"))
    x = extras
    return (f"{step} {curvature:6.2f} {pc:8.1f} {rec_f.water_saturation:7.4f} "
            f"{rec_m.water_saturation:7.4f} {x['dem_steps']:>9} {x['max_displacement']:6.3f} "
            f"{x['median_displacement']:6.3f} {yes_no(rec_f.percolated):>4}/{yes_no(rec_m.percolated):<3} "
            f"{reach_f:6.1f}/{reach_m:<7.1f} {x['sigma_v'] / 1e3:7.2f} "
            f"{x['sigma_h'] / 1e3:7.2f} {seconds:7.1f}"
            + ("  DEM CAPPED" if x["dem_capped"] else "")
            + ("" if x["settled"] else "  GRAINS STILL MOVING")
            + ("" if rec_m.converged and rec_f.converged else "  INTERFACE NOT AT REST"))


def _checkpoint(state, completed, model, forces):
    """Save the DEM after a step and carry on from the saved state, forces applied again.

    Going on from what was saved, not from the state in memory, makes a run
    resumed from the file the same as one that never stopped: O.load does
    not restore everything bit for bit (interaction order, permanent forces).
    The state is written under a name of its own and renamed, so that a stop
    while saving leaves the previous state whole.
    """
    O.tags[COMPLETED_TAG] = str(completed)
    partial = partial_path(state)
    try:
        O.save(partial)
        os.replace(partial, state)
    finally:
        if os.path.exists(partial):
            os.remove(partial)
    O.load(state)
    model.apply(forces)


def _load_dem_state(out, state):
    """Completed steps of both run files, after loading the DEM state that matches the movable one."""
    done = {}
    for name in VARIANTS:
        with RunFile.open(os.path.join(out, f"{name}.h5")) as run_file:
            done[name] = run_file.truncate_to_fields()
    if done["movable"]:
        if not os.path.exists(state):
            raise RuntimeError(f"cannot resume {out}: no saved DEM state {state}; start afresh")
        O.load(state)
        saved = int(O.tags[COMPLETED_TAG])
        if saved != done["movable"]:
            raise RuntimeError(f"cannot resume {out}: the DEM state is from step {saved}, the movable run file "
                               f"has {done['movable']} steps (stopped while saving); start afresh")
    return done
