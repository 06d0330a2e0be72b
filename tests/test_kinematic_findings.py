"""The report's kinematic findings (section 3) on small versions of the cases in ``cases/kinematic_*.py``.

Each test drains one packing with fixed grains and with the kinematic rule
(``cases/_runs.py`` does the runs and defines the measures) and checks
one behaviour the report describes:

* movable grains start to drain at a lower C than fixed grains;
* the movable C-Sw curve is more gradual (smaller largest single-step drop);
* movable grains end at a higher irreducible water saturation (on the 2D
  section only when the space a grain vacates fills with water);
* triangular lattice: fixed grains drain in one jump near the throat
  curvature 1/h, movable grains open a pathway from the offset disk M;
* larger k0 makes the effect stronger: drainage starts and percolates at
  lower (or equal) curvature;
* 3D random close pack: movable grains form channels (fewer skeleton tips
  per gas volume) with a smaller gas/water interface area per gas volume at
  percolation;
* 3D hcp with a defect: the gaps the gas opens between neighbours lie
  mostly across one gap between planes of the crystal (fracture-like
  openings along the ordering).

The small versions are the cases' ``--smoke`` settings (or smaller), so the
numbers differ from the full cases; the direction of each effect is what
is checked.
"""
import os
import sys
import warnings

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "cases"))
from _cracks import crack_growth, crack_plane, fracture_finding  # noqa: E402
from _ensemble import print_ensemble_findings  # noqa: E402
from _findings import Finding, common_findings  # noqa: E402
from _report import print_table  # noqa: E402
from _runs import add_shape_measures, drain_fixed_and_movable  # noqa: E402
from _setup import rcp_time_step_cap, reaching_plane, solver_voxels_per_radius  # noqa: E402
from lsmpqs import SolverSettings, curvature_schedule  # noqa: E402
from lsmpqs.generators import (HCP_PLANE_NORMALS, cross_section, hcp_packing, random_close_packing,  # noqa: E402
                               remove_near, triangular_lattice)

LATTICE_HALF_GAP = 0.2          # 2 nodes across each half-gap at 10 voxels per radius; 1/h = 5
LATTICE_K0 = (0.1, 0.2)         # 1 and 2 grid spacings
LATTICE_DEFECT = 1              # disk M: row 3 // 2 of column 0
RCP3D_K0 = (0.3, 0.6)           # 1.5 and 3 grid spacings; the findings are checked on the first, the trend on both


def _drain(tmp_path_factory, name, packing, schedule, voxels, k0s, max_time_steps, vacated_space="touching"):
    out = str(tmp_path_factory.mktemp(name))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # unresolved narrow gaps and capped steps: measured, not asserted
        runs = drain_fixed_and_movable(packing, schedule, voxels, out, k0s, 0.8, progress=False,
                                       numerics={"max_time_steps": max_time_steps},
                                       vacated_space=vacated_space)
    add_shape_measures(runs)
    print_table(runs, name)
    return runs


@pytest.fixture(scope="module")
def lattice(tmp_path_factory):
    packing = triangular_lattice(5, 3, half_gap=LATTICE_HALF_GAP, defect_offset=(0.0, LATTICE_HALF_GAP))
    return packing, _drain(tmp_path_factory, "lattice", packing, curvature_schedule(1.16, 6.76, 0.4, +1), 10,
                           LATTICE_K0, 10000)


@pytest.fixture(scope="module")
def rcp3d(tmp_path_factory):
    packing = random_close_packing(5.0, 3, solid_fraction=0.6, seed=1)
    # the case's --smoke setting; on this small sample the gas's shape at percolation depends on
    # the per-step cap (at 2000 time steps, or at 4 voxels per radius, channels do not come out)
    return packing, _drain(tmp_path_factory, "rcp3d", packing, curvature_schedule(3.0, 11.0, 1.0, +1), 5,
                           RCP3D_K0, rcp_time_step_cap(5))


def test_lattice_fixed_grains_drain_in_one_jump_near_throat_curvature(lattice):
    _, (fixed, *_) = lattice
    assert fixed.largest_drop >= 0.5
    assert abs(fixed.largest_drop_at - 1 / LATTICE_HALF_GAP) <= 0.1 / LATTICE_HALF_GAP


@pytest.mark.parametrize("which", [0, 1], ids=[f"k0={k}" for k in LATTICE_K0])
def test_lattice_movable_grains_start_to_drain_at_lower_curvature(lattice, which):
    _, (fixed, *movable) = lattice
    assert movable[which].entry is not None
    assert movable[which].entry < fixed.entry


@pytest.mark.parametrize("which", [0, 1], ids=[f"k0={k}" for k in LATTICE_K0])
def test_lattice_movable_curve_is_more_gradual(lattice, which):
    _, (fixed, *movable) = lattice
    assert movable[which].largest_drop < fixed.largest_drop


@pytest.mark.parametrize("which", [0, 1], ids=[f"k0={k}" for k in LATTICE_K0])
def test_lattice_movable_grains_hold_more_water_at_the_end(lattice, which):
    _, (fixed, *movable) = lattice
    assert movable[which].final_saturation > fixed.final_saturation


