"""The shape of the invading gas: how far it reaches, how much there is, how it branches, where it opened.

These are the measures the cases compare between fixed and movable grains:
capillary invasion spreads as a ramified cluster, fracturing opens a few
long channels.  The functions take plain arrays: a bool gas field, the
source nodes the gas enters by (the inlet face and/or an injection region,
``PQSSolver.source_nodes``), grain centres.

skeleton
    The medial axis of a body of gas, thinned to lines one node wide
    (scikit-image's ``skeletonize``).  Its tips are the skeleton nodes with
    one neighbour (through faces, edges or corners): one straight channel
    has one or two, a ramified, branching gas many.  Its junctions are the
    clusters of skeleton nodes with three or more neighbours.  Its length
    sums the links between neighbouring skeleton nodes, each as long as the
    distance between their centres, leaving out a diagonal link that two
    shorter links through a skeleton node already join (a staircase is
    measured along its steps): exact for straight lines along the axes and
    the diagonals.  The gas's area (2D) over its skeleton's length is its
    mean width.
pathways
    Separate pieces of gas in one node plane across the flow: how many
    channels the gas advances in.
envelope
    The body of gas with the grains and gaps inside it filled: its
    morphological closing by a disk (ball) of a given radius, holes filled.
    A thin fracture's envelope is a thin band, a cavity's a broad patch,
    whether or not grains float in it; its area over its extent along an
    axis is its mean width across that axis.
openings
    Pairs of grains that were neighbours at the start and that the grain
    moves have pushed at least one grid spacing further apart (a gap the
    grid resolves), with gas at their midpoint: the gaps the gas opened.
"""
from dataclasses import dataclass
import itertools
from typing import NamedTuple

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree
from skimage import morphology

from .connectivity import gas_connected_to_inlet


@dataclass(frozen=True)
class GasPattern:
    """Measures of the gas connected to the source, and of gas cut off from it.

    Attributes
    ----------
    reach : float
        Largest distance from the source of a gas node connected to it
        (packing length unit).
    volume : float
        Area (2D) or volume (3D) of the connected gas.
    branches : int
        Tips of the connected gas's skeleton (module doc): 1-2 for a single
        channel, more for a branching or ramified cluster.
    junctions : int
        Junctions of the connected gas's skeleton (module doc).
    length : float
        Length of the connected gas's skeleton (module doc; packing length unit).
    trapped_volume : float
        Gas not connected to the source (cut off, e.g. by moving grains).
    """

    reach: float
    volume: float
    branches: int
    junctions: int
    length: float
    trapped_volume: float


def gas_pattern(gas, source, spacing, skip=0, method=None):
    """The measures of ``gas`` against the nodes it enters by.

    Parameters
    ----------
    gas : ndarray of bool, 2D or 3D
        The gas nodes.
    source : ndarray of bool
        The source nodes (``PQSSolver.source_nodes``); gas is connected to
        them through shared voxel faces (``lsmpqs.connectivity``).
    spacing : float
        Grid spacing (packing length unit).
    skip, method
        How the skeleton is taken, as for ``skeleton_counts``; the defaults
        take it of the whole connected gas with scikit-image's default
        thinning.

    Returns
    -------
    GasPattern
    """
    connected = gas_connected_to_inlet(gas, source)
    cell = spacing ** gas.ndim
    trapped_volume = float((gas & ~connected).sum()) * cell
    if not connected.any():
        return GasPattern(reach=0.0, volume=0.0, branches=0, junctions=0, length=0.0, trapped_volume=trapped_volume)
    distance = ndimage.distance_transform_edt(~source, sampling=spacing)
    skeleton = skeleton_counts(connected, source, skip, method)
    return GasPattern(reach=float(distance[connected].max()), volume=float(connected.sum()) * cell,
                      branches=skeleton.tips, junctions=skeleton.junctions, length=skeleton.length * spacing,
                      trapped_volume=trapped_volume)


class SkeletonCounts(NamedTuple):
    """Tips, junctions and length (in node spacings) of a skeleton (module doc)."""

    tips: int
    junctions: int
    length: float


