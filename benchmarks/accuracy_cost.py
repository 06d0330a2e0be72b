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
long a step runs, and tracemalloc slows the Python-level loop 1.4-2.2x, so
it is kept out of the timed pass.
Every run caps a curvature step at ``STEP_CAP`` x voxels_per_radius^2 time
steps (the default 200 000 lets a step that never meets the steady-state
test run for an hour); "unconv" counts the steps that hit the cap.

Scaling: a 2D pack of 40 disks (a jammed packing shrunk by 15 %) drained
through C = 3, 3.5, 4 at 4-12 voxels per radius; least-squares exponents of
the wall time per curvature step, the time steps per curvature step and the
wall time per time step against the number of grid nodes N, and of the wall
time per time step against N and the number of band nodes jointly (the
interface area in node units times the band width; fitted on the first 300
time steps at C = 3 with the narrow band on and off, since with it on the
band grows as N^(1/2) and the two cannot be told apart).  The same
exponents are printed for the 3D throat's resolution sweep.

    nice -n 5 /usr/bin/python3 benchmarks/accuracy_cost.py [--quick] [--out DIR] [--only CASE ...]

Writes DIR/accuracy_cost.csv and DIR/accuracy_cost.png (default
benchmarks/results).  About 9 minutes on 2 shared cores at load 5
(``--quick``: about 1.5).
"""
import argparse
import csv
from dataclasses import dataclass, replace
import math
import os
import sys
import time
import tracemalloc
import warnings

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))            # this checkout's lsmpqs

from lsmpqs import Packing, PQSSolver, SolverSettings, curvature_schedule  # noqa: E402
from lsmpqs.forces import grain_forces  # noqa: E402
from lsmpqs.generators import random_packing  # noqa: E402
from lsmpqs.throats import (haines_curvature, mirror_mismatch, msp_critical_curvature, three_sphere_throat,  # noqa: E402
                            throat_2d)

CASES = ("throat2d", "throat3d", "pack3d", "scaling")
parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--quick", action="store_true", help="fewer and coarser settings, about 2 minutes")
parser.add_argument("--out", default=os.path.join(HERE, "results"), help="folder for the CSV and the PNG")
parser.add_argument("--only", nargs="+", choices=CASES, help="run only these parts")
args = parser.parse_args()
QUICK = args.quick

STEP_CAP = 300          # time steps per curvature step allowed, times voxels_per_radius^2
HALF_GAP = 0.2          # 2D throat half-gap (radius 1): entry 1/h = 5
GAP_3D = 0.2            # 3D throat gap (radius 1)
COLUMN = (9.0, 4.0, 4.0)  # box of the 3D pack's column, from the origin of the 100-sphere pack
PACK_SCHEDULE = (2.0, 4.0)  # first and last curvature of the pack's C-Sw curve


def log(text=""):
    print(text, flush=True)


# --- one setting ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Setting:
    """What a user chooses: resolution, curvature step and the solver settings."""

    voxels: float
    step: float               # throats: fraction of the expected entry; pack: absolute
    settings: SolverSettings

    def capped(self):
        return replace(self, settings=replace(self.settings,
                                              max_time_steps=int(STEP_CAP * self.voxels ** 2)))


def knob_variants(default, values):
    """(knob, label, Setting) for the default and each value of each knob, one knob changed at a time."""
    out = [("default", "", default)]
    for knob, choices in values.items():
        for value in choices:
            if knob == "voxels_per_radius":
                out.append((knob, f"{value:.4g}", replace(default, voxels=value)))
            elif knob == "curvature_step":
                out.append((knob, f"{value:g}", replace(default, step=value)))
            else:
                out.append((knob, f"{value}", replace(default, settings=replace(default.settings, **{knob: value}))))
    return out


def drain(solver, schedule, stop_at_percolation, after_step=None):
    """Equilibrate through ``schedule``; returns records, the state before each step, and the wall time.

    Only the equilibrate calls are timed; ``after_step(solver, record)`` (forces) is not.
    """
    records, states, wall = [], [], 0.0
    for curvature in schedule:
        states.append((solver.state(), solver.last_curvature))
        tick = time.perf_counter()
        record = solver.equilibrate(curvature)
        wall += time.perf_counter() - tick
        records.append(record)
        if after_step is not None:
            after_step(solver, record)
        if stop_at_percolation and record.percolated:
            break
    return records, states, wall


def timed_solver(packing, setting, **kwargs):
    tick = time.perf_counter()
    solver = PQSSolver(packing, setting.voxels, settings=setting.settings, **kwargs)
    return solver, time.perf_counter() - tick


def peak_memory(packing, setting, states, schedule, **kwargs):
    """tracemalloc peak in MB of building the solver and replaying each step for one check interval."""
    short = replace(setting.settings, max_time_steps=1)
    tracemalloc.start()
    try:
        solver = PQSSolver(packing, setting.voxels, settings=short, **kwargs)
        for (state, last), curvature in zip(states, schedule):
            solver.restore(state)
            solver.last_curvature = last
            solver.equilibrate(curvature)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak / 1e6


def summary(records, wall, construction, voxels):
    converged = [r.time_steps for r in records if r.converged]
    return {"wall_s": construction + wall, "time_steps": sum(r.time_steps for r in records),
            "curvature_steps": len(records), "unconverged": sum(not r.converged for r in records),
            "unconverged_at": " ".join(f"{r.curvature:.4g}" for r in records if not r.converged),
            "max_steps_per_vpr2": max(converged) / voxels ** 2 if converged else np.nan}


def relative_rms(forces, reference):
    forces, reference = np.asarray(forces), np.asarray(reference)
    return float(np.sqrt(np.sum((forces - reference) ** 2) / np.sum(reference ** 2)))


# --- throats: entry curvature ---------------------------------------------------------------------

def throat_schedule(expected, start, setting, stop=1.12):
    """0.7 x expected, then start, start + step, ... (multiples of the expected entry)."""
    rest = curvature_schedule(start, stop, setting.step, +1)
    return [0.7 * expected] + [f * expected for f in rest]


def refine_entry(solver, records, states, resolve):
    """Bisect the bracket (last dry C, first percolating C] down to width ``resolve``.

    Each trial starts from the rest state at the dry end, as the next step of
    a schedule would.  Returns (low, high) of the final bracket; low is None
    if the very first step percolated, high is None if none did.
    """
    wet = next((k for k, r in enumerate(records) if r.percolated), None)
    if wet is None:
        return records[-1].curvature, None
    if wet == 0:
        return None, records[0].curvature
    low, high = records[wet - 1].curvature, records[wet].curvature
    state, last = states[wet]
    while high - low > resolve * (1 + 1e-9):
        middle = 0.5 * (low + high)
        solver.restore(state)
        solver.last_curvature = last
        if solver.equilibrate(middle).percolated:
            high = middle
        else:
            low, state, last = middle, solver.state(), middle
    return low, high


def entry_errors(low, high, expected, first_wet):
    """Signed relative errors of the refined entry (bracket midpoint) and of the first percolating C."""
    if low is None:          # percolated at the first step: the entry lies below it
        entry = high
    elif high is None:       # never percolated: the entry lies above the last step
        entry = low
    else:
        entry = 0.5 * (low + high)
    read = np.nan if first_wet is None else first_wet / expected - 1.0
    return entry, entry / expected - 1.0, read


def run_throat(case, packing_for, expected, start, resolve, setting, force_at=None, analytic_force=None):
    """One setting on a throat: the timed schedule, forces at ``force_at``, bisection, memory pass."""
    packing = packing_for(setting.voxels)
    setting = setting.capped()
    solver, construction = timed_solver(packing, setting)
    schedule = throat_schedule(expected, start, setting)
    forces = {}

    def after_step(solver, record):
        if force_at is not None and abs(record.curvature - force_at) < 1e-9:
            forces["total"] = grain_forces(solver.phi, solver.grid, solver.packing, record.curvature, 1.0).total
            forces["percolated"] = record.percolated

    records, states, wall = drain(solver, schedule, True, after_step)
    first_wet = next((r.curvature for r in records if r.percolated), None)
    dry = [r.curvature for r in records if not r.percolated]
    middle = first_wet if not dry or first_wet is None else 0.5 * (dry[-1] + first_wet)
    row = {"case": case, "vpr": setting.voxels, "scheme": setting.settings.scheme,
           "speed_tol": setting.settings.speed_tolerance, "step": setting.step,
           "narrow_band": setting.settings.narrow_band, "nodes": solver.grid.size,
           "spacings_across_gap": 2 * HALF_GAP / solver.grid.spacing if packing.dim == 2 else np.nan}
    row.update(summary(records, wall, construction, setting.voxels))
    low, high = refine_entry(solver, records, states, resolve * expected)
    entry, err, read = entry_errors(low, high, expected, first_wet)
    row.update({"entry": entry, "entry_low": low, "entry_high": high, "entry_err": err, "read_err": read,
                "mid_err": np.nan if middle is None else middle / expected - 1.0})
    if "total" in forces:
        row["_forces"] = forces["total"]
        if analytic_force is not None:
            row["force_err_analytic"] = relative_rms(forces["total"], analytic_force)
    row["peak_MB"] = peak_memory(packing, setting, states, [r.curvature for r in records])
    return row


def throat_2d_forces(curvature, radius=1.0, half_gap=HALF_GAP):
    """Closed-form forces on the two disks of ``throat_2d`` from a meniscus of radius 1/C tangent to both.

    docs/physics.md, 2D disk: F = [-2 Pc R sin(alpha) + 2 gamma sin(theta - alpha)] e for a gas
    cap of half-angle alpha about e.  The mirror plane through each centre
    repeats the throat, so each disk carries a cap about e = -x bounded by the
    tangent points of the meniscus and of its image: sin(alpha) = (R + h) / (R + 1/C).
    With theta = 0, Pc = C and gamma = 1: F = 2 sin(alpha) (C R + 1) along +x.
    """
    sin_alpha = (radius + half_gap) / (radius + 1.0 / curvature)
    fx = 2.0 * sin_alpha * (curvature * radius + 1.0)
    return np.array([[fx, 0.0], [fx, 0.0]])


# --- 3D pack: C-Sw curve and forces ----------------------------------------------------------------

def pack_column():
    """The grains of the 100-sphere pack reaching into the box [0, COLUMN] (whole lengths: exact mirror planes)."""
    full = random_packing(100, 3, seed=1)
    upper = full.box[0] + np.array(COLUMN)
    r = full.radii[:, None]
    keep = np.all((full.centres + r > full.box[0]) & (full.centres - r < upper), axis=1)
    return Packing(full.centres[keep], full.radii[keep], [full.box[0], upper])


def run_pack(packing, setting):
    setting = setting.capped()
    solver, construction = timed_solver(packing, setting)
    schedule = curvature_schedule(PACK_SCHEDULE[0], PACK_SCHEDULE[1], setting.step, +1)
    forces = {}

    def after_step(solver, record):
        forces[round(record.curvature, 9)] = grain_forces(solver.phi, solver.grid, solver.packing,
                                                           record.curvature, 1.0).total

    records, states, wall = drain(solver, schedule, False, after_step)
    row = {"case": "pack3d", "vpr": setting.voxels, "scheme": setting.settings.scheme,
           "speed_tol": setting.settings.speed_tolerance, "step": setting.step,
           "narrow_band": setting.settings.narrow_band, "nodes": solver.grid.size}
    row.update(summary(records, wall, construction, setting.voxels))
    row["_curve"] = {round(r.curvature, 9): r.water_saturation for r in records}
    row["_forces"] = forces
    row["peak_MB"] = peak_memory(packing, setting, states, schedule)
    return row


def compare_pack(row, reference):
    common = sorted(set(row["_curve"]) & set(reference["_curve"]))
    dsw = np.array([abs(row["_curve"][c] - reference["_curve"][c]) for c in common])
    row["mean_dSw"], row["max_dSw"] = float(dsw.mean()), float(dsw.max())
    row["force_err"] = relative_rms([row["_forces"][c] for c in common], [reference["_forces"][c] for c in common])
    row["sw_curve"] = " ".join(f"{c:g}:{row['_curve'][c]:.3f}" for c in sorted(row["_curve"]))


# --- the sweeps ------------------------------------------------------------------------------------

def sweep(case, variants, run, reference_setting):
    """Run the reference (finest) setting first, then every variant; returns the rows."""
    rows = []
    log(f"\n== {case}: reference {describe(reference_setting)}")
    reference = run(reference_setting)
    reference.update(knob="reference", value="")
    rows.append(reference)
    log(progress(reference))
    for knob, value, setting in variants:
        row = run(setting)
        row.update(knob=knob, value=value)
        rows.append(row)
        log(progress(row))
    return rows, reference


def describe(setting):
    s = setting.settings
    return (f"{setting.voxels:.4g} voxels/radius, {s.scheme}, speed_tolerance {s.speed_tolerance:g}, "
            f"curvature step {setting.step:g}, narrow_band {s.narrow_band}")


def progress(row):
    extra = f"entry err {100 * row['entry_err']:+.2f} %" if "entry_err" in row else \
        " ".join(f"{c:g}:{sw:.3f}" for c, sw in sorted(row["_curve"].items()))
    return (f"  {row['knob']:<20} {row['value']:<8} {row['wall_s']:7.1f} s  {row['time_steps']:>7} steps  "
            f"{row['peak_MB']:6.1f} MB  unconverged {row['unconverged']}"
            f"{' (C = ' + row['unconverged_at'] + ')' if row['unconverged'] else ''}  {extra}")


def warm_up():
    """Load the numba kernels (cache=True) of both schemes in 2D and 3D before anything is timed."""
    for scheme in ("weno5", "eno2"):
        settings = SolverSettings(scheme=scheme, max_time_steps=200)
        for packing, voxels, curvatures in ((throat_2d(half_gap=HALF_GAP), 4, (3.0, 6.0)),
                                            (three_sphere_throat(1.0, GAP_3D, 40 / 11), 40 / 11, (3.0, 9.0))):
            solver = PQSSolver(packing, voxels, settings=settings)
            for c in curvatures:
                solver.equilibrate(c)
            grain_forces(solver.phi, solver.grid, solver.packing, 3.0, 1.0)


def throat2d_rows():
    expected = 1.0 / HALF_GAP
    # multiples of 2.5 voxels per radius: the box height 2.4 is a whole number of spacings
    default = Setting(10 if QUICK else 15, 0.02, SolverSettings())
    values = {"voxels_per_radius": [5, 7.5, 15] if QUICK else [5, 7.5, 10, 20, 25],
              "scheme": ["eno2"],
              "speed_tolerance": [3e-2, 3e-3] if QUICK else [1e-1, 3e-2, 3e-3, 1e-3],
              "curvature_step": [0.01, 0.05] if QUICK else [0.005, 0.01, 0.05],
              "narrow_band": [False],
              "cfl": [0.5]}
    if not QUICK:
        values.update({"runge_kutta": [3], "morphological_start": [False]})
    variants = [v for v in knob_variants(default, values) if not (v[0] == "voxels_per_radius" and v[2] == default)]
    force_at = 0.9 * expected

    def run(setting):
        return run_throat("throat2d", lambda v: throat_2d(half_gap=HALF_GAP), expected, 0.9, 0.0025, setting,
                          force_at=force_at, analytic_force=throat_2d_forces(force_at))

    rows, reference = sweep("2D throat, entry 1/h = 5", variants,
                            run, replace(default, voxels=20 if QUICK else 30))
    for row in rows:
        row["force_err"] = relative_rms(row["_forces"], reference["_forces"]) if "_forces" in row else np.nan
    return rows


def throat3d_rows():
    expected = msp_critical_curvature(1.0, GAP_3D)
    # a/2 = 2.2 / 2 R a whole number of spacings, and the z mirror within 0.12 spacing of sphere 3
    default = Setting(70 / 11 if QUICK else 10.0, 0.02, SolverSettings())
    values = {"voxels_per_radius": [40 / 11] if QUICK else [40 / 11, 70 / 11],
              "scheme": ["eno2"],
              "speed_tolerance": [3e-2] if QUICK else [3e-2, 3e-3],
              "curvature_step": [0.05] if QUICK else [0.01, 0.05],
              "narrow_band": [] if QUICK else [False],
              "cfl": [0.5]}
    variants = knob_variants(default, values)

    def run(setting):
        return run_throat("throat3d", lambda v: three_sphere_throat(1.0, GAP_3D, v), expected, 0.84, 0.005,
                          setting)

    reference = replace(default, voxels=10.0 if QUICK else 150 / 11)
    log(f"\nMS-P C R = {expected:.4f}, Haines {haines_curvature(1.0, GAP_3D):.4f}")
    rows, _ = sweep("3D three-sphere throat, against MS-P", variants, run, reference)
    for row in rows:
        solver = PQSSolver(three_sphere_throat(1.0, GAP_3D, row["vpr"]), row["vpr"])
        row["mirror_mismatch"] = float(np.max(np.abs(mirror_mismatch(solver))))
    return rows


def pack3d_rows():
    packing = pack_column()
    log(f"\n3D pack column: {packing.n_grains} spheres, box {np.round(packing.box[1] - packing.box[0], 3).tolist()}")
    default = Setting(3 if QUICK else 4, 0.5, SolverSettings())
    values = {"voxels_per_radius": [] if QUICK else [3, 5],
              "scheme": [] if QUICK else ["eno2"],
              "speed_tolerance": [3e-2] if QUICK else [3e-2, 3e-3],
              "curvature_step": [] if QUICK else [0.25, 1.0],
              "narrow_band": [] if QUICK else [False],
              "cfl": [0.5]}
    variants = knob_variants(default, values)
    reference = replace(default, voxels=4 if QUICK else 6)
    rows, ref = sweep(f"3D pack ({packing.n_grains} spheres), C-Sw curve and forces against the finest",
                      variants, lambda s: run_pack(packing, s), reference)
    for row in rows:
        compare_pack(row, ref)
    return rows


# --- scaling ----------------------------------------------------------------------------------------

def fit(x, y):
    """Exponent p of y ~ x^p (least squares on logs)."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def scaling():
    jammed = random_packing(40, 2, radius_range=(0.8, 1.2), seed=1)
    packing = Packing(jammed.centres, 0.85 * jammed.radii, jammed.box)
    resolutions = [4, 6, 8] if QUICK else [4, 6, 8, 12]
    curvatures = (3.0, 3.5, 4.0)
    log(f"\n== scaling: 2D pack of {packing.n_grains} disks, C = {curvatures}, "
        f"{resolutions} voxels per radius")
    log(f"{'vpr':>4} {'nodes':>7} {'band nodes':>10} {'steps/C-step':>12} {'s/C-step':>9} {'us/step':>8} unconverged")
    per_resolution = []
    for voxels in resolutions:
        setting = Setting(voxels, 0.0, SolverSettings()).capped()
        solver = PQSSolver(packing, voxels, settings=setting.settings)
        records = [solver.equilibrate(c) for c in curvatures]
        nodes = solver.grid.size
        steps = np.mean([r.time_steps for r in records])
        wall = np.mean([r.wall_seconds for r in records])
        band = np.mean([r.node_updates / (r.time_steps * setting.settings.runge_kutta) for r in records])
        per_resolution.append((voxels, nodes, band, steps, wall, wall / steps))
        log(f"{voxels:>4} {nodes:>7} {band:>10.0f} {steps:>12.0f} {wall:>9.2f} {1e6 * wall / steps:>8.1f} "
            f"{sum(not r.converged for r in records)}")
    v, n, band, steps, wall, per = (np.array(c, dtype=float) for c in zip(*per_resolution))
    exponents = {"2D wall per curvature step vs N": fit(n, wall),
                 "2D time steps per curvature step vs N": fit(n, steps),
                 "2D wall per time step vs N": fit(n, per),
                 "2D band nodes vs N": fit(n, band)}
    # band and grid grow together (band ~ N^(1/2) in 2D); to tell them apart, the first 300 time
    # steps at C = 3 with the narrow band on (band << N) and off (band = N) at each resolution
    samples = []
    for voxels in resolutions:
        for narrow in (True, False):
            settings = SolverSettings(narrow_band=narrow, max_time_steps=300)
            solver = PQSSolver(packing, voxels, settings=settings)
            r = solver.equilibrate(curvatures[0])
            samples.append((solver.grid.size, r.node_updates / (r.time_steps * settings.runge_kutta),
                            r.wall_seconds / r.time_steps))
    pn, pb, pt = (np.log(np.array(c, dtype=float)) for c in zip(*samples))
    joint = np.linalg.lstsq(np.column_stack([np.ones_like(pn), pn, pb]), pt, rcond=None)[0]
    exponents["2D wall per time step vs N, jointly with band nodes"] = float(joint[1])
    exponents["2D wall per time step vs band nodes, jointly with N"] = float(joint[2])
    return exponents


