"""Accuracy against cost: what each solver setting buys.

One knob at a time around a default, on three problems with known or
reference answers, measuring for each setting the error, the wall time, the
time steps and the peak memory:

* 2D throat between two unit disks, half-gap h = 0.2 (``lsmpqs.throats.throat_2d``):
  entry curvature against 1/h = 5, and the fluid forces on the two disks at
  C = 0.9/h against the finest run (and against the closed form of
  docs/physics.md for a circular meniscus tangent to both disks).
* 3D throat of three unit spheres, gap 0.2 (``lsmpqs.throats.three_sphere_throat``):
  entry curvature against Mayer-Stowe-Princen, computed here with
  ``lsmpqs.throats.msp_critical_curvature`` (C R = 6.406).  docs/physics.md: the
  converged level set sits below MS-P (public LSMPQS: 0.94-0.98 x MS-P at
  12-16 voxels per radius), so read the signed error, not its size alone.
* 3D random pack: the grains of ``random_packing(100, 3, seed=1)`` (unit
  spheres, box side L = 8.97) that reach into the column 0 <= x <= 9,
  0 <= y, z <= 4 (30 spheres, 22 of them centred inside; gas enters at
  x = 0), drained through C = 2, 2.5, ..., 4: the
  C-Sw curve (mean |dSw| at the common curvatures) and the per-grain forces
  (relative RMS of ``grain_forces(...).total`` over all grains and
  curvatures, Pc = C, gamma = 1) against the finest setting, 6 voxels per
  radius.  The whole 100-sphere pack takes minutes per curvature step
  above 4 voxels per radius; this column keeps the benchmark under 15
  minutes.  Its box lengths are whole numbers, so at every resolution the
  grid's last nodes lie on the box faces (the mirror planes).  For the same
  reason the 2D throat (box height 2.4) is run at multiples of 2.5 voxels
  per radius: elsewhere the top mirror plane misses the upper disk's centre
  and its force is that of a different grain.

How each number is measured
---------------------------
Entry curvature: the throat is drained on a schedule (one step at 0.7 x the
expected entry to bring the flat inlet interface up to the throat, then
0.9 (2D) / 0.84 (3D) x expected in steps of dC) until the gas percolates;
the bracket (last dry C, first percolating C] is then refined by bisection,
each trial restarted from the rest state at the bracket's dry end, to
0.25 % (2D) / 0.5 % (3D) of the expected value.  "entry err" is the
refined value's signed error: the solver's own accuracy at that setting.
"read err" is the error of the first percolating C, what the tests read
off; "mid err" that of the middle of the schedule's bracket, a user's best
estimate from that schedule, within half a curvature step of the solver's
own value: the curvature-step knob is plotted with it (the first
percolating C can land on the analytic value by the schedule's alignment
alone).
Wall time: solver construction plus every equilibrate of the schedule up to
percolation (the bisection is measurement, not counted), in this process,
on a shared machine: compare rows with each other, not with other runs
(the load average is printed).  Time steps: summed over the same steps.
Peak memory: ``tracemalloc`` peak (numpy arrays and Python objects; numba's
internal temporaries are not seen) over a second, untimed pass that builds
the solver again and replays every curvature step from the timed run's
saved state for one check interval.  Allocation sizes do not depend on how
long a step runs, and tracemalloc slows the Python-level loop, so it is kept
out of the timed pass.  The peak differs slightly from run to run of the
same code by a little, unlike the errors and step counts.
Every run caps a curvature step at ``STEP_CAP`` x voxels_per_radius^2 time
steps (the solver's default cap), so that a step that never meets the
steady-state test is counted instead of running on; "unconv" counts the
steps that hit the cap.

Scaling: a 2D pack of 40 disks (a jammed packing shrunk by 15 %) drained
through C = 3, 3.5, 4 at 4-12 voxels per radius; least-squares exponents of
the wall time per curvature step, the time steps per curvature step and the
wall time per time step against the number of grid nodes N, and of the wall
time per time step against N and the number of band nodes jointly (the
interface area in node units times the band width; fitted on the first 300
time steps at C = 3 with the narrow band on and off, since with it on the
band grows as N^(1/2) and the two cannot be told apart).  The same
exponents are printed for the 3D throat's resolution sweep.

    NUMBA_NUM_THREADS=1 nice -n 5 /usr/bin/python3 benchmarks/accuracy_cost.py [--quick] [--out DIR] [--only CASE ...]

On a machine other jobs share, one numba thread (docs/solver.md) gives the
same numbers, and wall times that do not wait for a busy core.

Writes DIR/accuracy_cost.md (the tables), DIR/accuracy_cost.csv (every row)
and DIR/accuracy_cost.png (the figure); DIR defaults to docs/results.  A run
with ``--only`` replaces the page's sections of the parts it ran and keeps
the others; the CSV and the figure hold the parts it ran.  Several minutes
on 2 shared cores (``--quick``: a minute or two).  The parts live in
``benchmarks/_accuracy``.
"""
import argparse
import os
import sys
import time
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))            # this checkout's lsmpqs

