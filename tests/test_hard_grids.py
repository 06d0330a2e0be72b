"""Hard cases for the grid: touching and overlapping grains, throats narrower than two node spacings.

See ``hard_cases`` for what these tests share and how they mark what the solver does not do yet.
"""
import warnings

import numpy as np
import pytest

from lsmpqs import Packing, PQSSolver, SolverSettings
from lsmpqs.resolution import ResolutionWarning, check_schedule, narrow_throats
from lsmpqs.run import run_schedule
from lsmpqs.throats import half_throat_2d, three_sphere_throat, throat_2d, walled_throat_2d

from geometries import shifted
from hard_cases import THROAT_VOXELS, field_is_bounded, node_x, quiet_solver, settings
from msp import drain_until_percolation, pore_volume, water_volume
import test_imbibition
import test_trapping


# --- 1. touching and slightly overlapping grains -------------------------------------------------

CONTACT_VOXELS = 10                              # spacing 0.1 R
CONTACT_SCHEDULE = (2.0, 5.0, 10.0, 15.0, 20.0)  # up to 2/dx, twice the grid's curvature range
# Shifts of the disks, in spacings.  Unshifted, the contact point is a node (psi = 0: no pore).
# (0.5, 0) and (0.3, 0) keep it on a node row but between two nodes, which then both lie in the pore
# space (psi = -s^2 / 2R at a distance s from the contact), face to face across it: the worst case.
# Off the rows, the nodes nearest the contact are in solid.
SHIFTS = [(0.0, 0.0), (0.5, 0.0), (0.3, 0.0), (0.5, 0.5), (0.2, 0.37)]
CONTACTS = {"touching": 0.0, "overlapping": -0.01}   # half_gap of throat_2d: overlap 0.02 R


def contact_solver(kind, shift, trapping):
    # throat_2d with half_gap <= 0: two disks in contact on the line x = 0, repeated by the mirror
    # planes through their centres into a wall between inlet and outlet.  Shifted in y the disks
    # still overlap their mirror images, so the wall stays closed.
    packing = shifted(throat_2d(half_gap=CONTACTS[kind]), np.array(shift) / CONTACT_VOXELS)
    return quiet_solver(packing, CONTACT_VOXELS, settings=settings(), trapping=trapping), packing.centres[0, 0]


@pytest.mark.parametrize("trapping", [True, False], ids=["trapping", "no-trapping"])
@pytest.mark.parametrize("shift", SHIFTS, ids=str)
@pytest.mark.parametrize("kind", CONTACTS)
def test_no_gas_crosses_a_contact(kind, shift, trapping):
    """Gas never reaches a node beyond the contact (x > x_contact) at any C up to 2/dx.

    No tolerance: one gas node beyond the line of contact is a leak.  Without
    trapping the water is free to vanish, so the gas presses into the wedge
    at the contact as far as the grid lets it.
    """
    solver, x_contact = contact_solver(kind, shift, trapping)
    beyond = node_x(solver) > x_contact + 1e-9 * solver.grid.spacing
    for C in CONTACT_SCHEDULE:
        record = solver.equilibrate(C)
        assert not record.percolated, f"gas crossed the {kind} contact at C = {record.curvature}"
        assert not solver.gas()[beyond].any(), f"gas beyond the {kind} contact at C = {record.curvature}"
        assert record.converged and field_is_bounded(solver)


