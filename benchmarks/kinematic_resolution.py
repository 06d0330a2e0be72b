"""What refining the grid does to the kinematic findings, and what it costs.

The 3D random-pack case (``cases/kinematic_rcp3d.py``) runs at 5 voxels per
radius, where C = 1/spacing = 5 lies inside its schedule: from there on the
grid holds no meniscus, and the final (irreducible) water saturation comes
from steps where gas crosses throats the grid does not resolve.  This
benchmark drains the case's smoke sample (a cube of side 5, solid fraction
0.6, fixed grains against k0 = 0.3 radii at R_f = 0.8, C = 3, 4, ..., 11)
for several seeds at several resolutions, and prints per resolution which
of the three common findings hold on how many seeds, the mean measures, and
the wall time against the coarsest resolution.  The cap per curvature step
scales with the time step (dt ~ dx^2) as in the case: 160 x
voxels_per_radius^2, 4000 at 5 voxels per radius.

    python3 benchmarks/kinematic_resolution.py [--voxels-per-radius 5 7 10] [--seeds 1 2 3 4] [--reuse]
    python3 benchmarks/kinematic_resolution.py --from-csv

Writes run files under ``--out`` (one folder per resolution and seed) and,
into ``--results`` (default docs/results), ``kinematic_resolution.csv`` (a
row per resolution and seed), ``.md`` (the table per resolution) and
``.png``.  The default resolutions and seeds drain for well over an hour on
one thread, most of it at 10 voxels per radius.  With ``--reuse`` finished
run files are read back, so the resolutions or seeds can be run in separate
processes and the table made afterwards; with ``--from-csv`` nothing is
drained: the table and the figure are made again from the CSV in
``--results``.
"""
import argparse
import csv
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))            # this checkout's lsmpqs
sys.path.insert(0, os.path.join(HERE, "..", "cases"))
from _findings import common_findings  # noqa: E402
from _runs import drain_fixed_and_movable  # noqa: E402
from _setup import rcp_time_step_cap  # noqa: E402
from lsmpqs import curvature_schedule, plot  # noqa: E402
from lsmpqs.generators import random_close_packing  # noqa: E402
from lsmpqs.pages import RESULTS, Column, markdown_table, printed_header, printed_row, write_page  # noqa: E402

SIDE, SOLID_FRACTION, K0, RIGID_FRACTION = 5.0, 0.6, 0.3, 0.8
SCHEDULE = curvature_schedule(3.0, 11.0, 1.0, +1)
FINDINGS = ("earlier entry", "more gradual", "wetter end")
NAME = "kinematic_resolution"
HEADING = "Per resolution"


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--voxels-per-radius", type=float, nargs="+", default=[5.0, 7.0, 10.0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--out", default="runs/kinematic_resolution", help="folder for the run files")
    parser.add_argument("--reuse", action="store_true", help="read back run files that hold the whole schedule")
    parser.add_argument("--results", default=RESULTS, help="folder for the csv, the table and the png")
    parser.add_argument("--from-csv", action="store_true",
                        help="drain nothing: make the table and the figure again from the csv in --results")
    args = parser.parse_args()
    if min(args.voxels_per_radius) < SCHEDULE[0]:
        parser.error(f"--voxels-per-radius must be at least {SCHEDULE[0]:g}: on a coarser grid every curvature of "
                     "the schedule lies above 1/spacing, where no meniscus rests")
    return args


def saturation_at(run, curvature):
    """Sw at the last step with C <= ``curvature``."""
    return float(run.saturation[np.flatnonzero(run.curvature <= curvature + 1e-9)[-1]])


def mean_of(group, name, digits):
    """The mean of ``name`` over ``group``'s rows, formatted; nan where a run never drained or percolated."""
    return f"{np.nanmean([np.nan if r[name] is None else r[name] for r in group]):.{digits}f}"


def drained_rows(args):
    """Drain fixed and movable grains for every resolution and seed; one row of measures per pair."""
    rows = []
    for voxels in sorted(args.voxels_per_radius):
        numerics = {"max_time_steps": rcp_time_step_cap(voxels)}
        resolved = voxels  # 1/spacing in unit radii: the largest curvature the grid holds
        for seed in args.seeds:
            out = os.path.join(args.out, f"vpr_{voxels:g}", f"seed_{seed}")
            print(f"\n=== {voxels:g} voxels per radius, seed {seed}: {out}", flush=True)
            packing = random_close_packing(SIDE, 3, solid_fraction=SOLID_FRACTION, seed=seed)
            fixed, movable = drain_fixed_and_movable(packing, SCHEDULE, voxels, out, [K0], RIGID_FRACTION,
                                                 numerics=numerics, reuse=args.reuse)
            held = [f.holds for f in common_findings(fixed, movable)]
            rows.append(dict(
                voxels_per_radius=voxels, seed=seed,
                entry_fixed=fixed.entry, entry_movable=movable.entry,
                percolation_fixed=fixed.percolation, percolation_movable=movable.percolation,
                largest_drop_fixed=fixed.largest_drop, largest_drop_movable=movable.largest_drop,
                sw_resolved_fixed=saturation_at(fixed, resolved), sw_resolved_movable=saturation_at(movable, resolved),
                final_sw_fixed=fixed.final_saturation, final_sw_movable=movable.final_saturation,
                unconverged=int((~fixed.converged).sum() + (~movable.converged).sum()),
                wall_seconds=fixed.wall_seconds + movable.wall_seconds,
                **{name.replace(" ", "_"): holds for name, holds in zip(FINDINGS, held)}))
    return rows


