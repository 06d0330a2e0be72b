"""What the kinematic cases print and draw of their runs: the table of measures, the C-Sw curves, the gas."""
from lsmpqs import plot
from lsmpqs.connectivity import gas_connected_to_inlet


def fmt(value, spec=".3g"):
    """``value`` formatted by ``spec``; None as '-', right-aligned to the spec's width."""
    if value is not None:
        return format(value, spec)
    width = "".join(c for c in spec.split(".")[0] if c.isdigit())
    return "-".rjust(int(width) if width else 1)


def print_table(runs, title):
    """One line per run with the measures of ``_runs``' module doc."""
    print(f"\n{title}")
    print(f"{'run':<22} {'entry C':>8} {'perc. C':>8} {'max dSw':>8} {'at C':>6} {'final Sw':>8} "
          f"{'area@perc':>9} {'gas vol':>7} {'area/vol':>8} {'tips':>5} {'tips/vol':>8} {'junct':>5} "
          f"{'unconv':>6} {'wall s':>7}")
    for r in runs:
        print(f"{r.label:<22} {fmt(r.entry, '8.2f')} {fmt(r.percolation, '8.2f')} {r.largest_drop:8.3f} "
              f"{r.largest_drop_at:6.2f} {r.final_saturation:8.3f} {fmt(r.area_at_percolation, '9.2f')} "
              f"{r.gas_volume:7.1f} {fmt(r.specific_area_at_percolation, '8.3f')} {r.branches:5d} "
              f"{r.branch_density:8.3f} {r.junctions:5d} {int((~r.converged).sum()):6d} {r.wall_seconds:7.0f}")


def plot_curves(runs, path, title):
    """The C-Sw curves of all runs in one axes, the first percolating steps starred, C > 1/spacing shaded."""
    fig, axes = plot.figure(1, width=4.8, height=3.8)
    for r in runs:
        plot.capillary_curve(axes[0], r.curvature, r.saturation, r.percolated, label=r.label)
    plot.shade_unresolved(axes[0], min(r.grid.spacing for r in runs), unit="1/radius")
    plot.legend_with_percolation(axes[0], fontsize=7)
    axes[0].set_ylabel("curvature $C$ (1/radius)")
    axes[0].set_title(title, fontsize=9)
    plot.save(fig, path)


def plot_configurations(runs, path, section_axis=2):
    """Gas of every run (one row each) at the same steps: the first, and each run's percolation step.

    Columns are steps of the common schedule, so every row is at the same C
    in a column.  Grains where the step left them outlined dark, their start
    positions dashed grey.  3D runs show the middle node plane across
    ``section_axis``.
    """
    shown = sorted({0} | {r.shown_index for r in runs})
    fig, axes = plot.figure_grid(len(runs), len(shown), width=3.0, height=3.2)
    for row, r in zip(axes, runs):
        for ax, index in zip(row, shown):
            phi = r.snapshot(index)
            moved = r.centres[index] if r.movable else None
            when = "percolation" if index == r.percolation_index else ("first step" if index == 0 else "")
            title = f"{r.label}\nC = {r.curvature[index]:.2f}, Sw = {r.saturation[index]:.2f}" \
                    + (f" ({when})" if when else "")
            if r.grid.dim == 2:
                gas = phi < 0
                plot.gas_configuration(ax, phi, r.grid, r.packing, title=title, moved_centres=moved,
                                       trapped=gas & ~gas_connected_to_inlet(gas, r.source))
            else:
                plot.gas_section(ax, phi, r.grid, r.packing, axis=section_axis, title=title, moved_centres=moved)
    fig.tight_layout(rect=(0, 0.4 / fig.get_figheight(), 1, 1))
    plot.phase_legend(fig, loc="lower center", fontsize=7, frameon=False)
    plot.save(fig, path, tight=False)