@pytest.mark.parametrize("kind", CONTACTS)
def test_wedge_water_at_a_contact_does_not_depend_on_sub_voxel_shifts(kind):
    """Water in the wedge in front of the contact is the same for every shift, at each C.

    Trapping off, so the wedge drains as C rises (with trapping on it is cut
    off from the outlet from the start: next test).  The water in front of
    the contact (x < x_contact) is compared with the unshifted case at
    C = 2 ... 5, menisci of radius 5 to 2 spacings.  Tolerance: one node
    spacing of meniscus motion along its whole length (interface_area): the
    level set places a contact line to within half a spacing of the grain,
    in each of the two runs compared.  Measured: up to 0.52 of it.  At
    C >= 1/dx (radius one spacing) the wedge water is the unresolved cusp and
    does depend on the shift, by up to 0.016 (10 times this tolerance).
    """
    schedule = (2.0, 3.0, 4.0, 5.0)
    reference = None
    for shift in SHIFTS:
        solver, x_contact = contact_solver(kind, shift, trapping=False)
        front = node_x(solver) < x_contact
        rows = []
        for C in schedule:
            record = solver.equilibrate(C)
            assert record.converged
            rows.append((water_volume(solver, front), record.interface_area))
        if reference is None:
            reference = rows
            continue
        dx = solver.grid.spacing
        for C, (wedge, area), (wedge0, area0) in zip(schedule, rows, reference):
            tol = dx * max(area, area0)
            print(f"{kind} shift {shift}: C = {C:3.1f} wedge water {wedge:.5f} (unshifted {wedge0:.5f}), "
                  f"difference {abs(wedge - wedge0):.5f} = {abs(wedge - wedge0) / tol:.2f} x tolerance")
            assert abs(wedge - wedge0) <= tol


@pytest.mark.xfail(strict=True, reason="a touching contact on a node row but between two nodes leaves both in "
                   "the pore space (psi = -s^2/2R); water connects through them, so whether the water behind the "
                   "contact is trapped depends on where the grid falls (lsmpqs.connectivity, lsmpqs.geometry)")
def test_water_behind_a_touching_contact_is_trapped_for_every_shift():
    """With trapping on, the water in front of a wall of touching disks has no way to the outlet.

    It is trapped from the start (PQSSolver locks it before the first step),
    so gas cannot enter and Sw stays 1 whatever the shift.  Tolerance: none
    beyond rounding; a shift that opens the contact on the grid drains the
    front half of the sample (Sw about 0.48 at C = 5).
    """
    for shift in SHIFTS:
        solver, _ = contact_solver("touching", shift, trapping=True)
        record = solver.equilibrate(5.0)
        print(f"shift {shift}: Sw = {record.water_saturation:.4f}")
        assert record.water_saturation == pytest.approx(1.0, abs=1e-9), f"shift {shift}"


THROAT_SHIFTS = [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.37, 0.81)]


def test_entry_curvature_and_saturations_do_not_depend_on_sub_voxel_shifts():
    """The throat's entry curvature, and the gas volume before entry, are the same for every shift.

    ``walled_throat_2d`` (h = 0.2, entry 1/h = 5) shifted by fractions of a
    spacing; (0, 0.5) puts the throat axis midway between two node rows.
    Entry: first percolating C on 1 % steps; tolerance 2 % of 1/h, the
    accuracy target (as in test_throat_2d), for every shift.  speed_tolerance 1e-3,
    so that what is measured is the grid's sampling of the throat and not the
    steady-state test, which stops a creeping meniscus early with the default
    1e-2 and adds a step (test_creeping_meniscus_is_not_stopped_early).
    Gas volume at C = 3, 4, 4.5, less the strip an x shift adds in front of
    the grains: tolerance one node spacing of meniscus motion along the
    interface (see the wedge test above).
    """
    half_gap = 0.2
    schedule = [3.0, 4.0, 4.5] + list(np.round(np.arange(4.9, 5.201, 0.05), 4))
    base = walled_throat_2d(half_gap=half_gap)
    height = base.box[1, 1] - base.box[0, 1]
    reference = None
    for shift in THROAT_SHIFTS:
        offset = np.array(shift) / THROAT_VOXELS
        solver = quiet_solver(shifted(base, offset), THROAT_VOXELS, settings=settings(speed_tolerance=1e-3))
        records, C_entry = drain_until_percolation(solver, schedule)
        assert all(r.converged for r in records)
        # water saturation before entry -> gas volume, less the strip of width offset_x at the inlet
        pore = pore_volume(solver)
        gas = [(1.0 - r.water_saturation) * pore - offset[0] * height for r in records[:3]]
        areas = [r.interface_area for r in records[:3]]
        assert C_entry is not None, f"shift {shift}: no entry up to C = {schedule[-1]}"
        print(f"shift {shift}: entry C = {C_entry} ({C_entry * half_gap:.3f} / h); gas volume at C = 3, 4, 4.5: "
              f"{np.round(gas, 5).tolist()}")
        assert abs(C_entry * half_gap - 1.0) <= 0.02 * (1 + 1e-9)
        if reference is None:
            reference = gas, areas
            continue
        dx = solver.grid.spacing
        ratios = [abs(g - g0) / (dx * max(a, a0)) for g, g0, a, a0 in zip(gas, reference[0], areas, reference[1])]
        print(f"  gas volume differences from the unshifted case: {np.round(ratios, 2).tolist()} x tolerance")
        assert max(ratios) <= 1.0


