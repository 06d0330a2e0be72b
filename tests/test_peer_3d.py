"""The pore-network peer (yade_bridge.network_peer) against the level set on a small 3D sample.

The sample's preparation and the network run in their own /usr/bin/python3
process, as in test_yade_build.py, so a YADE abort fails this test, not the
session; the level set then drains the same packing here.
"""
import json
import os
import subprocess
import warnings

import numpy as np
import pytest

from lsmpqs import Packing, PQSSolver, ResolutionWarning, curvature_schedule
from lsmpqs.run import run_schedule

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DEBIAN_PYTHON = "/usr/bin/python3"
YADE_PY = "/usr/lib/x86_64-linux-gnu/yade-double/py"

needs_yade = pytest.mark.skipif(not (os.path.isdir(YADE_PY) and os.path.exists(DEBIAN_PYTHON)),
                                reason="Debian's YADE is not installed")
GAMMA, R_MIN = 0.05, 1e-6
SCHEDULE = curvature_schedule(1.0, 3.5, 0.5, +1)   # C in 1/r_min; the 30-sphere sample percolates near C = 2.5
VOXELS_PER_R_MIN = 3
# Percolation Pc of the network over the level set's, allowed within this factor either way: one schedule
# step (0.5 in C, 20 % at C = 2.5) times the level set's error on coarse grids (its entry on a three-sphere
# throat is 30 % below MS-P at 3.6 voxels per radius, docs/results/accuracy_cost.md).  A network run with
# Pc in the wrong units misses it by far, one with the reservoirs swapped never percolates.
PERCOLATION_FACTOR = 1.2 * 1.3
MONOTONE_SLACK = 1e-12  # Sw is a sum over the same pores from step to step: only rounding may raise it

NETWORK_RUN = """
import json, sys, types
from yade_bridge.fracture_case import scene
from yade_bridge.network_peer import network_drainage
from yade_bridge.prepare import Preparation, prepare_sample

material = types.SimpleNamespace(gamma=0.05, friction_angle=30.0, c0=1e4, young=1e8, density=2650.0)
sample = prepare_sample(scene(material, 3), Preparation(n_grains=30), cache_dir=sys.argv[1], log=None)
drained = network_drainage([float(pc) for pc in sys.argv[2:]], material.gamma)
print("RESULT " + json.dumps({
    "water_saturation": drained.water_saturation.tolist(), "percolated": drained.percolated.tolist(),
    "centres": sample.packing.centres.tolist(), "radii": sample.packing.radii.tolist(),
    "box": sample.packing.box.tolist()}), flush=True)
"""


def _network_run(workdir, pressures):
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=os.pathsep.join(
        [REPO] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    proc = subprocess.run([DEBIAN_PYTHON, "-c", NETWORK_RUN, str(workdir)] + [repr(pc) for pc in pressures],
                          capture_output=True, text=True, env=env, cwd=str(workdir), timeout=120)
    assert proc.returncode == 0, f"the network run exited with {proc.returncode}:\n{proc.stderr[-3000:]}"
    lines = [line for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    assert lines, f"the network run printed no RESULT:\n{proc.stdout[-2000:]}"
    return json.loads(lines[-1][len("RESULT "):])


@pytest.mark.yade
@needs_yade
def test_network_drains_monotonically_and_percolates_near_the_level_set(tmp_path):
    pressures = GAMMA * SCHEDULE / R_MIN
    network = _network_run(tmp_path, pressures)
    saturation = np.array(network["water_saturation"])
    assert np.all(np.isfinite(saturation)) and np.all((saturation >= 0) & (saturation <= 1))
    assert np.all(np.diff(saturation) <= MONOTONE_SLACK)
    assert saturation[-1] < 0.5  # the gas has drained the sample's bulk by C = 3.5

    packing = Packing(np.array(network["centres"]) / R_MIN, np.array(network["radii"]) / R_MIN,
                      np.array(network["box"]) / R_MIN)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResolutionWarning)  # the coarse grid's unresolved throats, known
        solver = PQSSolver(packing, VOXELS_PER_R_MIN, inlet="y+", outlet="y-", trapping=True)
        level_set = run_schedule(solver, SCHEDULE, progress=False)
    assert network["percolated"][-1] and level_set[-1].percolated
    first = {name: int(np.argmax(flags)) for name, flags in
             (("network", network["percolated"]), ("level set", [r.percolated for r in level_set]))}
    ratio = pressures[first["network"]] / pressures[first["level set"]]
    assert 1 / PERCOLATION_FACTOR <= ratio <= PERCOLATION_FACTOR, first
