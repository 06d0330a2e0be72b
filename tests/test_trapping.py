"""Trapping: "A water pocket closed off behind a throat stays trapped through drainage; without trapping it drains."

Geometry (2D, mirror plane y = 0 through the middle): a ring of disks at
distance 2 around an empty site at (4, 0), at 0, 60, 120 and 180 degrees in
the half domain y >= 0 (the 0 and 180 degree disks are cut by the mirror, so
the full ring has six disks).  The side disks have radius 1.05, the two top
disks 0.8: between the top disks is a throat of half-gap h = 0.2 (entry
curvature 1/h = 5, docs/physics.md), between a top disk and a side disk a gap of
0.15 (half-gap 0.075, entry 13.3, far above the C = 8 reached here).  Box
x in [0, 8], y in [0, 4]; the mirror plane y = 4 makes the channel above the
ring 2.9 wide, so gas floods it at C of order 1 and reaches the outlet, which
cuts the pocket's water off from the outlet long before the pocket's own
throat could be entered.

Grid: 16 voxels per smallest radius 0.8, spacing 0.05: h = 4 spacings, the
"at least 4 voxels across the half-gap" of the accuracy targets (docs/solver.md).
"""
from functools import lru_cache

import numpy as np
import pytest
from scipy import ndimage

from lsmpqs import Packing, PQSSolver

from msp import ascii_picture, inside_convex_polygon, node_coordinates, pore_volume, water_volume

RING = np.array([4.0, 0.0])
ANGLES = np.radians([0.0, 60.0, 120.0, 180.0])
CENTRES = RING + 2.0 * np.column_stack([np.cos(ANGLES), np.sin(ANGLES)])
RADII = np.array([1.05, 0.8, 0.8, 1.05])
BOX = [[0.0, 0.0], [8.0, 4.0]]
VOXELS = 16
HALF_GAP = 0.2                                   # top throat: 2 - 2 * 0.8 = 0.4 wide
SIDE_GAP = 2.0 - 1.05 - 0.8                      # 0.15 wide
SCHEDULE = (1.0, 2.0, 3.0, 4.0, 4.6, 5.2, 5.6, 6.0, 7.0, 8.0)
IMBIBITION = (4.0, 2.0, 1.0)                     # after SCHEDULE[:7], into the pocket
BELOW_ENTRY, ABOVE_ENTRY = 4.6, 5.2              # 8 % below and 4 % above 1/h


def make_solver(trapping):
    packing = Packing(CENTRES, RADII, BOX)
    solver = PQSSolver(packing, VOXELS, inlet="x-", outlet="x+", trapping=trapping)
    # the ring interior: nodes inside the polygon of the four centres (the pocket and the inner half of its throats)
    interior = inside_convex_polygon(node_coordinates(solver.grid), CENTRES)
    return solver, interior


def volume_tolerance(solver):
    # One node spacing of interface motion across each of the pocket's three
    # openings (the top throat, 2h wide, and the two side gaps): the voxel
    # scale on which the level set places a meniscus.
    return solver.grid.spacing * (2 * HALF_GAP + 2 * SIDE_GAP)


def test_geometry_closes_the_pocket_behind_a_throat_of_half_gap_h():
    solver, interior = make_solver(trapping=True)
    dx = solver.grid.spacing
    print("\n" + ascii_picture(solver, stride=2))
    centre = tuple(np.rint((RING - np.array(BOX[0])) / dx).astype(int))

    def pocket_reaches_outside(clearance):
        # can a disk of radius ``clearance`` move from the ring centre to outside the ring?
        room = solver.psi < -clearance
        labels, _ = ndimage.label(room)
        return bool(np.any((labels == labels[centre]) & ~interior))

    assert solver.psi[centre] < -0.9
    assert pocket_reaches_outside(HALF_GAP - dx)
    assert not pocket_reaches_outside(HALF_GAP + dx)


@lru_cache(maxsize=None)   # each run is shared by the tests that read it
def drain(trapping):
    solver, interior = make_solver(trapping)
    pocket_pore = pore_volume(solver, interior)
    rows = []
    for C in SCHEDULE:
        record = solver.equilibrate(C)
        locked = bool(np.all(solver.water_lock[interior & (solver.psi < 0)] > -np.inf))
        rows.append((C, record, water_volume(solver, interior), locked))
        print(f"  trapping={trapping}  C = {C:4.1f}  Sw = {record.water_saturation:.4f}  "
              f"pocket water {rows[-1][2]:.4f} / {pocket_pore:.4f}  pocket locked {locked}  "
              f"percolated {record.percolated}  {record.wall_seconds:.2f} s")
    return solver, interior, pocket_pore, rows


def test_pocket_stays_trapped_through_drainage():
    solver, interior, pocket_pore, rows = drain(trapping=True)
    tol = volume_tolerance(solver)
    assert all(r.converged for _, r, _, _ in rows)
    trapped_at = next(i for i, (_, _, _, locked) in enumerate(rows) if locked)
    C_trap, record, V_trap, _ = rows[trapped_at]
    print(f"pocket trapped at C = {C_trap} with water {V_trap:.4f} (pore {pocket_pore:.4f}); tolerance {tol:.4f}")
    print(ascii_picture(solver, stride=2))
    # cut off by gas that crossed to the outlet, before its own throat could be entered
    assert record.percolated and C_trap < 1 / HALF_GAP
    assert V_trap >= pocket_pore - tol
    for C, record, V, locked in rows[trapped_at:]:
        assert locked
        assert abs(V - V_trap) <= tol, f"trapped pocket water changed to {V:.4f} at C = {C}"


