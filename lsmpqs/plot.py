"""Figures of runs: capillary pressure curves and 2D gas configurations (matplotlib, optional)."""
import os

import numpy as np


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise ImportError("figures need matplotlib: apt-get install python3-matplotlib or pip install matplotlib") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# Colours that stay apart for colour-blind readers (Okabe-Ito), on white water and grey grains
GAS = "#e69f00"          # gas connected to its source (Okabe-Ito orange, as in the ParaView screenshot)
CUT_OFF_GAS = "#cc79a7"  # gas cut off from its source (Okabe-Ito reddish purple)
GRAIN_OUTLINE = "#404040"
START_OUTLINE = "#9a9a9a"  # where the grains were at the start (dashed)
DISPLACEMENT_MAP = "Greys"


def capillary_curve(ax, curvature, water_saturation, percolated=None, label=None, **style):
    """Drainage or imbibition curve: C (or Pc) against Sw, the first percolating step starred."""
    line, = ax.plot(water_saturation, curvature, marker="o", markersize=3, label=label, **style)
    if percolated is not None and np.any(percolated):
        first = int(np.argmax(percolated))
        ax.plot(water_saturation[first], curvature[first], marker="*", markersize=12, color=line.get_color(),
                linestyle="none")
    ax.set_xlabel("water saturation $S_w$")
    ax.set_ylabel("curvature $C$ (1/length)")
    ax.set_xlim(-0.02, 1.02)
    return line


def legend_with_percolation(ax, **kwargs):
    """The axes' legend plus one entry for the star that marks each curve's first percolating step, if any is."""
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    if any(line.get_marker() == "*" for line in ax.get_lines()):
        handles.append(Line2D([], [], marker="*", markersize=10, color="black", linestyle="none"))
        labels.append("first step that percolates")
    return ax.legend(handles, labels, **kwargs)


def shade_unresolved(ax, spacing, unit="1/length"):
    """Shade curvatures above 1/spacing, where no meniscus can rest on the grid (resolution.check_schedule)."""
    limit = 1.0 / spacing
    top = max(ax.get_ylim()[1], limit)
    if limit < top:
        ax.axhspan(limit, top, color="#dddddd", zorder=0, label=f"C > 1/spacing = {limit:.3g} {unit}")
        ax.set_ylim(top=top)


def gas_configuration(ax, phi, grid, packing, title=None, centres=None, moved_centres=None, trapped=None,
                      displacement=None, norm=None, view=None):
    """A 2D configuration: gas orange, gas cut off from its source purple, water white, grains outlined.

    ``trapped`` (bool on the grid) is the cut-off gas.  Grains are drawn
    where ``moved_centres`` puts them (default ``centres``, default the
    packing's), their start positions dashed grey when they moved.  With
    ``displacement`` (per grain, in ``norm``'s units), grains are filled in
    greys by it, light for none.  ``view`` is (x0, x1, y0, y1), default the grid.
    """
    start = packing.centres if centres is None else centres
    moved = None if moved_centres is None else (moved_centres, packing.radii)
    _draw_plane(ax, phi, trapped, (*grid.origin, *grid.upper), (start, packing.radii), moved, displacement, norm,
                view, title)


def _draw_plane(ax, phi, trapped, corners, start, moved, displacement, norm, view, title):
    """Draw a plane of phi (node axes as the figure's x, y) and grain circles.

    ``corners`` (x0, y0, x1, y1) of the plane's nodes; ``start`` and ``moved``
    are (centres, radii) of the circles at the start and now (``moved`` None:
    the grains did not move); ``displacement`` is per circle of the grains
    drawn now.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Circle

    x0, y0, x1, y1 = corners
    phase = (phi < 0).astype(int)
    if trapped is not None:
        phase[trapped & (phi < 0)] = 2
    ax.imshow(phase.T, origin="lower", extent=(x0, x1, y0, y1), cmap=ListedColormap(["white", GAS, CUT_OFF_GAS]),
              vmin=0, vmax=2, interpolation="nearest")
    if moved is not None:
        for c, r in zip(*start):
            ax.add_patch(Circle(c, r, fill=False, color=START_OUTLINE, linewidth=0.4, linestyle="--"))
    faces = None if displacement is None else displacement_colours(displacement, norm)
    for k, (c, r) in enumerate(zip(*(start if moved is None else moved))):
        face = "none" if faces is None else faces[k]
        ax.add_patch(Circle(c, r, facecolor=face, edgecolor=GRAIN_OUTLINE, linewidth=0.5,
                            alpha=0.85 if displacement is not None else 1.0))
    view = (x0, x1, y0, y1) if view is None else view
    ax.set_xlim(view[0], view[1])
    ax.set_ylim(view[2], view[3])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def phase_legend(fig, **kwargs):
    """One legend for the figure: gas, cut-off gas, water, grains (in one row on a wide figure, else three columns)."""
    from matplotlib.patches import Patch

    handles = [Patch(facecolor=GAS, label="gas connected to its source"),
               Patch(facecolor=CUT_OFF_GAS, label="gas cut off from its source"),
               Patch(facecolor="white", edgecolor="black", label="water"),
               Patch(facecolor="none", edgecolor=GRAIN_OUTLINE, label="grain"),
               Patch(facecolor="none", edgecolor=START_OUTLINE, linestyle="--", label="grain at the start")]
    kwargs.setdefault("ncol", len(handles) if fig.get_figwidth() >= 9 else 3)
    return fig.legend(handles=handles, **kwargs)


def displacement_colours(displacement, norm):
    """RGBA colours of grain displacements under ``norm``: light grey for none, dark for the largest."""
    full = _pyplot().get_cmap(DISPLACEMENT_MAP)
    return full(0.15 + 0.7 * norm(np.asarray(displacement)))


def displacement_colorbar(fig, axes, norm, label):
    """A colour bar for ``displacement_colours`` (the grain fill of ``gas_configuration``)."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import LinearSegmentedColormap, Normalize

    used = LinearSegmentedColormap.from_list("used", displacement_colours(np.linspace(0, 1, 64), Normalize(0, 1)))
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=used), ax=axes, shrink=0.8, pad=0.02)
    bar.set_label(label, fontsize=8)
    return bar


