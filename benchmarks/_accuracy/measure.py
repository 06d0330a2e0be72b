"""One setting of a sweep, and how a run of it is capped, timed and measured."""
from dataclasses import dataclass, replace
import time
import tracemalloc

import numpy as np

from lsmpqs import PQSSolver, SolverSettings
from lsmpqs.grains import FixedGrains
from lsmpqs.step import curvature_step

FIXED = FixedGrains()  # gamma 1, contact angle 0, both force terms
STEP_CAP = 300          # time steps per curvature step allowed, times voxels_per_radius^2


@dataclass(frozen=True)
class Setting:
    """What a user chooses: resolution, curvature step and the solver settings."""

    voxels: float
    step: float               # throats: fraction of the expected entry; pack: absolute
    settings: SolverSettings

    def capped(self):
        return replace(self, settings=replace(self.settings,
                                              max_time_steps=int(STEP_CAP * self.voxels ** 2)))


def knob_variants(default, values):
    """(knob, label, Setting) for the default and each value of each knob, one knob changed at a time."""
    out = [("default", "", default)]
    for knob, choices in values.items():
        for value in choices:
            if knob == "voxels_per_radius":
                out.append((knob, f"{value:.4g}", replace(default, voxels=value)))
            elif knob == "curvature_step":
                out.append((knob, f"{value:g}", replace(default, step=value)))
            else:
                out.append((knob, f"{value}", replace(default, settings=replace(default.settings, **{knob: value}))))
    return out


def drain(solver, schedule, stop_at_percolation):
    """Drain with fixed grains through ``schedule``, each step by ``lsmpqs.step.curvature_step``.

    Returns the records, the forces of each step (gamma 1: in units of gamma
    times the packing's length), the state before each step and the wall
    time of the equilibrations (the forces are not timed).
    """
    records, forces, states = [], [], []
    for curvature in schedule:
        states.append((solver.state(), solver.last_curvature))
        record, grain_step = curvature_step(solver, curvature, FIXED)
        records.append(record)
        forces.append(grain_step.forces)
        if stop_at_percolation and record.percolated:
            break
    return records, forces, states, sum(r.wall_seconds for r in records)


def timed_solver(packing, setting, **kwargs):
    """The solver of ``setting`` on ``packing``, and the seconds its construction took."""
    tick = time.perf_counter()
    solver = PQSSolver(packing, setting.voxels, settings=setting.settings, **kwargs)
    return solver, time.perf_counter() - tick


def peak_memory(packing, setting, states, schedule, **kwargs):
    """tracemalloc peak in MB of building the solver and replaying each step for one check interval."""
    short = replace(setting.settings, max_time_steps=1)
    tracemalloc.start()
    try:
        solver = PQSSolver(packing, setting.voxels, settings=short, **kwargs)
        for (state, last), curvature in zip(states, schedule):
            solver.restore(state)
            solver.last_curvature = last
            solver.equilibrate(curvature)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak / 1e6


def summary(records, wall, construction, voxels):
    """The cost columns of a row: wall time, time steps, curvature steps and those that hit the cap."""
    converged = [r.time_steps for r in records if r.converged]
    return {"wall_s": construction + wall, "time_steps": sum(r.time_steps for r in records),
            "curvature_steps": len(records), "unconverged": sum(not r.converged for r in records),
            "unconverged_at": " ".join(f"{r.curvature:.4g}" for r in records if not r.converged),
            "max_steps_per_vpr2": max(converged) / voxels ** 2 if converged else np.nan}


def relative_rms(forces, reference):
    """The RMS of ``forces - reference`` relative to the RMS of ``reference``."""
    forces, reference = np.asarray(forces), np.asarray(reference)
    return float(np.sqrt(np.sum((forces - reference) ** 2) / np.sum(reference ** 2)))