def test_without_trapping_the_pocket_drains_above_its_entry_curvature():
    solver, interior, pocket_pore, rows = drain(trapping=False)
    tol = volume_tolerance(solver)
    assert all(r.converged for _, r, _, _ in rows)
    assert not any(locked for *_, locked in rows)
    for C, record, V, _ in rows:
        if C <= BELOW_ENTRY:
            assert V >= pocket_pore - tol, f"pocket lost water at C = {C} < 1/h"
        if C >= ABOVE_ENTRY:
            # what stays is the water held in the two side gaps (entry 13.3) and the corners next to them
            assert V <= 0.15 * pocket_pore, f"pocket still holds {V:.4f} of {pocket_pore:.4f} at C = {C} > 1/h"


def test_trapping_keeps_the_saturation_higher():
    _, _, pocket_pore, trapped = drain(trapping=True)
    solver, _, _, free = drain(trapping=False)
    share = pocket_pore / pore_volume(solver)
    sw_trapped, sw_free = trapped[-1][1].water_saturation, free[-1][1].water_saturation
    print(f"at C = {SCHEDULE[-1]}: Sw with trapping {sw_trapped:.4f}, without {sw_free:.4f}; "
          f"pocket share of the pore space {share:.4f}")
    # the pocket's share of the pore space, less half of it for the water both runs keep in gaps and corners
    assert sw_trapped >= sw_free + 0.5 * share


@pytest.mark.parametrize("labelling", ["water_connected_to_outlet", "gas_connected_to_inlet"])
def test_trapping_checks_skipped_give_the_same_run(monkeypatch, labelling):
    """The labellings skipped by PQSSolver._update_trapping change nothing.

    Both are skipped when the phases are those of the last check without
    news, the gas's also while it only grows from connected gas.  Over a
    drainage into the pocket and an imbibition back (where the gas
    retreats and must be labelled), bit for bit the same fields, locks and
    records as a run that labels both at every check; and each labelling
    is skipped (fewer calls), or this test could not fail.
    """
    import lsmpqs.trapping

    calls = {"count": 0}
    label = getattr(lsmpqs.trapping, labelling)

    def counted(*args):
        calls["count"] += 1
        return label(*args)

    monkeypatch.setattr(lsmpqs.trapping, labelling, counted)
    results = {}
    for skipping in (True, False):
        calls["count"] = 0
        solver, _ = make_solver(trapping=True)
        if not skipping:
            solver._update_trapping = _without_skip(solver)
        records = [solver.equilibrate(c) for c in SCHEDULE[:7] + IMBIBITION]
        results[skipping] = (solver.state(), [(r.water_saturation, r.time_steps) for r in records], calls["count"])
    (state, records, labelled), (state_all, records_all, labelled_all) = results[True], results[False]
    for name in state:
        assert np.array_equal(state[name], state_all[name]), name
    assert records == records_all
    print(f"\n{labelling}: {labelled} calls with the skips, {labelled_all} without")
    assert labelled < labelled_all


def _without_skip(solver):
    update = solver._update_trapping

    def every_time():
        solver._phases_without_news = None
        solver._connected_gas = None
        return update()
    return every_time


def test_gas_is_known_connected_only_when_it_grew_from_unlocked_connected_gas():
    """gas_stays_connected: True only for growth by face neighbours of unlocked gas, else a labelling decides."""
    from lsmpqs.trapping import gas_stays_connected

    labelled = np.zeros((6, 7), dtype=bool)
    labelled[:, :2] = True                 # connected gas along the inlet face x-
    unlocked = np.full(labelled.shape, np.inf)
    grown = labelled.copy()
    grown[2, 2] = grown[3, 2] = grown[5, 2] = True
    assert gas_stays_connected(labelled, labelled, unlocked)
    assert gas_stays_connected(grown, labelled, unlocked)
    retreated = grown.copy()
    retreated[0, 1] = False
    assert not gas_stays_connected(retreated, labelled, unlocked)
    apart = grown.copy()
    apart[2, 4] = True                     # no face neighbour in the connected gas
    assert not gas_stays_connected(apart, labelled, unlocked)
    chained = grown.copy()
    chained[2, 3] = True                   # touches only gas added since: only a labelling can tell
    assert not gas_stays_connected(chained, labelled, unlocked)
    locked = unlocked.copy()
    locked[2, 1] = -1.0                    # (2, 2) touches only locked gas
    assert not gas_stays_connected(grown, labelled, locked)
    wrapped = labelled.copy()
    wrapped[2, 6] = True                   # next to (3, 0) in flat order only, across the array's edge
    assert not gas_stays_connected(wrapped, labelled, unlocked)


def test_dilation_and_connectivity_are_scipys_reference_operations():
    # dilate is d one-dimensional maximum filters and connected_to a table lookup by label; both must
    # give node for node what a binary dilation by the 3^d cube and np.isin on the labels give
    from lsmpqs.connectivity import connected_to, dilate

    rng = np.random.default_rng(5)
    for shape in ((40, 31), (17, 23, 19)):
        phase = ndimage.gaussian_filter(rng.standard_normal(shape), 1.5) > 0.1  # blobs touching the faces
        cube = ndimage.generate_binary_structure(len(shape), len(shape))
        assert np.array_equal(dilate(phase), ndimage.binary_dilation(phase, structure=cube))
        seeds = np.zeros(shape, dtype=bool)
        seeds[0] = True
        for full in (False, True):
            labels, _ = ndimage.label(phase, structure=cube if full else None)
            touching = np.unique(labels[seeds])
            expected = np.isin(labels, touching[touching > 0])
            assert expected.any() and not expected.all()
            assert np.array_equal(connected_to(phase, seeds, full_connectivity=full), expected)
