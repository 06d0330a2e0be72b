"""Contact angle in the interface: phi continued into the grains meets them at theta (lsmpqs.levelset.wetting)."""
import math

import numpy as np
import pytest

from lsmpqs import PQSSolver, curvature_schedule
from lsmpqs.cli import main
from lsmpqs.grid import Grid
from lsmpqs.levelset import PaddedLayout, continue_into_solid, solid_normals
from lsmpqs.packing import Packing
from lsmpqs.scene import Scene, SceneError
from lsmpqs.settings import SolverSettings
from lsmpqs.throats import throat_2d, two_disk_critical_curvature

from geometries import first_percolating

HALF_GAP = 0.3
VOXELS = 16  # 4.8 nodes across the half-gap: the ">= 4 nodes across the half-gap"


@pytest.mark.parametrize("theta", [30.0, 60.0])
def test_continuation_reproduces_a_plane_meeting_a_flat_wall_at_theta(theta):
    # A plane meeting the wall y = 0.5 at theta is the exact steady state of the continuation: with the grain
    # nodes overwritten, 400 pseudo-time steps must rebuild it.  ENO2 is exact on a linear field; the 0.03
    # spacings allow for the slow decay along the wall of the error the overwriting made.
    n = 60
    dx = 1.0 / n
    layout = PaddedLayout((n, n))
    x = np.arange(n) * dx
    X, Y = np.meshgrid(x, x, indexing="ij")
    psi = 0.5 - Y                         # grain below y = 0.5, normal into it -y
    t = math.radians(theta)
    plane = -(X - 0.5) * math.sin(t) - (Y - 0.5) * math.cos(t)   # water (phi > 0) towards -x; n_phi . n_s = cos t
    field = layout.pad(np.where(psi > 0, 0.3, plane))
    nodes = layout.interior_index[(psi.ravel() > 0) & (psi.ravel() < 10 * dx)]
    normals = solid_normals(layout.pad(psi), nodes, layout.strides)
    scratch = np.empty_like(field)
    for _ in range(400):
        layout.fill_ghosts(field)
        continue_into_solid(field.ravel(), scratch.ravel(), nodes, normals, layout.strides, math.cos(t), 1)
    near = (psi > 0) & (psi < 8 * dx) & (np.abs(X - 0.5) < 0.2)
    assert np.abs(layout.interior(field) - plane)[near].max() < 0.03 * dx


def _staircase(theta, radii, schedule_from):
    """The two-disk throat drained on 0.5 % steps of its analytic entry until it percolates: (records, entry).

    The spacing is 1 / VOXELS whatever the radii, so the half-gap spans the same nodes.
    """
    expected = two_disk_critical_curvature(*radii, HALF_GAP, theta)
    solver = PQSSolver(throat_2d(*radii, half_gap=HALF_GAP), VOXELS * min(radii), contact_angle=theta)
    records = [solver.equilibrate(c) for c in
               curvature_schedule(schedule_from * expected, 1.08 * expected, 0.005 * expected, +1)
               if not (solver.percolated())]
    return records, expected


@pytest.mark.parametrize("theta", [30.0, 60.0])
@pytest.mark.parametrize("radii", [(1.0, 1.0), (1.0, 1.5)], ids=["equal", "unequal"])
def test_two_disk_entry_follows_the_contact_angle(theta, radii):
    # Measured at 16 voxels per radius, 0.5 % steps: -2.5 % to +2.5 % of the analytic entry over
    # theta 0-60 and both pairs; at theta = 0 the same throat enters at +1.5 % (equal) and +2 % (unequal),
    # the solver's own bias (speed_tolerance; docs/physics.md).  3 % is that spread plus one step.
    records, expected = _staircase(theta, radii, schedule_from=0.94)
    assert all(r.converged for r in records)
    entry = first_percolating(records)
    print(f"theta {theta}, radii {radii}: first percolating C = {entry:.4f}, analytic {expected:.4f} "
          f"({100 * (entry / expected - 1):+.2f} %)")
    assert entry is not None
    assert abs(entry / expected - 1) <= 0.03


def test_resting_meniscus_meets_the_disks_at_theta():
    # Below entry the meniscus rests; in the grain the continued level sets make the angle theta with the
    # grain's normal.  Measured 29.1-30.0 degrees at 30 (1 node to 2.5 nodes deep); 1.5 degrees is that spread.
    theta = 30.0
    solver = PQSSolver(throat_2d(1.0, 1.0, half_gap=HALF_GAP), VOXELS, contact_angle=theta)
    for c in (1.0, 2.0, 2.5):
        assert solver.equilibrate(c).converged
    phi, psi, dx = solver.state()["phi"], solver.psi, solver.grid.spacing
    grad_phi, grad_psi = np.gradient(phi, dx), np.gradient(psi, dx)
    dot = sum(a * b for a, b in zip(grad_phi, grad_psi))
    length = np.sqrt(sum(a * a for a in grad_phi) * sum(b * b for b in grad_psi))
    contact = (np.abs(phi) < 0.5 * dx) & (psi > 0.5 * dx) & (psi < 2.5 * dx)
    angles = np.degrees(np.arccos(np.clip(dot[contact] / length[contact], -1.0, 1.0)))
    print(f"angles at the contact lines: {np.round(angles, 2)}")
    assert angles.size >= 4                     # two contact lines, a few nodes deep each
    assert np.abs(angles - theta).max() <= 1.5
    assert np.all(solver.phi >= solver.psi)     # what the forces and the run file see is masked by the grains


