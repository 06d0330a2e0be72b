"""Gas injected into a pore (``gas_source``, no inlet face) stays behind the pore's throats until C passes their entry.

Geometry: the trapping test's ring (tests/test_trapping.py): a pocket closed
by a top throat of half-gap 0.2 (entry 1/h = 5, docs/physics.md) and side gaps of
half-gap 0.075 (entry 13.3).  The source is a ball of radius 0.3 at the ring's
centre; the outlet is x+.  16 voxels per smallest radius (4 across h).
"""
import numpy as np
import pytest

from lsmpqs import Packing, PQSSolver

from msp import inside_convex_polygon, node_coordinates
from test_trapping import BOX, CENTRES, RADII, RING, VOXELS


def make_solver():
    packing = Packing(CENTRES, RADII, BOX)
    probe = PQSSolver(packing, VOXELS)
    distance = np.linalg.norm(node_coordinates(probe.grid) - RING, axis=-1)
    solver = PQSSolver(packing, VOXELS, inlet=None, outlet="x+", gas_source=distance - 0.3)
    return solver, inside_convex_polygon(node_coordinates(solver.grid), CENTRES)


def test_injected_gas_fills_its_pore_and_escapes_only_above_the_throat_entry():
    solver, ring = make_solver()
    dx = solver.grid.spacing
    for curvature in (2.0, 3.0, 4.6):    # 8 % below the entry 1/h = 5
        record = solver.equilibrate(curvature)
        outside = solver.gas() & ~ring
        # a meniscus held in the throat bulges past the line of centres by less than h
        assert outside.sum() * dx ** 2 < 2 * 0.2 * 0.2, f"gas left the pocket at C = {curvature}"
        assert not record.percolated
        assert record.water_saturation < 1.0
    escaped = solver.equilibrate(5.6)    # 12 % above the entry
    assert escaped.percolated, "gas held in the pocket above its throat's entry curvature"


def test_no_inlet_needs_a_source():
    packing = Packing(CENTRES, RADII, BOX)
    with pytest.raises(ValueError, match="gas_source"):
        PQSSolver(packing, VOXELS, inlet=None)
