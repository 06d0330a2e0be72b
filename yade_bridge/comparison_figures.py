"""Figures of the fixed against movable comparison (:mod:`yade_bridge.experiment`), from its run files."""
import os

import numpy as np

from lsmpqs import plot
from lsmpqs.connectivity import gas_connected_to_inlet

from .experiment import VARIANTS
from .outcome import UP_AXIS as UP

STAGES = 4  # columns of the configuration figure


def figures(results, out, length_unit, r_min, gamma, sigma_v, sigma_h):
    """Figures for readers from both variants' ``Results`` (by name); returns the paths written (PNG and PDF).

    ``capillary_curves``: Pc (kPa) against Sw for both variants, C r_min on
    the right axis, the confining stresses sigma'_v and sigma'_h dashed,
    the first percolating step starred.  ``gas_configurations``: one row
    per variant, the same ``STAGES`` steps in the columns (same C, same
    view: the part of the domain that holds grains; in 3D two vertical
    sections through the gas source, x-y and z-y, so four rows), Pc in kPa and in
    units of sigma'_v above each column; gas connected to its source orange,
    cut-off gas purple, grains filled by their displacement since the start
    (colour bar, micrometres), their start positions dashed, and a scale
    bar in micrometres.  ``grain_displacements``: the movable grains'
    displacements from the start to the last step both variants completed,
    as arrows from the start positions (micrometres, coloured by length),
    seen along z (x-y) and, in 3D, along x (z-y).  No figure (an empty
    tuple) when a variant has no completed step.
    """
    runs = {name: _snapshots(run) for name, run in results.items()}
    done = min(len(run["steps"]["curvature"]) for run in runs.values())
    if not done:
        return ()
    to_kpa = gamma / length_unit / 1e3          # Pc (kPa) per unit of the solver's curvature
    return (_capillary_curves(runs, out, to_kpa, r_min, gamma, sigma_v, sigma_h)
            + _gas_configurations(runs, done, out, to_kpa, length_unit, r_min, sigma_v)
            + _grain_displacements(runs["movable"], done - 1, out, to_kpa, length_unit))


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
    tops = [(run["steps"]["centres"][k][:, UP] + radii).max() for run in runs.values() for k in shown]
    rows = _rows(grid)
    view_top = min(grid.upper[UP], max(tops) + radii.min())
    width_axis = rows[0][1]
    view = (grid.origin[width_axis], grid.upper[width_axis], grid.origin[UP], view_top)
    aspect = (view[3] - view[2]) / (view[1] - view[0])
    left, right = (0.05 if grid.dim == 2 else 0.08), 0.86   # the colour bar takes the right
    # each panel is as high as its share of the width makes it, so the rows stack without gaps
    fig, axes = plot.figure_grid(len(rows), len(shown), width=2.3, height=2.3 * (right - left) * aspect + 0.1)
    for row_index, (row, (name, across, plane)) in enumerate(zip(axes, rows)):
        run = runs[name]
        for column, (ax, index) in enumerate(zip(row, shown)):
            phi = run["phi"][index]
            gas = phi < 0
            drawn = dict(centres=start, moved_centres=run["steps"]["centres"][index] if name == "movable" else None,
                         trapped=gas & ~gas_connected_to_inlet(gas, run["source"]),
                         displacement=displacement[name][column], norm=norm, view=view)
            if grid.dim == 2:
                plot.gas_configuration(ax, phi, grid, run["packing"], **drawn)
            else:
                position = plot.gas_section(ax, phi, grid, run["packing"], axis=plane,
                                            index=_through(run["source"], plane), up=UP, **drawn)
                ax.set_xlabel("")
            if row_index == 0:
                curvature = run["steps"]["curvature"][index]
                pc = curvature * to_kpa
                ax.set_title(f"$C\\,r_{{min}}$ = {curvature * r_min / length_unit:.2f}\n$P_c$ = {pc:.0f} kPa "
                             f"= {pc * 1e3 / sigma_v:.1f} $\\sigma'_v$", fontsize=8)
            if column == 0:
                label = (f"{name} grains" if grid.dim == 2 else
                         f"{name} grains\n{'xyz'[across]}-y plane, {'xyz'[plane]} = {position * to_um:.1f} $\\mu$m")
                ax.set_ylabel(label, fontsize=9)
                width_um = (view[1] - view[0]) * to_um
                bar = plot.round_length(0.3 * width_um)
                plot.scale_bar(ax, bar / to_um, f"{bar:g} $\\mu$m")
            else:
                ax.set_ylabel("")
    height = fig.get_figheight()
    fig.subplots_adjust(left=left, right=right, bottom=0.4 / height,
                        top=1 - 0.5 / height, wspace=0.05, hspace=0.04)
    plot.displacement_colorbar(fig, axes, norm, "grain displacement ($\\mu$m)")
    plot.phase_legend(fig, loc="lower center", fontsize=7, frameon=False)
    return plot.save(fig, os.path.join(out, "gas_configurations.png"), tight=False)


