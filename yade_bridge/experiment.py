"""Fixed against movable grains on one prepared sample: the loop, the table, the outcome, the figures.

The case scripts keep only their parameters; this module runs both
variants through the same curvature schedule, step by step, prints one row
per step, writes one run file per variant, and measures the outcome that
separates capillary invasion from fracturing (``lsmpqs.patterns``).

The fixed variant never touches the DEM: it is plain lsmpqs on the
prepared grain positions (checked: O.iter does not change while it runs).
"""
from dataclasses import dataclass, field
import json
import math
import os
import sys
import time

import numpy as np

from lsmpqs import plot
from lsmpqs.connectivity import gas_connected_to_inlet
from lsmpqs.grains import FixedGrains
from lsmpqs.io import RunFile
from lsmpqs.packing import PackingError
from lsmpqs.patterns import gas_pattern
from lsmpqs.pqs import PQSSolver

from .build import O
from .coupling import DemGrains
from .prepare import DEMBlowUp

VARIANTS = ("fixed", "movable")


@dataclass
class Variant:
    """One variant's solver, grain model, run file and history."""

    name: str
    path: str
    solver: PQSSolver
    grains: object
    run_file: RunFile
    records: list = field(default_factory=list)
    grain_steps: list = field(default_factory=list)
    patterns: list = field(default_factory=list)
    snapshots: dict = field(default_factory=dict)
    initial: object = None

    def step(self, curvature):
        record, grain_step = self.grains.settle(self.solver, curvature, self.solver.equilibrate(curvature))
        self.run_file.append(record, self.solver, grain_step)
        self.records.append(record)
        self.grain_steps.append(grain_step)
        self.patterns.append(gas_pattern(self.solver.gas(), self.solver.source_nodes(), self.solver.grid.spacing))
        return record, grain_step


def compare(packing, scene, schedule, voxels_per_radius, gas_source, length_unit, out, coupling,
            settings=None, outlet="y+", log=print):
    """Run fixed and movable grains through ``schedule``; returns the two Variants.

    Parameters
    ----------
    packing : lsmpqs.Packing
        The prepared sample in lsmpqs units (``length_unit`` metres).
    scene : lsmpqs.scene.Scene
        The movable (mobility 'dem') scene; the fixed variant uses its gamma and contact angle.
    schedule : sequence of float
        Curvatures in 1/length_unit.
    gas_source : ndarray
        Injection region on the solver grid (``lsmpqs.injection``).
    out : str
        Folder of the run files ``fixed.h5`` and ``movable.h5``.
    coupling : CouplingSettings
    """
    os.makedirs(out, exist_ok=True)
    theta = math.radians(scene.contact_angle)
    models = {"fixed": FixedGrains(scene.gamma, theta), "movable": DemGrains(scene, length_unit, coupling)}
    variants = {}
    for name in VARIANTS:
        solver = PQSSolver(packing, voxels_per_radius, inlet=None, outlet=outlet, settings=settings,
                           gas_source=gas_source)
        path = os.path.join(out, f"{name}.h5")
        run_file = RunFile.create(path, solver, "drainage", schedule, grains=models[name])
        effects = scene.effects() if name == "movable" else [e for e in scene.effects() if e not in
                                                                 ("dem", "friction", "cohesion", "gravity")]
        run_file.attrs.update({"scene": scene.to_json(), "effects": json.dumps(effects),
                               "length_unit_m": length_unit})
        variants[name] = Variant(name, path, solver, models[name], run_file)
        variants[name].snapshots[-1] = (solver.phi, solver.packing.centres.copy())
        variants[name].initial = gas_pattern(solver.gas(), solver.source_nodes(), solver.grid.spacing)
    header = (f"{'step':>9} {'C r':>6} {'Pc kPa':>8} {'Sw fix':>7} {'Sw mov':>7} {'DEM steps':>9} "
              f"{'max d':>6} {'med d':>6} {'perc f/m':>8} {'reach f/m (r)':>14} {'sv kPa':>7} {'sh kPa':>7} {'time s':>7}")
    log(header)
    started = time.perf_counter()
    fixed, movable = variants["fixed"], variants["movable"]
    for index, curvature in enumerate(schedule):
        try:
            rec_m, step_m = movable.step(curvature)
        except (PackingError, DEMBlowUp) as error:
            log(f"stopped at C r = {curvature:g}: {error}\n"
                f"every completed step is in the run files in {out}")
            break
        dem_iterations = O.iter
        rec_f, _ = fixed.step(curvature)
        if O.iter != dem_iterations:
            raise RuntimeError("the fixed-grain variant stepped the DEM")
        for variant in (fixed, movable):
            variant.snapshots[index] = (variant.solver.phi, variant.solver.packing.centres.copy())
        x = step_m.extras
        pc = scene.gamma * curvature / length_unit / 1e3
        log(f"[{index + 1:>3}/{len(schedule)}] {curvature:6.2f} {pc:8.1f} {rec_f.water_saturation:7.4f} "
            f"{rec_m.water_saturation:7.4f} {x['dem_steps']:>9} {x['max_displacement']:6.3f} "
            f"{x['median_displacement']:6.3f} {'yes' if rec_f.percolated else 'no':>4}/{'yes' if rec_m.percolated else 'no':<3} "
            f"{fixed.patterns[-1].reach:6.1f}/{movable.patterns[-1].reach:<7.1f} {x['sigma_v'] / 1e3:7.2f} "
            f"{x['sigma_h'] / 1e3:7.2f} {time.perf_counter() - started:7.1f}"
            + ("  DEM CAPPED" if x["dem_capped"] else "")
            + ("" if rec_m.converged and rec_f.converged else "  INTERFACE NOT AT REST"))
        sys.stdout.flush()
    for variant in variants.values():
        variant.run_file.close()
    return variants


