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
capillary_curves, gas_configurations and grain_displacements (.png and .pdf), and, last,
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

from yade_bridge import fracture_case  # noqa: E402

status = fracture_case.run(p, PARAMETERS, fracture_case.scene(p, dimension=2))  # a run the DEM failed exits non-zero
if status:
    sys.exit(status)