from _accuracy.figure import plot  # noqa: E402
from _accuracy.scaling import scaling, throat3d_scaling  # noqa: E402
from _accuracy.sweeps import pack3d_rows, throat2d_angle_rows, throat2d_rows, throat3d_rows, warm_up  # noqa: E402
from _accuracy.tables import CASE_TITLES, SCALING_HEADING, log, markdown_sections, print_tables, write_csv  # noqa: E402
from lsmpqs.pages import RESULTS, write_page  # noqa: E402

CASES = ("throat2d", "throat2d_angle", "throat3d", "pack3d", "scaling")
ABOUT = """Written by `benchmarks/accuracy_cost.py`; its docstring says how each column is measured.
Every row: [accuracy_cost.csv](accuracy_cost.csv).  Wall times are of one process on a shared
machine: compare rows of one run with each other.

![accuracy against cost](accuracy_cost.png)
"""


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer and coarser settings, a minute or two")
    parser.add_argument("--out", default=RESULTS, help="folder for the tables, the CSV and the PNG")
    parser.add_argument("--only", nargs="+", choices=CASES, help="run only these parts")
    return parser.parse_args()


def main():
    args = parse_args()
    os.makedirs(args.out, exist_ok=True)
    warnings.simplefilter("ignore")       # unresolved throats and capped steps are counted in the table
    started = time.perf_counter()
    log(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
        f"({'quick' if args.quick else 'full'} mode)")
    warm_up()
    log(f"warm-up {time.perf_counter() - started:.1f} s")
    wanted = args.only or CASES
    rows, throat_exponents, scaled = [], {}, None
    if "throat2d" in wanted:
        rows += throat2d_rows(args.quick)
    if "throat2d_angle" in wanted:
        rows += throat2d_angle_rows(args.quick)
    if "throat3d" in wanted:
        three = throat3d_rows(args.quick)
        rows += three
        throat_exponents = throat3d_scaling(three)
    if "pack3d" in wanted:
        rows += pack3d_rows(args.quick)
    if "scaling" in wanted:
        scaled = scaling(args.quick)
    print_tables(rows, {**throat_exponents, **(scaled.exponents if scaled else {})})
    csv_path = os.path.join(args.out, "accuracy_cost.csv")
    png_path = os.path.join(args.out, "accuracy_cost.png")
    write_csv(rows, csv_path)
    plot(rows, png_path)
    page = write_page(args.out, "accuracy_cost", "Accuracy against cost", ABOUT,
                      markdown_sections(rows, throat_exponents, scaled),
                      order=[heading for heading, _ in CASE_TITLES.values()] + [SCALING_HEADING])
    log(f"\nwrote {page}, {csv_path} and {png_path}")
    log(f"total {time.perf_counter() - started:.0f} s; load average at end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
