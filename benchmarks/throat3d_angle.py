"""The three-sphere throat's entry at a contact angle, against MS-P at that angle, for three gaps.

Each throat (``lsmpqs.throats.three_sphere_throat``: a plane triangular
lattice of equal spheres of radius 1, gap g between neighbours) is drained
on a staircase of multiples of its MS-P entry curvature at theta
(``msp_critical_curvature``) until the gas percolates; the entry lies
between the last dry step and the first percolating one.  The grids keep
at least 2.5 nodes across the gap and the mirror planes near the sphere
centres.  ``tests/test_throat_3d.py`` takes "near MS-P" as 10 % below to 3 %
above it at zero angle; this asks where that holds at 30 and 60 degrees.

MS-P balances the throat plane's arc menisci, which bridge the gaps between
neighbouring spheres; where the gap is too wide for an arc meeting both
spheres at theta there is no MS-P root, and before that limit the prism
picture is poorest.  The page's first table says where the root exists.

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python3 benchmarks/throat3d_angle.py

About 15 minutes on one core.  Writes docs/results/throat3d_angle.md and
throat3d_angle.png.
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))            # this checkout's lsmpqs

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from lsmpqs import PQSSolver  # noqa: E402
from lsmpqs.pages import RESULTS, Column, markdown_table, printed_header, printed_row, write_page  # noqa: E402
from lsmpqs.throats import msp_critical_curvature, three_sphere_throat  # noqa: E402

NAME = "throat3d_angle"
ANGLES = (0.0, 30.0, 60.0)
GRIDS = {0.1: 25.0, 0.15: 20.0, 0.2: 150 / 11, 0.3: 10.0}  # gap -> voxels per radius (0.2: tests/test_throat_3d.py's)
ROOT_GAPS = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4)
ROOT_ANGLES = (0.0, 30.0, 45.0, 60.0)
MULTIPLES = (0.6, 0.7, 0.76) + tuple(np.round(np.arange(0.80, 1.081, 0.02), 2))  # of MS-P
BAND = (0.90, 1.03)                                # tests/test_throat_3d.py


def msp_or_none(gap, theta):
    """MS-P entry curvature, or None where no arc meniscus bridges the gap at theta."""
    try:
        return msp_critical_curvature(1.0, gap, theta)
    except ValueError:
        return None


def entry_bracket(gap, voxels, theta):
    """(MS-P, last dry multiple, first percolating multiple, seconds) on the staircase MULTIPLES.

    Without an MS-P root there is no staircase: (None, None, None, 0).
    """
    msp = msp_or_none(gap, theta)
    if msp is None:
        return None, None, None, 0.0
    started = time.process_time()
    solver = PQSSolver(three_sphere_throat(1.0, gap, voxels), voxels, contact_angle=theta)
    dry = None
    for multiple in MULTIPLES:
        record = solver.equilibrate(multiple * msp)
        if not record.converged:
            raise RuntimeError(f"gap {gap}, theta {theta}: the step at {multiple} x MS-P did not come to rest")
        if record.percolated:
            return msp, dry, multiple, time.process_time() - started
        dry = multiple
    return msp, dry, None, time.process_time() - started


def in_band(row):
    if row["msp"] is None:
        return None
    low, high = row["dry"], row["wet"]
    return low is not None and high is not None and low >= BAND[0] - 1e-9 and high <= BAND[1] + 1e-9


def _bracket(row, in_curvature):
    """The entry bracket (last dry, first percolating] as multiples of MS-P, or as C R."""
    if row["msp"] is None:
        return "-"
    scale = row["msp"] if in_curvature else 1.0
    low, high = (None if m is None else f"{m * scale:.2f}" for m in (row["dry"], row["wet"]))
    return f"({low or '-'}, {high or '-'}]"


COLUMNS = [
    Column("gap", 5, lambda r: f"{r['gap']:g}"),
    Column("vpr", 5, lambda r: f"{r['vpr']:.1f}"),
    Column("nodes across gap", 16, lambda r: f"{r['gap'] * r['vpr']:.1f}"),
    Column("theta", 6, lambda r: f"{r['theta']:g}"),
    Column("MS-P C R", 9, lambda r: "no root" if r["msp"] is None else f"{r['msp']:.3f}"),
    Column("entry / MS-P", 13, lambda r: _bracket(r, False)),
    Column("entry C R", 14, lambda r: _bracket(r, True)),
    Column("in band", 8, lambda r: {None: "-", True: "yes", False: "no"}[in_band(r)]),
    Column("CPU s", 6, lambda r: f"{r['seconds']:.0f}"),
]


def root_table():
    """Markdown: MS-P's entry curvature per gap and angle, '-' where it has no root."""
    lines = ["| gap | " + " | ".join(f"theta {t:g}" for t in ROOT_ANGLES) + " |",
             "|" + "---|" * (len(ROOT_ANGLES) + 1)]
    for gap in ROOT_GAPS:
        values = [msp_or_none(gap, theta) for theta in ROOT_ANGLES]
        lines.append(f"| {gap:g} | " + " | ".join("-" if v is None else f"{v:.3f}" for v in values) + " |")
    return "\n".join(lines)


