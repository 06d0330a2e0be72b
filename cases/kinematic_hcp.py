"""3D hexagonal close packing with one defect sphere moved and shrunk at the inlet, k0 = 2 grid spacings, R_f = 0.8 (report Figs 8-9).

Unit spheres in hcp (``hcp_packing``: close-packed layers in x-y stacked
ABAB along z, rows along y, the box faces across the flow on mirror planes
of the crystal); the defect sphere in the first row of the middle layer is
shifted by 0.15 radii along y and shrunk to 0.8, an entry point for the
gas.  Gas enters from x-, water leaves by x+.  The curvature rises from 4.05
in steps of 0.2 as in the report.  Fixed grains against the kinematic rule
with the report's k0 = 2 and R_f = 0.8, k0 read as 2 grid spacings of the
run (0.25 radii at the default 8 voxels per sphere radius).

Besides the three findings every case checks, the report's finding for
this packing (Fig. 9): fracture-like openings oriented by the ordering.
An opening is a pair of neighbours the gas pushed at least a grid spacing
apart, with gas between them (``lsmpqs.patterns.openings``); a fracture along
the ordering puts most of them across one gap between two planes of
centres of the crystal, for one of its plane orientations (the
close-packed layers; the planes through each of the three row
directions), where a diffuse loosening spreads them over several
(``_cracks.crack_plane``).  The gas skeleton's tips are printed, not
checked: the report gives channels for the random pack, not the crystal,
whose fixed grains drain nearly all at once, so that at percolation their
gas is the lattice's whole pore space.

The report says how far the patterns emerge depends on R_f and k0 (Fig.
10).  Measured on 4 rows (the most crossed gap against all openings, at
percolation): k0 = 1 spacing 9 of 19; k0 = 2 spacings 10 of 24, 13 of 26
and 10 of 22 at R_f 0.7, 0.8, 0.9; k0 = 4 spacings 12 of 23, 13 of 24 and
10 of 17, the -60-degree rows' gap every time, so the finding holds only at
the largest k0.  On 6 rows it does not hold at k0 = 2 (15 of 36) or 4 (15
of 33).  The default stays the report's 2 spacings.

Step by step (printed, and ``openings.png``), the openings do start as a
crack: at k0 = 2 spacings, from C 4.25 to 4.65, more than half of them
(7 of 11, then 8-9 of 14-17) cross the -60-degree rows' gap at 2.54 in
every run (4 rows at R_f 0.7, 0.8 and 0.9; 6 rows).  As the gas breaks
through, most new openings come elsewhere (on 4 rows at R_f 0.8, from 9
of 17 to 13 of 26 at percolation), and the crack stops short of the whole
gap (13 of the 22 neighbour pairs across it).

Kept small: 4 rows, 2 periods across, 3 layers, 8 voxels per sphere radius (a
47 x 36 x 30 grid): about 2 minutes fixed and 6.5 movable on one thread,
with two other runs sharing the two cores.  Neighbours are 0.2 radii apart (``--gap``), not
touching as in the report: the three-sphere windows of touching spheres
(inscribed radius 0.15 R) would need some 20 voxels per sphere radius to be
resolved, and their entry curvature (MS-P C R = 11.3) lies above what a
coarse grid holds (about 1/spacing).  With the gap the lattice's windows
enter near C R = 6.4 (MS-P), so the schedule ends at 8.45, not 13.45.

It writes its tables and findings as its section of docs/results/kinematic_cases.md
(``--results``; a ``--smoke`` run into ``--out``).

    python3 cases/kinematic_hcp.py [--out runs/kinematic_hcp] [--smoke] [--rows 4]
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _cracks import crack_growth, fracture_finding, growth_columns, plot_crack_growth  # noqa: E402
from _findings import common_findings, print_findings  # noqa: E402
from _options import add_case_arguments, results_folder  # noqa: E402
from _page import case_text, section_heading, write_case_section  # noqa: E402
from _report import plot_configurations, plot_curves, print_table  # noqa: E402
from _runs import add_shape_measures, drain_fixed_and_movable  # noqa: E402
from _setup import solver_voxels_per_radius  # noqa: E402
from lsmpqs import curvature_schedule  # noqa: E402
from lsmpqs.packing import write_text  # noqa: E402
from lsmpqs.generators import HCP_PLANE_NORMALS, hcp_packing  # noqa: E402
from lsmpqs.pages import markdown_table, printed_header, printed_row  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--out", default="runs/kinematic_hcp", help="folder for run files and figures")
parser.add_argument("--smoke", action="store_true", help="3 rows, coarser grid, steps of 0.5")
parser.add_argument("--rows", type=int, help="rows of spheres along the flow (default 4; smoke 3)")
parser.add_argument("--voxels-per-sphere-radius", type=float,
                    help="grid nodes per radius of the crystal's spheres, i.e. per unit length (default 8; smoke 6); "
                         "the solver's nodes per smallest radius, the defect sphere's, follow from it")
parser.add_argument("--gap", type=float, default=0.2, help="gap between neighbouring spheres, in radii")
parser.add_argument("--k0-spacings", type=float, default=2.0, help="k0 in grid spacings of this run (report: 2)")
add_case_arguments(parser)
parser.add_argument("--max-time-steps", type=int, default=4000, help="cap per equilibration")
args = parser.parse_args()

# The crystal with its defect, the grid and the schedule
voxels_per_sphere_radius = args.voxels_per_sphere_radius or (6.0 if args.smoke else 8.0)
rows = args.rows or (3 if args.smoke else 4)
schedule = curvature_schedule(4.05, 8.05, 0.5, +1) if args.smoke else curvature_schedule(4.05, 8.45, 0.2, +1)
packing = hcp_packing(n_x=rows, n_y=2, n_layers=3, gap=args.gap)
defect = int(np.argmin(packing.radii))
os.makedirs(args.out, exist_ok=True)
write_text(os.path.join(args.out, "packing.txt"), packing)
voxels_per_radius = solver_voxels_per_radius(packing, voxels_per_sphere_radius)
spacing = packing.radii.min() / voxels_per_radius
k0 = args.k0_spacings * spacing
settings = (f"{packing.n_grains} spheres in hcp, gap {args.gap:g}; defect sphere {defect} at "
            f"{np.round(packing.centres[defect], 3).tolist()}, radius {packing.radii[defect]:g}; grid spacing "
            f"{spacing:.3g}; k0 = {args.k0_spacings:g} grid spacings = {k0:.3g} radii, R_f = {args.rigid_fraction:g}")
print(settings)

# Drainage with fixed grains, then movable grains
numerics = {"max_time_steps": args.max_time_steps}
runs = drain_fixed_and_movable(packing, schedule, voxels_per_radius, args.out, [k0],
                               args.rigid_fraction, numerics=numerics, reuse=args.reuse,
                               vacated_space=args.vacated_space, units=(args.radius_m, args.gamma))
add_shape_measures(runs)
fixed, movable = runs[0], runs[1]
print_table(runs, "hcp with one defect sphere")

# Where the grains moved: displacement at the end, and its direction against the crystal's rows (y)
displacement = movable.centres[-1] - packing.centres
moved = np.linalg.norm(displacement, axis=1) > 1e-9
if moved.any():
    unit = displacement[moved] / np.linalg.norm(displacement[moved], axis=1)[:, None]
    print(f"{int(moved.sum())} of {packing.n_grains} spheres moved, by up to "
          f"{np.linalg.norm(displacement, axis=1).max():.3f}; mean |direction| along x, y, z: "
          f"{np.round(np.abs(unit).mean(axis=0), 2).tolist()}")

# The report's findings: the common three, and fracture-like openings oriented by the ordering (Fig. 9)
findings = common_findings(fixed, movable) + [fracture_finding(movable, HCP_PLANE_NORMALS)]
print_findings(findings)

# How the openings grew: step by step, the gap most of them cross (a crack) and what breakthrough did to it
growth, columns = crack_growth(movable, HCP_PLANE_NORMALS), growth_columns(movable.percolation)
growth_title = "Openings step by step (movable grains): all of them, and those across the gap most of them cross"
print(f"\n{growth_title}\n{printed_header(columns)}")
for row in growth:
    print(printed_row(columns, row))
plot_crack_growth(movable, growth, os.path.join(args.out, "openings.png"),
                  f"hcp, k0 = {args.k0_spacings:g} grid spacings, R_f = {args.rigid_fraction:g}")

# The section of the results page: the settings, the runs, the findings, the openings step by step
heading = section_heading("hcp with one defect sphere", [
    f"{rows} rows", f"gap {args.gap:g} R", f"{voxels_per_sphere_radius:g} voxels per sphere radius",
    f"k0 {args.k0_spacings:g} grid spacings", f"R_f {args.rigid_fraction:g}"], args.vacated_space)
write_case_section(results_folder(args), heading, case_text(settings, schedule, args.max_time_steps, runs, findings)
                   + f"\n\n{growth_title}:\n\n{markdown_table(columns, growth)}")

# Figures: C-Sw curves; the gas in the defect's layer z = const at the first step, mid-way and at percolation
plot_curves(runs, os.path.join(args.out, "curves.png"), "hcp with one defect, R_f = 0.8")
plot_configurations(runs, os.path.join(args.out, "configurations.png"), section_axis=2)
print(f"run files and figures in {args.out}/ (curves.png, openings.png, configurations.png: mid-plane of the "
      "middle layer)")
