"""What the kinematic cases print and draw of their runs: the table of measures, the C-Sw curves, the gas.

The table is made of ``RUN_COLUMNS``, printed by ``print_table`` and written
as markdown by ``run_table`` (the case's section of the results page,
``_page``).
"""
from lsmpqs import plot
from lsmpqs.connectivity import gas_connected_to_inlet
from lsmpqs.pages import Column, markdown_table, printed_header, printed_row


def fmt(value, spec=".3g"):
    """``value`` formatted by ``spec``; None (a run without that measure) as '-'."""
    return "-" if value is None else format(value, spec)


RUN_COLUMNS = [   # the measures of ``_runs``' module doc, one row per Run
    Column("run", 22, lambda r: r.label, "<"),
    Column("entry C", 8, lambda r: fmt(r.entry, ".2f")),
    Column("perc. C", 8, lambda r: fmt(r.percolation, ".2f")),
    Column("max dSw", 8, lambda r: f"{r.largest_drop:.3f}"),
    Column("at C", 6, lambda r: f"{r.largest_drop_at:.2f}"),
    Column("final Sw", 8, lambda r: f"{r.final_saturation:.3f}"),
    Column("area@perc", 9, lambda r: fmt(r.area_at_percolation, ".2f")),
    Column("gas vol", 7, lambda r: f"{r.gas_volume:.1f}"),
    Column("area/vol", 8, lambda r: fmt(r.specific_area_at_percolation, ".3f")),
    Column("tips", 5, lambda r: f"{r.branches:d}"),
    Column("tips/vol", 8, lambda r: f"{r.branch_density:.3f}"),
    Column("junct", 5, lambda r: f"{r.junctions:d}"),
    Column("unconv", 6, lambda r: f"{int((~r.converged).sum()):d}"),
    Column("wall s", 7, lambda r: f"{r.wall_seconds:.0f}"),
]


def print_table(runs, title):
    """Print ``title`` and one line per run in the columns of ``RUN_COLUMNS``."""
    print(f"\n{title}")
    print(printed_header(RUN_COLUMNS))
    for r in runs:
        print(printed_row(RUN_COLUMNS, r))


def run_table(runs):
    """The table of ``print_table`` as markdown."""
    return markdown_table(RUN_COLUMNS, runs)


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
            gas = phi < 0
            trapped = gas & ~gas_connected_to_inlet(gas, r.source)
            if r.grid.dim == 2:
                plot.gas_configuration(ax, phi, r.grid, r.packing, title=title, moved_centres=moved, trapped=trapped)
            else:
                plot.gas_section(ax, phi, r.grid, r.packing, axis=section_axis, title=title, moved_centres=moved,
                                 trapped=trapped)
    fig.tight_layout(rect=(0, 0.4 / fig.get_figheight(), 1, 1))
    plot.phase_legend(fig, loc="lower center", fontsize=7, frameon=False)
    plot.save(fig, path, tight=False)
