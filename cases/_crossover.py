"""The crossover map from a sweep's finished runs: one CSV row per run, the entry curvature, the fracturing number.

Each run of ``cases/fracture.py`` writes its measured outcome last
(``yade_bridge.outcome``: ``outcome.json``); this module reads those files,
so it needs neither yade nor the run files.

Entry curvature C_e
    The curvature (in 1/r_min) at which the gas of the fixed-grain
    variant first spans to the outlet: the capillary entry of the sample
    when grains cannot move.  The fixed variant goes on alone to its
    percolation after the movable one stops, so every run whose schedule
    reaches its entry measures its own C_e; a run whose fixed gas never
    spanned takes the median over the sweep (CSV column ``c_entry_from``).
Fracturing number
    N_f = gamma C_e / (r_min sigma'_v): the capillary entry pressure over
    the confining stress.  Above about 1 the gas pressure that invading
    the pores takes is enough to push the grains apart.  With cohesion,
    N_fc = gamma C_e / (r_min (sigma'_v + c(r_min))), where c(r_min) is the
    bond stress of the smallest grains (c0 r_ref / r_min): a bond holds
    the grains with a tensile stress that adds to the confinement.
Crossover
    For each stress and seed, along r_min: the geometric mean of the
    smallest N_f of a run that fractured and the largest N_f of a run that
    did not, when every fracturing run has the larger N_f (otherwise the
    two overlap, and both are reported).  Runs that failed (a DEM blow-up)
    or did not finish are left out.
"""
import ast
import csv
import json
import os
import shutil

import numpy as np

from lsmpqs import plot
from lsmpqs.pages import write_page
from yade_bridge.outcome import OUTCOME

OUTCOMES = ("fracturing", "capillary invasion", "no invasion", "failed")
STYLE = {"fracturing": ("#d62728", "^"), "capillary invasion": ("#1f77b4", "o"), "no invasion": ("#7f7f7f", "s"),
         "failed": ("black", "x")}
FIELDS = ("description", "r_min_m", "sigma_v_target_Pa", "sigma_v_Pa", "sigma_h_Pa", "seed", "n_grains",
          "voxels_per_r_min", "c_step", "gamma_N_per_m", "cohesion_Pa", "verdict", "c_move", "pc_move_Pa",
          "c_entry_fixed", "pc_entry_fixed_Pa", "c_percolation_movable", "pc_percolation_movable_Pa",
          "max_displacement_m", "median_displacement_m", "uplift_m", "reach_fixed_m", "reach_movable_m",
          "gas_area_movable_m2", "skeleton_length_m", "gas_width_m", "opening_length_m", "opening_width_m",
          "sw_fixed", "sw_movable", "max_displacement_per_r_min", "uplift_per_r_min", "opening_width_per_r_min",
          "c_entry", "c_entry_from", "N_f", "N_fc", "steps", "unsettled_steps", "wall_s", "failure")


def table_lines(path):
    """The lines of a yade-batch table that are not comments or blank: (line number from 1, as yade-batch counts,
    the line's cells); the first is the header."""
    with open(path) as handle:
        return [(number, line.split()) for number, line in enumerate(handle, 1)
                if line.strip() and not line.lstrip().startswith("#")]


def read_table(path):
    """The runs of a yade-batch table: one dict per line, the description as text, the rest as Python literals."""
    (_, header), *runs = table_lines(path)
    return [{name: value if name == "description" else ast.literal_eval(value) for name, value in zip(header, cells)}
            for _, cells in runs]


def run_row(finished):
    """One CSV row (``FIELDS``, SI units and dimensionless numbers) from a run's ``outcome.json`` contents."""
    par, sample, out = finished["parameters"], finished["sample"] or {}, finished["outcome"]
    r = par["r_min"]
    fixed, movable = out.get("fixed", {}), out.get("movable", {})
    metres = {"max_displacement_m": movable.get("max_displacement"),
              "median_displacement_m": movable.get("median_displacement"), "uplift_m": movable.get("uplift"),
              "reach_fixed_m": fixed.get("reach"), "reach_movable_m": movable.get("reach"),
              "skeleton_length_m": movable.get("skeleton_length"), "gas_width_m": movable.get("width"),
              "opening_length_m": movable.get("envelope_height"), "opening_width_m": movable.get("envelope_width")}
    row = {name: None if value is None else value * r for name, value in metres.items()}
    area = movable.get("gas_area")
    seconds = sum(sum(variant.get("time", {}).values()) for variant in (fixed, movable))
    row.update({
        "description": os.path.basename(os.path.normpath(par["out"])), "r_min_m": r,
        "sigma_v_target_Pa": par["sigma_v"], "sigma_v_Pa": sample.get("sigma_v"), "sigma_h_Pa": sample.get("sigma_h"),
        "seed": par["seed"], "n_grains": par["n_grains"], "voxels_per_r_min": par["voxels_per_r_min"],
        "c_step": par["c_step"], "gamma_N_per_m": par["gamma"],
        "cohesion_Pa": sample.get("cohesion_of_r_min"), "verdict": out["verdict"],
        "c_move": movable.get("c_move"), "pc_move_Pa": movable.get("pc_move"),
        "c_entry_fixed": fixed.get("c_percolation"), "pc_entry_fixed_Pa": fixed.get("pc_percolation"),
        "c_percolation_movable": movable.get("c_percolation"),
        "pc_percolation_movable_Pa": movable.get("pc_percolation"),
        "gas_area_movable_m2": None if area is None else area * r ** 2,
        "sw_fixed": fixed.get("water_saturation"), "sw_movable": movable.get("water_saturation"),
        "max_displacement_per_r_min": movable.get("max_displacement"), "uplift_per_r_min": movable.get("uplift"),
        "opening_width_per_r_min": movable.get("envelope_width"), "steps": movable.get("steps"),
        "unsettled_steps": movable.get("unsettled_steps"), "wall_s": seconds,
        "failure": out.get("failure")})
    return row


