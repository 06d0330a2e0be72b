"""3D throat of three equal spheres: entry curvature near Mayer-Stowe-Princen, below Haines (docs/physics.md).

Accuracy target (docs/solver.md): "3D throat of three equal spheres (touching, and with small gaps): the
critical C lies within 5 % of the MS-P value, which the test computes itself,
and clearly below the Haines value."

docs/physics.md: MS-P treats the throat as a prism; a real throat widens on both
sides, so the converged 3D entry curvature sits somewhat below MS-P (public C
LSMPQS, gap 0.2 R: C R = 6.25-6.30 at 12 voxels per radius, 6.01-6.03 at 16,
against MS-P 6.41), and "within 5 %" is to be read as the band from 10 %
below to 3 % above MS-P.  That band is what these tests assert.

How the entry curvature is measured: drainage on a schedule of multiples of
the MS-P value C0, in 2 % steps around the band (0.80 first, to move the flat
inlet interface up to the throat, then 0.86, 0.88, 0.90, ..., 1.02, 1.03).
The entry lies in (C_dry, C_wet], C_dry the last step that did not
percolate and C_wet the first that did.  The test asks for the whole bracket
inside the band, C_dry >= 0.90 C0 and C_wet <= 1.03 C0, so that a first
percolating step exactly on the lower band edge (entry somewhere in
(0.88, 0.90] C0) does not count as a pass.
"""
import math

import numpy as np
import pytest

from lsmpqs import PQSSolver
from lsmpqs.throats import (haines_curvature, inscribed_radius, mirror_mismatch, msp_critical_curvature,
                            msp_radius_range, three_sphere_throat, throat_plane)

from msp import drain_until_percolation, opening_area

R = 1.0
BAND = (0.90, 1.03)       # docs/physics.md: "within 5 %" read as 10 % below to 3 % above MS-P
HAINES_MARGIN = 0.95      # "clearly below the Haines value" (accuracy targets): at least 5 % below 2/r_t
SCHEDULE = (0.80, 0.86, 0.88, 0.90, 0.92, 0.94, 0.96, 0.98, 1.00, 1.02, 1.03)  # multiples of MS-P


# --- the analytic reference ------------------------------------------------------------------

def test_msp_reproduces_the_reference_values():
    # docs/physics.md: MS-P for gap 0.2 R is C R = 6.41 (two decimals: +-0.005);
    # Haines for touching spheres r_t = (2/sqrt(3) - 1) R, C R = 12.93.
    c_gap = msp_critical_curvature(R, 0.2 * R)
    c_touch = msp_critical_curvature(R, 0.0)
    print(f"\nMS-P: gap 0.2 R: C R = {c_gap:.4f}; touching: C R = {c_touch:.4f}")
    print(f"Haines: gap 0.2 R: C R = {haines_curvature(R, 0.2 * R):.4f}; touching: C R = {haines_curvature(R, 0.0):.4f}")
    assert abs(c_gap - 6.41) <= 0.005
    assert abs(inscribed_radius(R, 0.0) - (2 / math.sqrt(3) - 1) * R) < 1e-12
    assert abs(haines_curvature(R, 0.0) - 12.93) <= 0.005
    # MS-P sits below Haines (the inscribed circle over-predicts the entry curvature)
    for gap in (0.0, 0.1, 0.2, 0.3):
        assert msp_critical_curvature(R, gap) < haines_curvature(R, gap)
    # scale invariance: C R depends on gap / R only
    assert abs(msp_critical_curvature(2.0, 0.4) * 2.0 - c_gap) < 1e-9


@pytest.mark.parametrize("gap, r", [(0.0, 0.05), (0.0, 0.0883), (0.0, 0.12),
                                    (0.2, 0.11), (0.2, 0.156), (0.2, 0.2), (0.2, 0.25)])
def test_throat_plane_geometry_matches_a_rasterised_opening(gap, r):
    """The area and arc lengths of the gas region, checked independently.

    At theta = 0 the gas region in the throat plane is the morphological
    opening of the pore cross-section by a disk of radius r, rasterised here
    on 1000 pixels per side; its area and perimeter (Crofton) converge to the
    analytic values at first order in the pixel size, and are within 1 % and
    1.5 % at this resolution (measured: <= 0.8 % and <= 1.0 %).
    """
    t = throat_plane(R, gap, r)
    # the shoelace construction reduces to the closed form of the derivation at theta = 0
    a = 2 * R + gap
    d_m = math.sqrt((R + r) ** 2 - (a / 2) ** 2)
    beta = 2 * math.asin(a / (2 * (R + r)))
    phi_s = math.pi / 3 - 2 * math.atan(2 * d_m / a)
    closed = math.sqrt(3) / 4 * a * a - 3 * (a / 2) * d_m - 3 * R * R / 2 * phi_s + 3 * r * r / 2 * beta
    assert t.area == pytest.approx(closed, rel=1e-12)
    assert t.l_nw == pytest.approx(3 * r * beta, rel=1e-12)
    assert t.l_ns == pytest.approx(3 * R * phi_s, rel=1e-12)
    area, perimeter = opening_area(R, gap, r, pixels=1000)
    print(f"\ngap {gap}, r {r}: A_nw {t.area:.5f} (raster {area:.5f}), "
          f"L_nw + L_ns {t.l_nw + t.l_ns:.5f} (raster {perimeter:.5f})")
    assert area == pytest.approx(t.area, rel=0.01)
    assert perimeter == pytest.approx(t.l_nw + t.l_ns, rel=0.015)


