"""Hard cases for a run: curvature jumps, long runs, trapped volumes, creeping menisci and degenerate input.

See ``hard_cases`` for what these tests share and how they mark what the solver does not do yet.
"""
from functools import lru_cache
import warnings

import numpy as np
import pytest

from lsmpqs import Packing, PackingError, PQSSolver
from lsmpqs.generators import random_packing
from lsmpqs.resolution import ResolutionWarning
from lsmpqs.throats import half_throat_2d, tangent_meniscus_apex, throat_2d, walled_throat_2d

from geometries import shifted
from hard_cases import THROAT_VOXELS, axis_apex, field_is_bounded, node_x, quiet_solver, settings
from msp import drain_until_percolation, pore_volume, water_volume
import test_imbibition
import test_trapping


# --- 3. a large curvature jump -------------------------------------------------------------------

JUMP_TOP = 2 * 6.7        # twice test_imbibition's highest entry curvature; 0.67/dx
JUMP_STEPS = np.arange(0.5, JUMP_TOP + 1e-9, 0.25)


def imbibition_packing():
    return Packing(test_imbibition.CENTRES, test_imbibition.RADII, test_imbibition.BOX)


@lru_cache(maxsize=None)   # shared by both parametrizations
def drained_in_small_steps():
    solver = quiet_solver(imbibition_packing(), test_imbibition.VOXELS, settings=settings(), trapping=False)
    for C in JUMP_STEPS:
        record = solver.equilibrate(C)
        assert record.converged and field_is_bounded(solver)
    return record


@pytest.mark.parametrize("morphological_start", [True, False], ids=["morphological-start", "level-set-only"])
def test_one_large_curvature_jump_ends_where_many_small_steps_end(morphological_start):
    """From the initial state straight to twice the highest entry curvature, in one step.

    Geometry of test_imbibition (two throats in series, entries 5 and 6.7;
    percolation at about 6.5): the jump goes to C = 13.4 = 0.67/dx.  phi must
    stay finite and bounded; the end state must match drainage in steps of
    0.25 from C = 0.5 (with the default morphological start).  Trapping off:
    with trapping, water cut off while the gas sweeps through keeps the volume
    it had when cut off, which depends on the path (a physical difference,
    not a numerical one).  Tolerance: one node spacing of meniscus motion
    along the end state's interface.  Measured: 1e-5 in Sw, tolerance 1.2e-3.
    """
    jump = quiet_solver(imbibition_packing(), test_imbibition.VOXELS,
                        settings=settings(morphological_start=morphological_start), trapping=False)
    record = jump.equilibrate(JUMP_TOP)
    assert record.converged and record.percolated and field_is_bounded(jump)
    reference = drained_in_small_steps()
    tol = jump.grid.spacing * max(record.interface_area, reference.interface_area) / pore_volume(jump)
    print(f"Sw after one jump {record.water_saturation:.5f} ({record.time_steps} time steps), after "
          f"{len(JUMP_STEPS)} steps {reference.water_saturation:.5f}; tolerance {tol:.5f}")
    assert abs(record.water_saturation - reference.water_saturation) <= tol


def test_a_large_jump_with_trapping_keeps_phi_bounded():
    solver = quiet_solver(imbibition_packing(), test_imbibition.VOXELS, settings=settings())
    for C in (0.5, 13.4, 20.0):   # below every entry, far beyond percolation, then to 1/dx
        record = solver.equilibrate(C)
        assert record.converged and field_is_bounded(solver)
    assert record.percolated


# --- 5. a long run -------------------------------------------------------------------------------