def add_fracturing_numbers(rows):
    """Fill ``c_entry`` (own or the sweep's median), ``N_f`` and ``N_fc`` (module doc); returns the median C_e."""
    measured = [row["c_entry_fixed"] for row in rows if row["c_entry_fixed"] is not None]
    median = float(np.median(measured)) if measured else None
    for row in rows:
        own = row["c_entry_fixed"]
        row["c_entry"], row["c_entry_from"] = ((own, "own") if own is not None else
                                               (median, "sweep median" if median is not None else "none"))
        if row["c_entry"] is None:
            row["N_f"] = row["N_fc"] = None
            continue
        entry_pressure = row["gamma_N_per_m"] * row["c_entry"] / row["r_min_m"]
        row["N_f"] = entry_pressure / row["sigma_v_target_Pa"]
        row["N_fc"] = None if row["cohesion_Pa"] is None else \
            entry_pressure / (row["sigma_v_target_Pa"] + row["cohesion_Pa"])
    return median


def crossovers(rows, number="N_f"):
    """Per (sigma'_v, seed): (sigma_v, seed, low, high, crossover or None) along r_min (module doc)."""
    found = []
    groups = sorted({(row["sigma_v_target_Pa"], row["seed"]) for row in rows})
    for sigma, seed in groups:
        group = [row for row in rows if (row["sigma_v_target_Pa"], row["seed"]) == (sigma, seed)
                 and row["verdict"] != "failed" and row[number] is not None]
        fracturing = [row[number] for row in group if row["verdict"] == "fracturing"]
        other = [row[number] for row in group if row["verdict"] != "fracturing"]
        if not fracturing or not other:
            continue  # no crossover inside the range of r_min
        low, high = max(other), min(fracturing)
        found.append((sigma, seed, low, high, float(np.sqrt(low * high)) if high > low else None))
    return found


def gather(folder, table, results=None):
    """Write crossover.csv and the figures of the finished runs of ``table``; print the crossover; exit status."""
    planned = read_table(table)
    finished = []
    for run in planned:
        path = os.path.join(run["out"], OUTCOME)
        if os.path.exists(path):
            with open(path) as handle:
                finished.append(json.load(handle))
    print(f"{len(finished)} of {len(planned)} runs finished" +
          ("" if len(finished) == len(planned) else " (the others are left out; run the table again to finish them)"))
    if not finished:
        return 1
    rows = sorted((run_row(run) for run in finished),
                  key=lambda row: (row["sigma_v_target_Pa"], row["r_min_m"], row["seed"]))
    median = add_fracturing_numbers(rows)
    csv_path = os.path.join(folder, "crossover.csv")
    with open(csv_path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, FIELDS)
        writer.writeheader()
        writer.writerows({name: "" if row[name] is None else row[name] for name in FIELDS} for row in rows)
    print(f"written: {csv_path}")
    summary = summary_text(rows, median)
    print(summary)
    paths = map_figure(rows, median, os.path.join(folder, "crossover_map.png"))
    paths += number_figure(rows, os.path.join(folder, "fracturing_number.png"))
    for path in paths:
        print(f"figure: {path}")
    if results:
        page_section(results, folder, rows, summary, paths)
    return 0


