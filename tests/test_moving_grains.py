"""Grains moved across the interface keep the fields sound.

After every kinematic step (the DEM version is checked on the fracture
case's run files in test_fracture_case.py): phi finite, no gas inside a
grain, no gas that is neither connected to the source nor held by a
trapping lock (an orphan), and 0 <= Sw <= 1.  The lattice is the report's
(Fig. 2) at 10 voxels per radius (3 across each gap) with a large step k0 = 0.3 R, so
grains are pushed well across where the interface was.
"""
import numpy as np
import pytest

from lsmpqs.connectivity import gas_connected_to_inlet
from lsmpqs.grains import KinematicGrains
from lsmpqs.step import curvature_step
from lsmpqs.kinematic import KinematicRule
from lsmpqs.packing import Packing
from lsmpqs.generators import triangular_lattice
from lsmpqs import PQSSolver, curvature_schedule


def assert_sound(solver):
    phi = solver.phi
    assert np.isfinite(phi).all()
    gas = phi < 0
    assert not (gas & (solver.psi > 0)).any(), "gas inside a grain"
    orphans = gas & ~gas_connected_to_inlet(gas, solver.source_nodes()) & (solver.gas_lock == np.inf)
    assert not orphans.any(), f"{orphans.sum()} gas nodes cut off from the source and not trapped"
    assert 0.0 <= solver.water_saturation() <= 1.0


def test_kinematic_moves_keep_phi_finite_gas_out_of_grains_and_no_orphans():
    packing = triangular_lattice(n_columns=5, n_rows=3, half_gap=0.15, defect_offset=(0.0, 0.12), clearance=0.5)
    solver = PQSSolver(packing, 10)
    grains = KinematicGrains(rule=KinematicRule(k0=0.3))
    moved = 0
    for curvature in curvature_schedule(2.0, 7.0, 0.5, +1):
        record, step = curvature_step(solver, curvature, grains)
        moved += step.moved
        assert_sound(solver)
    assert moved > 0, "no grain moved: the test checks nothing"


def test_space_a_grain_vacates_fills_with_the_fluid_that_touched_it():
    # One disk, 10 voxels per radius, moved 0.4 R along x.  Surrounded by gas, the crescent it leaves
    # must be gas: kept as water it would be enclosed by gas, trapped, and counted as irreducible water.
    # Surrounded by water, the crescent is water.
    packing = Packing([[2.0, 2.0]], [1.0], [[0.0, 0.0], [5.0, 4.0]])
    for initial_gas, phase in ((-np.ones((51, 41)), "gas"), (None, "water")):
        solver = PQSSolver(packing, 10, initial_gas=initial_gas)
        old_solid = solver.psi > 0
        solver.move_grains([[2.4, 2.0]])
        vacated = old_solid & (solver.psi < 0)
        assert vacated.sum() > 50, "the move vacates too little to check"
        assert_sound(solver)
        assert ((solver.phi[vacated] < 0) if phase == "gas" else (solver.phi[vacated] > 0)).all(), phase


def test_vacated_space_water_adds_the_crescent_a_grain_leaves_in_gas_as_water():
    # The same disk in gas, moved 0.4 R: with vacated_space "water" the move adds the crescent of the
    # old disk outside the new one as water, pi - lens(0.4) = 0.7946 R^2 (two unit circles d apart
    # overlap in 2 acos(d/2) - (d/2) sqrt(4 - d^2)).  1 %: the sub-voxel volume of its curved edges at
    # 10 voxels per radius (measured 0.08 %).
    packing = Packing([[2.0, 2.0]], [1.0], [[0.0, 0.0], [5.0, 4.0]])
    d = 0.4
    crescent = np.pi - (2.0 * np.arccos(d / 2.0) - d / 2.0 * np.sqrt(4.0 - d * d))
    solver = PQSSolver(packing, 10, initial_gas=-np.ones((51, 41)))
    before = solver.water_saturation() * solver.pore_volume
    solver.move_grains([[2.0 + d, 2.0]], "water")
    assert_sound(solver)
    added = solver.water_saturation() * solver.pore_volume - before
    assert abs(added - crescent) <= 0.01 * crescent, (added, crescent)
    with pytest.raises(ValueError, match="vacated_space"):
        solver.move_grains([[2.0, 2.0]], "gas")
