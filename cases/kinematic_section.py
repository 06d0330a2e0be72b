"""2D cross-section of a random close pack of equal spheres, three disks removed at the inlet (report Figs 4-5).

A dense random packing of unit spheres (``random_close_packing``: a periodic
cell, so no loose layer along the faces) is cut by its mid-plane; the disks
the plane cuts have radius 1 or less (those under ``--min-radius`` are
dropped, the grid would not resolve them).  The three disks nearest the
middle of the inlet face are removed, the preferred region where grain
displacement starts.  Gas enters from the left, water leaves at the right.
The curvature rises from 2.48 in steps of 0.2, as in the report, to 12.08,
where fixed grains have drained all but throats narrower than about 0.08
radii; fixed grains against the report's kinematic rule (k0, R_f = 0.8).

The section must let fixed grains through for the comparison to mean
anything, and few sections of a dense pack do within the range a grid
holds (C up to about 1/spacing).  The curvature at which balls of radius
1/C first pass from inlet to outlet (30 nodes per radius, exact distances
to the disks), seeds 0-9: at side 10, 40+, 29.2, 12.5, 26.0, 10.4, 30.6,
9.3, 5.6, 40+, 18.4; at side 14, 31.6, 25.0, 21.8, 5.8, 18.0, 15.3, 9.4,
12.9, 29.1, 33.8.  The default is the most open of them, seed 7 at side 10
(5.6; fixed grains percolate at C = 5.28 on the 12-node grid); seed 2 at
side 14, the default of earlier versions, needs 21.8.  The three sections
at side 10 that fixed grains cross below the schedule's end, ``--seeds 4 6
7``, make a small ensemble: each finding with the seeds it holds for
(reproduced if more than half), mean and spread of the measures, and
``ensemble.png``; at side 14 the two such sections are ``--side 14
--seeds 3 6``.

k0 is a length (largest grain step per curvature step); the default 0.1 is
1.2 grid spacings at the default 12 voxels per sphere radius (the report's
grid units are unknown).

It writes its tables and findings (each seed's and the ensemble's) as its section of
docs/results/kinematic_cases.md (``--results``; a ``--smoke`` run into ``--out``).

    python3 cases/kinematic_section.py [--out runs/kinematic_section] [--smoke] [--seeds 4 6 7]
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _ensemble import report_ensemble  # noqa: E402
from _findings import common_findings, print_findings  # noqa: E402
from _options import add_case_arguments, add_seeds_argument, results_folder, sample_folder  # noqa: E402
from _page import case_text, samples_text, section_heading, seeds_setting, write_case_section  # noqa: E402
from _report import plot_configurations, plot_curves, print_table  # noqa: E402
from _runs import add_shape_measures, drain_fixed_and_movable  # noqa: E402
from _setup import reaching_plane, solver_voxels_per_radius  # noqa: E402
from lsmpqs import curvature_schedule  # noqa: E402
from lsmpqs.packing import write_text  # noqa: E402
from lsmpqs.generators import cross_section, random_close_packing, remove_near  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--out", default="runs/kinematic_section", help="folder for run files and figures")
parser.add_argument("--smoke", action="store_true", help="coarser grid, steps of 0.4")
parser.add_argument("--side", type=float, default=10.0, help="box side in sphere radii")
parser.add_argument("--voxels-per-sphere-radius", type=float,
                    help="grid nodes per radius of the spheres the section cuts, i.e. per unit length (default 12; "
                         "smoke 8); the solver's nodes per smallest disk radius follow from it")
parser.add_argument("--min-radius", type=float, default=0.4, help="smallest disk kept")
parser.add_argument("--solid-fraction", type=float, default=0.62, help="of the 3D packing")
parser.add_argument("--k0", type=float, nargs="+", default=[0.1], help="kinematic k0, lengths in sphere radii")
add_case_arguments(parser)
add_seeds_argument(parser, default=7)
parser.add_argument("--max-time-steps", type=int, default=10000, help="cap per equilibration")
args = parser.parse_args()

# The grid, the schedule and the settings, the same for every sample
side = args.side
voxels_per_sphere_radius = args.voxels_per_sphere_radius or (8.0 if args.smoke else 12.0)
schedule = curvature_schedule(2.48, 12.08, 0.4 if args.smoke else 0.2, +1)
numerics = {"max_time_steps": args.max_time_steps}
spacing = 1.0 / voxels_per_sphere_radius

runs_by_seed, findings_by_seed, texts = [], [], []
for seed in args.seeds:
    # The section: mid-plane of a periodic dense pack, three disks removed at the middle of the inlet face
    out = sample_folder(args.out, args.seeds, seed)
    spheres = random_close_packing(side, 3, solid_fraction=args.solid_fraction, seed=seed)
    section = cross_section(reaching_plane(spheres, side / 2.0), side / 2.0, min_radius=args.min_radius)
    packing, removed = remove_near(section, [0.0, side / 2.0], 3)
    os.makedirs(out, exist_ok=True)
    write_text(os.path.join(out, "packing.txt"), packing)
    settings = (f"{spheres.n_grains} spheres (solid fraction {args.solid_fraction:g}, seed {seed}) -> "
                f"{section.n_grains} disks of radius {section.radii.min():.2f}-{section.radii.max():.2f}; removed "
                f"{removed.tolist()} at the inlet; grid spacing {spacing:.3g}; "
                f"k0 = {', '.join(f'{k:g}' for k in args.k0)} (= {', '.join(f'{k / spacing:.3g}' for k in args.k0)} "
                f"grid spacings), R_f = {args.rigid_fraction:g}")
    print(f"\n=== {settings}")

    # Drainage with fixed grains, then movable grains for each k0
    runs = drain_fixed_and_movable(packing, schedule, solver_voxels_per_radius(packing, voxels_per_sphere_radius),
                                   out, args.k0, args.rigid_fraction, numerics=numerics, reuse=args.reuse,
                                   vacated_space=args.vacated_space, units=(args.radius_m, args.gamma))
    add_shape_measures(runs)
    print_table(runs, f"2D section of a random close pack, three disks removed at the inlet, seed {seed}")

    # The report's findings
    findings = [f for r in runs[1:] for f in common_findings(runs[0], r)]
    print_findings(findings)
    runs_by_seed.append(runs)
    findings_by_seed.append(findings)
    texts.append(case_text(settings, schedule, args.max_time_steps, runs, findings))

    # Figures: C-Sw curves; gas at the first step, mid-way and at percolation
    plot_curves(runs, os.path.join(out, "curves.png"), f"section of a random close pack, seed {seed}")
    plot_configurations(runs, os.path.join(out, "configurations.png"))
    print(f"run files and figures in {out}/ (curves.png, configurations.png)")

ensemble = None
if len(args.seeds) > 1:
    ensemble = report_ensemble(runs_by_seed, findings_by_seed, args.seeds, args.out, "section of a random close pack")

# The section of the results page: each seed's settings, runs and findings, and the ensemble's
heading = section_heading("2D section of a random close pack", [
    f"side {side:g} R", f"{voxels_per_sphere_radius:g} voxels per sphere radius", seeds_setting(args.seeds),
    f"k0 {', '.join(f'{k:g}' for k in args.k0)} R", f"R_f {args.rigid_fraction:g}"], args.vacated_space)
write_case_section(results_folder(args), heading, samples_text(args.seeds, texts, ensemble))