def test_msp_root_is_a_force_balance_and_contact_angle_lowers_it():
    for gap in (0.0, 0.2):
        c = msp_critical_curvature(R, gap)
        r = 1 / c
        t = throat_plane(R, gap, r)
        assert t.area == pytest.approx(r * (t.l_nw + t.l_ns), rel=1e-9)
        lo, hi = msp_radius_range(R, gap)
        assert lo < r < hi
        # a wetting film that is less wetting (theta > 0) enters more easily
        values = [msp_critical_curvature(R, gap, theta) for theta in (0.0, 10.0, 30.0, 45.0)]
        assert all(b < a for a, b in zip(values, values[1:]))


# --- the solver --------------------------------------------------------------------------------

def fmt(value, scale):
    return "none" if value is None else f"{value * scale:.4f}"


def measure_entry(gap, voxels):
    packing = three_sphere_throat(R, gap, voxels)
    solver = PQSSolver(packing, voxels, inlet="x-", outlet="x+")
    c0 = msp_critical_curvature(R, gap)
    haines = haines_curvature(R, gap)
    print(f"\ngap {gap} R, {voxels:.4g} voxels per radius: grid {solver.grid.shape}, "
          f"mirror planes off the sphere centres by {np.round(mirror_mismatch(solver), 3).tolist()} node spacings")
    records, c_wet = drain_until_percolation(solver, [f * c0 for f in SCHEDULE], log=print)
    dry = [r.curvature for r in records if not r.percolated]
    c_dry = dry[-1] if dry else None
    wall = sum(r.wall_seconds for r in records)
    print(f"entry C R in ({fmt(c_dry, R)}, {fmt(c_wet, R)}] = ({fmt(c_dry, 1 / c0)}, {fmt(c_wet, 1 / c0)}] x MS-P; "
          f"MS-P {c0 * R:.4f}, Haines {haines * R:.4f}, C_wet / Haines {fmt(c_wet, 1 / haines)}; "
          f"band [{BAND[0] * c0 * R:.4f}, {BAND[1] * c0 * R:.4f}]; {wall:.1f} s")
    return records, c_dry, c_wet, c0, haines


def check_entry(records, c_dry, c_wet, c0, haines):
    assert all(r.converged for r in records), "a curvature step did not come to rest"
    assert c_wet is not None, f"no percolation up to {SCHEDULE[-1]} x MS-P"
    assert c_dry is not None and c_dry >= BAND[0] * c0 * (1 - 1e-12), (
        f"gas crossed the throat at C R = {c_wet * R:.4f} = {c_wet / c0:.3f} x MS-P, at or below the band's "
        f"lower edge {BAND[0]} x MS-P = {BAND[0] * c0 * R:.4f}: entry in ({fmt(c_dry, R)}, {c_wet * R:.4f}]")
    assert c_wet <= BAND[1] * c0 * (1 + 1e-12)
    assert c_wet < HAINES_MARGIN * haines


# Gap 0.2 R.  At 10 voxels per radius a/2 = 11 spacings and the z mirror plane
# misses sphere 3 by 0.05 spacing.  12 voxels per radius cannot put the mirror
# planes on the sphere centres: a/2 = 13.2 spacings, so the y mirror lands 0.2
# spacing off sphere 3 (joining it with its image) and the image of sphere 1
# narrows the 1-2 gap from 0.2 R to 0.167 R; the full cell y in [0, a] (26.4
# spacings) has the same defect.  The finer case therefore uses 150/11 = 13.64
# voxels per radius, where a/2 = 15 spacings and the z mirror misses by 0.02.
def test_gap_throat_entry_is_near_msp_and_settles_under_refinement():
    # At 10 voxels per radius the entry lies just below the band; refined to 13.6 it
    # rises into it: the value approaches MS-P from below.
    coarse = measure_entry(0.2 * R, 10)
    fine = measure_entry(0.2 * R, 150 / 11)
    check_entry(*fine)
    assert fine[2] >= coarse[2], "the entry curvature moved away from MS-P under refinement"


# Touching spheres.  15 voxels per radius: a/2 = 15 spacings, the z mirror
# misses sphere 3 by 0.02 spacing, and the MS-P corner menisci (radius 0.088 R)
# span 1.3 spacings; at 11 voxels per radius (one spacing) the entry drops
# to 0.90-0.92 x MS-P.
def test_touching_throat_entry_is_near_msp():
    check_entry(*measure_entry(0.0, 15))