# --- 2. throats narrower than two node spacings --------------------------------------------------

NARROW_HALF_GAP = 0.02   # half_throat_2d: gap 0.04 to the mirror image, 0.8 spacings at 20 voxels per radius


def narrow_solver():
    with pytest.warns(ResolutionWarning) as caught:
        solver = PQSSolver(half_throat_2d(half_gap=NARROW_HALF_GAP), THROAT_VOXELS, settings=settings())
    return solver, str(caught[0].message)


def test_narrow_throat_warns_and_names_the_voxels_per_radius_that_resolve_it():
    _, message = narrow_solver()
    print(message)
    assert "narrower than 2 node spacings" in message
    assert "between grain 0 and the mirror image of grain 0 across face y-" in message
    assert "(0.80 spacings)" in message
    # 2 spacings across a gap of 0.04 R: spacing 0.02 R, 50 voxels per radius
    assert "voxels_per_radius >= 50 would resolve it (now 20)" in message
    quiet_solver(half_throat_2d(half_gap=NARROW_HALF_GAP), 50)


@pytest.mark.parametrize("packing, voxels", [
    (throat_2d(), 20), (throat_2d(1.0, 1.5), 20), (half_throat_2d(), 20), (walled_throat_2d(), 20),
    (Packing(test_trapping.CENTRES, test_trapping.RADII, test_trapping.BOX), test_trapping.VOXELS),
    (Packing(test_imbibition.CENTRES, test_imbibition.RADII, test_imbibition.BOX), test_imbibition.VOXELS),
    (three_sphere_throat(1.0, 0.2, 10), 10), (three_sphere_throat(1.0, 0.2, 150 / 11), 150 / 11),
    (three_sphere_throat(1.0, 0.0, 15), 15), (three_sphere_throat(1.0, 0.0, 11), 11),
], ids=["throat", "unequal-throat", "half-throat", "walled-throat", "trapping-ring", "imbibition",
        "3-spheres-gap-10", "3-spheres-gap-13.6", "3-spheres-touching-15", "3-spheres-touching-11"])
def test_the_other_tests_geometries_do_not_warn(packing, voxels):
    # their narrowest gaps: 2 spacings (3 spheres, gap 0.2 R at 10 voxels) up to 8; contacts; overlaps
    quiet_solver(packing, voxels)


def test_a_schedule_above_one_over_spacing_warns_and_names_the_limit():
    # 20 voxels per radius of 1: spacing 0.05, and the curvature kernel clamps kappa at 1/spacing = 20,
    # so no meniscus rests at C = 25 or 30; C = 20 itself is still held
    solver = quiet_solver(throat_2d(), 20, settings=SolverSettings(max_time_steps=20))
    with pytest.warns(ResolutionWarning) as caught:
        assert check_schedule(solver, [5.0, 20.0, 25.0, 30.0]) == [25.0, 30.0]
    message = str(caught[0].message)
    print(message)
    assert "2 of the schedule's 4 curvatures (C = 25 to 30) lie above 1/spacing = 20" in message
    assert "voxels_per_radius >= 30 (now 20)" in message
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResolutionWarning)
        assert check_schedule(solver, [5.0, 20.0]) == []
    # run_schedule checks its schedule before the first step
    with pytest.warns(ResolutionWarning, match="above 1/spacing"):
        run_schedule(solver, [25.0], progress=False)


