"""The speed benchmark's recorded baseline: what one fixed version of the solver took, workload by workload.

``speed.py --record-baseline`` writes ``benchmarks/speed_baseline/<workload>.csv``
(one row per curvature step, or per throat), its first line saying how it
was made.  Every later run of that workload is compared with it: the ratio
of the wall times and the largest difference in water saturation per step.
A speed change is so judged against a reference that stays put until it is
recorded again on purpose, not against whatever ran last.

The machines this runs on differ several times in speed, and a baseline is
often read on another machine than the one that recorded it.  So each
baseline also keeps the seconds of a fixed numpy/scipy workload timed where
it was recorded (``machine_seconds``); a later run times it again, and the
ratio of the two says how much of a speed-up is the machine's.
"""
import csv
import math
import os
import time

import numpy as np
from scipy import ndimage

FOLDER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "speed_baseline")
MACHINE = "# machine seconds: "


def path(workload):
    """The baseline file of ``workload`` (a name such as '3D', '2D-quick' or 'throats')."""
    return os.path.join(FOLDER, f"{workload}.csv")


def machine_seconds(repeats=5):
    """Seconds of a fixed workload that does not use lsmpqs: the fastest of ``repeats``.

    Labelling, sorting and filtering a seeded 96^3 field, on one thread:
    memory traffic and branchy loops as in the solver's kernels, but in
    numpy and scipy, which stay the same while the solver changes.
    """
    field = np.random.default_rng(0).random((96, 96, 96))
    best = math.inf
    for _ in range(repeats):
        started = time.perf_counter()
        ndimage.label(field < 0.6)
        np.sort(field, axis=None)
        ndimage.uniform_filter(field, 5)
        best = min(best, time.perf_counter() - started)
    return best


def write(workload, rows, fields, how, machine):
    """Record ``rows`` (dicts) of ``workload`` with the columns ``fields``.

    ``how`` says how they were made, ``machine`` is ``machine_seconds()`` on
    the machine that made them.  Returns the file's path from the repository's root.
    """
    os.makedirs(FOLDER, exist_ok=True)
    with open(path(workload), "w", newline="") as handle:
        handle.write(f"# {how}\n{MACHINE}{machine:.4f}\n")
        writer = csv.DictWriter(handle, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    return os.path.relpath(path(workload), os.path.dirname(os.path.dirname(FOLDER)))


def read(workload):
    """(how it was made, its machine seconds or NaN, rows as dicts of str), or (None, NaN, []) if there is none."""
    if not os.path.exists(path(workload)):
        return None, math.nan, []
    with open(path(workload), newline="") as handle:
        how = handle.readline()[2:].strip()
        start = handle.tell()
        line = handle.readline()
        machine = float(line[len(MACHINE):]) if line.startswith(MACHINE) else math.nan
        if math.isnan(machine):
            handle.seek(start)
        return how, machine, list(csv.DictReader(handle))


def machine_note(recorded, now):
    """How this machine compares with the baseline's, for the notes under a comparison."""
    if math.isnan(recorded):
        return "the baseline has no machine seconds: its speed-ups mix the machine's with the solver's"
    factor = recorded / now
    return (f"machine seconds {now:.3f} here, {recorded:.3f} where the baseline was recorded: this machine "
            f"is {factor:.2f} times as fast, so a speed-up of S here is about S / {factor:.2f} on a like machine")


def compare_steps(rows, baseline):
    """Each row (C, Sw, wall) against the baseline row of the same C: adds 'base', 'ratio' and 'dSw'.

    Returns the summary: steps compared, baseline and current wall seconds
    over them, the largest |dSw|, and whether every compared step converged
    in both.  Rows at a curvature the baseline does not have get NaN.
    """
    by_curvature = {round(float(b["C"]), 9): b for b in baseline}
    compared = []
    for row in rows:
        base = by_curvature.get(round(row["C"], 9))
        row["base"] = float(base["wall"]) if base else float("nan")
        row["ratio"] = row["base"] / row["wall"] if base else float("nan")
        row["dSw"] = abs(row["Sw"] - float(base["Sw"])) if base else float("nan")
        if base:
            compared.append((row, base))
    return {"steps": len(compared),
            "base_wall": sum(float(b["wall"]) for _, b in compared), "wall": sum(r["wall"] for r, _ in compared),
            "max_dSw": max((r["dSw"] for r, _ in compared), default=float("nan")),
            "converged": all(r["converged"] and b["converged"] == "True" for r, b in compared)}
