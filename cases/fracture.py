"""Gas invasion of a compacted sediment: fixed grains against grains moved by YADE (report section 4).

    yade -x cases/fracture.py                    # the report's case, 300 grains, r_min = 1 micrometre
    YADE_BATCH=cases/fracture.table:7 yade -x cases/fracture.py   # the CI smoke setting (60 grains)
    yade-batch -L yade_bridge.nohttp --log 'runs/fracture-@.log' -l 6-9 -j 2 cases/fracture.table cases/fracture.py
                                                 # lines 6-9 of the table, no web overview (docs/fracture_case.md: all options)
    python3 cases/fracture.py                    # the same, in import mode (no network servers at all)

300 grains, radii uniform in [r_min, 2 r_min], settled by gravity and compacted
oedometrically to sigma'_v = 10 kPa (sigma'_h comes out near 8 kPa); cohesion
c0 r_ref / R with r_ref = 1 micrometre; gamma = 0.05 N/m; gas put into the three
pores nearest a point 4 r_min above the middle of the bottom wall; water leaves at the top.  The
curvature C (in 1/r_min) is raised step by step; at each step the fixed-grain
variant is plain lsmpqs, the movable one couples lsmpqs and the DEM
(yade_bridge.coupling).  The flow geometry sees each grain at
``flow_radius_factor`` of its radius: touching disks close every 2D pore, and
the gap stands for the pore connectivity a 2D layer lacks.

Writes to ``out``: fixed.h5 and movable.h5 (run files), pc_sw.csv (Pc in Pa against Sw),
paraview/fixed and paraview/movable (time value Pc in Pa), the figures
capillary_curves and gas_configurations (.png and .pdf), and, last,
outcome.json (the parameters, the sample's stresses and the measured
outcome, which sweeps gather: cases/crossover.py); prints a per-step
table, the outcome and the time split.  With ``resume`` it continues the
run files in ``out``, and does nothing for a run whose outcome.json is
written.
"""
import inspect
import os
import sys

# the repository, also under `yade -x`, where __file__ is yade's launcher
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(inspect.currentframe().f_code.co_filename))))
from yade_bridge import noremote  # noqa: E402  (first: closes yade's TCP and XML-RPC servers)

noremote.close_servers()

import yade_bridge.build  # noqa: E402,F401  (imports yade, also in import mode)
from yade.utils import readParamsFromTable  # noqa: E402

PARAMETERS = dict(
    n_grains=300, r_min=1e-6, seed=1, sigma_v=1e4, gamma=0.05, c0=1e4, friction_angle=30.0,
    young=1e8, density=2650.0,
    c_start=0.25, c_stop=2.5, c_step=0.25,           # curvature schedule, 1/r_min
    voxels_per_r_min=6, flow_radius_factor=0.85,     # grid spacing r_min / voxels_per_r_min
    unbalanced_tolerance=0.01, move_tolerance=0.02, max_rounds=3, max_dem_steps=60000, max_time_steps=4000,
    out="runs/fracture", cache="runs/cache", resume=0,
    progress="auto",   # heartbeat and DEM rounds as they go: auto (on a terminal), on, off
)
readParamsFromTable(noTableOk=True, **PARAMETERS)
from yade.params import table as p  # noqa: E402

import numpy as np  # noqa: E402

from lsmpqs import Packing  # noqa: E402
from lsmpqs.grid import Grid  # noqa: E402
from lsmpqs.injection import pore_injection  # noqa: E402
from lsmpqs.outputs import write_case_outputs  # noqa: E402
from lsmpqs import curvature_schedule  # noqa: E402
from lsmpqs.scene import Scene  # noqa: E402
from yade_bridge import comparison_figures, experiment  # noqa: E402
from yade_bridge.coupling import CouplingSettings  # noqa: E402
from yade_bridge.outcome import OUTCOME, finished_outcome, report, write_outcome  # noqa: E402
from yade_bridge.prepare import Preparation, PreparationError, prepare_sample  # noqa: E402

# The sediment and what the movable variant simulates
scene = Scene(mobility="dem", dimension=2, gas_pressure=True, surface_tension=True, friction=True,
              cohesion=True, gravity=True, gamma=p.gamma, friction_angle=p.friction_angle, c0=p.c0,
              cohesion_radius=1e-6, young=p.young, density=p.density, gravity_vector=(0.0, -9.81))
