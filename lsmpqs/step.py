"""One curvature step, the one loop every run goes through.

    interface at rest -> forces -> the grain model proposes new centres (or none)
        -> grains moved, interface at rest again -> forces -> ...

until the model proposes none or has had its ``max_rounds``.  A grain model
(``lsmpqs.grains``; the DEM in ``yade_bridge.coupling``) is a mover: it
computes the forces at the current interface, proposes centres from them,
and reports what the step did.  Forces are always those of the converged
interface at the step's final grain positions, so a run-file row's centres
and forces describe the same state.
"""
from dataclasses import replace
import time

from .records import GrainStep

SUMMED = ("time_steps", "node_updates", "wall_seconds", "levelset_seconds", "reinit_seconds",
          "connectivity_seconds")


def combine(first, second):
    """One StepRecord for two equilibrations at the same curvature (counts and times add up)."""
    summed = {name: getattr(first, name) + getattr(second, name) for name in SUMMED}
    return replace(second, converged=first.converged and second.converged, **summed)


def curvature_step(solver, curvature, grains):
    """Bring interface and grains to rest together at ``curvature``; returns (StepRecord, GrainStep).

    Parameters
    ----------
    solver : PQSSolver
    curvature : float
    grains : grain model
        Has ``max_rounds``, ``vacated_space``, ``forces(solver, curvature)``,
        ``propose(packing, forces, round)`` (new centres, or None to stop) and
        ``report(start, centres)`` (grains moved, extras), as
        ``lsmpqs.grains.FixedGrains`` does.
    """
    record = solver.equilibrate(curvature)
    start = solver.packing.centres.copy()
    tick = time.perf_counter()
    forces = grains.forces(solver, curvature)
    forces_seconds, motion_seconds = time.perf_counter() - tick, 0.0
    for round_index in range(grains.max_rounds):
        tick = time.perf_counter()
        centres = grains.propose(solver.packing, forces, round_index)
        if centres is not None:
            solver.move_grains(centres, grains.vacated_space)
        motion_seconds += time.perf_counter() - tick
        if centres is None:
            break
        record = combine(record, solver.equilibrate(curvature))
        tick = time.perf_counter()
        forces = grains.forces(solver, curvature)
        forces_seconds += time.perf_counter() - tick
    moved, extras = grains.report(start, solver.packing.centres)
    return record, GrainStep(solver.packing.centres.copy(), forces.total, forces.gas_fraction, moved,
                             forces_seconds, motion_seconds, extras)
