"""2D throats between two disks: entry curvature 1/h, meniscus shape and position (docs/physics.md)."""
import numpy as np
import pytest

from lsmpqs import PQSSolver, curvature_schedule
from lsmpqs.run import run_schedule
from lsmpqs.throats import half_throat_2d, tangent_meniscus_apex, throat_2d

from geometries import first_percolating

HALF_GAP = 0.2
VOXELS = 20  # spacing 0.05 = h / 4: "at least 4 voxels across the half-gap" (accuracy targets, docs/solver.md)


@pytest.mark.parametrize("radii", [(1.0, 1.0), (1.0, 1.5)], ids=["equal", "unequal"])
def test_entry_curvature_is_one_over_half_gap(radii):
    # 1 % curvature steps; the accuracy targets allow 2 % between the first percolating C and 1/h.
    packing = throat_2d(*radii, half_gap=HALF_GAP)
    solver = PQSSolver(packing, VOXELS)
    records = run_schedule(solver, curvature_schedule(4.5, 5.5, 0.05, +1), progress=False)
    entry = first_percolating(records)
    print(f"radii {radii}: first percolating C = {entry}, 1/h = {1 / HALF_GAP}")
    assert entry is not None, "gas never crossed the throat"
    assert abs(entry - 1 / HALF_GAP) <= 0.02 / HALF_GAP
    assert all(r.converged for r in records)


def test_resting_meniscus_has_curvature_c_and_touches_both_disks():
    packing = half_throat_2d(half_gap=HALF_GAP)
    solver = PQSSolver(packing, VOXELS)
    dx = solver.grid.spacing
    x = solver.grid.axis_coordinates(0)
    for curvature in (3.0, 3.6, 4.2, 4.8):
        record = solver.equilibrate(curvature)
        assert record.converged and not record.percolated
        # free interface: more than two node spacings from the disk; 3 % (accuracy targets)
        kappa = solver.free_interface_curvature(clearance=2 * dx)
        assert kappa.size >= 4
        assert abs(kappa.mean() - curvature) <= 0.03 * curvature
        # apex on the throat axis (mirror plane y = 0), by linear interpolation of phi:
        # within a quarter node spacing of the circle of radius 1/C tangent to both disks
        row = solver.phi[:, 0]
        i = np.nonzero((row[:-1] < 0) & (row[1:] >= 0))[0][-1]
        apex = x[i] + dx * row[i] / (row[i] - row[i + 1])
        expected = tangent_meniscus_apex(1.0, HALF_GAP, curvature)
        print(f"C = {curvature}: mean free curvature {kappa.mean():.4f}, apex {apex:.4f} vs {expected:.4f}")
        assert abs(apex - expected) <= 0.25 * dx