def skeleton_counts(region, source=None, skip=0, method=None):
    """Tips and junctions of the skeleton (module doc) of ``region``.

    Parameters
    ----------
    region : ndarray of bool, 2D or 3D
        The body of gas, usually the gas connected to ``source``.
    source : ndarray of bool, optional
        The source nodes; needed only with ``skip``.
    skip : int, optional
        Nodes closer than ``skip`` grid spacings to ``source`` are left out
        before thinning, and tips within ``skip`` spacings of it are not
        counted: there the cut, not the gas, ended the skeleton.  Along an
        inlet face this leaves out the sheet of gas the reservoir lays on
        it, whose skeleton would count tips of its own.  Default 0: the
        whole region, every tip.
    method : {None, 'lee'}, optional
        The thinning, as for scikit-image's ``skeletonize``: None for its
        default (Zhang's in 2D, Lee's in 3D), 'lee' for Lee's in both.

    Returns
    -------
    SkeletonCounts
        ``tips`` and ``junctions`` (int), ``length`` (float, in node spacings).
    """
    body = region.copy()
    if skip:
        if source is None:
            raise ValueError("skip counts grid spacings from the source nodes: give source")
        from_source = ndimage.distance_transform_edt(~source)
        body &= from_source >= skip
    if not body.any():
        return SkeletonCounts(0, 0, 0.0)
    skeleton = morphology.skeletonize(body, method=method) > 0
    kernel = np.ones((3,) * region.ndim, dtype=np.int32)
    neighbours = ndimage.convolve(skeleton.astype(np.int32), kernel, mode="constant") - 1
    tips = skeleton & (neighbours == 1)
    if skip:
        tips &= from_source > skip
    _, junctions = ndimage.label(skeleton & (neighbours >= 3), structure=kernel)
    return SkeletonCounts(int(tips.sum()), int(junctions), skeleton_length(skeleton))


def skeleton_length(skeleton):
    """Length of a one-node-wide ``skeleton`` (bool array), in node spacings (module doc)."""
    length = 0.0
    for offset in itertools.product((-1, 0, 1), repeat=skeleton.ndim):
        if offset <= (0,) * skeleton.ndim:
            continue  # each link once: the offsets after zero in lexicographic order
        links = skeleton & _shifted(skeleton, offset)
        for between in itertools.product(*[sorted({0, o}) for o in offset]):
            if between != (0,) * skeleton.ndim and between != offset:
                links &= ~_shifted(skeleton, between)  # joined by two shorter links through this node
        length += float(links.sum()) * float(np.sqrt(np.abs(offset).sum()))
    return length


def _shifted(mask, offset):
    """``mask`` read at node + ``offset`` (False beyond the array)."""
    out = np.zeros_like(mask)
    target = tuple(slice(max(0, -o), mask.shape[i] - max(0, o)) for i, o in enumerate(offset))
    source = tuple(slice(max(0, o), mask.shape[i] - max(0, -o)) for i, o in enumerate(offset))
    out[target] = mask[source]
    return out


def envelope(region, radius):
    """The envelope (module doc) of ``region``: closed by a disk or ball of ``radius`` nodes, holes filled.

    Parameters
    ----------
    region : ndarray of bool, 2D or 3D
        The body of gas, usually the gas connected to the source.
    radius : int
        Radius of the closing's disk (2D) or ball (3D), in nodes: gaps
        narrower than about twice this are bridged.

    Returns
    -------
    ndarray of bool
        The envelope, of ``region``'s shape; it holds ``region``.
    """
    radius = int(radius)
    axes = np.mgrid[(slice(-radius, radius + 1),) * region.ndim]
    ball = (axes ** 2).sum(axis=0) <= radius ** 2
    padded = np.pad(region, radius)   # so that the closing does not erode at the array's faces
    closed = ndimage.binary_closing(padded, structure=ball)[(slice(radius, -radius or None),) * region.ndim]
    return ndimage.binary_fill_holes(closed | region)


def pathways(gas, index):
    """Pathways (module doc): separate pieces of ``gas`` in its node plane ``index``.

    Parameters
    ----------
    gas : ndarray of bool, 2D or 3D
        The gas nodes, usually those connected to the source.
    index : int
        The plane across the first axis (2D: a node line), the direction
        of the flow in the cases.

    Returns
    -------
    int
    """
    _, count = ndimage.label(gas[index])
    return int(count)


def openings(start, now, gas, grid):
    """Openings (module doc) of grains that moved from ``start`` to ``now``: (n, 2) grain indices.

    Parameters
    ----------
    start, now : ndarray, shape (N, d)
        Grain centres at the start and after the grain moves.
    gas : ndarray of bool
        The gas after the grain moves (the cases take the gas connected to
        the source), on ``grid``.
    grid : lsmpqs.grid.Grid

    Notes
    -----
    Neighbours are the pairs whose centres at the start lie within 1.1
    times the median nearest-neighbour distance: in a crystal, its nearest
    neighbours and a defect's (next-nearest ones in hcp lie 1.41 times as
    far).  The gas at a midpoint is that of its nearest node.
    """
    tree = cKDTree(start)
    nearest = np.median(tree.query(start, k=2)[0][:, 1])
    pairs = np.array(sorted(tree.query_pairs(1.1 * nearest)), dtype=int).reshape(-1, 2)
    growth = (np.linalg.norm(now[pairs[:, 0]] - now[pairs[:, 1]], axis=1)
              - np.linalg.norm(start[pairs[:, 0]] - start[pairs[:, 1]], axis=1))
    midpoints = (now[pairs[:, 0]] + now[pairs[:, 1]]) / 2
    nodes = np.round(grid.to_voxel(midpoints)).astype(int)
    nodes = np.clip(nodes, 0, np.array(gas.shape) - 1)
    return pairs[(growth >= grid.spacing) & gas[tuple(nodes.T)]]