def scale_bar(ax, length, label, fraction=0.06):
    """A horizontal bar of ``length`` (data units) in the lower left corner, ``label`` above it."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    x, y = x0 + fraction * (x1 - x0), y0 + fraction * (y1 - y0)
    ax.plot([x, x + length], [y, y], color="black", linewidth=2.5, solid_capstyle="butt")
    ax.text(x + length / 2, y + 0.02 * (y1 - y0), label, ha="center", va="bottom", fontsize=7)


def round_length(target):
    """The largest of 1, 2, 5 x 10^k not above ``target`` (a scale bar's length)."""
    power = 10.0 ** np.floor(np.log10(target))
    return max(m * power for m in (1, 2, 5) if m * power <= target)


def figure(n_columns, width=3.2, height=3.0):
    """A row of axes."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, n_columns, figsize=(width * n_columns, height), squeeze=False)
    return fig, axes[0]


def save(fig, path, tight=True):
    """Write ``path`` (PNG) and the same figure as PDF beside it; returns both paths."""
    if tight:
        fig.tight_layout()
    pdf = os.path.splitext(path)[0] + ".pdf"
    fig.savefig(path, dpi=130)
    fig.savefig(pdf)
    _pyplot().close(fig)
    return path, pdf


def section_circles(centres, radii, axis, position):
    """The circles a plane ``x[axis] = position`` cuts from spheres: (M, 2) in-plane centres, (M,) radii, indices."""
    centres = np.asarray(centres, dtype=float)
    offset = centres[:, axis] - position
    cut = np.abs(offset) < radii
    keep = [a for a in range(3) if a != axis]
    return centres[cut][:, keep], np.sqrt(radii[cut] ** 2 - offset[cut] ** 2), np.flatnonzero(cut)


def gas_section(ax, phi, grid, packing, axis=2, index=None, title=None, centres=None, moved_centres=None,
                trapped=None, displacement=None, norm=None, view=None, up=None):
    """A node plane of a 3D run, drawn as ``gas_configuration`` draws a 2D one; returns the plane's position.

    The plane is node ``index`` along ``axis`` (default the middle one);
    the figure's axes are the other two, labelled, ``up`` (default the
    later of the two) drawn vertically.  ``centres`` are the original
    grain centres (default the packing's), ``moved_centres`` those after
    the grains moved; each set is cut by the same plane, so a grain that
    moved across it changes its section.  ``trapped`` is on the 3D grid,
    ``displacement`` per grain; ``view`` is (x0, x1, y0, y1) in the
    figure's axes, default the grid's.
    """
    index = grid.shape[axis] // 2 if index is None else int(index)
    position = grid.origin[axis] + index * grid.spacing
    in_plane = [a for a in range(3) if a != axis]
    up = in_plane[1] if up is None else up
    if up not in in_plane:
        raise ValueError(f"up must be one of the plane's axes {in_plane}, got {up}")
    order = [0, 1] if up == in_plane[1] else [1, 0]        # the in-plane axes as (horizontal, vertical)
    keep = [in_plane[k] for k in order]

    def circles(at):
        centre, radius, cut = section_circles(at, packing.radii, axis, position)
        return (centre[:, order], radius), cut

    def plane(field):
        cut = np.take(field, index, axis=axis)
        return cut if order == [0, 1] else cut.T

    start, shown = circles(packing.centres if centres is None else centres)
    moved = None
    if moved_centres is not None:
        moved, shown = circles(moved_centres)
    _draw_plane(ax, plane(phi), None if trapped is None else plane(trapped),
                (grid.origin[keep[0]], grid.origin[keep[1]], grid.upper[keep[0]], grid.upper[keep[1]]),
                start, moved, None if displacement is None else np.asarray(displacement)[shown], norm, view, title)
    ax.set_xlabel("xyz"[keep[0]], fontsize=8)
    ax.set_ylabel("xyz"[keep[1]], fontsize=8)
    return position


def figure_grid(n_rows, n_columns, width=3.2, height=3.0):
    """Rows of axes (a 2D array of them)."""
    plt = _pyplot()
    fig, axes = plt.subplots(n_rows, n_columns, figsize=(width * n_columns, height * n_rows), squeeze=False)
    return fig, axes