def throat3d_scaling(rows):
    """Exponents over the 3D throat's resolutions (default knobs), per curvature step."""
    sel = sorted((r for r in rows if r["knob"] in ("default", "voxels_per_radius", "reference")),
                 key=lambda r: r["vpr"])
    if len(sel) < 3:
        return {}
    n = np.array([r["nodes"] for r in sel], dtype=float)
    wall = np.array([r["wall_s"] / r["curvature_steps"] for r in sel])
    steps = np.array([r["time_steps"] / r["curvature_steps"] for r in sel])
    return {"3D throat wall per curvature step vs N": fit(n, wall),
            "3D throat time steps per curvature step vs N": fit(n, steps),
            "3D throat wall per time step vs N": fit(n, wall / steps)}


# --- output -----------------------------------------------------------------------------------------

def pct(x, signed=True):
    if x is None or not np.isfinite(x):
        return "-"
    return f"{100 * x:+.2f}" if signed else f"{100 * x:.2f}"


def entry_text(row):
    low, high = row["entry_low"], row["entry_high"]
    if low is None:
        return f"<={high:.4f}"
    if high is None:
        return f">{low:.4f}"
    return f"{0.5 * (low + high):.4f}"


def print_tables(rows):
    throat = [r for r in rows if r["case"] in ("throat2d", "throat3d")]
    for case, title in (("throat2d", "2D throat: entry against 1/h = 5; forces at C = 4.5 (rel. RMS)"),
                        ("throat3d", "3D three-sphere throat: entry against MS-P")):
        sel = [r for r in throat if r["case"] == case]
        if not sel:
            continue
        log(f"\n{title}")
        head = (f"{'knob':<20} {'value':<7} {'vpr':>6} {'nodes':>7} {'entry C':>9} {'entry err %':>11} "
                f"{'read err %':>10} {'mid err %':>9} ")
        head += f"{'F err %':>8} {'F vs exact %':>12} " if case == "throat2d" else f"{'mirror':>6} "
        head += f"{'wall s':>7} {'steps':>7} {'C-steps':>7} {'peak MB':>7} {'unconv':>6}"
        log(head)
        for r in sel:
            line = (f"{r['knob']:<20} {r['value']:<7} {r['vpr']:>6.3g} {r['nodes']:>7} {entry_text(r):>9} "
                    f"{pct(r['entry_err']):>11} {pct(r['read_err']):>10} {pct(r['mid_err']):>9} ")
            if case == "throat2d":
                line += f"{pct(r.get('force_err'), False):>8} {pct(r.get('force_err_analytic'), False):>12} "
            else:
                line += f"{r['mirror_mismatch']:>6.2f} "
            line += (f"{r['wall_s']:>7.1f} {r['time_steps']:>7} {r['curvature_steps']:>7} {r['peak_MB']:>7.1f} "
                     f"{r['unconverged']:>6}")
            log(line)
    sel = [r for r in rows if r["case"] == "pack3d"]
    if sel:
        log("\n3D pack: C-Sw curve and per-grain forces against the reference (finest) row")
        log(f"{'knob':<20} {'value':<7} {'vpr':>4} {'nodes':>7} {'mean|dSw|':>9} {'max|dSw|':>8} {'F err %':>8} "
            f"{'wall s':>7} {'steps':>7} {'C-steps':>7} {'peak MB':>7} {'unconv':>6}  Sw at C")
        for r in sel:
            log(f"{r['knob']:<20} {r['value']:<7} {r['vpr']:>4.3g} {r['nodes']:>7} {r['mean_dSw']:>9.4f} "
                f"{r['max_dSw']:>8.4f} {pct(r['force_err'], False):>8} {r['wall_s']:>7.1f} {r['time_steps']:>7} "
                f"{r['curvature_steps']:>7} {r['peak_MB']:>7.1f} {r['unconverged']:>6}  {r['sw_curve']}")


