"""Imbibition: "Imbibition from a drained state refills at lower C (hysteresis: the imbibition curve lies below the drainage curve)."

Geometry (2D, mirror plane y = 0 on the axis, mirror plane y = 1.2 through
the grain centres): a pore body between two throats.

    A  (0, 1.2)   radius 1     throat 1 on the axis at x = 0, half-gap 0.2 (entry 1/h = 5)
    P  (1.2, 1.2) radius 0.4   the roof of the pore body (overlaps A and B)
    B  (2.4, 1.2) radius 1.05  throat 2 on the outlet face x = 2.4, half-gap 0.15 (entry 6.7)

Box x in [-1.5, 2.4], y in [0, 1.2].  The body between the throats is about
0.8-0.9 in half-width, with water-holding corners where P meets A and B.
Drainage: gas fills the wide inlet region at C of order 1, enters the body
through throat 1 at C about 5 and crosses throat 2 to the outlet at C about
6.5.  Imbibition from C = 8 back down: the body refills only when the
meniscus radius 1/C approaches the body's width, at C of order 1.

Throat 2 sits on the outlet face on purpose.  The outlet plane is a water
reservoir, and gas that covers a whole outlet plane (as it does when the
region next to the outlet is an open channel) touches only grains, mirror
planes and the reservoir: it has no free interface, and lowering C never
brings the water back.  With the throat on the outlet face the grain B meets
the reservoir plane, the water in that corner keeps a meniscus, and
imbibition can start from it.

Grid: spacing 0.05 (8 voxels per smallest radius 0.4): throat 1 has 4 voxels
across its half-gap, throat 2 has 3.
"""

from lsmpqs import Packing, PQSSolver

from msp import ascii_picture, pore_volume

CENTRES = [[0.0, 1.2], [1.2, 1.2], [2.4, 1.2]]
RADII = [1.0, 0.4, 1.05]
BOX = [[-1.5, 0.0], [2.4, 1.2]]
VOXELS = 8
DRAINAGE = (1.0, 2.0, 3.0, 4.0, 4.6, 5.2, 5.6, 6.0, 6.4, 7.0, 8.0)
IMBIBITION = (7.0, 6.0, 5.2, 4.6, 4.0, 3.0, 2.0, 1.6, 1.4, 1.2, 1.0, 0.8, 0.6)
BODY_SCALE = 0.1      # a saturation change this large moves a pore body (the body is ~45 % of the pore space)
CLEARLY_BELOW = 0.5   # "clearly below the drainage entry": at most half of it


def test_imbibition_refills_below_the_drainage_curve():
    solver = PQSSolver(Packing(CENTRES, RADII, BOX), VOXELS, inlet="x-", outlet="x+")
    dx = solver.grid.spacing
    pore = pore_volume(solver)
    drainage = [solver.equilibrate(C) for C in DRAINAGE]
    print("\nafter drainage:\n" + ascii_picture(solver))
    imbibition = [solver.equilibrate(C) for C in IMBIBITION]
    print("after imbibition:\n" + ascii_picture(solver))
    for name, records in (("drainage", drainage), ("imbibition", imbibition)):
        print(name + ": " + "  ".join(f"C {r.curvature:g}: Sw {r.water_saturation:.4f}"
                                      f"{' (percolated)' if r.percolated else ''}" for r in records))
        assert all(r.converged for r in records)
    assert drainage[-1].percolated, "drainage must go past percolation"

    # the drainage entry: the first step that moves a pore body's worth of water out
    sw_drain = [r.water_saturation for r in drainage]
    entry = next(C for C, before, after in zip(DRAINAGE[1:], sw_drain, sw_drain[1:]) if before - after > BODY_SCALE)

    # imbibition below drainage at every curvature both visited; tolerance: the
    # saturation of one node spacing of interface motion along the whole free
    # interface (the level set's resolution of a meniscus position)
    drained = {r.curvature: r for r in drainage}
    gaps = []
    for r in imbibition:
        if r.curvature in drained:
            d = drained[r.curvature]
            tol = dx * max(d.interface_area, r.interface_area) / pore
            gaps.append(d.water_saturation - r.water_saturation)
            print(f"C = {r.curvature:g}: Sw drainage {d.water_saturation:.4f}, imbibition {r.water_saturation:.4f}, "
                  f"tolerance {tol:.4f}")
            assert r.water_saturation <= d.water_saturation + tol
    assert len(gaps) >= 5
    assert max(gaps) > BODY_SCALE, "no hysteresis gap"

    # water refills (Sw rises by a pore body) only at C clearly below the drainage entry
    sw_imb = [drainage[-1].water_saturation] + [r.water_saturation for r in imbibition]
    refills = [C for C, before, after in zip(IMBIBITION, sw_imb, sw_imb[1:]) if after - before > BODY_SCALE]
    print(f"drainage entry C = {entry:g}; imbibition refills at C = {refills}")
    assert refills, "the pore body never refilled"
    assert max(refills) <= CLEARLY_BELOW * entry
    assert sw_imb[-1] >= sw_drain[0] - BODY_SCALE, "imbibition did not bring back the water of the first drainage step"