def gradient_deviation_near_interface(solver):
    """Largest | |grad phi| - 1 | at nodes within a spacing of the interface and more than one from a grain.

    Central differences, with the mirror plane y = 0 of ``half_throat_2d``
    and the closed face y+ mirrored; the inlet and outlet planes are left out.
    """
    dx = solver.grid.spacing
    phi = np.pad(solver.phi, ((0, 0), (1, 1)), mode="reflect")
    gx = np.gradient(phi, dx, axis=0)[:, 1:-1]
    gy = (phi[:, 2:] - phi[:, :-2]) / (2 * dx)
    near = (np.abs(solver.phi) < dx) & (solver.psi < -dx)
    near[0] = near[-1] = False
    return float(np.max(np.abs(np.hypot(gx, gy)[near] - 1.0))) if near.any() else 0.0


def test_long_run_keeps_phi_a_distance_and_the_interface_at_rest():
    """271 curvature steps and 100 re-equilibrations at one C, on a 31 x 13 grid.

    half_throat_2d (h = 0.2) at 10 voxels per radius: 250 steps of 0.01 from
    C = 2 to 4.5 (the apex creeps 0.016 spacing per step, 3.9 in all), then
    ten round trips 4.5 -> 2 -> 4.5 (3.9 spacings each way, in one step), then
    C = 4.5 a hundred times more.

    |grad phi| within [0.5, 1.5] at every step, at nodes within a spacing of
    the interface and more than one from a grain: the solver reinitialises
    when the mean deviation has grown by 0.1 (GRADIENT_TOLERANCE); single
    nodes at a meniscus of radius 2 spacings deviate more under central
    differences; at 0.5 the band (5 spacings of phi) would span 3 to 10
    spacings.  Measured: up to 0.33.
    Drift at fixed C: the apex (on the axis) may settle by a quarter spacing
    (the throat tests' accuracy of the apex), measured 0.03; over the last 50
    re-equilibrations it must not move by more than 0.01 spacing: no drift
    accumulating from repeated reinitialisation.  The final apex lies within a
    quarter spacing of the analytic circle of radius 1/C tangent to the disk.
    """
    solver = quiet_solver(half_throat_2d(half_gap=0.2), 10, settings=settings())
    dx = solver.grid.spacing
    schedule = list(np.round(np.arange(2.0, 4.5, 0.01), 4)) + [4.5] + [2.0, 4.5] * 10
    worst = 0.0
    for C in schedule:
        record = solver.equilibrate(C)
        assert record.converged, f"C = {C} did not converge"
        worst = max(worst, gradient_deviation_near_interface(solver))
    assert worst <= 0.5
    start = axis_apex(solver)
    expected = tangent_meniscus_apex(1.0, 0.2, 4.5)
    assert abs(start - expected) <= 0.25 * dx
    drift = []
    for _ in range(100):
        record = solver.equilibrate(4.5)
        assert record.converged
        worst = max(worst, gradient_deviation_near_interface(solver))
        drift.append((axis_apex(solver) - start) / dx)
    print(f"{len(schedule)} steps: largest | |grad phi| - 1 | {worst:.3f}; apex {start:.4f} (analytic {expected:.4f}); "
          f"drift over 100 re-equilibrations at C = 4.5: up to {max(map(abs, drift)):.4f} spacings, "
          f"{max(drift[50:]) - min(drift[50:]):.4f} over the last 50")
    assert worst <= 0.5
    assert max(map(abs, drift)) <= 0.25
    assert max(drift[50:]) - min(drift[50:]) <= 0.01
    assert abs(axis_apex(solver) - expected) <= 0.25 * dx


def test_steps_on_a_coarse_pack_come_to_rest_at_the_default_cfl():
    """300 disks (a jammed packing shrunk by 15 %, as in benchmarks/speed.py) at 4 voxels per radius.

    C = 5 ran to the cap (30,000 time steps) at cfl 0.8 and 1: the trigger for
    reinitialisation compared the mean |grad phi| error right after one with
    the mean a time step later, and that step clamps many nodes next to the
    grains, which the mean then skips; over the few nodes left the error
    "grew" by more than GRADIENT_TOLERANCE at once, so every check interval
    reinitialised and its nudge kept the interface from coming to rest.
    Now both are measured on the same nodes (levelset.band.gradient_drift);
    measured: 136, 394 and 221 time steps.  The default cap (300 x 4^2) is
    the bound.
    """
    jammed = random_packing(300, 2, radius_range=(0.8, 1.2), seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResolutionWarning)   # under-resolved on purpose
        solver = PQSSolver(Packing(jammed.centres, 0.85 * jammed.radii, jammed.box), 4)
    for C in (3.0, 4.0, 5.0):
        record = solver.equilibrate(C)
        assert record.converged, f"C = {C} ran to the cap"


