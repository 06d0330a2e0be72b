"""The speed benchmark's recorded baseline: what one fixed version of the solver took, workload by workload.

``speed.py --record-baseline`` writes ``benchmarks/speed_baseline/<workload>.csv``
(one row per curvature step, or per throat), its first line saying how it
was made.  Every later run of that workload is compared with it: the ratio
of the wall times and the largest difference in water saturation per step.
A speed change is so judged against a reference that stays put until it is
recorded again on purpose, not against whatever ran last.
"""
import csv
import os

FOLDER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "speed_baseline")


def path(workload):
    """The baseline file of ``workload`` (a name such as '3D', '2D-quick' or 'throats')."""
    return os.path.join(FOLDER, f"{workload}.csv")


def write(workload, rows, fields, how):
    """Record ``rows`` (dicts) of ``workload`` with the columns ``fields``; ``how`` says how they were made.

    Returns the file's path from the repository's root.
    """
    os.makedirs(FOLDER, exist_ok=True)
    with open(path(workload), "w", newline="") as handle:
        handle.write(f"# {how}\n")
        writer = csv.DictWriter(handle, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    return os.path.relpath(path(workload), os.path.dirname(os.path.dirname(FOLDER)))


def read(workload):
    """(how it was made, rows as dicts of str) of the recorded baseline, or (None, []) if there is none."""
    if not os.path.exists(path(workload)):
        return None, []
    with open(path(workload), newline="") as handle:
        how = handle.readline()[2:].strip()
        return how, list(csv.DictReader(handle))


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
