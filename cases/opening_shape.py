"""Does a finer curvature increment open a thin fracture?  The report's case at three increments, compared.

    python3 cases/opening_shape.py                        # runs the unfinished lines of cases/opening_shape.table,
                                                          # then compares them (about 15 min on 2 cores)
    python3 cases/opening_shape.py --results docs/results # also writes its section of docs/results/opening_shape.md

At r_min = 1 micrometre and sigma'_v = 10 kPa the gas pressure of the
first steps (C r_min = 0.25: 12.5 kPa) is already above the confining
stress, and the opening is a broad cavity.  The table runs the same case
with C raised by 0.25, 0.1 and 0.05 per step.  For each step of the
movable variant this script measures the opening (the envelope of the gas,
``lsmpqs.patterns``: the gas with the grains inside it filled in): its mean
width (area over height) and its height; the gas's own width (its area
over its skeleton's length: the width of the films and channels between
the grains); and the uplift of the sample (the mean rise of the grains
that started in its top fifth; ``yade_bridge.outcome``), and draws them
against Pc.  Each run stops where a grain leaves the flow domain
(the top of the domain is half the sample's height above it).
"""
import argparse
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from crossover import run_table  # noqa: E402
from _crossover import read_table  # noqa: E402
from lsmpqs import plot  # noqa: E402
from lsmpqs.pages import REPOSITORY, write_page  # noqa: E402
from lsmpqs.results import Results  # noqa: E402
from yade_bridge.outcome import OUTCOME, measures  # noqa: E402

TABLE = os.path.join(REPOSITORY, "cases", "opening_shape.table")
QUANTITIES = (("envelope_width", "opening's mean width, $r_{min}$"),
              ("envelope_height", "opening's height, $r_{min}$"),
              ("width", "gas area / skeleton length, $r_{min}$"),
              ("uplift", "uplift of the sample's top fifth, $r_{min}$"))   # the table's columns
ONSET = 5.0   # r_min: an opening higher than this has started (the gas's pores are about 2 r_min high)
HEADS = {"envelope_width": "opening width", "envelope_height": "opening height", "width": "width",
         "uplift": "uplift"}
COMPARED_AT = (1.25, 1.5, 1.75, 2.0, 2.5)   # C r_min where the runs are set side by side, when they got there


def series(out):
    """Per-step measures of the movable variant of the run in ``out`` (a list of ``measures`` dicts)."""
    result = Results.read(os.path.join(out, "movable.h5"))
    length_unit = float(result.attributes["length_unit_m"])
    return [measures(result, length_unit, length_unit, step) for step in range(len(result.curvature))]


def figure(runs, path):
    """The opening's width and height and the uplift against Pc, and width against height; the paths written."""
    fig, axes = plot.figure(4, width=3.0, height=3.0)
    against_pc = [(axes[0], "envelope_width"), (axes[1], "envelope_height"), (axes[3], "uplift")]
    labels = dict(QUANTITIES)
    for step, rows in runs.items():
        style = dict(marker="o", markersize=2.5, linewidth=1, label=f"$\\Delta C\\, r_{{min}}$ = {step:g}")
        for ax, name in against_pc:
            ax.plot([row["pc"] / 1e3 for row in rows], [row[name] for row in rows], **style)
        axes[2].plot([row["envelope_height"] for row in rows], [row["envelope_width"] for row in rows], **style)
    for ax, name in against_pc:
        ax.axvline(10.0, color="black", linewidth=0.8, linestyle="--")
        ax.set_xlabel("capillary pressure $P_c$ (kPa)")
        ax.set_ylabel(labels[name], fontsize=8)
    top = max(row["envelope_height"] for rows in runs.values() for row in rows)
    axes[2].plot([0, top], [0, top], color="grey", linewidth=0.8, linestyle=":", label="as wide as high")
    axes[2].set_xlabel(labels["envelope_height"])
    axes[2].set_ylabel(labels["envelope_width"], fontsize=8)
    axes[2].legend(fontsize=7)
    axes[0].legend(fontsize=7, title="$\\sigma'_v$ = 10 kPa dashed", title_fontsize=7, loc="upper left")
    fig.suptitle("movable grains, r$_{min}$ = 1 $\\mu$m, 300 grains: the opening against the curvature increment",
                 fontsize=9)
    return plot.save(fig, path)


