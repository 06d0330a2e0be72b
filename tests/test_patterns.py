"""The measures of a gas pattern (``lsmpqs.patterns``) on small bodies of gas drawn node by node."""
import numpy as np
import pytest

from lsmpqs.connectivity import face_mask
from lsmpqs.grid import Grid
from lsmpqs.patterns import GasPattern, envelope, gas_pattern, openings, skeleton_counts, skeleton_length

INLET = (0, -1)   # the face x-


@pytest.mark.parametrize("method", [None, "lee"])
@pytest.mark.parametrize("dim, tips", [(2, 4), (3, 6)])
def test_skeleton_of_a_cross_of_thick_arms_has_a_tip_per_arm_and_one_junction(dim, tips, method):
    # arms three nodes thick along every axis
    body = np.zeros((21,) * dim, dtype=bool)
    for axis in range(dim):
        arm = [slice(9, 12)] * dim
        arm[axis] = slice(5, 17)
        body[tuple(arm)] = True
    assert skeleton_counts(body, method=method)[:2] == (tips, 1)


@pytest.mark.parametrize("dim", [2, 3])
def test_skeleton_length_is_exact_along_axes_and_diagonals_and_follows_a_staircase_by_its_steps(dim):
    line, diagonal = np.zeros((9,) * dim, dtype=bool), np.zeros((9,) * dim, dtype=bool)
    line[(4,) * (dim - 1) + (slice(1, 8),)] = True            # 7 nodes: 6 links of one spacing
    diagonal[(np.arange(1, 8),) * dim] = True                   # 7 nodes: 6 links of sqrt(dim) spacings
    stairs = np.zeros((9,) * dim, dtype=bool)
    for k in range(4):                                          # (k, k) and (k + 1, k): 8 nodes, 7 unit steps
        stairs[(k, k) + (4,) * (dim - 2)] = stairs[(k + 1, k) + (4,) * (dim - 2)] = True
    assert skeleton_length(line) == 6.0
    assert skeleton_length(diagonal) == pytest.approx(6 * np.sqrt(dim), rel=1e-12)
    assert skeleton_length(stairs) == 7.0
    assert skeleton_length(np.zeros((9,) * dim, dtype=bool)) == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_skip_leaves_the_gas_sheet_along_the_inlet_face_out_of_the_skeleton(dim):
    # a channel three nodes thick from the inlet face, and a sheet of gas two nodes deep along the face
    channel = np.zeros((18,) + (21,) * (dim - 1), dtype=bool)
    channel[(slice(0, 15),) + (slice(9, 12),) * (dim - 1)] = True
    sheet = np.zeros_like(channel)
    sheet[:2] = True
    source = face_mask(channel.shape, INLET)
    assert skeleton_counts(sheet | channel, source, skip=2, method="lee") == \
        skeleton_counts(channel, source, skip=2, method="lee")
    with pytest.raises(ValueError, match="give source"):
        skeleton_counts(channel, skip=2)


def test_gas_pattern_measures_the_connected_gas_and_the_gas_cut_off():
    # a channel 12 nodes long from the inlet face, and 4 nodes of gas apart from it; grid spacing 0.5
    channel = np.zeros((16, 9), dtype=bool)
    channel[0:12, 3:6] = True
    cut_off = np.zeros_like(channel)
    cut_off[14:16, 7:9] = True
    source = face_mask(channel.shape, INLET)
    pattern = gas_pattern(channel | cut_off, source, 0.5)
    assert pattern.reach == 11 * 0.5
    assert pattern.volume == 36 * 0.25 and pattern.trapped_volume == 4 * 0.25
    assert (pattern.branches, pattern.junctions) == skeleton_counts(channel)[:2]
    assert pattern.length == skeleton_counts(channel).length * 0.5 and 8 * 0.5 <= pattern.length <= 12 * 0.5
    assert gas_pattern(cut_off, source, 0.5) == GasPattern(reach=0.0, volume=0.0, branches=0, junctions=0,
                                                           length=0.0, trapped_volume=1.0)


def test_the_envelope_of_gas_around_grains_is_the_patch_they_float_in_and_a_thin_channel_stays_thin():
    # a 20 x 30 patch of gas with 3-node-wide holes (grains) a node apart, and a channel one node wide
    patch = np.zeros((40, 40), dtype=bool)
    patch[5:25, 5:35] = True
    for i in range(6, 22, 4):
        for j in range(6, 32, 4):
            patch[i:i + 3, j:j + 3] = False
    channel = np.zeros((40, 40), dtype=bool)
    channel[2:38, 20] = True
    assert envelope(patch, 2).sum() == 20 * 30   # holes filled, nothing outside the patch (its corners are square)
    assert (envelope(channel, 2) == channel).all()
    assert envelope(np.zeros((9, 9, 9), dtype=bool), 2).sum() == 0


def test_openings_are_neighbours_pushed_a_grid_spacing_apart_with_gas_between_them():
    # four disks in a row 2.2 apart; the last two move +0.5 along x: only the pair (1, 2) opens
    start = np.array([[1.0, 1.0], [3.2, 1.0], [5.4, 1.0], [7.6, 1.0]])
    moved = start + np.array([[0.0, 0.0], [0.0, 0.0], [0.5, 0.0], [0.5, 0.0]])
    grid = Grid((90, 21), 0.1, (0.0, 0.0))
    gas, water = np.ones(grid.shape, bool), np.zeros(grid.shape, bool)
    assert openings(start, moved, gas, grid).tolist() == [[1, 2]]
    assert openings(start, moved, water, grid).tolist() == []
    barely = start + np.array([[0.0, 0.0], [0.0, 0.0], [0.09, 0.0], [0.09, 0.0]])
    assert openings(start, barely, gas, grid).tolist() == []          # 0.09 < one grid spacing: not resolved
