"""3D random close pack of equal spheres, fixed against movable grains for several k0, R_f = 0.8 (report Figs 6-7, 10).

A cubic sample of a dense random packing of unit spheres
(``random_close_packing``: a periodic cell and the images that reach into
it, so the pore space is the bulk packing's up to the faces).  Gas enters
from the face x-, water leaves by x+, the four other faces are closed
mirror planes (the report closed them too).  Fixed grains, then the
report's kinematic rule for each k0 at R_f = 0.8, on the same schedule.

The curvature rises from 3 in steps of 0.2, the report's step (Fig. 7:
C6 = 5.38, C7 = 5.58); in steps of 0.5 every run percolates at the same
step and the gas at percolation cannot be told apart.

Kept affordable on purpose: about 50 spheres and 5 nodes per radius (a
36^3 grid): 3.5 to 25 minutes a run on one thread, 20 to 48 minutes for
the five runs of a seed, with two jobs sharing the two cores (0-79 % of
a run in steps capped above C = 1/spacing; seeds 1, 2, 3, 5); the
report's runs were larger and finer.  The narrowest gaps between spheres
are not resolved at this grid (the solver warns), which shifts entry
curvatures but treats fixed and movable grains alike.  k0 is a length:
the defaults 0.1, 0.2, 0.4, 0.8 radii are 0.5, 1, 2 and 4 grid spacings
here, or 1, 2, 4 and 8 spacings of a 10 voxels-per-radius grid (the
report's grid units are unknown); 0.8 shows where the trend with k0
turns.  ``benchmarks/kinematic_resolution.py`` drains the smoke sample
at 5, 7 and 10 voxels per radius: what refining changes, and what it costs.

On one sample some findings are decided by a step or two of one gas
path; ``--seeds 1 2 3`` drains a sample per seed and adds the ensemble:
each finding with the seeds it holds for (reproduced if more than half),
mean and spread of the measures, and ``ensemble.png``.

It writes its tables and findings (each seed's and the ensemble's) as its section of
docs/results/kinematic_cases.md (``--results``; a ``--smoke`` run into ``--out``).

    python3 cases/kinematic_rcp3d.py [--out runs/kinematic_rcp3d] [--smoke] [--k0 0.1 0.2 0.4 0.8] [--seeds 1 2 3]
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _ensemble import report_ensemble  # noqa: E402
from _findings import Finding, common_findings, print_findings  # noqa: E402
from _options import add_case_arguments, add_seeds_argument, results_folder, sample_folder  # noqa: E402
from _page import case_text, samples_text, section_heading, seeds_setting, write_case_section  # noqa: E402
from _report import fmt, plot_configurations, plot_curves, print_table  # noqa: E402
from _runs import add_shape_measures, drain_fixed_and_movable  # noqa: E402
from _setup import rcp_time_step_cap  # noqa: E402
from lsmpqs import curvature_schedule  # noqa: E402
from lsmpqs.packing import write_text  # noqa: E402
from lsmpqs.generators import random_close_packing  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--out", default="runs/kinematic_rcp3d", help="folder for run files and figures")
parser.add_argument("--smoke", action="store_true", help="smaller cube, coarser grid, one k0")
parser.add_argument("--side", type=float, help="cube side in sphere radii (default 7; smoke 5)")
parser.add_argument("--voxels-per-radius", type=float,
                    help="grid nodes per grain radius (the spheres all have radius 1; default 5)")
parser.add_argument("--solid-fraction", type=float, default=0.6)
parser.add_argument("--k0", type=float, nargs="+", help="kinematic k0, lengths in radii (default 0.1 0.2 0.4 0.8; smoke 0.3)")
add_case_arguments(parser)
add_seeds_argument(parser, default=1)
parser.add_argument("--max-time-steps", type=int,
                    help="cap per equilibration (default 160 x voxels-per-radius^2, 4000 at 5: the time step "
                         "scales with the spacing squared)")
args = parser.parse_args()


def findings_of(fixed, movable):
    """The report's findings: the common three, channels instead of a ramified gas, and the trend with k0.

    The gas's shape is compared per unit gas volume (``_runs``' module doc):
    movable grains percolate with more gas, and a larger body has more tips
    and area whatever its shape.
    """
    findings = []
    for r in movable:
        findings += common_findings(fixed, r)
        percolated = r.percolation is not None and fixed.percolation is not None
        findings.append(Finding(
            f"k0 = {r.k0:g}: movable grains form channels (fewer gas branches per gas volume at percolation)",
            percolated and r.branch_density < fixed.branch_density,
            f"skeleton tips per volume {r.branch_density:.3f} (movable) vs {fixed.branch_density:.3f} (fixed): "
            f"tips {r.branches} vs {fixed.branches}, gas volume {r.gas_volume:.1f} vs {fixed.gas_volume:.1f}; "
            f"percolation C {r.percolation} vs {fixed.percolation}"))
        findings.append(Finding(
            f"k0 = {r.k0:g}: smaller gas/water interface area per gas volume at percolation",
            percolated and r.specific_area_at_percolation < fixed.specific_area_at_percolation,
            f"area per volume {fmt(r.specific_area_at_percolation)} (movable) vs "
            f"{fmt(fixed.specific_area_at_percolation)} (fixed): area {fmt(r.area_at_percolation)} "
            f"vs {fmt(fixed.area_at_percolation)}"))
    if len(movable) > 1:
        # The report (Fig. 10): drainage occurs at lower curvatures the faster grains move, and is most
        # gradual at intermediate k0; and the expectation that a larger k0 makes the channels' effect stronger.  Two
        # findings, so that each part shows whether it holds: the entry and percolation curvatures fall
        # with k0, and the channels get more compact (area per gas volume at percolation falls with k0)
        ordered = sorted(movable, key=lambda r: r.k0)
        k0_list = ", ".join(f"{r.k0:g}" for r in ordered)
        entries = [np.inf if r.entry is None else r.entry for r in ordered]
        percolations = [np.inf if r.percolation is None else r.percolation for r in ordered]
        specific_areas = [np.inf if r.percolation is None else r.specific_area_at_percolation for r in ordered]
        findings.append(Finding(
            "larger k0: drainage starts and percolates at lower (or equal) C",
            bool(np.all(np.diff(entries) <= 0) and np.all(np.diff(percolations) <= 0)),
            f"k0 {k0_list}: entry C {entries}, percolation C {percolations}; (not checked) largest drop "
            + ", ".join(f"{r.largest_drop:.3f}" for r in ordered)
            + ", final Sw " + ", ".join(f"{r.final_saturation:.3f}" for r in ordered)))
        findings.append(Finding(
            "larger k0: more compact channels (area per gas volume at percolation falls with k0)",
            bool(np.all(np.diff(specific_areas) < 0)),
            f"k0 {k0_list}: area per volume " + ", ".join(f"{a:.3f}" for a in specific_areas)
            + "; (not checked) tips per volume " + ", ".join(f"{r.branch_density:.3f}" for r in ordered)))
    return findings


# The grid, the schedule and the settings, the same for every sample
side = args.side or (5.0 if args.smoke else 7.0)
voxels = args.voxels_per_radius or 5.0
k0s = args.k0 or ([0.3] if args.smoke else [0.1, 0.2, 0.4, 0.8])
schedule = curvature_schedule(3.0, 11.0, 1.0, +1) if args.smoke else curvature_schedule(3.0, 11.0, 0.2, +1)
numerics = {"max_time_steps": args.max_time_steps or rcp_time_step_cap(voxels)}
spacing = 1.0 / voxels

runs_by_seed, findings_by_seed, texts = [], [], []
for seed in args.seeds:
    out = sample_folder(args.out, args.seeds, seed)
    packing = random_close_packing(side, 3, solid_fraction=args.solid_fraction, seed=seed)
    os.makedirs(out, exist_ok=True)
    write_text(os.path.join(out, "packing.txt"), packing)
    inside = int(np.all((packing.centres >= 0) & (packing.centres <= side), axis=1).sum())
    settings = (f"{inside} spheres centred in a cube of side {side:g} (+{packing.n_grains - inside} periodic "
                f"images reaching in), solid fraction {args.solid_fraction:g}, seed {seed}; grid spacing "
                f"{spacing:.3g}; k0 = {', '.join(f'{k:g}' for k in k0s)} (= "
                f"{', '.join(f'{k / spacing:.3g}' for k in k0s)} grid spacings), R_f = {args.rigid_fraction:g}")
    print(f"\n=== {settings}")

    # Drainage with fixed grains, then movable grains for each k0
    runs = drain_fixed_and_movable(packing, schedule, voxels, out, k0s, args.rigid_fraction,
                                   numerics=numerics, reuse=args.reuse,
                                   vacated_space=args.vacated_space, units=(args.radius_m, args.gamma))
    add_shape_measures(runs)
    print_table(runs, f"3D random close pack, seed {seed}")
    findings = findings_of(runs[0], runs[1:])
    print_findings(findings)
    runs_by_seed.append(runs)
    findings_by_seed.append(findings)
    texts.append(case_text(settings, schedule, numerics["max_time_steps"], runs, findings))

    # Figures: C-Sw curves; the gas in the mid-plane z = side / 2 at the first step, mid-way and at percolation
    plot_curves(runs, os.path.join(out, "curves.png"), f"3D random close pack, R_f = 0.8, seed {seed}")
    plot_configurations(runs, os.path.join(out, "configurations.png"), section_axis=2)
    print(f"run files and figures in {out}/ (curves.png, configurations.png: mid-plane z = {side / 2:g})")

ensemble = None
if len(args.seeds) == 1:
    print("one sample: its gas path decides the wetter end and the trend with k0 by a step or two; "
          "--seeds 1 2 3 4 5 drains an ensemble (20 to 50 minutes a seed on one thread)")
else:
    ensemble = report_ensemble(runs_by_seed, findings_by_seed, args.seeds, args.out, "3D random close pack, R_f = 0.8")

# The section of the results page: each seed's settings, runs and findings, and the ensemble's
heading = section_heading("3D random close pack", [
    f"side {side:g} R", f"{voxels:g} voxels per radius", seeds_setting(args.seeds),
    f"k0 {', '.join(f'{k:g}' for k in k0s)} R", f"R_f {args.rigid_fraction:g}"], args.vacated_space)
write_case_section(results_folder(args), heading, samples_text(args.seeds, texts, ensemble))