def test_between_large_grains_the_entry_is_that_of_a_slit_at_any_angle():
    # Disks of radius 5 across a half-gap of 0.3 are nearly a slit (entry cos(theta) / h, 7 % below the
    # two-disk value at 60 degrees).  Measured: +1.5 % at 0, 30 and 60 degrees alike, the staircase's own
    # bias at zero angle; the error of the small disks above comes from the grains' curvature
    # (docs/physics.md).  2 %: that bias plus one 0.5 % step.
    entries = {}
    for theta in (0.0, 60.0):
        records, expected = _staircase(theta, (5.0, 5.0), schedule_from=0.96)
        entries[theta] = first_percolating(records)
        print(f"theta {theta}: first percolating C = {entries[theta]:.4f}, analytic {expected:.4f}, "
              f"slit {math.cos(math.radians(theta)) / HALF_GAP:.4f}")
        assert abs(entries[theta] / expected - 1) <= 0.02
    assert entries[60.0] < 0.6 * entries[0.0]


def _flat_interface_at_rest(theta, voxels, start):
    """A flat interface x = ``start`` across a slit between two walls of disks, brought to rest at C = 0.

    Each wall is a row of disks of radius 1 on a mirror plane (y = 0 and y = 6), 0.4 apart (4 spacings at
    10 voxels per radius), so the slit is 4 radii wide.  The interface crosses the walls on the disks at
    x = 0, which it meets at theta where x = -cos(theta): a straight interface is then at rest at C = 0.
    The stricter speed tolerance: the contact line relaxes by diffusion across the slit, and the default
    stops it while it still creeps (up to a spacing short at 20 voxels per radius).
    Returns the interface's mean x over the rows clear of the walls, their spread (spacings), the solver.
    """
    walls = [[x, y] for y in (0.0, 6.0) for x in 2.4 * np.arange(-1, 2)]
    packing = Packing(np.array(walls), np.ones(len(walls)), np.array([[-3.6, 0.0], [3.6, 6.0]]))
    grid = Grid.for_box(packing.box, 1.0 / voxels)
    gas = np.broadcast_to((grid.axis_coordinates(0) - start)[:, None], grid.shape)
    solver = PQSSolver(packing, voxels, contact_angle=theta, initial_gas=gas,
                       settings=SolverSettings(speed_tolerance=1e-3))
    assert solver.equilibrate(0.0).converged
    return (*_crossing(solver), solver)


def _crossing(solver):
    """Mean x of the zero crossing over the rows 1.5 radii or more from the walls, and its spread in spacings."""
    phi, dx = solver.phi, solver.grid.spacing
    x_nodes, y_nodes = (solver.grid.axis_coordinates(axis) for axis in (0, 1))
    rows = phi[:, (y_nodes > 1.5) & (y_nodes < 4.5)]
    k = np.argmax((rows[:-1] < 0) & (rows[1:] >= 0), axis=0)        # the first gas-to-water node in each row
    left, right = np.take_along_axis(rows, k[None], 0)[0], np.take_along_axis(rows, k[None] + 1, 0)[0]
    crossings = x_nodes[k] - left * dx / (right - left)
    return crossings.mean(), (crossings.max() - crossings.min()) / dx


@pytest.mark.parametrize("theta, other", [(30.0, 60.0), (60.0, 30.0)])
def test_a_flat_interface_between_walls_of_grains_rests_where_it_meets_them_at_theta(theta, other):
    # The slit's interface rests flat at C = 0, at the place where it meets the grains at theta, reached
    # from either side, and stays there.  Measured at 10 voxels per radius: 0.50 spacings past -cos(theta)
    # at 30 degrees and 0.16 at 60 (towards 90 degrees: the contact line's lag, docs/physics.md), from
    # either side within 0.01; at 20 voxels per radius 0.18 and 0.09 spacings, so 0.009 and 0.005 radii
    # against 0.050 and 0.016; flat within 0.025 spacings.  At 30 degrees one degree more than theta
    # moves the rest by 0.09 spacings at 10 voxels per radius, so 0.6 spacings is theta within about a
    # degree beyond the measured lag; 0.05 spacings of spread or of difference between the two starts is
    # twice what was measured.
    analytic = -math.cos(math.radians(theta))
    rest, spread, solver = _flat_interface_at_rest(theta, 10, analytic)
    dx = solver.grid.spacing
    from_other_side, spread_other, _ = _flat_interface_at_rest(theta, 10, -math.cos(math.radians(other)))
    finer, spread_finer, _ = _flat_interface_at_rest(theta, 20, analytic)
    print(f"theta {theta}: rests at x = {rest:+.4f} ({(rest - analytic) / dx:+.3f} spacings past "
          f"{analytic:+.4f}), from the other side {from_other_side:+.4f}; at 20 voxels per radius "
          f"{finer:+.4f}; spreads {spread:.3f}, {spread_other:.3f}, {spread_finer:.3f} spacings")
    assert max(spread, spread_other, spread_finer) < 0.05
    assert abs(from_other_side - rest) < 0.05 * dx
    assert 0.0 <= rest - analytic < 0.6 * dx
    assert abs(finer - analytic) < 0.5 * abs(rest - analytic)
    assert solver.equilibrate(0.0).converged
    assert abs(_crossing(solver)[0] - rest) < 0.02 * dx      # no motion along the grains once at rest