def plot(rows, path):
    """Entry bracket over MS-P against theta (left) and the entry curvature with MS-P's (right), per gap."""
    figure, (ratio, curvature) = plt.subplots(1, 2, figsize=(11, 4.6))
    ratio.axhspan(*BAND, color="0.9", label=f"the tests' band, {BAND[0]:.2f}-{BAND[1]:.2f} x MS-P")
    for k, gap in enumerate(GRIDS):
        mine = [r for r in rows if r["gap"] == gap and r["msp"] is not None]
        colour = f"C{k}"
        shift = 1.5 * (k - 0.5 * (len(GRIDS) - 1))
        for r in mine:
            low, high = r["dry"] or MULTIPLES[0], r["wet"] or MULTIPLES[-1]
            ratio.plot([r["theta"] + shift] * 2, [low, high], color=colour, lw=4, solid_capstyle="butt",
                       label=f"gap {gap:g} R ({GRIDS[gap]:.1f} voxels per radius)" if r is mine[0] else None)
            curvature.plot([r["theta"] + shift] * 2, [low * r["msp"], high * r["msp"]], color=colour, lw=4,
                           solid_capstyle="butt")
        angles = np.linspace(0.0, 60.0, 31)
        curvature.plot(angles, [msp_or_none(gap, t) for t in angles], color=colour, lw=1)
    ratio.set(xlabel="contact angle theta (degrees, through water)", ylabel="entry curvature / MS-P at theta",
              title="Where the level set enters, against MS-P", xticks=ANGLES)
    curvature.set(xlabel="contact angle theta (degrees, through water)", ylabel="entry curvature C R",
                  title="Entry curvature (bars: level set; lines: MS-P)", xticks=ANGLES)
    handles, labels = ratio.get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=3, fontsize=9, frameon=False)
    figure.tight_layout(rect=(0, 0.11, 1, 1))
    figure.savefig(path, dpi=120)
    plt.close(figure)


def main():
    rows = []
    print(printed_header(COLUMNS), flush=True)
    for gap, voxels in GRIDS.items():
        for theta in ANGLES:
            msp, dry, wet, seconds = entry_bracket(gap, voxels, theta)
            rows.append({"gap": gap, "vpr": voxels, "theta": theta, "msp": msp, "dry": dry, "wet": wet,
                         "seconds": seconds})
            print(printed_row(COLUMNS, rows[-1]), flush=True)
    plot(rows, os.path.join(RESULTS, f"{NAME}.png"))
    about = ("Written by `benchmarks/throat3d_angle.py`; its docstring says what is drained and how the "
             f"grids were chosen.\n\n![entry against MS-P]({NAME}.png)")
    sections = {"MS-P entry curvature": "C R for spheres of radius 1; '-': no arc meniscus meeting both spheres "
                                        "at theta bridges the gap.\n\n" + root_table(),
                "Level-set entry against MS-P": f"Staircase in multiples of MS-P at theta: "
                                                f"{', '.join(f'{m:g}' for m in MULTIPLES)}.\n\n"
                                                + markdown_table(COLUMNS, rows)}
    print(write_page(RESULTS, NAME, "Three-sphere throat at a contact angle", about, sections))


if __name__ == "__main__":
    main()
