"""What a case run leaves beside its run files for readers: ``pc_sw.csv`` and ParaView collections.

The solver works in a length unit of the caller's choosing (grain radii,
or r_min); a reader wants 1/m and Pa.  At zero contact angle the imposed
curvature C (the sum of the principal curvatures: 1/r in 2D, 2/r for a
sphere) gives Pc = gamma C (Young-Laplace), which is also the time value of
the ParaView collections, so that the slider runs in pascals.
"""
import argparse
import csv
import math
import os

import numpy as np


PC_SW_COLUMNS = ("variant", "C (1/m)", "Pc (Pa)", "Sw", "percolated", "converged")
UNIT_RADIUS_M = 1e-6   # default physical size of a case's unit length: the report's r_min (section 4)
GAMMA = 0.05           # default interfacial tension, N/m: the report's (section 4)


def add_units_arguments(parser):
    """``--radius-m`` and ``--gamma`` for a case in grain-radius units: the scale of pc_sw.csv and ParaView's Pc."""
    parser.add_argument("--radius-m", type=_positive, default=UNIT_RADIUS_M,
                        help=f"the unit length (a grain radius) in metres (default {UNIT_RADIUS_M:g}, the "
                             "report's r_min), for pc_sw.csv and the ParaView files' Pc")
    parser.add_argument("--gamma", type=_positive, default=GAMMA,
                        help=f"interfacial tension in N/m (default {GAMMA:g}, the report's)")


def _positive(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite positive number, got '{text}'")
    return value


def pc_sw_rows(variant, steps, length_unit_m, gamma):
    """Rows of ``PC_SW_COLUMNS`` from a run file's ``steps()`` (curvatures in 1/length unit)."""
    curvature = np.asarray(steps["curvature"], dtype=float) / length_unit_m
    return [(variant, f"{c:.6g}", f"{gamma * c:.6g}", f"{sw:.6f}", int(perc), int(conv))
            for c, sw, perc, conv in zip(curvature, steps["water_saturation"], steps["percolated"],
                                         steps["converged"])]


def write_pc_sw(path, runs, length_unit_m, gamma):
    """Write the CSV ``path``: one row per completed step of every run, variant by variant.

    Parameters
    ----------
    path : str
        The file to write (replaced if it exists).
    runs : dict
        Variant name -> ``Results``, in the order the rows are written.
    length_unit_m : float
        The solver's length unit in metres (its curvatures are in 1/length unit).
    gamma : float
        Interfacial tension (N/m).

    Returns
    -------
    str
        ``path``.
    """
    _check_units(length_unit_m, gamma)
    rows = []
    for variant, results in runs.items():
        rows += pc_sw_rows(variant, results.steps, length_unit_m, gamma)
    with open(path, "w", newline="") as table:
        writer = csv.writer(table)
        writer.writerow(PC_SW_COLUMNS)
        writer.writerows(rows)
    return path


def write_case_outputs(runs, out, length_unit_m, gamma, log=print):
    """``out/pc_sw.csv`` and, when VTK is installed, ``out/paraview/<variant>/`` for every run.

    ``runs`` maps variant names to their ``Results``.  The ParaView time value
    is Pc in Pa; lengths in the files stay in the solver's unit
    (``length_unit_m`` metres).  Returns the paths written.
    """
    _check_units(length_unit_m, gamma)
    written = [write_pc_sw(os.path.join(out, "pc_sw.csv"), runs, length_unit_m, gamma)]
    try:
        from .paraview import export
    except ImportError as error:
        log(f"ParaView files not written: they need VTK (python3-vtk9, or pip install vtk): {error}")
        return written
    for variant, results in runs.items():
        exported = export(results.path, os.path.join(out, "paraview", variant), time_scale=gamma / length_unit_m)
        written += [exported["gas"], exported["grains"]]
    return written


def _check_units(length_unit_m, gamma):
    if not all(math.isfinite(v) and v > 0 for v in (length_unit_m, gamma)):
        raise ValueError(f"the length unit (m) and gamma (N/m) must be finite and positive, "
                         f"got {length_unit_m} and {gamma}")
