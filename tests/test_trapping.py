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


def test_trapping_checks_followed_and_skipped_give_the_same_run(monkeypatch):
    """What PQSSolver._update_trapping saves changes nothing.

    A check is skipped when the phases are those of the last check without
    news; otherwise the connected parts are followed from the last check
    (connectivity.ConnectedPart).  Over a drainage into the pocket and an
    imbibition back (where the gas retreats), bit for bit the same fields,
    locks and records as a run that labels both phases at every check; and
    fewer labellings, or this test could not fail.
    """
    import lsmpqs.connectivity

    calls = {"count": 0}
    label = lsmpqs.connectivity.connected_to

    def counted(*args, **kwargs):
        calls["count"] += 1
        return label(*args, **kwargs)

    monkeypatch.setattr(lsmpqs.connectivity, "connected_to", counted)
    results = {}
    for saving in (True, False):
        calls["count"] = 0
        solver, _ = make_solver(trapping=True)
        if not saving:
            solver._update_trapping = _labelling_every_check(solver)
        records = [solver.equilibrate(c) for c in SCHEDULE[:7] + IMBIBITION]
        results[saving] = (solver.state(), [(r.water_saturation, r.time_steps) for r in records], calls["count"])
    (state, records, labelled), (state_all, records_all, labelled_all) = results[True], results[False]
    for name in state:
        assert np.array_equal(state[name], state_all[name]), name
    assert records == records_all
    print(f"\n{labelled} labellings with the savings, {labelled_all} without")
    assert labelled < labelled_all / 2


def _labelling_every_check(solver):
    update = solver._update_trapping

    def every_time():
        solver._phases_without_news = None
        for part in (solver._water_part, solver._gas_part):
            part._phase = None          # nothing to follow from: the part is labelled
        return update()
    return every_time


def test_a_followed_connected_part_is_the_labelled_one():
    """ConnectedPart.update gives connected_to's answer node for node, following where it can.

    Blobs drifting through the grid in 2D and 3D, faces and full
    connectivity, against a labelling at every step; and the cases that
    need care: a ring cut at one node stays connected the other way round,
    a bridge cut is a split, a seed dropped, nodes joining through one
    another, neighbours in flat order across the array's edge.
    """
    from lsmpqs.connectivity import ConnectedPart, connected_to

    rng = np.random.default_rng(7)
    for shape in ((40, 31), (17, 23, 19)):
        for full in (False, True):
            seeds = np.zeros(shape, dtype=bool)
            seeds[0] = True
            field = ndimage.gaussian_filter(rng.standard_normal(shape), 1.5)
            part = ConnectedPart(seeds, full)
            for _ in range(150):
                field += 0.02 * ndimage.gaussian_filter(rng.standard_normal(shape), 2.0)
                phase = field > 0.05
                assert np.array_equal(part.update(phase), connected_to(phase, seeds, full))
            assert part.labellings < 150

    seeds = np.zeros((9, 9), dtype=bool)
    seeds[0] = True
    ring = np.zeros((9, 9), dtype=bool)
    ring[0] = ring[:, 0] = ring[:, 8] = ring[8] = True        # a square ring through the seed row
    stem = seeds.copy()
    stem[1:8, 4] = True                                        # a stem down from the seed row
    cases = {
        "ring cut at one node": (ring, _without(ring, (8, 4))),
        "bridge cut": (stem, _without(stem, (3, 4))),
        "seed dropped": (ring, _without(ring, (0, 4))),
        "joining through one another": (seeds, seeds | _nodes((9, 9), (1, 3), (2, 3), (3, 3), (3, 4))),
        "across the array's edge": (seeds, seeds | _nodes((9, 9), (2, 8), (3, 0))),
    }
    for name, (before, after) in cases.items():
        for full in (False, True):
            part = ConnectedPart(seeds, full)
            part.update(before)
            assert np.array_equal(part.update(after), connected_to(after, seeds, full)), (name, full)


def _without(mask, node):
    out = mask.copy()
    out[node] = False
    return out


def _nodes(shape, *nodes):
    out = np.zeros(shape, dtype=bool)
    for node in nodes:
        out[node] = True
    return out


def test_dilation_and_connectivity_are_scipys_reference_operations():
    # dilate is three one-node passes and connected_to a table lookup by label; both must give node
    # for node what a binary dilation by the 3^d cube and np.isin on the labels give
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