# A finished run (its outcome written) is not run again by a resume: sweeps resubmit all their lines
parameters = {name: getattr(p, name) for name in PARAMETERS}
finished = finished_outcome(p.out) if p.resume else None
if finished is not None:
    verdict = finished["outcome"]["verdict"]
    print(f"finished already: {os.path.join(p.out, OUTCOME)} holds the outcome {verdict!r}; "
          "nothing to resume (delete it to report the run again)")
    sys.exit(1 if verdict == "failed" else 0)
if not p.resume and os.path.exists(os.path.join(p.out, OUTCOME)):
    os.remove(os.path.join(p.out, OUTCOME))  # the run files there are about to be replaced
try:
    sample = prepare_sample(scene, Preparation(n_grains=p.n_grains, r_min=p.r_min, seed=p.seed, sigma_v=p.sigma_v),
                            cache_dir=p.cache)
except PreparationError as error:
    print(f"outcome: failed ({error})")
    os.makedirs(p.out, exist_ok=True)
    write_outcome(p.out, parameters, None, {"verdict": "failed", "failure": str(error)})
    sys.exit(1)
print(f"sample: {p.n_grains} grains, sigma'_v {sample.sigma_v / 1e3:.2f} kPa, sigma'_h {sample.sigma_h / 1e3:.2f} kPa "
      f"(K0 {sample.lateral_ratio:.2f}), {sample.bonds} bonds, depth {sample.depth:.3g} m")

# lsmpqs works in units of r_min.  During invasion the lateral walls stay put and the top wall
# holds sigma'_v, rising when the gas lifts the grains above it: the flow domain reaches half the
# sample's height above the wall (water, up to the outlet); a grain leaving it ends the run,
# keeping every completed step
L = p.r_min
(x0, y0), (x1, y1) = sample.packing.box / L
packing = Packing(sample.packing.centres / L, p.flow_radius_factor * sample.packing.radii / L,
                  [[x0, y0], [x1, y1 + 0.5 * (y1 - y0)]])
voxels = p.voxels_per_r_min * p.flow_radius_factor      # the solver counts nodes per smallest flow radius
grid = Grid.for_box(packing.box, packing.radii.min() / voxels)
# gas in the three pores nearest a point one grain diameter (4 r_min) above the middle of the base:
# pores closed by grains all round, so the gas pushes grains apart rather than lifting the sample
source, pores = pore_injection(packing, grid, near=((x0 + x1) / 2, y0 + 4.0), count=3)
print(f"gas put into the pores at {np.round(pores, 2).tolist()} (r_min)")

# Both variants, step by step
schedule = curvature_schedule(p.c_start, p.c_stop, p.c_step, +1)
coupling = CouplingSettings(unbalanced_tolerance=p.unbalanced_tolerance, move_tolerance=p.move_tolerance,
                            max_rounds=p.max_rounds, max_dem_steps=p.max_dem_steps)
# an interface still creeping after max_time_steps is recorded as not converged (run files' /steps/converged)
settings = scene.solver_settings(max_time_steps=p.max_time_steps)
PROGRESS = {"auto": None, "on": True, "off": False}
if p.progress not in PROGRESS:
    raise ValueError(f"progress must be auto, on or off, got {p.progress!r}")
progress = PROGRESS[p.progress]
runs = experiment.compare(packing, scene, schedule, voxels, source, L, p.out, coupling, settings,
                          resume=bool(p.resume), progress=progress)

# What happened, and where the time went; a run the DEM failed exits non-zero
outcome = report(runs, L, p.r_min)
for path in comparison_figures.figures(runs, p.out, L, p.r_min, scene.gamma, sample.sigma_v, sample.sigma_h):
    print(f"figure: {path}")
for path in write_case_outputs(runs, p.out, L, scene.gamma):
    print(f"written: {path}")
measured = {"sigma_v": sample.sigma_v, "sigma_h": sample.sigma_h, "lateral_ratio": sample.lateral_ratio,
            "bonds": sample.bonds, "cohesion_of_r_min": float(scene.cohesion_of(p.r_min))}
print(f"written: {write_outcome(p.out, parameters, measured, outcome)}")
if outcome["verdict"] == "failed":
    sys.exit(1)