COLUMNS = ["case", "knob", "value", "vpr", "scheme", "speed_tol", "step", "narrow_band", "nodes",
           "spacings_across_gap", "mirror_mismatch", "entry", "entry_low", "entry_high", "entry_err", "read_err", "mid_err",
           "mean_dSw", "max_dSw", "force_err", "force_err_analytic", "wall_s", "time_steps", "curvature_steps",
           "unconverged", "unconverged_at", "max_steps_per_vpr2", "peak_MB", "sw_curve"]


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else ("" if v is None else v))
                             for k, v in r.items() if k in COLUMNS})


def plotted_error(row, metric):
    if metric == "entry":   # the curvature step limits what a user can tell; the others, the solver
        value = row["mid_err"] if row["knob"] == "curvature_step" else row["entry_err"]
        return abs(value)
    return row[metric]


def pareto(points):
    """Points not beaten in both wall time and error, sorted by wall time."""
    front, best = [], np.inf
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [("throat2d", "entry", "2D throat: |entry C error| vs 1/h (bisection floor 0.12 %)"),
              ("throat3d", "entry", "3D throat: |entry C error| vs MS-P (converged level set lies below)"),
              ("pack3d", "mean_dSw", "3D pack: mean |dSw| vs finest (6 voxels/radius)"),
              (("throat2d", "pack3d"), "force_err", "forces: rel. RMS vs finest (o 2D throat, s 3D pack)")]
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    colours = {}
    for ax, (case, metric, title) in zip(axes.ravel(), panels):
        cases = case if isinstance(case, tuple) else (case,)
        for c in cases:
            points = []
            sel = [r for r in rows if r["case"] == c and r["knob"] != "reference"]
            default = next((r for r in sel if r["knob"] == "default"), None)
            if default is None:
                continue
            for knob in dict.fromkeys(r["knob"] for r in sel if r["knob"] != "default"):
                group = sorted([r for r in sel if r["knob"] == knob] + [default], key=lambda r: r["wall_s"])
                data = [(r["wall_s"], plotted_error(r, metric)) for r in group]
                data = [(t, max(e, 1e-5)) for t, e in data if np.isfinite(e)]
                if not data:
                    continue
                colour = colours.setdefault(knob, f"C{len(colours)}")
                marker = "o" if c.startswith("throat") else "s"
                label = knob if len(cases) == 1 else f"{knob} ({c})"
                ax.plot(*zip(*data), marker=marker, color=colour, label=label, alpha=0.8)
                for r, (t, e) in zip(group, data):
                    if r["knob"] != "default":
                        ax.annotate(r["value"], (t, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
                points += data
            e = plotted_error(default, metric)
            if np.isfinite(e):
                ax.plot([default["wall_s"]], [max(e, 1e-5)], "k*", ms=12, zorder=5)
            front = pareto(points)   # per problem: errors of different problems are not comparable
            if front:
                ax.step(*zip(*front), where="post", color="k", lw=1, ls="--",
                        label="Pareto front" if c == cases[0] else None)
                ax.plot(*zip(*front), "o", mfc="none", mec="k", ms=11)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time, s")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.suptitle("Accuracy against cost (one knob at a time; star = default; curvature_step plotted with "
                 "the middle of the schedule's bracket)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main():
    os.makedirs(args.out, exist_ok=True)
    warnings.simplefilter("ignore")       # unresolved throats and capped steps are counted in the table
    started = time.perf_counter()
    log(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
        f"({'quick' if QUICK else 'full'} mode)")
    warm_up()
    log(f"warm-up {time.perf_counter() - started:.1f} s")
    wanted = args.only or CASES
    rows, exponents = [], {}
    if "throat2d" in wanted:
        rows += throat2d_rows()
    if "throat3d" in wanted:
        three = throat3d_rows()
        rows += three
        exponents.update(throat3d_scaling(three))
    if "pack3d" in wanted:
        rows += pack3d_rows()
    if "scaling" in wanted:
        exponents.update(scaling())
    print_tables(rows)
    if exponents:
        log("\nscaling exponents (y ~ x^p)")
        for name, p in exponents.items():
            log(f"  {name:<55} p = {p:.2f}")
    csv_path = os.path.join(args.out, "accuracy_cost.csv")
    png_path = os.path.join(args.out, "accuracy_cost.png")
    write_csv(rows, csv_path)
    plot(rows, png_path)
    log(f"\nwrote {csv_path} and {png_path}")
    log(f"total {time.perf_counter() - started:.0f} s; load average at end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
