"""The throats: a drainage schedule up to the entry, its bisection, and one setting's row."""
import numpy as np

from lsmpqs import curvature_schedule
from lsmpqs.step import curvature_step

from .measure import FIXED, drain, peak_memory, relative_rms, summary, timed_solver

HALF_GAP = 0.2          # 2D throat half-gap (radius 1): entry 1/h = 5
GAP_3D = 0.2            # 3D throat gap (radius 1)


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
        if curvature_step(solver, middle, FIXED)[0].percolated:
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


def run_throat(case, packing_for, expected, start, resolve, setting, force_at=None, analytic_force=None,
               contact_angle=0.0):
    """One setting on a throat: the timed schedule, forces at ``force_at``, bisection, memory pass."""
    packing = packing_for(setting.voxels)
    setting = setting.capped()
    solver, construction = timed_solver(packing, setting, contact_angle=contact_angle)
    schedule = throat_schedule(expected, start, setting)
    records, step_forces, states, wall = drain(solver, schedule, True)
    forces = {"total": f for r, f in zip(records, step_forces)
              if force_at is not None and abs(r.curvature - force_at) < 1e-9}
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
    row["peak_MB"] = peak_memory(packing, setting, states, [r.curvature for r in records], contact_angle=contact_angle)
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
