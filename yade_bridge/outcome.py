"""What a coupled run did: the measured outcome of fixed against movable grains, and its file ``outcome.json``.

Read from the run files' ``Results`` only, so this module does not need
yade: :mod:`yade_bridge.experiment` runs the variants and calls
``report``; the case writes the outcome last (``write_outcome``), and a
sweep gathers the outcomes of its runs (``cases/crossover.py``) in any
Python.
"""
import json
import os
import uuid

import numpy as np

from lsmpqs.connectivity import gas_connected_to_inlet
from lsmpqs.patterns import envelope, gas_pattern

FAILURE = "failure"      # run-file attribute: why the variant stopped without a physical result
OUTCOME = "outcome.json"  # a finished run's parameters, sample and outcome (``write_outcome``)


def timing(results):
    """Seconds a run's steps spent in the interface, forces, grain motion (DEM) and I/O (from its ``Results``)."""
    steps, io = results.steps, float(results.attributes.get("io_seconds", 0.0))
    return {"interface": float(steps["wall_seconds"].sum()), "forces": float(steps["forces_seconds"].sum()),
            "dem": float(steps["motion_seconds"].sum()), "io": io}


def _pattern(result, step, closing):
    """Gas pattern after completed ``step`` of a run (from its ``Results``; -1: the last), and its envelope.

    The envelope (``lsmpqs.patterns``) of the gas connected to the source,
    closed by a disk of radius ``closing`` (packing length unit).
    """
    fields = result.fields()
    gas = fields["phi"] < 0 if step in (-1, len(result.curvature) - 1) else result.phi(step) < 0
    source = fields["gas_source"] < 0
    spacing = result.grid.spacing
    hull = envelope(gas_connected_to_inlet(gas, source), round(closing / spacing))
    return gas_pattern(gas, source, spacing), hull


FURTHER = 2.0        # r_min: gas that reaches this much further than where it started has invaded
DISPLACED = 0.5      # r_min: a grain, or the sample's top, moved this far has been pushed, not jostled
TOP_FRACTION = 0.2   # the uplift is that of the grains that started in this top fraction of the sample
UP_AXIS = 1          # the cases' vertical axis (their outlet is y+)
ENVELOPE_RADIUS = 2.0  # r_min: the gas's envelope is closed by a disk as large as the largest grains
# per dimension, what the gas fills (r_min^d) and what that over a length is: mean width, or mean cross-section
SIZE = {2: ("area", "width"), 3: ("volume", "section")}


def report(results, length_unit, r_min, log=print):
    """Print the effects, the time split and the outcome of both variants; returns the outcome as a dict.

    Read from the ``Results`` of both variants (by name).  Lengths are printed in
    ``r_min`` (m), the smallest grain radius.  Outcome: 'failed' when a
    variant stopped on a DEM failure (its run file's ``failure`` attribute
    says why; the steps before it are kept, but they are not a result);
    otherwise 'fracturing' when, before the capillary entry, the movable
    gas reached ``FURTHER`` beyond the fixed gas and the grains made room
    for it by lifting the overburden (the uplift, below, above
    ``DISPLACED`` r_min: the lateral walls are fixed, so an opening of area
    A in a sample of width W lifts it by about A / W, while grains that
    only rearrange lift nothing): at the last step both variants completed
    before the fixed gas first spanned (``compared_at``, its curvature);
    'capillary invasion' when the gas of either variant reached further
    than ``FURTHER`` by the last step both completed; 'no invasion'
    otherwise.  (After the movable variant stops, the fixed one goes on
    alone to its percolation, which only its entry curvature counts.)

    The dict has, per variant (``measures`` at the last step both completed): the gas's reach, area,
    skeleton tips and length and mean width (area over length), its
    envelope's area, height (extent along ``UP_AXIS``) and mean width (area
    over height; the envelope closed by a disk of ``ENVELOPE_RADIUS``),
    trapped area, grain displacements (largest and median) and uplift (the mean
    vertical displacement of the grains that started in the top
    ``TOP_FRACTION`` of the sample), all in r_min and r_min^2 (in 3D
    volumes in r_min^3 and mean cross-sections in r_min^2 instead of areas
    and widths, named by ``SIZE``: 'gas_volume', 'section', ...); the
    curvature (1/r_min) and Pc (Pa) of the first step at which a grain had
    moved more than ``DISPLACED`` and of the first percolating step (None
    when none did); Sw, steps, the steps that ended with grains still
    moving (``yade_bridge.coupling``) and the time split; and 'verdict'.
    """
    summary, failures = {}, {}
    for name, result in results.items():
        if FAILURE in result.attributes:
            failures[name] = str(result.attributes[FAILURE])
    common = min(len(result.curvature) for result in results.values())
    for name in results:
        steps, effects = results[name].steps, json.loads(results[name].attributes["effects"])
        log(f"{name:>7}: effects {', '.join(effects)}")
        if not len(steps["curvature"]):
            if failures:
                log(f"{name:>7}: no completed step")
                continue
            raise RuntimeError(f"{results[name].path} has no completed step")
        summary[name] = m = measures(results[name], length_unit, r_min, max(common, 1) - 1)
        m["effects"] = effects
        size, dim = SIZE[results[name].grid.dim][0], results[name].grid.dim
        log(f"{name:>7}: after {max(common, 1)} steps the gas reaches {m['reach']:.1f} r_min from "
            f"where it was put, {size} {m['gas_' + size]:.1f} r_min^{dim}, {m['branches']} skeleton tips, "
            f"trapped gas {m['trapped_' + size]:.2f} r_min^{dim}; largest grain displacement "
            f"{m['max_displacement']:.2f} r_min; percolated: {m['percolated']}"
            + ("" if m["c_percolation"] is None else f" (first at C r_min {m['c_percolation']:g})"))
        t = m["time"]
        log(f"{name:>7}: time interface {t['interface']:.1f} s, forces {t['forces']:.1f} s, DEM {t['dem']:.1f} s, "
            f"I/O {t['io']:.1f} s")
    if failures:
        why = "; ".join(f"{name} grains: {message}" for name, message in failures.items())
        log(f"outcome: failed ({why})")
        summary.update(verdict="failed", failure=why)
        return summary
    entry = np.flatnonzero(results["fixed"].steps["percolated"][:common])
    before = max((entry[0] if len(entry) else common) - 1, 0)  # the last common step before the fixed gas spans
    fixed, movable = (summary[name] if before == max(common, 1) - 1 else
                      measures(results[name], length_unit, r_min, before) for name in ("fixed", "movable"))
    stays = fixed["reach"] < FURTHER
    further = movable["reach"] > fixed["reach"] + FURTHER
    lifted = movable["uplift"] > DISPLACED
    if further and lifted:
        verdict = "fracturing"
    elif max(summary["fixed"]["reach"], summary["movable"]["reach"]) > FURTHER:
        verdict = "capillary invasion"
    else:
        verdict = "no invasion"
    where = (f"at C r_min {fixed['curvature']:g}" +
             (", the last step before the fixed gas spans" if len(entry) else ""))
    log(f"check: fixed grains keep the gas near its start (reach < {FURTHER} r_min) {where}: {yes_no(stays)}")
    log(f"check: movable grains take the gas further (> {FURTHER} r_min beyond fixed) {where}: {yes_no(further)}")
    log(f"check: the grains lift the overburden (top fifth up by > {DISPLACED} r_min, now {movable['uplift']:.2f}) "
        f"{where}: {yes_no(lifted)}")
    log(f"outcome: {verdict}")
    summary.update(verdict=verdict, compared_at=fixed["curvature"])
    return summary


