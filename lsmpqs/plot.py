"""Figures of runs: capillary pressure curves and 2D gas configurations (matplotlib, optional)."""
import numpy as np


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise ImportError("figures need matplotlib: apt-get install python3-matplotlib or pip install matplotlib") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def capillary_curve(ax, curvature, water_saturation, percolated=None, label=None, **style):
    """Drainage or imbibition curve: C against Sw, the percolation point marked."""
    line, = ax.plot(water_saturation, curvature, marker="o", markersize=3, label=label, **style)
    if percolated is not None and np.any(percolated):
        first = int(np.argmax(percolated))
        ax.plot(water_saturation[first], curvature[first], marker="*", markersize=12, color=line.get_color())
    ax.set_xlabel("water saturation $S_w$")
    ax.set_ylabel("curvature $C$ (1/length)")
    ax.set_xlim(-0.02, 1.02)
    return line


def gas_configuration(ax, phi, grid, packing, title=None, centres=None, moved_centres=None, trapped=None):
    """Gas (phi < 0) in red over a 2D packing, grain outlines black (and moved ones red).

    ``trapped`` (bool array on the grid) is gas shown apart, in blue: gas cut off from its source.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Circle

    x0, y0 = grid.origin
    x1, y1 = grid.upper
    phase = (phi < 0).astype(int)
    if trapped is not None:
        phase[trapped] = 2
    colours = ListedColormap(["white", "#e34a33", "#3182bd"])
    ax.imshow(phase.T, origin="lower", extent=(x0, x1, y0, y1), cmap=colours, vmin=0, vmax=2,
              interpolation="nearest")
    for outline, colour in ((packing.centres if centres is None else centres, "black"), (moved_centres, "red")):
        if outline is None:
            continue
        for c, r in zip(outline, packing.radii):
            ax.add_patch(Circle(c, r, fill=False, color=colour, linewidth=0.6))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def figure(n_columns, width=3.2, height=3.0):
    """A row of axes."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, n_columns, figsize=(width * n_columns, height), squeeze=False)
    return fig, axes[0]


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    _pyplot().close(fig)


def section_circles(centres, radii, axis, position):
    """The circles a plane ``x[axis] = position`` cuts from spheres: (M, 2) in-plane centres, (M,) radii, indices."""
    centres = np.asarray(centres, dtype=float)
    offset = centres[:, axis] - position
    cut = np.abs(offset) < radii
    keep = [a for a in range(3) if a != axis]
    return centres[cut][:, keep], np.sqrt(radii[cut] ** 2 - offset[cut] ** 2), np.flatnonzero(cut)


def gas_section(ax, phi, grid, packing, axis=2, index=None, title=None, centres=None, moved_centres=None):
    """A node plane of a 3D run: gas (phi < 0) in red, the grains' sections outlined black (moved ones red).

    The plane is node ``index`` along ``axis`` (default the middle one).
    ``centres`` are the original grain centres (default the packing's),
    ``moved_centres`` those after the grains moved; each set is cut by the
    same plane, so a grain that moved across it changes its section.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Circle

    index = grid.shape[axis] // 2 if index is None else int(index)
    position = grid.origin[axis] + index * grid.spacing
    keep = [a for a in range(3) if a != axis]
    plane = np.take(phi, index, axis=axis)
    lower = [grid.origin[a] for a in keep]
    upper = [grid.upper[a] for a in keep]
    ax.imshow((plane < 0).astype(int).T, origin="lower", extent=(lower[0], upper[0], lower[1], upper[1]),
              cmap=ListedColormap(["white", "#e34a33"]), vmin=0, vmax=1, interpolation="nearest")
    for outline, colour, width in ((packing.centres if centres is None else centres, "black", 0.6),
                                   (moved_centres, "red", 0.9)):
        if outline is None:
            continue
        circles, radii, _ = section_circles(outline, packing.radii, axis, position)
        for c, r in zip(circles, radii):
            ax.add_patch(Circle(c, r, fill=False, color=colour, linewidth=width))
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel("xyz"[keep[0]], fontsize=8)
    ax.set_ylabel("xyz"[keep[1]], fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)


def figure_grid(n_rows, n_columns, width=3.2, height=3.0):
    """Rows of axes (a 2D array of them)."""
    plt = _pyplot()
    fig, axes = plt.subplots(n_rows, n_columns, figsize=(width * n_columns, height * n_rows), squeeze=False)
    return fig, axes
