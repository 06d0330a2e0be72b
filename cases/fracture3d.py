"""Gas invasion of a compacted 3D sediment: fixed grains against grains moved by YADE, in 3D.

    yade -x cases/fracture3d.py                    # 500 spheres, r_min = 1 micrometre
    YADE_BATCH=cases/fracture3d.table:7 yade -x cases/fracture3d.py   # the CI smoke setting (30 spheres)
    yade-batch -L yade_bridge.nohttp --log 'runs/fracture3d-@.log' -l 6-9 -j 2 cases/fracture3d.table cases/fracture3d.py
    python3 cases/fracture3d.py                    # the same, in import mode (no network servers at all)

The question of ``cases/fracture.py`` in a 3D sample: spheres with radii
uniform in [r_min, 2 r_min], settled by gravity and compacted oedometrically
to sigma'_v = 10 kPa in a box of six walls (sigma'_h is measured: the mean
of the four lateral walls); cohesion c0 r_ref / R with r_ref = 1
micrometre; gamma = 0.05 N/m; gas put into the three pores nearest a point
4 r_min above the middle of the base; water leaves at the top; y is up.
The curvature C (in 1/r_min) is raised step by step, fixed grains against
grains moved by the DEM on the same prepared sample, with the rounds of
the 2D case (yade_bridge.coupling: forces per grain in newtons).  The flow
geometry sees each grain at its own radius (``flow_radius_factor`` 1): 3D
pores connect through throats between touching spheres, which the 2D layer
needs its shrunk grains for.

Why 500 spheres: the box is then about 8 mean diameters wide and 9 high,
so the three source pores sit some 4 grain diameters from every lateral
wall and the gas has eight grain layers above it to either invade or
push apart; at 100 spheres the lateral walls are within 2 diameters of the
source, and an opening the walls stop from widening cannot be told from one
the grains resist.

Writes to ``out`` what the 2D case writes (fixed.h5, movable.h5, pc_sw.csv,
paraview/, the figures capillary_curves, gas_configurations (two
vertical sections through the gas source, x-y and z-y, per variant) and
grain_displacements, and outcome.json); prints the per-step table, the
outcome and the time split.
With ``resume`` it continues the run files in ``out``.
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
    n_grains=500, r_min=1e-6, seed=1, sigma_v=1e4, gamma=0.05, c0=1e4, friction_angle=30.0,
    young=1e8, density=2650.0,
    c_start=1.5, c_stop=5.0, c_step=0.25,            # curvature schedule, 1/r_min
    voxels_per_r_min=5, flow_radius_factor=1.0,      # grid spacing r_min / voxels_per_r_min
    unbalanced_tolerance=0.01, move_tolerance=0.02, max_rounds=3, max_dem_steps=60000, max_time_steps=4000,
    out="runs/fracture3d", cache="runs/cache", resume=0,
    progress="auto",   # heartbeat and DEM rounds as they go: auto (on a terminal), on, off
)
readParamsFromTable(noTableOk=True, **PARAMETERS)
from yade.params import table as p  # noqa: E402

from yade_bridge import fracture_case  # noqa: E402

status = fracture_case.run(p, PARAMETERS, fracture_case.scene(p, dimension=3))  # a run the DEM failed exits non-zero
if status:
    sys.exit(status)