def test_at_zero_angle_a_flat_interface_between_walls_of_grains_comes_to_rest_along_them():
    # The obstacle: at theta = 0 the interface rests tangent to the grains, at x = -1, and flat.  Measured
    # 0.03 spacings short of it from x = -0.8 at 10 voxels per radius.
    rest, spread, solver = _flat_interface_at_rest(0.0, 10, -0.8)
    print(f"theta 0: rests at x = {rest:+.4f}, spread {spread:.3f} spacings")
    assert abs(rest + 1.0) < 0.05 * solver.grid.spacing and spread < 0.05


@pytest.mark.parametrize("theta", [-1.0, 90.0, 120.0, float("nan")])
def test_a_contact_angle_outside_0_to_90_degrees_is_refused(theta, tmp_path, capsys):
    packing = throat_2d(half_gap=HALF_GAP)
    with pytest.raises(ValueError, match=r"degrees, in \[0, 90\)"):
        PQSSolver(packing, 4, contact_angle=theta)
    with pytest.raises(SceneError, match=r"degrees, in \[0, 90\)"):
        Scene("fixed", 2, contact_angle=theta)
    grains = tmp_path / "grains.txt"
    grains.write_text("#format x_y_z_r\n0 -1.3 0 1\n0 1.3 0 1\n")
    code = main(["drain", str(grains), "--box", "-1.5,-1.3,1.5,1.3", "--curvature", "1:2:1",
                 "--voxels-per-radius", "4", "--out", str(tmp_path / "run.h5"), "--contact-angle", str(theta),
                 "--quiet"])
    assert code == 2
    assert "degrees, in [0, 90)" in capsys.readouterr().err
    assert not (tmp_path / "run.h5").exists()


def test_three_sphere_entry_follows_msp_with_theta():
    # The band of tests/test_throat_3d.py (10 % below to 3 % above MS-P, docs/physics.md), at its
    # 13.6 voxels per radius; MS-P takes theta.  Measured: (0.96, 0.98] x MS-P at 30 degrees, against
    # (0.90, 0.92] at zero angle; and below zero angle's MS-P (6.41) by far more than the band.
    from msp import drain_until_percolation
    from lsmpqs.throats import msp_critical_curvature, three_sphere_throat
    schedule = (0.80, 0.86, 0.88, 0.90, 0.92, 0.94, 0.96, 0.98, 1.00, 1.02, 1.03)
    voxels, gap, theta = 150 / 11, 0.2, 30.0
    c0 = msp_critical_curvature(1.0, gap, theta)
    solver = PQSSolver(three_sphere_throat(1.0, gap, voxels), voxels, contact_angle=theta)
    records, entry = drain_until_percolation(solver, [f * c0 for f in schedule])
    assert entry is not None and all(r.converged for r in records)
    dry = records[-2].curvature
    print(f"theta {theta}: entry in ({dry / c0:.2f}, {entry / c0:.2f}] x MS-P {c0:.4f}")
    assert 0.90 * c0 <= dry * (1 + 1e-12) and entry <= 1.03 * c0 * (1 + 1e-12)
    assert entry < 0.90 * msp_critical_curvature(1.0, gap)


def test_imbibition_at_an_angle_lies_below_drainage():
    # Hysteresis: at every curvature imbibition holds no more water than drainage did (0.005: the
    # saturation of a resting step moves by about that between neighbouring steps' paths), and
    # imbibition to C = 0 takes water back.
    from lsmpqs.generators import random_packing
    from lsmpqs.packing import Packing
    jammed = random_packing(40, 2, radius_range=(0.8, 1.2), seed=3)
    solver = PQSSolver(Packing(jammed.centres, 0.85 * jammed.radii, jammed.box), 5, contact_angle=30.0)
    curvatures = np.arange(1.0, 7.01, 2.0)
    drained = [solver.equilibrate(c) for c in curvatures]
    imbibed = [solver.equilibrate(c) for c in curvatures[::-1]] + [solver.equilibrate(0.0)]
    assert all(r.converged for r in drained + imbibed)
    for down, up in zip(drained, imbibed[-2::-1]):
        assert up.water_saturation <= down.water_saturation + 0.005
    assert imbibed[-1].water_saturation > drained[-1].water_saturation + 0.2
    assert all(0.0 <= r.water_saturation <= 1.0 for r in drained + imbibed)