def _grain_displacements(run, step, out, to_kpa, length_unit):
    """The figure ``grain_displacements`` (see figures) of the movable run after ``step``; the paths written."""
    import matplotlib.colors

    to_um = length_unit * 1e6
    start = run["packing"].centres * to_um
    radii = run["packing"].radii * to_um
    moved = run["steps"]["centres"][step] * to_um - start
    length = np.linalg.norm(moved, axis=1)
    norm = matplotlib.colors.Normalize(0.0, max(1e-12, length.max()))
    grid = run["grid"]
    source = (np.asarray(grid.origin) + grid.spacing * np.mean(np.nonzero(run["source"]), axis=1)) * to_um
    views = [(0, "x")] if start.shape[1] == 2 else [(0, "x"), (2, "z")]
    fig, axes = plot.figure(len(views), width=3.4 if len(views) > 1 else 4.4, height=3.8)
    for ax, (across, name) in zip(axes, views):
        order = np.argsort(length)  # the longest arrows on top
        ax.quiver(start[order, across], start[order, UP], moved[order, across], moved[order, UP],
                  color=plot.displacement_colours(length[order], norm), angles="xy", scale_units="xy", scale=1.0,
                  width=0.006)
        ax.plot(source[across], source[UP], "x", color=plot.GAS, markersize=8, markeredgewidth=2,
                label="where the gas was put")
        lower, upper = np.asarray(grid.origin) * to_um, np.asarray(grid.upper) * to_um
        top = max((start[:, UP] + moved[:, UP] + radii).max(), (start[:, UP] + radii).max())
        ax.set_xlim(lower[across], upper[across])
        ax.set_ylim(lower[UP], min(upper[UP], top + radii.min()))
        ax.set_aspect("equal")
        ax.set_xlabel(f"{name} ($\\mu$m)")
        ax.set_ylabel("y ($\\mu$m)")
        if len(views) > 1:
            ax.set_title(f"seen along {'zx'[views.index((across, name))]}", fontsize=9)
    curvature = run["steps"]["curvature"][step]
    fig.suptitle(f"movable grains' displacement up to $P_c$ = {curvature * to_kpa:.0f} kPa\n"
                 f"(largest {length.max():.2g} $\\mu$m)", fontsize=9)
    axes[0].legend(fontsize=7, loc="upper right")
    fig.subplots_adjust(left=0.1, right=0.9, bottom=0.13, top=0.85, wspace=0.3)
    plot.displacement_colorbar(fig, list(axes), norm, "grain displacement ($\\mu$m)")
    return plot.save(fig, os.path.join(out, "grain_displacements.png"), tight=False)


def _rows(grid):
    """The figure's rows: (variant, horizontal axis, normal of the section plane or None in 2D).

    In 3D the rows are two vertical planes through the gas source, x-y and z-y, each for both variants.
    """
    if grid.dim == 2:
        return [(name, 0, None) for name in VARIANTS]
    return [(name, across, normal) for across, normal in ((0, 2), (2, 0)) for name in VARIANTS]


def _through(source, axis):
    """The node index along ``axis`` through the middle of the gas source."""
    return int(round(np.mean(np.nonzero(source)[axis])))


def _snapshots(results):
    """Steps, phi per step, the source, grid and initial packing of a run's ``Results``."""
    phi = [results.phi(k) for k in range(len(results.curvature))]
    source = results.fields()["gas_source"] < 0
    return {"steps": results.steps, "phi": phi, "source": source, "grid": results.grid, "packing": results.packing}