# --- 6. trapped water through later drainage -----------------------------------------------------

def test_trapped_pocket_keeps_its_volume_through_later_drainage():
    """The ring pocket of test_trapping, trapped at C = 1, drained on to C = 16 (0.8/dx) in steps of 0.5.

    Beyond C = 13.3 the pocket's side gaps would drain too if its water were
    not trapped.  Tolerance: test_trapping's, one node spacing of interface
    motion across each of the pocket's three openings; checked at every step.
    Measured: no change at all (the lock holds phi where it was).
    """
    cached, interior, pocket_pore, rows = test_trapping.drain(trapping=True)
    solver, _ = test_trapping.make_solver(trapping=True)
    solver.restore(cached.state())    # continue from the shared run without changing it
    tol = test_trapping.volume_tolerance(solver)
    trapped_at = next(i for i, (*_, locked) in enumerate(rows) if locked)
    volume = rows[trapped_at][2]
    history = [(C, V) for C, _, V, _ in rows[trapped_at:]]
    for C in np.arange(8.5, 16.01, 0.5):
        record = solver.equilibrate(C)
        assert record.converged
        assert np.all(solver.water_lock[interior & (solver.psi < 0)] > -np.inf), f"pocket unlocked at C = {C}"
        history.append((C, water_volume(solver, interior)))
    print(f"pocket trapped at C = {rows[trapped_at][0]} with {volume:.5f} (pore {pocket_pore:.5f}), "
          f"tolerance {tol:.5f}; largest change {max(abs(V - volume) for _, V in history):.2e}")
    for C, V in history:
        assert abs(V - volume) <= tol, f"trapped pocket water changed by {V - volume:+.5f} at C = {C}"


def test_trapped_wedges_keep_their_volume_through_later_drainage():
    """Water trapped with a free meniscus: the corners of test_imbibition's pore body.

    Drainage from C = 0.5 to 13.4 in steps of 0.25; wedges are cut off when the
    gas enters the body (C about 5) and when it sweeps through to the outlet.
    At every step, the water in the nodes locked by the previous step must
    keep its volume.  Tolerance: one node spacing of motion along the whole
    gas/water interface (an upper bound on the trapped menisci's share).
    Measured: no change at all.
    """
    solver = quiet_solver(imbibition_packing(), test_imbibition.VOXELS, settings=settings())
    locked, trapped, largest = None, 0.0, 0.0
    for C in np.arange(0.5, 13.41, 0.25):
        record = solver.equilibrate(C)
        assert record.converged
        if locked is not None and locked.any():
            change = water_volume(solver, locked) - trapped
            largest = max(largest, abs(change))
            assert abs(change) <= solver.grid.spacing * record.interface_area, \
                f"trapped water changed by {change:+.5f} at C = {C:g}"
        locked = solver.water_lock > -np.inf
        trapped = water_volume(solver, locked)
    print(f"trapped water at the end {trapped:.5f} in {int(locked.sum())} nodes; largest change {largest:.2e}")
    assert locked.sum() > 20, "the geometry no longer traps water in the pore body's corners"


# --- 7. a meniscus creeping just above its entry curvature ---------------------------------------

CREEP_STEPS = np.round(np.arange(0.97, 1.0501, 0.005), 4)   # multiples of 1/h: 0.5 % steps


