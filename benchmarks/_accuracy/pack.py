"""The 3D pack: a column of the 100-sphere pack, its C-Sw curve and forces, compared with the finest setting."""
import numpy as np

from lsmpqs import Packing, curvature_schedule
from lsmpqs.generators import random_packing

from .measure import drain, peak_memory, relative_rms, summary, timed_solver

COLUMN = (9.0, 4.0, 4.0)  # box of the 3D pack's column, from the origin of the 100-sphere pack
PACK_SCHEDULE = (2.0, 4.0)  # first and last curvature of the pack's C-Sw curve


def pack_column():
    """The grains of the 100-sphere pack reaching into the box [0, COLUMN] (whole lengths: exact mirror planes)."""
    full = random_packing(100, 3, seed=1)
    upper = full.box[0] + np.array(COLUMN)
    r = full.radii[:, None]
    keep = np.all((full.centres + r > full.box[0]) & (full.centres - r < upper), axis=1)
    return Packing(full.centres[keep], full.radii[keep], [full.box[0], upper])


def run_pack(packing, setting):
    """One setting on the column: the timed schedule with the forces of every step, and the memory pass."""
    setting = setting.capped()
    solver, construction = timed_solver(packing, setting)
    schedule = curvature_schedule(PACK_SCHEDULE[0], PACK_SCHEDULE[1], setting.step, +1)
    records, forces, states, wall = drain(solver, schedule, False)
    row = {"case": "pack3d", "vpr": setting.voxels, "scheme": setting.settings.scheme,
           "speed_tol": setting.settings.speed_tolerance, "step": setting.step,
           "narrow_band": setting.settings.narrow_band, "nodes": solver.grid.size}
    row.update(summary(records, wall, construction, setting.voxels))
    row["_curve"] = {round(r.curvature, 9): r.water_saturation for r in records}
    row["_forces"] = {round(r.curvature, 9): f for r, f in zip(records, forces)}
    row["peak_MB"] = peak_memory(packing, setting, states, schedule)
    return row


def compare_pack(row, reference):
    """Add the C-Sw and force differences from the ``reference`` row at their common curvatures to ``row``."""
    common = sorted(set(row["_curve"]) & set(reference["_curve"]))
    dsw = np.array([abs(row["_curve"][c] - reference["_curve"][c]) for c in common])
    row["mean_dSw"], row["max_dSw"] = float(dsw.mean()), float(dsw.max())
    row["force_err"] = relative_rms([row["_forces"][c] for c in common], [reference["_forces"][c] for c in common])
    row["sw_curve"] = " ".join(f"{c:g}:{row['_curve'][c]:.3f}" for c in sorted(row["_curve"]))