def summary_text(rows, median):
    """The crossover in words and a table per run (markdown)."""
    measured = [row["c_entry_fixed"] for row in rows if row["c_entry_fixed"] is not None]
    lines = []
    if measured:
        lines.append(f"Entry curvature of the fixed grains C_e = {median:.2f} / r_min (median of {len(measured)} "
                     f"runs, range {min(measured):.2f} to {max(measured):.2f}).")
    else:
        lines.append("No fixed-grain run percolated: C_e is not measured, and neither N_f nor the line is drawn.")
    counts = {verdict: sum(row["verdict"] == verdict for row in rows) for verdict in OUTCOMES}
    lines.append("Outcomes: " + ", ".join(f"{verdict} {count}" for verdict, count in counts.items() if count) + ".")
    for number, name in (("N_f", "N_f"), ("N_fc", "N_fc (with cohesion)")):
        found = crossovers(rows, number)
        clean = [c for sigma, seed, low, high, c in found if c is not None]
        overlaps = [(sigma, seed, low, high) for sigma, seed, low, high, c in found if c is None]
        if not found:
            lines.append(f"{name}: the outcome does not change along r_min at any stress and seed.")
            continue
        text = (f"{name}: crossover at {np.median(clean):.2g} (median of {len(clean)} stress-seed pairs, "
                f"range {min(clean):.2g} to {max(clean):.2g})" if clean else f"{name}: no clean crossover")
        text += "; per stress: " + "; ".join(
            f"{sigma / 1e3:g} kPa seed {seed}: " + (f"{c:.2g}" if c is not None else f"overlap {low:.2g}-{high:.2g}")
            for sigma, seed, low, high, c in found) + "."
        lines.append(text)
    return "\n\n".join(lines)


def _run_table(rows):
    """Markdown table of the runs, the columns a reader compares."""
    head = ("r_min um", "sigma'_v kPa", "seed", "outcome", "C move", "C_e fixed", "C perc mov", "N_f", "N_fc",
            "max d / r_min", "uplift / r_min", "width / r_min", "Sw mov", "wall s")

    def cell(value, form):
        return "-" if value is None else format(value, form)

    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        lines.append("| " + " | ".join([
            f"{row['r_min_m'] * 1e6:g}", f"{row['sigma_v_target_Pa'] / 1e3:g}", str(row["seed"]), row["verdict"],
            cell(row["c_move"], ".2f"), cell(row["c_entry_fixed"], ".2f"), cell(row["c_percolation_movable"], ".2f"),
            cell(row["N_f"], ".3g"), cell(row["N_fc"], ".3g"), cell(row["max_displacement_per_r_min"], ".2f"),
            cell(row["uplift_per_r_min"], ".2f"),
            cell(row["opening_width_per_r_min"], ".2f"), cell(row["sw_movable"], ".3f"),
            f"{row['wall_s']:.0f}"]) + " |")
    return "\n".join(lines)


def page_section(results, folder, rows, summary, paths):
    """Write the section of ``results``/crossover.md for this sweep, figures copied beside the page."""
    first = rows[0]
    heading = (f"{len({r['r_min_m'] for r in rows})} r_min x {len({r['sigma_v_target_Pa'] for r in rows})} sigma'_v"
               f" x {len({r['seed'] for r in rows})} seeds, {first['n_grains']} grains, "
               f"{first['voxels_per_r_min']} voxels per r_min, C step {first['c_step']}")
    os.makedirs(results, exist_ok=True)
    names = []
    for path in paths:
        if path.endswith(".png"):
            name = f"crossover_{first['n_grains']}grains_{os.path.basename(path)}"
            shutil.copy(path, os.path.join(results, name))
            names.append(name)
    csv_name = f"crossover_{first['n_grains']}grains.csv"
    shutil.copy(os.path.join(folder, "crossover.csv"), os.path.join(results, csv_name))
    figures = "\n\n".join(f"![{name}]({name})" for name in names)
    text = f"{summary}\n\n{figures}\n\n{_run_table(rows)}\n\nEvery column of every run: [{csv_name}]({csv_name})."
    path = write_page(results, "crossover", "Fracturing or capillary invasion: the crossover map", ABOUT,
                      {heading: text})
    print(f"written: {path}")


ABOUT = """Sweeps of the coupled case `cases/fracture.py` over r_min and sigma'_v (two or more seeds per point), run
and gathered by `cases/crossover.py` (see [the crossover page](../crossover.md)); each section is written by
`python3 cases/crossover.py gather FOLDER --results docs/results` from the runs' `outcome.json` files.  *C move*:
the first curvature (1/r_min) at which a movable grain had moved more than 0.5 r_min; *C_e fixed* and *C perc mov*:
the first percolating step of the fixed and the movable variant; *N_f* = gamma C_e / (r_min sigma'_v), *N_fc* the
same with the smallest grains' bond stress added to sigma'_v; *max d*, *uplift* (mean rise of the grains that
started in the top fifth of the sample) and *width* of the movable variant at its last step (the width of its
opening: the gas with the grains inside it filled in, its area over its height); *wall s*: both variants'
interface, forces, DEM and I/O seconds."""