def creep_entry(packing, **changes):
    solver = quiet_solver(packing, THROAT_VOXELS, settings=settings(**changes))
    records, C_entry = drain_until_percolation(solver, CREEP_STEPS / 0.2)
    assert all(r.converged for r in records)
    return None if C_entry is None else round(C_entry * 0.2, 4)


def test_creeping_meniscus_enters_at_the_first_step_above_one_over_h():
    """throat_2d, h = 0.2 = 4 spacings, default settings: the entry is 1.005/h, the first step above 1/h.

    Tolerance: none (the 0.5 % resolution of the schedule).
    """
    found = creep_entry(throat_2d(half_gap=0.2))
    print(f"entry at {found} / h")
    assert found == 1.005


def test_creeping_meniscus_is_not_stopped_early():
    """The same throat with its axis midway between two node rows (walled_throat_2d shifted by dx/2).

    There no ball of radius h fits on the grid, so the level set decides the
    entry (as in every 3D throat, where the balls need more than MS-P).
    Reference: speed_tolerance 1e-3 (1e-4 gives the same).  The default
    settings must find the entry no later than one 0.5 % step after it.
    """
    packing = shifted(walled_throat_2d(half_gap=0.2), [0.0, 0.5 / THROAT_VOXELS])
    reference = creep_entry(packing, speed_tolerance=1e-3)
    found = creep_entry(packing)
    print(f"entry at {found} / h with the default speed tolerance, {reference} / h with 1e-3")
    assert reference is not None and found is not None and found <= reference + 0.005 + 1e-9


# --- 9. degenerate input -------------------------------------------------------------------------

def test_one_grain_clear_of_every_face():
    """One disk (radius 0.8) in the middle of a 4 x 2 box: no grain touches the inlet.

    At the first step the gas must fill the open space in front of the disk
    (a flat front enters at any C > 0); then gas crosses between the disk and
    its mirror images (half-gap 0.2 = 4 spacings, entry 1/h = 5) within the
    2 % of the accuracy targets.  Water left in front of the disk: at most a sliver of one
    node spacing along the box height.  (The box is a whole number of
    spacings: otherwise the last node plane, the mirror, moves and widens a
    throat.)
    """
    packing = Packing([[2.0, 1.0]], [0.8], [[0.0, 0.0], [4.0, 2.0]])
    solver = quiet_solver(packing, 16, settings=settings())
    dx = solver.grid.spacing
    front = node_x(solver) < 2.0 - 0.8 - dx
    first = solver.equilibrate(1.0)
    left = water_volume(solver, front)
    print(f"C = 1: water left in front of the disk {left:.5f}")
    assert first.converged and not first.percolated and left <= dx * 2.0
    records, C_entry = drain_until_percolation(solver, [2.0, 4.0, 4.8, 4.9, 4.95, 5.0, 5.05, 5.1, 5.2])
    print(f"entry at C = {C_entry}, 1/h = 5")
    assert all(r.converged for r in records)
    assert C_entry is not None and abs(C_entry * 0.2 - 1.0) <= 0.02 * (1 + 1e-9)


@pytest.mark.xfail(strict=True, reason="the first drainage step's morphological jump adds balls of radius 1/C only "
                   "where they fit; water between the inlet face and the grains that they miss is cut off from "
                   "the outlet and trapped before the flat inlet front (curvature 0) can sweep it "
                   "(PQSSolver.equilibrate / lsmpqs.morphology)")