def measures(result, length_unit, r_min, step=-1):
    """The measured quantities of one variant's run (``report``'s dict entry), from its ``Results``.

    The gas and the grains are those after completed ``step`` (-1: the
    last); the curvatures of the first grain move and of percolation are
    over all the run's steps.
    """
    scale = length_unit / r_min
    steps = result.steps
    start, centres = result.packing.centres, steps["centres"][step]
    displacement = np.linalg.norm(steps["centres"] - start, axis=2) * scale   # (steps, grains), r_min
    height = start[:, UP_AXIS]
    top = height >= height.max() - TOP_FRACTION * (height.max() - height.min())
    pc = result.capillary_pressure(length_unit, result.scene.gamma)
    curvature = result.curvature * r_min / length_unit
    moved = np.flatnonzero(displacement.max(axis=1) > DISPLACED)
    percolated = np.flatnonzero(steps["percolated"])
    pattern, hull = _pattern(result, step, ENVELOPE_RADIUS * r_min / length_unit)
    length = pattern.length * scale
    size, across = SIZE[hull.ndim]
    gas, hull_size = pattern.volume * scale ** hull.ndim, float(hull.sum()) * (result.grid.spacing * scale) ** hull.ndim
    rows = np.moveaxis(hull, UP_AXIS, 0).reshape(hull.shape[UP_AXIS], -1).any(axis=1)
    hull_height = float(rows.sum()) * result.grid.spacing * scale
    return {"curvature": float(curvature[step]), "pc": float(pc[step]),
            "reach": pattern.reach * scale, "branches": pattern.branches, f"gas_{size}": gas,
            "skeleton_length": length, across: gas / length if length else 0.0,
            f"envelope_{size}": hull_size, "envelope_height": hull_height,
            f"envelope_{across}": hull_size / hull_height if hull_height else 0.0,
            f"trapped_{size}": pattern.trapped_volume * scale ** hull.ndim,
            "percolated": bool(steps["percolated"][step]),
            "max_displacement": float(displacement[step].max()),
            "median_displacement": float(np.median(displacement[step])),
            "uplift": float((centres[top, UP_AXIS] - start[top, UP_AXIS]).mean() * scale),
            "c_move": _at(curvature, moved), "pc_move": _at(pc, moved),
            "c_percolation": _at(curvature, percolated), "pc_percolation": _at(pc, percolated),
            "water_saturation": float(steps["water_saturation"][step]),
            "unsettled_steps": int((~steps["settled"]).sum()) if "settled" in steps else 0,
            "steps": len(steps["curvature"]), "time": timing(result)}


def _at(values, indices):
    """values[indices[0]] as a float, None when ``indices`` is empty."""
    return float(values[indices[0]]) if len(indices) else None


def write_outcome(out, parameters, sample, outcome):
    """Write ``out``/outcome.json: the run's parameters, its sample's measured stresses and ``report``'s outcome.

    It is written last, under a name of its own and then renamed: a run
    folder with this file is finished (``finished_outcome``), one without
    it can be resumed.  Sweeps gather these files (``cases/crossover.py``).
    """
    path = os.path.join(out, OUTCOME)
    partial = f"{path}.{os.getpid()}-{uuid.uuid4().hex}.partial"
    with open(partial, "w") as stream:
        json.dump({"parameters": parameters, "sample": sample, "outcome": outcome}, stream, indent=1)
    os.replace(partial, path)
    return path


def finished_outcome(out):
    """The contents of ``out``/outcome.json (``write_outcome``), or None when the run there has not finished."""
    path = os.path.join(out, OUTCOME)
    if not os.path.exists(path):
        return None
    with open(path) as stream:
        return json.load(stream)


def yes_no(flag):
    """'yes' or 'no'."""
    return "yes" if flag else "no"