BOX_2D = [[-5.0, -5.0], [5.0, 5.0]]
CLOSED_2D = ("y-", "y+")   # x- and x+ are the reservoirs


@pytest.mark.parametrize("centres, radii, box, expected", [
    ([[-1.0, 0.0], [1.0, 0.0]], [1.0, 1.0], BOX_2D, 0),                     # touching
    ([[-1.0, 0.0], [0.95, 0.0]], [1.0, 1.0], BOX_2D, 0),                    # overlapping
    ([[-1.0, 0.0], [1.0 + 1e-9, 0.0]], [1.0, 1.0], BOX_2D, 0),              # touching up to rounding
    ([[-1.0, 0.0], [1.2, 0.0]], [1.0, 1.0], BOX_2D, 0),                     # gap of exactly 2 spacings
    ([[-1.0, 0.0], [1.19, 0.0]], [1.0, 1.0], BOX_2D, 1),                    # 1.9 spacings
    ([[-1.0, 0.0], [1.09, 0.0], [0.045, 0.0]], [1.0, 1.0, 0.3], BOX_2D, 0),  # a third grain fills the gap
    ([[0.0, -3.95]], [1.0], BOX_2D, 1),                  # 0.05 from the mirror plane y = -5: gap 0.1 to its image
    ([[-3.95, 0.0]], [1.0], BOX_2D, 0),                  # the same against the inlet face: a reservoir, no mirror
    ([[0.0, -5.0], [0.0, -2.95]], [1.0, 1.0], BOX_2D, 1),   # centre on a face, gap 0.05 to a neighbour
    ([[0.0, 0.0, 0.0], [2.15, 0.0, 0.0]], [1.0, 1.0], [[-5.0] * 3, [5.0] * 3], 1),  # 3D pair, 1.5 spacings
], ids=["touching", "overlapping", "rounding", "two-spacings", "1.9-spacings", "third-grain", "mirror",
        "inlet-face", "centre-on-face", "3D"])
def test_what_counts_as_a_narrow_throat(centres, radii, box, expected):
    """Gaps 0 < gap < 2 spacings (spacing 0.1 here), between grains or a grain and a mirror image."""
    packing = Packing(centres, radii, box)
    closed = CLOSED_2D if packing.dim == 2 else ("y-", "y+", "z-", "z+")
    throats = narrow_throats(packing, 0.1, closed)
    print([(t.describe(), round(t.gap, 4)) for t in throats])
    assert len(throats) == expected


def test_no_invasion_through_an_unresolved_throat_within_the_grids_curvature_range():
    """Entry 1/h = 50 lies beyond what the grid holds (1/dx = 20): up to C = 1/dx the gas must stay out.

    No tolerance: any percolation below 1/h is spurious.
    """
    solver, _ = narrow_solver()
    for C in (5.0, 10.0, 15.0, 20.0):
        record = solver.equilibrate(C)
        assert record.converged and not record.percolated, f"gas crossed the unresolved throat at C = {C}"


@pytest.mark.xfail(strict=True, reason="no meniscus of curvature above 1/dx is held (the curvature kernel clamps "
                   "kappa at one per spacing): gas crosses an unresolved throat at 1.2-2/dx, below its entry 1/h; "
                   "this is what the ResolutionWarning says")
def test_unresolved_throat_holds_the_gas_up_to_its_entry_curvature():
    """Measured: h = 0.02, dx = 0.05 percolates at C = 30 (entry 50); h = 0.025 at 23-24, h = 0.01 at 35-40."""
    solver, _ = narrow_solver()
    for C in (20.0, 25.0, 30.0, 35.0, 40.0, 45.0):
        record = solver.equilibrate(C)
        print(f"C = {C}: percolated {record.percolated}")
        assert not record.percolated, f"gas crossed the unresolved throat at C = {C} < 1/h = {1 / NARROW_HALF_GAP:g}"
