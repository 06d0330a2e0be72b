"""Figures of the fixed against movable comparison (:mod:`yade_bridge.experiment`), from its run files."""
import os

import numpy as np

from lsmpqs import plot
from lsmpqs.connectivity import gas_connected_to_inlet

from .experiment import VARIANTS

STAGES = 4  # columns of the configuration figure


def figures(results, out, length_unit, r_min, gamma, sigma_v, sigma_h):
    """Figures for readers from both variants' ``Results`` (by name); returns the paths written (PNG and PDF).

    ``capillary_curves``: Pc (kPa) against Sw for both variants, C r_min on
    the right axis, the confining stresses sigma'_v and sigma'_h dashed,
    the first percolating step starred.  ``gas_configurations``: one row
    per variant, the same ``STAGES`` steps in the columns (same C, same
    view: the part of the domain that holds grains), Pc in kPa and in
    units of sigma'_v above each column; gas connected to its source orange,
    cut-off gas purple, grains filled by their displacement since the start
    (colour bar, micrometres), their start positions dashed, and a scale
    bar in micrometres.  No figure (an empty tuple) when a variant has no
    completed step.
    """
    runs = {name: _snapshots(run) for name, run in results.items()}
    done = min(len(run["steps"]["curvature"]) for run in runs.values())
    if not done:
        return ()
    to_kpa = gamma / length_unit / 1e3          # Pc (kPa) per unit of the solver's curvature
    return (_capillary_curves(runs, out, to_kpa, r_min, gamma, sigma_v, sigma_h)
            + _gas_configurations(runs, done, out, to_kpa, length_unit, r_min, sigma_v))


def _capillary_curves(runs, out, to_kpa, r_min, gamma, sigma_v, sigma_h):
    """The figure ``capillary_curves`` (see figures); the paths written."""
    fig, axes = plot.figure(1, width=4.8, height=3.8)
    ax = axes[0]
    for name, run in runs.items():
        steps = run["steps"]
        plot.capillary_curve(ax, steps["curvature"] * to_kpa, steps["water_saturation"], steps["percolated"],
                             label=f"{name} grains")
    for stress, name, style in ((sigma_v, "\\sigma'_v", "--"), (sigma_h, "\\sigma'_h", ":")):
        ax.axhline(stress / 1e3, color="black", linewidth=0.8, linestyle=style,
                   label=f"${name}$ = {stress / 1e3:.1f} kPa")
    ax.set_ylabel("capillary pressure $P_c$ (kPa)")
    ax.set_ylim(bottom=0)
    right = ax.secondary_yaxis("right", functions=(lambda pc: pc * 1e3 * r_min / gamma,
                                                   lambda c: c * gamma / (1e3 * r_min)))
    right.set_ylabel("curvature $C\\,r_{min}$")
    ax.set_title(f"gas injection, r$_{{min}}$ = {r_min * 1e6:g} $\\mu$m, $\\gamma$ = {gamma:g} N/m", fontsize=9)
    plot.legend_with_percolation(ax, fontsize=7, loc="center left")
    return plot.save(fig, os.path.join(out, "capillary_curves.png"))


def _gas_configurations(runs, done, out, to_kpa, length_unit, r_min, sigma_v):
    """The figure ``gas_configurations`` (see figures) of the first ``done`` steps; the paths written."""
    import matplotlib.colors

    to_um = length_unit * 1e6                   # micrometres per solver length unit
    shown = sorted({int(round(k)) for k in np.linspace(0, done - 1, min(STAGES, done))})
    start = runs["movable"]["packing"].centres
    radii = runs["movable"]["packing"].radii
    displacement = {name: [np.linalg.norm(run["steps"]["centres"][k] - start, axis=1) * to_um for k in shown]
                    for name, run in runs.items()}
    norm = matplotlib.colors.Normalize(0.0, max(1e-12, max(d.max() for d in displacement["movable"])))
    grid = runs["movable"]["grid"]
    tops = [(run["steps"]["centres"][k][:, 1] + radii).max() for run in runs.values() for k in shown]
    view = (grid.origin[0], grid.upper[0], grid.origin[1], min(grid.upper[1], max(tops) + radii.min()))
    aspect = (view[3] - view[2]) / (view[1] - view[0])
    fig, axes = plot.figure_grid(len(VARIANTS), len(shown), width=2.3, height=2.3 * aspect)
    for row, name in zip(axes, VARIANTS):
        run = runs[name]
        for column, (ax, index) in enumerate(zip(row, shown)):
            phi = run["phi"][index]
            gas = phi < 0
            curvature = run["steps"]["curvature"][index]
            plot.gas_configuration(ax, phi, grid, run["packing"], centres=start,
                                   moved_centres=run["steps"]["centres"][index] if name == "movable" else None,
                                   trapped=gas & ~gas_connected_to_inlet(gas, run["source"]),
                                   displacement=displacement[name][column], norm=norm, view=view)
            if name == VARIANTS[0]:
                pc = curvature * to_kpa
                ax.set_title(f"$C\\,r_{{min}}$ = {curvature * r_min / length_unit:.2f}\n$P_c$ = {pc:.0f} kPa "
                             f"= {pc * 1e3 / sigma_v:.1f} $\\sigma'_v$", fontsize=8)
            if column == 0:
                ax.set_ylabel(f"{name} grains", fontsize=9)
                width_um = (view[1] - view[0]) * to_um
                bar = plot.round_length(0.3 * width_um)
                plot.scale_bar(ax, bar / to_um, f"{bar:g} $\\mu$m")
    height = fig.get_figheight()
    fig.subplots_adjust(left=0.05, right=0.86, bottom=0.4 / height, top=1 - 0.5 / height, wspace=0.05, hspace=0.04)
    plot.displacement_colorbar(fig, axes, norm, "grain displacement ($\\mu$m)")
    plot.phase_legend(fig, loc="lower center", fontsize=7, frameon=False)
    return plot.save(fig, os.path.join(out, "gas_configurations.png"), tight=False)


def _snapshots(results):
    """Steps, phi per step, the source, grid and initial packing of a run's ``Results``."""
    phi = [results.phi(k) for k in range(len(results.curvature))]
    source = results.fields()["gas_source"] < 0
    return {"steps": results.steps, "phi": phi, "source": source, "grid": results.grid, "packing": results.packing}