def write_csv(rows, path):
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def read_csv(path):
    """The rows ``write_csv`` wrote, with their types: None for an empty cell, bools, ints and floats."""
    def value(text):
        if text in ("", "True", "False"):
            return {"": None, "True": True, "False": False}[text]
        try:
            return int(text)
        except ValueError:
            return float(text)

    with open(path, newline="") as handle:
        return [{key: value(text) for key, text in row.items()} for row in csv.DictReader(handle)]


def per_resolution(rows):
    """One row per resolution: mean measures over the seeds (fixed/movable), findings held, cost."""
    resolutions = sorted({r["voxels_per_radius"] for r in rows})
    baseline = np.mean([r["wall_seconds"] for r in rows if r["voxels_per_radius"] == resolutions[0]])
    out = []
    for voxels in resolutions:
        group = [r for r in rows if r["voxels_per_radius"] == voxels]
        means = {m: f"{mean_of(group, m + '_fixed', digits)}/{mean_of(group, m + '_movable', digits)}"
                 for m, digits in (("entry", 2), ("percolation", 2), ("largest_drop", 3), ("sw_resolved", 3),
                                   ("final_sw", 3))}
        wall = np.mean([r["wall_seconds"] for r in group])
        held = {n: f"{sum(r[n.replace(' ', '_')] for r in group)} of {len(group)}" for n in FINDINGS}
        out.append({"vpr": voxels, **means, **held, "unconverged": sum(r["unconverged"] for r in group),
                    "wall": wall, "cost": wall / baseline})
    return out


COLUMNS = ([Column("vpr", 4, lambda r: f"{r['vpr']:g}")]
           + [Column(title, width, lambda r, m=m: r[m]) for title, width, m in (
               ("entry", 11, "entry"), ("percolation", 11, "percolation"), ("largest drop", 13, "largest_drop"),
               ("Sw at C=1/dx", 13, "sw_resolved"), ("final Sw", 13, "final_sw"))]
           + [Column("unconv", 6, lambda r: f"{r['unconverged']}"), Column("wall s", 7, lambda r: f"{r['wall']:.0f}"),
              Column("x cost", 6, lambda r: f"{r['cost']:.1f}")]
           + [Column(n, len(n), lambda r, n=n: r[n]) for n in FINDINGS])


def draw(rows, path):
    """The wetter-end margin per seed against resolution, and the cost, saved to ``path``."""
    resolutions = sorted({r["voxels_per_radius"] for r in rows})
    baseline = np.mean([r["wall_seconds"] for r in rows if r["voxels_per_radius"] == resolutions[0]])
    fig, (margin, cost) = plot.figure(2, width=5.0, height=4.0)
    for seed in dict.fromkeys(r["seed"] for r in rows):
        group = [r for r in rows if r["seed"] == seed]
        x = [r["voxels_per_radius"] for r in group]
        margin.plot(x, [r["final_sw_movable"] - r["final_sw_fixed"] for r in group], "o-",
                    label=f"seed {seed}, C = 11")
        margin.plot(x, [r["sw_resolved_movable"] - r["sw_resolved_fixed"] for r in group], "x:", color="grey")
        cost.plot(x, [r["wall_seconds"] / 60 for r in group], "o-", label=f"seed {seed}")
    margin.plot([], [], "x:", color="grey", label="at C = 1/spacing")
    margin.axhline(0.0, color="k", lw=0.8)
    margin.set(xlabel="voxels per radius", ylabel="Sw movable - Sw fixed",
               title="wetter end: above 0 where movable grains hold more water")
    margin.legend(fontsize=8)
    grid = np.array(resolutions)
    cost.plot(grid, baseline / 60 * (grid / grid[0]) ** 4, "k--", lw=0.8, label="~ voxels^4 (band nodes x time steps)")
    cost.set(xlabel="voxels per radius", ylabel="wall minutes (fixed + movable, one thread)", xscale="log",
             yscale="log", title="cost")
    cost.legend(fontsize=8)
    for axes in (margin, cost):
        axes.set_xticks(resolutions, [f"{v:g}" for v in resolutions])
        axes.minorticks_off()
    plot.save(fig, path)


def main():
    args = parse_args()
    os.makedirs(args.results, exist_ok=True)
    csv_path = os.path.join(args.results, f"{NAME}.csv")
    if args.from_csv:
        rows = read_csv(csv_path)
    else:
        rows = drained_rows(args)
        write_csv(rows, csv_path)
    seeds = " ".join(str(s) for s in dict.fromkeys(r["seed"] for r in rows))
    title = (f"smoke rcp sample (side {SIDE:g}), fixed against k0 = {K0:g}, seeds {seeds}; "
             "means over the seeds (fixed / movable)")
    table = per_resolution(rows)
    print(f"\n{title}\n{printed_header(COLUMNS)}", flush=True)
    for row in table:
        print(printed_row(COLUMNS, row), flush=True)
    png_path = os.path.join(args.results, f"{NAME}.png")
    draw(rows, png_path)
    source = f"Made with `--from-csv` from [{NAME}.csv]({NAME}.csv) of an earlier run.\n\n" if args.from_csv else ""
    about = (f"Written by `benchmarks/{NAME}.py`; its docstring says what is drained.  Every run: "
             f"[{NAME}.csv]({NAME}.csv).\n\n![wetter end against resolution, and cost]({NAME}.png)\n")
    page = write_page(args.results, NAME, "The kinematic findings against resolution", about,
                      {HEADING: f"{source}{title}\n\n{markdown_table(COLUMNS, table)}"})
    print(f"\n{csv_path}\n{png_path}\n{page}")


if __name__ == "__main__":
    main()
