"""How the cost grows with the grid: exponents of wall time and time steps against the number of nodes."""
from dataclasses import dataclass

import numpy as np

from lsmpqs.pages import printed_header, printed_row
from lsmpqs import Packing, PQSSolver, SolverSettings
from lsmpqs.generators import random_packing

from .measure import Setting, drain
from .tables import SCALING_COLUMNS, log

CURVATURES = (3.0, 3.5, 4.0)    # the 2D pack's curvature steps
BAND_SAMPLE_STEPS = 300         # time steps timed with the narrow band on and off


@dataclass(frozen=True)
class Scaling:
    """The 2D pack's scaling run: what was drained, one row per resolution, the fitted exponents."""

    title: str
    rows: list
    exponents: dict


def fit(x, y):
    """Exponent p of y ~ x^p (least squares on logs)."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def scaling(quick):
    """Drain the 40-disk pack at each resolution and fit the cost exponents against the grid's nodes N."""
    jammed = random_packing(40, 2, radius_range=(0.8, 1.2), seed=1)
    packing = Packing(jammed.centres, 0.85 * jammed.radii, jammed.box)
    resolutions = [4, 6, 8] if quick else [4, 6, 8, 12]
    title = f"2D pack of {packing.n_grains} disks, C = {CURVATURES}, {resolutions} voxels per radius"
    log(f"\n== scaling: {title}")
    rows = resolution_rows(packing, resolutions)
    n, band, steps, wall, per = (np.array([r[k] for r in rows], dtype=float)
                                 for k in ("nodes", "band", "steps", "wall", "per_step"))
    exponents = {"2D wall per curvature step vs N": fit(n, wall),
                 "2D time steps per curvature step vs N": fit(n, steps),
                 "2D wall per time step vs N": fit(n, per),
                 "2D band nodes vs N": fit(n, band)}
    exponents.update(joint_exponents(packing, resolutions))
    return Scaling(title, rows, exponents)


def resolution_rows(packing, resolutions):
    """Per resolution, means over the curvature steps: band nodes, time steps, wall seconds (default settings)."""
    log(printed_header(SCALING_COLUMNS))
    rows = []
    for voxels in resolutions:
        setting = Setting(voxels, 0.0, SolverSettings()).capped()
        solver = PQSSolver(packing, voxels, settings=setting.settings)
        records = drain(solver, CURVATURES, False)[0]
        steps = np.mean([r.time_steps for r in records])
        wall = np.mean([r.wall_seconds for r in records])
        band = np.mean([r.node_updates / (r.time_steps * setting.settings.runge_kutta) for r in records])
        rows.append({"vpr": voxels, "nodes": solver.grid.size, "band": band, "steps": steps, "wall": wall,
                     "per_step": wall / steps, "unconverged": sum(not r.converged for r in records)})
        log(printed_row(SCALING_COLUMNS, rows[-1]))
    return rows


def joint_exponents(packing, resolutions):
    """Exponents of the wall time per time step against N and the band nodes jointly.

    Band and grid grow together (band ~ N^(1/2) in 2D); to tell them apart,
    the first time steps at the first curvature are timed with the narrow
    band on (band << N) and off (band = N) at each resolution.
    """
    samples = []
    for voxels in resolutions:
        for narrow in (True, False):
            settings = SolverSettings(narrow_band=narrow, max_time_steps=BAND_SAMPLE_STEPS)
            solver = PQSSolver(packing, voxels, settings=settings)
            r = solver.equilibrate(CURVATURES[0])
            samples.append((solver.grid.size, r.node_updates / (r.time_steps * settings.runge_kutta),
                            r.wall_seconds / r.time_steps))
    pn, pb, pt = (np.log(np.array(c, dtype=float)) for c in zip(*samples))
    joint = np.linalg.lstsq(np.column_stack([np.ones_like(pn), pn, pb]), pt, rcond=None)[0]
    return {"2D wall per time step vs N, jointly with band nodes": float(joint[1]),
            "2D wall per time step vs band nodes, jointly with N": float(joint[2])}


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