def timing(variant):
    """Seconds spent in the interface, forces, grain motion (DEM) and I/O."""
    records, steps = variant.records, variant.grain_steps
    with RunFile.open(variant.path, "r") as run:
        io = float(run.attrs.get("io_seconds", 0.0))
    return {"interface": sum(r.wall_seconds for r in records), "forces": sum(s.forces_seconds for s in steps),
            "dem": sum(s.motion_seconds for s in steps), "io": io}


FURTHER = 2.0        # r_min: gas that reaches this much further than where it started has invaded
DISPLACED = 0.5      # r_min: a grain moved this far has been pushed aside, not jostled


def report(variants, scene, length_unit, r_min, log=print):
    """Print the effects, the time split and the outcome of both variants; returns the outcome as a dict.

    Lengths are printed in ``r_min`` (m), the smallest grain radius.

    Outcome: 'fracturing' when the movable gas reached ``FURTHER`` beyond the
    fixed gas with grains displaced more than ``DISPLACED`` r_min;
    'capillary invasion' when gas invaded but grains stayed within
    ``DISPLACED``; 'no invasion' otherwise.
    """
    summary = {}
    for name, variant in variants.items():
        p0, p1 = variant.initial, variant.patterns[-1]
        start = variant.snapshots[-1][1]
        displaced = np.linalg.norm(variant.solver.packing.centres - start, axis=1) * length_unit / r_min
        t = timing(variant)
        total = sum(r.wall_seconds for r in variant.records) + sum(s.motion_seconds + s.forces_seconds
                                                                   for s in variant.grain_steps) + t["io"]
        with RunFile.open(variant.path, "r") as run:
            effects = json.loads(run.attrs["effects"])
        scale = length_unit / r_min
        summary[name] = {"reach_start": p0.reach * scale, "reach_end": p1.reach * scale, "branches": p1.branches,
                         "gas_area": p1.volume * scale ** 2, "trapped_area": p1.trapped_volume * scale ** 2,
                         "percolated": bool(variant.records[-1].percolated),
                         "max_displacement": float(displaced.max()), "time": t, "effects": effects}
        log(f"{name:>7}: effects {', '.join(effects)}")
        log(f"{name:>7}: gas reach {p0.reach * scale:.1f} -> {p1.reach * scale:.1f} r_min, area {p1.volume * scale ** 2:.1f} r_min^2, "
            f"{p1.branches} skeleton tips, trapped gas {p1.trapped_volume * scale ** 2:.2f} r_min^2, "
            f"largest grain displacement {displaced.max():.2f} r_min, percolated: {summary[name]['percolated']}")
        log(f"{name:>7}: time interface {t['interface']:.1f} s, forces {t['forces']:.1f} s, DEM {t['dem']:.1f} s, "
            f"I/O {t['io']:.1f} s (total {total:.1f} s)")
    fixed, movable = summary["fixed"], summary["movable"]
    stays = fixed["reach_end"] - fixed["reach_start"] < FURTHER
    further = movable["reach_end"] > fixed["reach_end"] + FURTHER
    if further and movable["max_displacement"] > DISPLACED:
        verdict = "fracturing"
    elif max(fixed["reach_end"] - fixed["reach_start"], movable["reach_end"] - movable["reach_start"]) > FURTHER:
        verdict = "capillary invasion"
    else:
        verdict = "no invasion"
    log(f"check: fixed grains keep the gas near its start (reach grew < {FURTHER} r_min): {'yes' if stays else 'no'}")
    log(f"check: movable grains take the gas further (> {FURTHER} r_min beyond fixed): {'yes' if further else 'no'}")
    log(f"outcome: {verdict}")
    summary["verdict"] = verdict
    return summary


def figures(variants, schedule, out, scene, length_unit):
    """C-Sw curves of both variants, and the gas at several steps (movable: outlines before black, after red)."""
    fig, axes = plot.figure(1, width=4.0, height=3.4)
    for name, variant in variants.items():
        plot.capillary_curve(axes[0], np.array([r.curvature for r in variant.records]),
                             np.array([r.water_saturation for r in variant.records]),
                             np.array([r.percolated for r in variant.records]), label=f"{name} grains")
    axes[0].set_ylabel("curvature C r$_{min}$")
    axes[0].legend(fontsize=8)
    curves = os.path.join(out, "capillary_curves.png")
    plot.save(fig, curves)

    done = len(variants["movable"].records)
    shown = sorted({0, done // 3, (2 * done) // 3, done - 1})
    fig, axes = plot.figure(len(shown) + 1)
    initial = variants["movable"].snapshots[-1][1]
    fixed = variants["fixed"]
    plot.gas_configuration(axes[0], fixed.snapshots[done - 1][0], fixed.solver.grid, fixed.solver.packing,
                           title=f"fixed, C r = {schedule[done - 1]:.2f}",
                           trapped=_trapped(fixed, done - 1))
    movable = variants["movable"]
    for ax, index in zip(axes[1:], shown):
        phi, centres = movable.snapshots[index]
        plot.gas_configuration(ax, phi, movable.solver.grid, movable.solver.packing, centres=initial,
                               moved_centres=centres, trapped=_trapped(movable, index),
                               title=f"movable, C r = {schedule[index]:.2f}")
    gas = os.path.join(out, "gas_configurations.png")
    plot.save(fig, gas)
    return curves, gas


def _trapped(variant, index):
    """Gas of a stored step not connected to the source."""
    gas = variant.snapshots[index][0] < 0
    return gas & ~gas_connected_to_inlet(gas, variant.solver.source_nodes())
