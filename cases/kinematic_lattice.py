"""Triangular lattice of unit disks with one offset disk at the inlet, fixed against movable grains (report Figs 2-3).

Disks of radius 1 on a regular triangular lattice, every neighbouring pair
a throat of half-gap h (entry curvature 1/h); disk M of the first column is
offset along the column, which widens one of its throats.  Gas enters from
the left face, which passes through the first column's centres; water leaves
at the right.  The curvature rises from 2.36 in steps of 0.2, as in the
report.  With fixed grains the lattice drains in one jump once C reaches 1/h;
with the report's kinematic rule (k0, R_f = 0.8) drainage starts at M.

k0 is a length: the largest step of a grain per curvature step (at half
gas cover).  The report gives no unit; read as grid units of its runs, the
default k0 = 0.1 is 2 grid spacings at the default 20 voxels per radius.

Writes its table and findings as its section of docs/results/kinematic_cases.md
(``--results``; a ``--smoke`` run into ``--out``).

    python3 cases/kinematic_lattice.py [--out runs/kinematic_lattice] [--smoke]
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _findings import Finding, common_findings, print_findings  # noqa: E402
from _options import add_case_arguments, results_folder  # noqa: E402
from _page import case_text, section_heading, write_case_section  # noqa: E402
from _report import plot_configurations, plot_curves, print_table  # noqa: E402
from _runs import add_shape_measures, drain_fixed_and_movable  # noqa: E402
from lsmpqs import curvature_schedule  # noqa: E402
from lsmpqs.packing import write_text  # noqa: E402
from lsmpqs.generators import triangular_lattice  # noqa: E402
from lsmpqs.patterns import pathways  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--out", default="runs/kinematic_lattice", help="folder for run files and figures")
parser.add_argument("--smoke", action="store_true", help="small lattice, coarse grid, few steps (about a minute)")
parser.add_argument("--voxels-per-radius", type=float,
                    help="grid nodes per grain radius (the disks all have radius 1; default 20; smoke 10)")
parser.add_argument("--half-gap", type=float, help="throat half-gap h (default 0.1: 1/h = 10; smoke 0.2)")
parser.add_argument("--k0", type=float, nargs="+", default=[0.1], help="kinematic k0, lengths in disk radii")
add_case_arguments(parser)
parser.add_argument("--max-time-steps", type=int, default=10000, help="cap per equilibration")
args = parser.parse_args()

# Lattice, grid and schedule; the smoke version keeps 2 nodes across each half-gap
if args.smoke:
    columns, rows, half_gap, voxels, schedule = 5, 3, args.half_gap or 0.2, args.voxels_per_radius or 10, \
        curvature_schedule(1.16, 6.76, 0.4, +1)
else:
    columns, rows, half_gap, voxels, schedule = 8, 5, args.half_gap or 0.1, args.voxels_per_radius or 20, \
        curvature_schedule(2.36, 12.16, 0.2, +1)
packing = triangular_lattice(columns, rows, half_gap=half_gap, defect_offset=(0.0, half_gap))
defect = rows // 2                                 # disk M: column 0 is listed first
os.makedirs(args.out, exist_ok=True)
write_text(os.path.join(args.out, "packing.txt"), packing)
spacing = 1.0 / voxels
settings = (f"{packing.n_grains} disks, h = {half_gap:g} (1/h = {1 / half_gap:.3g}), M = disk {defect} offset by "
            f"{half_gap:g} along y; grid spacing {spacing:g}; k0 = {', '.join(f'{k:g}' for k in args.k0)} "
            f"(= {', '.join(f'{k / spacing:.3g}' for k in args.k0)} grid spacings), R_f = {args.rigid_fraction:g}")
print(settings)

# Drainage with fixed grains, then movable grains for each k0
numerics = {"max_time_steps": args.max_time_steps}
runs = drain_fixed_and_movable(packing, schedule, voxels, args.out, args.k0, args.rigid_fraction,
                               numerics=numerics, reuse=args.reuse,
                               vacated_space=args.vacated_space, units=(args.radius_m, args.gamma))
add_shape_measures(runs)
fixed, movable = runs[0], runs[1:]
print_table(runs, "triangular lattice with one offset disk")

# Pathways from the defect: pieces of gas on the node line half-way between columns 1 and 2
column_step = 2.0 * (1.0 + half_gap) * np.sqrt(3.0) / 2.0
line = int(round(1.5 * column_step / fixed.grid.spacing))
for r in runs:
    shown = [0, r.mid_index, r.shown_index]
    counts = [pathways(r.gas(i), line) for i in shown]
    r.extra["pathways"] = dict(zip(("first", "mid", "percolation"), counts))
    print(f"{r.label}: gas pathways between columns 1 and 2 at C = "
          + ", ".join(f"{r.curvature[i]:.2f}: {n}" for i, n in zip(shown, counts)))

# The report's findings
findings = []
jump_ok = fixed.largest_drop >= 0.5 and abs(fixed.largest_drop_at - 1.0 / half_gap) <= 0.1 / half_gap
findings.append(Finding(
    "fixed grains drain in one jump near the lattice's throat curvature 1/h",
    jump_ok, f"largest Sw drop {fixed.largest_drop:.3f} at C = {fixed.largest_drop_at:.2f}; 1/h = {1 / half_gap:.3g}"))
for r in movable:
    findings += common_findings(fixed, r)
    # where gas first gets past column 1: within one lattice spacing of M (along y)?
    first = next((i for i in range(len(r.curvature)) if r.gas(i)[line].any()), None)
    if first is None:
        findings.append(Finding(f"k0 = {r.k0:g}: movable grains open pathways from the defect M",
                                False, "gas never got past column 1"))
        continue
    y = r.grid.axis_coordinates(1)[r.gas(first)[line]]
    near = np.abs(y - packing.centres[defect, 1]).max() <= 2.0 * (1.0 + half_gap) * 1.5
    pieces = pathways(r.gas(first), line)
    findings.append(Finding(
        f"k0 = {r.k0:g}: movable grains open pathways from the defect M",
        bool(near) and r.percolation is not None,
        f"gas first passes between columns 1 and 2 at C = {r.curvature[first]:.2f}, in {pieces} pathway(s) at "
        f"y = {y.min():.2f}-{y.max():.2f} (M at y = {packing.centres[defect, 1]:.2f}); fixed grains reach that line "
        f"at C = {next((fixed.curvature[i] for i in range(len(fixed.curvature)) if fixed.gas(i)[line].any()), None)}"))
print_findings(findings)

# The section of the results page: the settings, the runs and the findings
heading = section_heading("triangular lattice", [
    f"half-gap {half_gap:g} R", f"{voxels:g} voxels per radius", f"k0 {', '.join(f'{k:g}' for k in args.k0)} R",
    f"R_f {args.rigid_fraction:g}"], args.vacated_space)
write_case_section(results_folder(args), heading, case_text(settings, schedule, args.max_time_steps, runs, findings))

# Figures: C-Sw curves; gas at the first step, mid-way and at percolation
plot_curves(runs, os.path.join(args.out, "curves.png"), "triangular lattice, one offset disk")
plot_configurations(runs, os.path.join(args.out, "configurations.png"))
print(f"run files and figures in {args.out}/ (curves.png, configurations.png)")
