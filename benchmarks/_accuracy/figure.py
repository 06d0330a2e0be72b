"""The figure: error against wall time for each problem, one curve per knob, the Pareto front marked."""
import numpy as np

PANELS = [(("throat2d",), "entry", "2D throat: |entry C error| vs 1/h (bisection floor 0.12 %)"),
          (("throat2d_angle",), "entry", "2D throat at 30 degrees: |entry C error| vs the circular meniscus"),
          (("throat3d",), "entry", "3D throat: |entry C error| vs MS-P (converged level set lies below)"),
          (("pack3d",), "mean_dSw", "3D pack: mean |dSw| vs finest (6 voxels/radius)"),
          (("throat2d", "pack3d"), "force_err", "forces: rel. RMS vs finest (o 2D throat, s 3D pack)")]
FLOOR = 1e-5            # errors below this are drawn at it (log axes)


def plotted_error(row, metric):
    """The error a row is drawn at: for entries, the solver's own, or the schedule's for the curvature step."""
    if metric == "entry":   # the curvature step limits what a user can tell; the others, the solver
        value = row["mid_err"] if row["knob"] == "curvature_step" else row["entry_err"]
        return abs(value)
    return row[metric]


def pareto(points):
    """Points not beaten in both wall time and error, sorted by wall time."""
    front, best = [], np.inf
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


def plot(rows, path):
    """Draw the panels of ``PANELS`` from ``rows`` (two rows of three, the last left empty) and save them to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(15.5, 8.5))
    for ax in axes.ravel()[len(PANELS):]:
        ax.axis("off")
    colours = {}
    for ax, (cases, metric, title) in zip(axes.ravel(), PANELS):
        for case in cases:
            draw_case(ax, rows, case, metric, colours, several=len(cases) > 1, front_label=case == cases[0])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time, s")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.suptitle("Accuracy against cost (one knob at a time; star = default; curvature_step plotted with "
                 "the middle of the schedule's bracket)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def draw_case(ax, rows, case, metric, colours, several, front_label):
    """One problem on ``ax``: a curve per knob through the default (star), and the problem's Pareto front.

    ``colours`` holds a colour per knob across panels; ``several``: more than
    one problem shares the panel (labels name it); ``front_label``: label the front.
    """
    sel = [r for r in rows if r["case"] == case and r["knob"] != "reference"]
    default = next((r for r in sel if r["knob"] == "default"), None)
    if default is None:
        return
    points = []
    for knob in dict.fromkeys(r["knob"] for r in sel if r["knob"] != "default"):
        group = sorted([r for r in sel if r["knob"] == knob] + [default], key=lambda r: r["wall_s"])
        drawn = [(r, r["wall_s"], max(plotted_error(r, metric), FLOOR)) for r in group
                 if np.isfinite(plotted_error(r, metric))]
        if not drawn:
            continue
        colour = colours.setdefault(knob, f"C{len(colours)}")
        ax.plot([t for _, t, _ in drawn], [e for _, _, e in drawn], marker="o" if case.startswith("throat") else "s",
                color=colour, label=f"{knob} ({case})" if several else knob, alpha=0.8)
        for r, t, e in drawn:
            if r["knob"] != "default":
                ax.annotate(r["value"], (t, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
        points += [(t, e) for _, t, e in drawn]
    e = plotted_error(default, metric)
    if np.isfinite(e):
        ax.plot([default["wall_s"]], [max(e, FLOOR)], "k*", ms=12, zorder=5)
    front = pareto(points)   # per problem: errors of different problems are not comparable
    if front:
        ax.step(*zip(*front), where="post", color="k", lw=1, ls="--", label="Pareto front" if front_label else None)
        ax.plot(*zip(*front), "o", mfc="none", mec="k", ms=11)