def test_lattice_movable_grains_open_a_pathway_from_the_defect(lattice):
    # The first gas past column 1 (on the node line half-way to column 2) is found there
    # before fixed grains let any through, and it lies next to M's row
    packing, (fixed, _, movable) = lattice
    column_step = 2.0 * (1.0 + LATTICE_HALF_GAP) * np.sqrt(3.0) / 2.0
    line = int(round(1.5 * column_step / fixed.grid.spacing))

    def first_past(run):
        return next(i for i in range(len(run.curvature)) if run.gas(i)[line].any())

    first = first_past(movable)
    assert movable.curvature[first] < fixed.curvature[first_past(fixed)]
    y = movable.grid.axis_coordinates(1)[movable.gas(first)[line]]
    lattice_spacing = 2.0 * (1.0 + LATTICE_HALF_GAP)
    assert np.abs(y - packing.centres[LATTICE_DEFECT, 1]).min() <= 0.5 * lattice_spacing
    assert movable.percolation is not None


def test_lattice_larger_k0_makes_the_effect_stronger(lattice):
    # The report: drainage occurs at lower curvatures the faster grains move (and is most
    # gradual at intermediate k0, so neither the largest drop nor the final Sw need be monotone)
    _, (fixed, small, large) = lattice
    assert large.entry <= small.entry < fixed.entry
    assert large.percolation <= small.percolation <= fixed.percolation
    # and the larger k0's curve lies lower, step by step, until the gas spans (to within the solver's
    # Sw tolerance at rest: before the first grain moves the runs are the same)
    spans = small.percolation_index
    tolerance = SolverSettings().saturation_tolerance
    assert np.all(large.saturation[:spans] <= small.saturation[:spans] + tolerance)


@pytest.mark.xfail(strict=True, reason="at the step where the gas first spans, the largest drop of both runs, the "
                   "larger k0 ends wetter on this lattice: how far each drop goes before the interface and the "
                   "grains come to rest decides it, and a change of the rest test alone "
                   "reversed it; before that step the larger k0's curve lies lower at every step (the test above)")
def test_lattice_larger_k0_curve_is_lower_at_the_spanning_step(lattice):
    _, (_, small, large) = lattice
    spans = small.percolation_index
    assert large.saturation[spans] <= small.saturation[spans] + SolverSettings().saturation_tolerance


def test_rcp3d_movable_grains_form_channels(rcp3d):
    # per unit gas volume: movable grains percolate with more gas (_runs' module doc)
    _, (fixed, movable, _) = rcp3d
    assert movable.percolation is not None and fixed.percolation is not None
    assert movable.branch_density < fixed.branch_density


def test_rcp3d_movable_grains_leave_a_smaller_interface_at_percolation(rcp3d):
    _, (fixed, movable, _) = rcp3d
    assert movable.specific_area_at_percolation < fixed.specific_area_at_percolation


def test_rcp3d_common_findings(rcp3d):
    _, (fixed, movable, _) = rcp3d
    failed = [f for f in common_findings(fixed, movable) if not f.holds]
    assert not failed, "; ".join(f"{f.text}: {f.measured}" for f in failed)


def test_rcp3d_larger_k0_makes_the_effect_stronger(rcp3d):
    # the report (Fig. 10): drainage at lower C the faster grains move.  Whether the channels also get
    # more compact is not checked: on this sample the area per gas volume at percolation of the two k0
    # differs in the last bits of a force, and the full case does not show it either (it rises with k0
    # from 0.4 to 0.8 R on every seed; docs/kinematic_cases.md)
    _, (fixed, small, large) = rcp3d
    assert large.entry <= small.entry < fixed.entry
    assert large.percolation <= small.percolation


def _drain_section(tmp_path_factory, vacated_space):
    # the case's --smoke setting: seed 7's section is one whose fixed grains percolate (kinematic_section.py)
    spheres = random_close_packing(10.0, 3, solid_fraction=0.62, seed=7)
    packing, _ = remove_near(cross_section(reaching_plane(spheres, 5.0), 5.0, min_radius=0.4),
                             [0.0, 5.0], 3)
    return packing, _drain(tmp_path_factory, f"section_{vacated_space}", packing,
                           curvature_schedule(2.48, 12.08, 0.4, +1), solver_voxels_per_radius(packing, 8), (0.1,),
                           10000, vacated_space)


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    return _drain_section(tmp_path_factory, "touching")


@pytest.fixture(scope="module")
def section_water(tmp_path_factory):
    return _drain_section(tmp_path_factory, "water")


SECTION_NOT_GRADUAL = (
    "the section's fixed grains drain in several steps of similar size (throats of several widths), not one "
    "jump, and on this section the movable grains' own breakthrough is a larger single drop; over several "
    "sections the full case is more gradual on most, not all (kinematic_section.py --seeds 4 6 7, and "
    "--side 14 --seeds 3 6; docs/kinematic_cases.md)")
