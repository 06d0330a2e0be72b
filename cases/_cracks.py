"""Where a crystal's openings lie (report Fig. 9): fracture along its ordering, or a diffuse loosening.

crack plane
    For one orientation of a crystal's planes (a normal), the gap between
    two consecutive planes of centres that the most openings
    (``lsmpqs.patterns``) cross: gas that fractures the crystal along its
    ordering opens mostly across one such gap, a diffuse loosening across
    many.
"""
import numpy as np

from lsmpqs import plot
from lsmpqs.pages import Column

from _findings import Finding


def crack_plane(centres, opened, normal):
    """The crack plane (module doc) for planes normal to ``normal``: (position along it, openings crossing it).

    ``centres`` are the original packing's, ``opened`` the pairs of
    ``Run.openings``; the planes of centres are the distinct positions of the
    centres along the unit normal (to 1e-6).
    """
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    along = centres @ normal
    planes = np.unique(np.round(along, 6))
    gaps = (planes[1:] + planes[:-1]) / 2
    if len(opened) == 0 or len(gaps) == 0:
        return None, 0
    low = np.minimum(along[opened[:, 0]], along[opened[:, 1]])
    high = np.maximum(along[opened[:, 0]], along[opened[:, 1]])
    crossing = ((low[:, None] < gaps) & (high[:, None] > gaps)).sum(axis=0)
    best = int(np.argmax(crossing))
    return float(gaps[best]), int(crossing[best])


def crack_planes(run, plane_normals, index=None):
    """``crack_plane`` for each orientation of ``plane_normals`` ({name: normal}) after step ``index``.

    Returns the openings and {name: (position, crossing)}, ordered as ``plane_normals``.
    """
    opened = run.openings(index)
    return opened, {name: crack_plane(run.packing.centres, opened, normal) for name, normal in plane_normals.items()}


def most_crossed(cracks):
    """The orientation, position and crossing count of the gap most openings cross, of ``crack_planes``' dict."""
    name, (position, crossing) = max(cracks.items(), key=lambda item: item[1][1])
    return name, position, crossing


def crack_growth(run, plane_normals):
    """Step by step: (C, openings, orientation, position, crossing) of the most crossed gap (``crack_plane``).

    Shows whether the openings line up as the gas advances and what
    breakthrough does to them; ``fracture_finding`` judges percolation alone.
    """
    rows = []
    for index, curvature in enumerate(run.curvature):
        opened, cracks = crack_planes(run, plane_normals, index)
        rows.append((float(curvature), len(opened)) + most_crossed(cracks))
    return rows


def growth_columns(percolation):
    """The columns of a table of ``crack_growth``'s rows, the row at the curvature ``percolation`` marked."""
    return [Column("C", 5, lambda row: f"{row[0]:.2f}"),
            Column("percolation", 11, lambda row: "yes" if row[0] == percolation else ""),
            Column("openings", 8, lambda row: f"{row[1]:d}"), Column("across", 6, lambda row: f"{row[4]:d}"),
            Column("the most crossed gap", 32, lambda row: "" if row[3] is None else row[2], "<"),
            Column("at", 6, lambda row: "" if row[3] is None else f"{row[3]:.3f}")]


def fracture_finding(movable, plane_normals):
    """The report's finding for an ordered packing (Fig. 9): fracture-like openings along its ordering.

    It holds if the movable run percolates and more than half of its
    openings at percolation cross one crack plane, for one of the crystal's
    plane orientations ``plane_normals`` ({name: normal}).
    """
    opened, cracks = crack_planes(movable, plane_normals)
    name, position, crossing = most_crossed(cracks)
    where = "" if position is None else f", {name} at {position:.3f},"
    return Finding(
        f"k0 = {movable.k0:g}: fracture-like openings along the crystal's ordering (most openings at percolation "
        "cross one gap between planes of the crystal)",
        movable.percolation is not None and crossing > len(opened) / 2,
        f"{len(opened)} openings at percolation C {movable.percolation}; the most crossed gap{where} is crossed by "
        f"{crossing}; the most crossed per orientation: " + ", ".join(f"{n} {c}" for n, (_, c) in cracks.items()))


def plot_crack_growth(run, growth, path, title):
    """Openings and those across the most crossed gap against C (``crack_growth``), percolation marked."""
    fig, axes = plot.figure(1, width=4.5, height=3.2)
    curvature, total, crossing = (np.array([row[i] for row in growth], dtype=float) for i in (0, 1, 4))
    axes[0].plot(curvature, total, marker="o", markersize=3, label="openings")
    axes[0].plot(curvature, crossing, marker="o", markersize=3, label="across the most crossed gap")
    axes[0].plot(curvature, total / 2, color="grey", linestyle=":", linewidth=1, label="half the openings")
    if run.percolation is not None:
        axes[0].axvline(run.percolation, color="black", linewidth=0.8, linestyle="--", label="percolation")
    axes[0].set_xlabel("curvature $C$ (1/radius)")
    axes[0].set_ylabel("pairs of neighbours")
    axes[0].legend(fontsize=7)
    axes[0].set_title(title, fontsize=9)
    plot.save(fig, path)