def _onset(rows):
    """'Pc X kPa (C r_min Y)' of the first step whose opening is higher than ``ONSET``, or 'none'."""
    first = next((row for row in rows if row["envelope_height"] > ONSET), None)
    return "none" if first is None else f"Pc {first['pc'] / 1e3:.1f} kPa (C r_min {first['curvature']:g})"


def comparison_table(runs):
    """Markdown: each measure of each run at the curvatures ``COMPARED_AT`` and at its last step."""
    head = ["C r_min", "Pc kPa"] + [f"{HEADS[name]} dC {step:g}" for name, _ in QUANTITIES for step in runs]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def at(rows, curvature):
        near = [row for row in rows if abs(row["curvature"] - curvature) < 1e-9]
        return near[0] if near else None

    for curvature in COMPARED_AT:
        found = {step: at(rows, curvature) for step, rows in runs.items()}
        if not any(found.values()):
            continue
        pc = next(row["pc"] for row in found.values() if row)
        cells = [f"{curvature:g}", f"{pc / 1e3:.1f}"]
        cells += ["-" if found[step] is None else f"{found[step][name]:.1f}" for name, _ in QUANTITIES
                  for step in runs]
        lines.append("| " + " | ".join(cells) + " |")
    last = ["last step", ""] + [f"{rows[-1][name]:.1f} (C {rows[-1]['curvature']:g})" for name, _ in QUANTITIES
                                for step, rows in runs.items()]
    lines.append("| " + " | ".join(last) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--results", metavar="FOLDER", help="also write the section of FOLDER/opening_shape.md")
    parser.add_argument("-j", "--jobs", type=int, default=os.cpu_count(), help="runs at once (default: the cores)")
    args = parser.parse_args(argv)
    lines = read_table(TABLE)
    folders = {line["c_step"]: os.path.join(REPOSITORY, line["out"]) for line in lines}
    stops = {line["c_step"]: line["c_stop"] for line in lines}
    if not all(os.path.exists(os.path.join(out, OUTCOME)) for out in folders.values()):
        run_table(TABLE, os.path.join(REPOSITORY, "runs", "opening", "logs"), args.jobs)
    missing = [out for out in folders.values() if not os.path.exists(os.path.join(out, OUTCOME))]
    if missing:
        sys.exit(f"not finished: {', '.join(missing)} (see runs/opening/logs)")
    runs = {step: series(out) for step, out in folders.items()}
    table = comparison_table(runs)
    print(table)
    for step, rows in runs.items():
        print(f"dC {step:g}: the opening starts at {_onset(rows)}")
    out = os.path.dirname(next(iter(folders.values())))
    paths = figure(runs, os.path.join(out, "opening_shape.png"))
    print(f"figure: {paths[0]}")
    if args.results:
        shutil.copy(paths[0], os.path.join(args.results, "opening_shape.png"))
        onsets = "; ".join(f"dC {step:g}: {_onset(rows)}" for step, rows in runs.items())
        ends = "; ".join(f"dC {step:g}: {len(rows)} steps to C r_min {rows[-1]['curvature']:g} "
                         f"(Pc {rows[-1]['pc'] / 1e3:.1f} kPa, " +
                         ("the schedule's end)" if abs(rows[-1]["curvature"] - stops[step]) < 1e-9 else
                          "the next step lifted a grain out of the flow domain)") for step, rows in runs.items())
        text = (f"The opening starts (its height first above {ONSET:g} r_min) at {onsets}.  The movable variant's "
                f"last step: "
                f"{ends}.\n\n![opening shape](opening_shape.png)\n\n{table}\n\n"
                "Lengths in r_min; the opening is the gas with the grains inside it filled in (closed by a disk "
                "of radius 2 r_min), its width its area over its height; *width* alone is the gas's area over its "
                "skeleton's length.")
        page = write_page(args.results, "opening_shape", "The opening's shape against the curvature increment",
                          ABOUT, {"300 grains, r_min 1 micrometre, sigma'_v 10 kPa, 6 voxels per r_min": text})
        print(f"written: {page}")
    return 0


ABOUT = """The coupled case (`cases/fracture.py`) at r_min = 1 micrometre run with C raised by 0.25, 0.1 and 0.05
per step (`cases/opening_shape.table`), written by `python3 cases/opening_shape.py --results docs/results`: how
wide and how high the gas's opening is, how wide its films and channels between the grains are, and how far the
sample's top rises, against the gas pressure.  The discussion is in [the crossover page](../crossover.md)."""


if __name__ == "__main__":
    sys.exit(main())