SECTION_NOT_WETTER = (
    "with the space a grain vacates filled by the fluid that touched it (PQSSolver.move_grains), movable grains "
    "do not end wetter on this section, and on a minority of the full case's sections only "
    "(docs/kinematic_cases.md); with vacated_space 'water' they do (the test below)")


def test_section_movable_grains_start_to_drain_at_lower_curvature(section):
    _, (fixed, movable) = section
    assert movable.entry is not None
    assert common_findings(fixed, movable)[0].holds


@pytest.mark.xfail(reason=SECTION_NOT_GRADUAL, strict=True)
def test_section_movable_curve_is_more_gradual(section):
    _, (fixed, movable) = section
    assert movable.largest_drop < fixed.largest_drop


@pytest.mark.xfail(reason=SECTION_NOT_WETTER, strict=True)
def test_section_movable_grains_hold_more_water_at_the_end(section):
    _, (fixed, movable) = section
    assert movable.final_saturation > fixed.final_saturation


def test_section_movable_grains_end_wetter_when_vacated_space_fills_with_water(section_water):
    # The crescent a grain leaves behind in gas, kept as water (vacated_space "water"), is water the gas
    # around it traps: on the same section movable grains then end wetter than fixed ones (with "touching"
    # they do not, the xfail above), and they still start to drain earlier.
    _, (fixed, movable) = section_water
    assert movable.final_saturation > fixed.final_saturation
    assert common_findings(fixed, movable)[0].holds


@pytest.fixture(scope="module")
def hcp(tmp_path_factory):
    packing = hcp_packing(n_x=3, n_y=2, n_layers=3, gap=0.2)
    voxels = solver_voxels_per_radius(packing, 6)
    return packing, _drain(tmp_path_factory, "hcp", packing, curvature_schedule(4.05, 8.05, 0.5, +1), voxels,
                           (2.0 / 6.0,), 4000)


def test_hcp_common_findings(hcp):
    _, (fixed, movable) = hcp
    failed = [f for f in common_findings(fixed, movable) if not f.holds]
    assert not failed, "; ".join(f"{f.text}: {f.measured}" for f in failed)


def test_hcp_movable_grains_open_fracture_like_gaps_along_the_crystal_planes(hcp):
    _, (_, movable) = hcp
    finding = fracture_finding(movable, HCP_PLANE_NORMALS)
    assert finding.holds, finding.measured


def test_crack_growth_has_a_row_per_step_and_at_percolation_what_the_finding_judged(hcp):
    _, (_, movable) = hcp
    growth = crack_growth(movable, HCP_PLANE_NORMALS)
    assert [row[0] for row in growth] == movable.curvature.tolist()
    curvature, total, name, position, crossing = growth[movable.percolation_index]
    measured = fracture_finding(movable, HCP_PLANE_NORMALS).measured
    assert total == len(movable.openings()) and f"{total} openings at percolation" in measured
    assert f"{name} at {position:.3f}, is crossed by {crossing};" in measured
    assert all(0 <= row[4] <= row[1] for row in growth)


def test_crack_plane_finds_the_gap_a_crack_opens_and_not_a_diffuse_loosening():
    # a cubic block of centres 2 apart; a crack between the planes x = 2 and x = 4 opens the 9 bonds across it
    centres = np.array([(x, y, z) for x in (0, 2, 4, 6) for y in (0, 2, 4) for z in (0, 2, 4)], dtype=float)
    index = {tuple(c): i for i, c in enumerate(centres)}
    crack = np.array([(index[(2, y, z)], index[(4, y, z)]) for y in (0, 2, 4) for z in (0, 2, 4)])
    assert crack_plane(centres, crack, (1, 0, 0)) == (3.0, 9)
    assert crack_plane(centres, crack, (0, 1, 0))[1] == 0     # bonds along x cross no y plane
    # one bond opened across each of the three x gaps: the most crossed gap holds a third of them
    diffuse = np.array([(index[(0, 0, 0)], index[(2, 0, 0)]), (index[(2, 2, 2)], index[(4, 2, 2)]),
                        (index[(4, 4, 4)], index[(6, 4, 4)])])
    assert crack_plane(centres, diffuse, (1, 0, 0))[1] == 1
    assert crack_plane(centres, crack[:0], (1, 0, 0)) == (None, 0)


def test_an_ensemble_reproduces_a_finding_held_in_more_than_half_of_its_samples(capsys):
    # the rule the cases' --seeds apply: 2 of 3 samples reproduce a finding, 1 of 3 or a tie do not
    def findings(*holds):
        return [Finding(f"finding {i}", h, "") for i, h in enumerate(holds)]

    three = [findings(True, True, False), findings(True, False, False), findings(False, False, False)]
    assert print_ensemble_findings(three, ["a", "b", "c"]) == 2
    assert print_ensemble_findings(three[:2], ["a", "b"]) == 2   # finding 0 in 2 of 2, finding 1 a tie
    assert "[REPRODUCED in 2 of 3] finding 0" in capsys.readouterr().out