def _legend(ax, rows, target=None, **kwargs):
    """Legend (on ``target``, default ``ax``) of the outcomes present and of what ``ax`` labels."""
    for verdict in OUTCOMES:
        if any(row["verdict"] == verdict for row in rows):
            colour, marker = STYLE[verdict]
            ax.scatter([], [], color=colour, marker=marker, label=verdict)
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: labels[i] not in OUTCOMES)  # outcomes first
    return (target or ax).legend([handles[i] for i in order], [labels[i] for i in order], fontsize=7, **kwargs)


def _marker(row):
    """scatter() style of a run: colour and shape by its verdict."""
    colour, marker = STYLE[row["verdict"]]
    return dict(marker=marker, color=colour, linewidths=0)


def map_figure(rows, median, path):
    """Outcome over (r_min, sigma'_v), seeds side by side, with the line gamma C_e / r_min = sigma'_v."""
    fig, axes = plot.figure(1, width=5.4, height=5.2)
    ax = axes[0]
    seeds = sorted({row["seed"] for row in rows})
    for row in rows:
        offset = 1.15 ** (seeds.index(row["seed"]) - (len(seeds) - 1) / 2)  # seeds side by side
        ax.scatter(row["r_min_m"] * 1e6 * offset, row["sigma_v_target_Pa"] / 1e3, s=40, zorder=3, **_marker(row))
    if median is not None:
        gamma = rows[0]["gamma_N_per_m"]
        r = np.geomspace(min(row["r_min_m"] for row in rows) / 2, max(row["r_min_m"] for row in rows) * 2, 50)
        ax.plot(r * 1e6, gamma * median / r / 1e3, color="black", linewidth=1,
                label=f"$\\gamma C_e / r_{{min}} = \\sigma'_v$ ($C_e$ = {median:.2f}/r$_{{min}}$)")
        bonded = [row for row in rows if row["cohesion_Pa"]]
        if bonded:
            c_ref = bonded[0]["cohesion_Pa"] * bonded[0]["r_min_m"]  # c0 r_ref: c(r) = c_ref / r
            sigma = (gamma * median - c_ref) / r
            ax.plot(r * 1e6, np.where(sigma > 0, sigma, np.nan) / 1e3, color="black", linewidth=1, linestyle="--",
                    label="the same with cohesion: $\\gamma C_e / r_{min} = \\sigma'_v + c(r_{min})$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    stresses = [row["sigma_v_target_Pa"] / 1e3 for row in rows]
    ax.set_ylim(min(stresses) / 3, max(stresses) * 3)
    ax.set_xlabel("smallest grain radius $r_{min}$ ($\\mu$m)")
    ax.set_ylabel("vertical effective stress $\\sigma'_v$ (kPa)")
    ax.set_title(f"gas into a compacted sediment, {rows[0]['n_grains']} grains, seeds {', '.join(map(str, seeds))} "
                 "side by side", fontsize=9)
    _legend(ax, rows, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    return list(plot.save(fig, path))


def number_figure(rows, path):
    """Outcome against N_f and N_fc, one row of markers per stress, the crossovers marked."""
    fig, axes = plot.figure(2, width=3.6, height=4.0)
    stresses = sorted({row["sigma_v_target_Pa"] for row in rows})
    for ax, (number, title) in zip(axes, (("N_f", "$N_f = \\gamma C_e / (r_{min} \\sigma'_v)$"),
                                          ("N_fc", "$N_{fc} = \\gamma C_e / (r_{min} (\\sigma'_v + c))$"))):
        for row in rows:
            if row[number] is not None:
                level = stresses.index(row["sigma_v_target_Pa"]) + 0.12 * (row["seed"] - 1.5)
                ax.scatter(row[number], level, s=36, zorder=3, **_marker(row))
        for sigma, seed, low, high, crossover in crossovers(rows, number):
            if crossover is not None:
                level = stresses.index(sigma) + 0.12 * (seed - 1.5)
                ax.plot([crossover] * 2, [level - 0.1, level + 0.1], color="black", linewidth=1.5)
        ax.axvline(1.0, color="grey", linewidth=0.8, linestyle=":")
        ax.set_xscale("log")
        ax.set_yticks(range(len(stresses)), [f"{s / 1e3:g}" for s in stresses])
        ax.set_ylim(-0.6, len(stresses) - 0.4)
        ax.set_xlabel(title)
        ax.set_ylabel("$\\sigma'_v$ (kPa)")
    axes[0].plot([], [], color="black", linewidth=1.5, label="crossover (per seed)")
    _legend(axes[0], rows, target=fig, loc="lower center", ncol=3)
    fig.subplots_adjust(left=0.1, right=0.97, top=0.95, bottom=0.27, wspace=0.3)
    return list(plot.save(fig, path, tight=False))