def test_first_step_does_not_trap_water_between_the_inlet_and_the_grains():
    """walled_throat_2d with h = 0.5 at C = 1: 0.5 between the inlet and the disks, less than a ball of radius 1.

    The morphological start is documented as an accelerator: the state it
    reaches must be the level set's.  Tolerance: one node spacing of
    meniscus motion along the interface.  With the start, water in front
    of the disks is locked that the march without it drains.
    """
    packing = walled_throat_2d(half_gap=0.5)
    with_start = quiet_solver(packing, 10, settings=settings())
    without = quiet_solver(packing, 10, settings=settings(morphological_start=False))
    a, b = with_start.equilibrate(1.0), without.equilibrate(1.0)
    tol = with_start.grid.spacing * max(a.interface_area, b.interface_area) / pore_volume(with_start)
    print(f"Sw {a.water_saturation:.4f} with the morphological start, {b.water_saturation:.4f} without; "
          f"tolerance {tol:.4f}")
    assert abs(a.water_saturation - b.water_saturation) <= tol


def blocked(face):
    """A 4 x 2 box whose ``face`` ('x-' or 'x+') lies wholly inside a disk of radius 1.2, and one free disk."""
    x = 0.0 if face == "x-" else 4.0
    return Packing([[x, 1.0], [2.0, 1.0]], [1.2, 0.5], [[0.0, 0.0], [4.0, 2.0]])


def test_inlet_face_covered_by_grains_is_reported_and_no_gas_enters():
    with pytest.warns(ResolutionWarning, match="the inlet face x- is covered by grains.*gas cannot enter"):
        solver = PQSSolver(blocked("x-"), 10, settings=settings())
    for C in (1.0, 5.0, 10.0):
        record = solver.equilibrate(C)
        assert record.converged and not record.percolated and field_is_bounded(solver)
        assert record.water_saturation == 1.0 and not solver.gas().any()


@pytest.mark.parametrize("trapping", [True, False], ids=["trapping", "no-trapping"])
def test_outlet_face_covered_by_grains_is_reported(trapping):
    """With trapping the water has no exit: it is trapped from the start, and Sw stays 1.

    Without trapping, water is free to vanish and the gas drains the sample
    as if the outlet were open (what the warning says).
    """
    with pytest.warns(ResolutionWarning, match="the outlet face x\\+ is covered by grains.*water cannot leave"):
        solver = PQSSolver(blocked("x+"), 10, settings=settings(), trapping=trapping)
    for C in (1.0, 5.0):
        record = solver.equilibrate(C)
        assert record.converged and field_is_bounded(solver)
        print(f"trapping {trapping}: C = {C}, Sw = {record.water_saturation:.4f}")
        if trapping:
            assert record.water_saturation == 1.0
    if not trapping:
        assert record.water_saturation < 0.5


@pytest.mark.parametrize("centres, radii, box", [
    ([[0.0, 0.0], [0.5, 0.0], [3.0, 0.0]], [1.0, 1.0, 1.0], [[-2.0, -2.0], [5.0, 2.0]]),   # centres R/2 apart
    ([[0.0, 0.0], [0.0, 0.0]], [1.0, 1.0], [[-2.0, -2.0], [2.0, 2.0]]),                    # the same grain twice
    ([[0.0, 0.0, 0.0], [0.3, 0.2, 0.0]], [1.0, 0.2], [[-2.0] * 3, [2.0] * 3]),             # hidden in a larger one
], ids=["half-radius-apart", "coincident", "hidden-3D"])
def test_packing_denser_than_possible_is_refused(centres, radii, box):
    with pytest.raises(PackingError, match="centre of one lies inside the other.*move them at least"):
        Packing(centres, radii, box)


def test_slight_overlaps_and_moves_into_a_grain():
    # DEM-like contacts (1 % overlap) and test_imbibition's overlapping pore roof are packings
    Packing([[0.0, 0.0], [1.98, 0.0]], [1.0, 1.0], [[-2.0, -2.0], [4.0, 2.0]])
    Packing(test_imbibition.CENTRES, test_imbibition.RADII, test_imbibition.BOX)
    packing = Packing([[0.0, 0.0], [2.0, 0.0]], [1.0, 1.0], [[-2.0, -2.0], [4.0, 2.0]])
    with pytest.raises(PackingError, match="grains 0 and 1"):
        packing.moved([[0.0, 0.0], [0.9, 0.0]])
