"""Fixed-grain drainage of a 2D random packing: the standalone demo (no YADE needed).

Gas enters from the left face, water leaves at the right; the curvature is
raised step by step until the gas spans the sample.  Writes the run file,
pc_sw.csv and the ParaView files (lsmpqs.outputs, the disks' unit radius
being ``--radius-m``), and a figure of the capillary pressure curve with the
gas at three stages (PNG and PDF).

    python3 cases/demo_drainage.py --out runs/demo [--voxels-per-radius 6]
"""
import argparse
import os

import numpy as np

from lsmpqs import curvature_schedule, plot
from lsmpqs.outputs import add_units_arguments, write_case_outputs
from lsmpqs.packing import write_text
from lsmpqs.generators import cross_section, random_packing
from lsmpqs.run import drain

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--out", default="runs/demo", help="folder for the run file and figure")
parser.add_argument("--voxels-per-radius", type=float, default=5, help="grid nodes per smallest disk radius")
parser.add_argument("--seed", type=int, default=3)
add_units_arguments(parser)
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)

# The disks a mid-plane cuts from a random close pack of 300 unit spheres (as the report's
# 2D sections of a 3D pack); a jammed 2D disk packing would close every pore
packing_3d = random_packing(300, 3, seed=args.seed)
packing = cross_section(packing_3d, packing_3d.box[1, 2] / 2, min_radius=0.5)
write_text(os.path.join(args.out, "packing.txt"), packing)

# Drainage from C = 1 to 8 per unit length, in steps of 0.5
run_path = os.path.join(args.out, "drainage.h5")
schedule = curvature_schedule(1.0, 8.0, 0.5, +1)
results = drain(packing, schedule, args.voxels_per_radius, out=run_path)

# Figure: C-Sw curve, gas at the first step, half-way and at percolation
curvature, saturation, percolated = results.curvature, results.water_saturation, results.percolated
first = int(np.argmax(percolated)) if percolated.any() else len(curvature) - 1
shown = [0, first // 2, first]
fig, axes = plot.figure(4)
plot.capillary_curve(axes[0], curvature, saturation, percolated, label="fixed grains")
axes[0].set_title("drainage", fontsize=9)
for ax, index in zip(axes[1:], shown):
    plot.gas_configuration(ax, results.phi(index), results.grid, packing,
                           title=f"C = {curvature[index]:.2f}, Sw = {saturation[index]:.2f}")
figure_path = os.path.join(args.out, "drainage.png")
plot.save(fig, figure_path)

entry = curvature[first] if percolated.any() else None
print(f"gas percolated at C = {entry}" if entry else "gas did not percolate within the schedule")
print(f"run file: {run_path}\nfigure:   {figure_path}")
for path in write_case_outputs({"fixed": results}, args.out, args.radius_m, args.gamma):
    print(f"written:  {path}")
