"""The gas-injection case, from its parameters to its outcome: ``cases/fracture.py`` (2D) and ``cases/fracture3d.py`` (3D).

A case script holds its parameters (``readParamsFromTable``) and its scene;
:func:`run` does the rest the same way in both dimensions: the sample
(prepared or loaded from the cache), the flow domain, the gas source,
both variants through the curvature schedule (:mod:`yade_bridge.experiment`),
the outcome, the figures and the files.  y is up in both: gravity along
-y, the top wall (y max) holds sigma'_v, water leaves at the top.
"""
import os

import numpy as np

from lsmpqs import Packing, curvature_schedule
from lsmpqs.grid import Grid
from lsmpqs.injection import pore_injection
from lsmpqs.outputs import write_case_outputs
from lsmpqs.scene import Scene

from . import comparison_figures, experiment
from .coupling import CouplingSettings
from .outcome import OUTCOME, UP_AXIS, finished_outcome, report, write_outcome
from .prepare import Preparation, PreparationError, prepare_sample

PROGRESS = {"auto": None, "on": True, "off": False}
SOURCE_HEIGHT = 4.0   # r_min above the base: the gas goes into the pores nearest this point, one grain diameter up
SOURCE_PORES = 3
FLOW_HEADROOM = 0.5   # the flow domain reaches this fraction of the sample's height above the top wall


def scene(p, dimension):
    """The movable variant's scene: every effect on, the material of ``p`` (gamma, friction_angle, c0, young, density).

    Cohesion c0 r_ref / R with r_ref = 1 micrometre, real gravity along -y.
    """
    return Scene(mobility="dem", dimension=dimension, gas_pressure=True, surface_tension=True, friction=True,
                 cohesion=True, gravity=True, gamma=p.gamma, friction_angle=p.friction_angle, c0=p.c0,
                 cohesion_radius=1e-6, young=p.young, density=p.density,
                 gravity_vector=(0.0, -9.81, 0.0)[:dimension])


def run(p, names, scene):
    """Run the case with parameters ``p`` (yade.params.table) under ``scene``; returns the exit status.

    Parameters
    ----------
    p : object
        The case's parameters by attribute: n_grains, r_min, seed, sigma_v,
        c_start, c_stop, c_step, voxels_per_r_min, flow_radius_factor,
        unbalanced_tolerance, move_tolerance, max_rounds, max_dem_steps,
        max_time_steps, out, cache, resume, progress.
    names : iterable of str
        The parameter names written to outcome.json.
    scene : lsmpqs.scene.Scene
        The movable variant's scene (mobility 'dem'), of the case's dimension.

    Returns
    -------
    int
        0, or 1 when the run failed (the outcome says why) or was finished already with a failure.
    """
    if p.progress not in PROGRESS:
        raise ValueError(f"progress must be auto, on or off, got {p.progress!r}")
    parameters = {name: getattr(p, name) for name in names}
    # a finished run (its outcome written) is not run again by a resume: sweeps resubmit all their lines
    finished = finished_outcome(p.out) if p.resume else None
    if finished is not None:
        verdict = finished["outcome"]["verdict"]
        print(f"finished already: {os.path.join(p.out, OUTCOME)} holds the outcome {verdict!r}; "
              "nothing to resume (delete it to report the run again)")
        return 1 if verdict == "failed" else 0
    if not p.resume and os.path.exists(os.path.join(p.out, OUTCOME)):
        os.remove(os.path.join(p.out, OUTCOME))  # the run files there are about to be replaced
    try:
        sample = prepare_sample(scene, Preparation(n_grains=p.n_grains, r_min=p.r_min, seed=p.seed,
                                                   sigma_v=p.sigma_v), cache_dir=p.cache)
    except PreparationError as error:
        print(f"outcome: failed ({error})")
        os.makedirs(p.out, exist_ok=True)
        write_outcome(p.out, parameters, None, {"verdict": "failed", "failure": str(error)})
        return 1
    print(f"sample: {p.n_grains} grains, sigma'_v {sample.sigma_v / 1e3:.2f} kPa, sigma'_h {sample.sigma_h / 1e3:.2f} "
          f"kPa (K0 {sample.lateral_ratio:.2f}), {sample.bonds} bonds"
          + ("" if sample.depth is None else f", depth {sample.depth:.3g} m"))

    # lsmpqs works in units of r_min.  During invasion the lateral walls stay put and the top wall
    # holds sigma'_v, rising when the gas lifts the grains above it: the flow domain reaches
    # FLOW_HEADROOM of the sample's height above the wall (water, up to the outlet); a grain
    # leaving it ends the run, keeping every completed step
    L = p.r_min
    lower, upper = sample.packing.box / L
    top = upper.copy()
    top[UP_AXIS] += FLOW_HEADROOM * (upper[UP_AXIS] - lower[UP_AXIS])
    packing = Packing(sample.packing.centres / L, p.flow_radius_factor * sample.packing.radii / L, [lower, top])
    voxels = p.voxels_per_r_min * p.flow_radius_factor      # the solver counts nodes per smallest flow radius
    grid = Grid.for_box(packing.box, packing.radii.min() / voxels)
    # gas in the pores nearest a point one grain diameter above the middle of the base: pores closed
    # by grains all round, so the gas pushes grains apart rather than lifting the sample
    near = (lower + upper) / 2
    near[UP_AXIS] = lower[UP_AXIS] + SOURCE_HEIGHT
    source, pores = pore_injection(packing, grid, near=tuple(near), count=SOURCE_PORES)
    print(f"gas put into the pores at {np.round(pores, 2).tolist()} (r_min); grid {grid.shape} "
          f"({grid.size:,} nodes)")

    # both variants, step by step
    schedule = curvature_schedule(p.c_start, p.c_stop, p.c_step, +1)
    coupling = CouplingSettings(unbalanced_tolerance=p.unbalanced_tolerance, move_tolerance=p.move_tolerance,
                                max_rounds=p.max_rounds, max_dem_steps=p.max_dem_steps)
    # an interface still creeping after max_time_steps is recorded as not converged (run files' /steps/converged)
    settings = scene.solver_settings(max_time_steps=p.max_time_steps)
    runs = experiment.compare(packing, scene, schedule, voxels, source, L, p.out, coupling, settings,
                              resume=bool(p.resume), progress=PROGRESS[p.progress])

    # what happened, and where the time went
    outcome = report(runs, L, p.r_min)
    for path in comparison_figures.figures(runs, p.out, L, p.r_min, scene.gamma, sample.sigma_v, sample.sigma_h):
        print(f"figure: {path}")
    for path in write_case_outputs(runs, p.out, L, scene.gamma):
        print(f"written: {path}")
    measured = {"sigma_v": sample.sigma_v, "sigma_h": sample.sigma_h, "lateral_ratio": sample.lateral_ratio,
                "bonds": sample.bonds, "cohesion_of_r_min": float(scene.cohesion_of(p.r_min))}
    print(f"written: {write_outcome(p.out, parameters, measured, outcome)}")
    return 1 if outcome["verdict"] == "failed" else 0
