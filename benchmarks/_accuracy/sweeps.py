"""The sweeps: each problem's default, its finest reference, and one knob changed at a time."""
from dataclasses import replace

import numpy as np

from lsmpqs import PQSSolver, SolverSettings
from lsmpqs.throats import (haines_curvature, mirror_mismatch, msp_critical_curvature, three_sphere_throat, throat_2d,
                            two_disk_critical_curvature)

from .measure import Setting, drain, knob_variants, relative_rms
from .pack import compare_pack, pack_column, run_pack
from .tables import log
from .throats import GAP_3D, HALF_GAP, run_throat, throat_2d_forces


def sweep(case, variants, run, reference_setting):
    """Run the reference (finest) setting first, then every variant; returns the rows and the reference row."""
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
    """A setting in words, for the progress log."""
    s = setting.settings
    return (f"{setting.voxels:.4g} voxels/radius, {s.scheme}, speed_tolerance {s.speed_tolerance:g}, "
            f"curvature step {setting.step:g}, narrow_band {s.narrow_band}")


def progress(row):
    """One line of the progress log for a finished row."""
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
            drain(PQSSolver(packing, voxels, settings=settings), curvatures, False)


def throat2d_sweep(case, title, quick, values, expected, **options):
    """The 2D throat's default, finest reference and ``values`` knobs; ``options`` go to ``run_throat``.

    Returns (rows, reference row).
    """
    # multiples of 2.5 voxels per radius: the box height 2.4 is a whole number of spacings
    default = Setting(10 if quick else 15, 0.02, SolverSettings())
    variants = [v for v in knob_variants(default, values) if not (v[0] == "voxels_per_radius" and v[2] == default)]

    def run(setting):
        return run_throat(case, lambda v: throat_2d(half_gap=HALF_GAP), expected, 0.9, 0.0025, setting, **options)

    return sweep(title, variants, run, replace(default, voxels=20 if quick else 30))


def throat2d_rows(quick):
    """The 2D throat's rows: entry against 1/h and forces at 0.9/h against the finest run and the closed form."""
    expected = 1.0 / HALF_GAP
    values = {"voxels_per_radius": [5, 7.5, 15] if quick else [5, 7.5, 10, 20, 25],
              "scheme": ["eno2"],
              "speed_tolerance": [3e-2, 3e-3] if quick else [1e-1, 3e-2, 3e-3, 1e-3],
              "curvature_step": [0.01, 0.05] if quick else [0.005, 0.01, 0.05],
              "narrow_band": [False],
              "cfl": [0.5],
              "reinit_iterations": [4, 12]}
    if not quick:
        values.update({"runge_kutta": [3], "morphological_start": [False]})
    force_at = 0.9 * expected
    rows, reference = throat2d_sweep("throat2d", "2D throat, entry 1/h = 5", quick, values, expected,
                                     force_at=force_at, analytic_force=throat_2d_forces(force_at))
    for row in rows:
        row["force_err"] = relative_rms(row["_forces"], reference["_forces"]) if "_forces" in row else np.nan
    return rows


def throat2d_angle_rows(quick, theta=30.0):
    """The 2D throat at a contact angle: entry against the circular meniscus meeting both disks at theta.

    The same throat, default and bisection as ``throat2d_rows``; resolution and
    speed tolerance only (the forces' closed form there is for theta = 0).
    """
    expected = two_disk_critical_curvature(1.0, 1.0, HALF_GAP, theta)
    values = {"voxels_per_radius": [5, 7.5] if quick else [5, 7.5, 10, 20, 25],
              "speed_tolerance": [3e-3] if quick else [3e-2, 3e-3, 1e-3]}
    rows, _ = throat2d_sweep("throat2d_angle", f"2D throat at theta = {theta:g} degrees, entry {expected:.4f}",
                             quick, values, expected, contact_angle=theta)
    return rows


def throat3d_rows(quick):
    """The 3D three-sphere throat's rows: entry against MS-P, and how far the mirror planes miss the spheres."""
    expected = msp_critical_curvature(1.0, GAP_3D)
    # a/2 = 2.2 / 2 R a whole number of spacings, and the z mirror within 0.12 spacing of sphere 3
    default = Setting(70 / 11 if quick else 10.0, 0.02, SolverSettings())
    values = {"voxels_per_radius": [40 / 11] if quick else [40 / 11, 70 / 11],
              "scheme": ["eno2"],
              "speed_tolerance": [3e-2] if quick else [3e-2, 3e-3],
              "curvature_step": [0.05] if quick else [0.01, 0.05],
              "narrow_band": [] if quick else [False],
              "cfl": [0.5],
              "reinit_iterations": [12] if quick else [4, 12]}
    variants = knob_variants(default, values)

    def run(setting):
        return run_throat("throat3d", lambda v: three_sphere_throat(1.0, GAP_3D, v), expected, 0.84, 0.005,
                          setting)

    reference = replace(default, voxels=10.0 if quick else 150 / 11)
    log(f"\nMS-P C R = {expected:.4f}, Haines {haines_curvature(1.0, GAP_3D):.4f}")
    rows, _ = sweep("3D three-sphere throat, against MS-P", variants, run, reference)
    for row in rows:
        solver = PQSSolver(three_sphere_throat(1.0, GAP_3D, row["vpr"]), row["vpr"])
        row["mirror_mismatch"] = float(np.max(np.abs(mirror_mismatch(solver))))
    return rows


def pack3d_rows(quick):
    """The 3D pack column's rows: C-Sw curve and per-grain forces against the finest setting."""
    packing = pack_column()
    log(f"\n3D pack column: {packing.n_grains} spheres, box {np.round(packing.box[1] - packing.box[0], 3).tolist()}")
    default = Setting(3 if quick else 4, 0.5, SolverSettings())
    values = {"voxels_per_radius": [] if quick else [3, 5],
              "scheme": [] if quick else ["eno2"],
              "speed_tolerance": [3e-2] if quick else [3e-2, 3e-3],
              "curvature_step": [] if quick else [0.25, 1.0],
              "narrow_band": [] if quick else [False],
              "cfl": [0.5],
              "reinit_iterations": [] if quick else [4, 12]}
    variants = knob_variants(default, values)
    reference = replace(default, voxels=4 if quick else 6)
    rows, ref = sweep(f"3D pack ({packing.n_grains} spheres), C-Sw curve and forces against the finest",
                      variants, lambda s: run_pack(packing, s), reference)
    for row in rows:
        compare_pack(row, ref)
    return rows
