"""The kinematic rule: step length, refusal by the rigid fraction, pinning, move order."""
import numpy as np
import pytest

from lsmpqs.kinematic import KinematicRule
from lsmpqs.packing import Packing

BOX = [[-10.0, -10.0], [10.0, 10.0]]


def test_step_is_4r_1_minus_r_k0_along_the_direction():
    rule = KinematicRule(k0=0.5)
    fractions = np.array([0.0, 0.25, 0.5, 1.0])
    directions = np.tile([0.6, 0.8], (4, 1))
    step = rule.steps(fractions, directions)
    np.testing.assert_allclose(np.linalg.norm(step, axis=1), [0.0, 0.375, 0.5, 0.0])
    np.testing.assert_allclose(step[1] / 0.375, [0.6, 0.8])


def test_move_refused_closer_than_rigid_fraction():
    # two unit disks 2.0 apart; grain 0 pushed towards grain 1 by 0.3 would leave 1.7 = 0.85 (r0 + r1)
    packing = Packing([[0.0, 0.0], [2.0, 0.0]], [1.0, 1.0], BOX)
    push = np.array([[1.0, 0.0], [0.0, 0.0]])
    fractions = np.array([0.5, 0.0])
    allowed, moved = KinematicRule(k0=0.3, rigid_fraction=0.8).move(packing, fractions, push)
    assert moved.tolist() == [True, False]
    np.testing.assert_allclose(allowed[0], [0.3, 0.0])
    refused, moved = KinematicRule(k0=0.3, rigid_fraction=0.9).move(packing, fractions, push)
    assert not moved.any()
    np.testing.assert_array_equal(refused, packing.centres)


def test_larger_step_moves_first_and_blocks_the_other():
    # grains 0 and 2 step towards each other; either move alone fits, both do not (1.56 < 1.6 apart)
    packing = Packing([[-1.4, 0.0], [5.0, 5.0], [2.0, 0.0]], [1.0, 1.0, 1.0], BOX)
    directions = np.array([[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0]])
    fractions = np.array([0.3, 0.0, 0.5])   # grain 2 has the longer step (4 r (1 - r) = 1 > 0.84)
    centres, moved = KinematicRule(k0=1.0, rigid_fraction=0.8).move(packing, fractions, directions)
    assert moved.tolist() == [False, False, True]
    np.testing.assert_allclose(centres[2], [1.0, 0.0])


def test_pinned_grains_and_box_stay():
    packing = Packing([[0.0, 0.0], [9.5, 0.0]], [1.0, 1.0], BOX)
    directions = np.array([[1.0, 0.0], [1.0, 0.0]])
    centres, moved = KinematicRule(k0=1.0, pinned=(0,)).move(packing, [0.5, 0.5], directions)
    assert not moved.any(), "a pinned grain moved, or a centre left the box"
    np.testing.assert_array_equal(centres, packing.centres)


@pytest.mark.parametrize("k0, rigid", [(0.0, 0.8), (-1.0, 0.8), (np.nan, 0.8), (1.0, 0.0), (1.0, 1.5)])
def test_bad_parameters_are_refused(k0, rigid):
    with pytest.raises(ValueError, match="k0|rigid fraction"):
        KinematicRule(k0=k0, rigid_fraction=rigid)


def test_unknown_vacated_space_rule_is_refused():
    with pytest.raises(ValueError, match="vacated_space must be one of"):
        KinematicRule(k0=0.1, vacated_space="gas")
