"""Fluid forces on grains (lsmpqs.forces) against exact answers: closed forms, force balance, contacts, mirror faces.

Sources of the checks:
- closed forms for a gas cap of half-angle alpha on a disk / sphere (docs/physics.md,
  "Fluid forces on a grain"), with the cap cut by a plane;
- balance: an interface of uniform curvature C = Pc / gamma meeting the grains
  at the contact angle, touching no domain boundary, is in equilibrium with the
  grains alone (docs/physics.md), so the forces on the grains sum to zero; for a
  spherical bubble cut by grains each grain's force is zero on its own;
- contacts and mirror faces: overlapping grains in gas feel the pressure on their
  exposed surface only, and a grain on a mirror face feels the force of the full box.
"""
import math

import numpy as np
import pytest
from scipy import ndimage
from scipy.optimize import brentq

from lsmpqs import Grid, Packing, PQSSolver
from lsmpqs.forces import grain_forces

from force_scenes import cap_scene, masked
from msp import node_coordinates

CAP_TOLERANCE = 0.01        # accuracy target (docs/solver.md): closed forms within 1 %
ALPHAS = (30.0, 60.0, 90.0, 120.0)
THETAS = (0.0, 30.0, 60.0)
CAP_SPACING = {2: 1.0 / 20, 3: 1.0 / 12}   # grid spacing for a unit grain: 20 nodes per radius in 2D, 12 in 3D


def closed_form(dim, alpha, theta, pc, gamma, radius=1.0):
    """Pressure and tension along e, and the sizes of the cos and sin parts of the tension (docs/physics.md)."""
    if dim == 2:
        pressure = -2.0 * pc * radius * math.sin(alpha)
        cos_part = 2.0 * gamma * math.cos(theta) * math.sin(alpha)
        sin_part = 2.0 * gamma * math.sin(theta) * math.cos(alpha)
        fraction = alpha / math.pi
    else:
        pressure = -math.pi * pc * radius ** 2 * math.sin(alpha) ** 2
        cos_part = 2.0 * math.pi * gamma * radius * math.sin(alpha) ** 2 * math.cos(theta)
        sin_part = 2.0 * math.pi * gamma * radius * math.sin(alpha) * math.cos(alpha) * math.sin(theta)
        fraction = 0.5 * (1.0 - math.cos(alpha))
    return pressure, sin_part - cos_part, abs(cos_part) + abs(sin_part), fraction


# --- 1. closed forms -----------------------------------------------------------------------------

@pytest.mark.parametrize("dim", [2, 3])
def test_gas_cap_matches_the_closed_forms(dim):
    pc, gamma = 3.0, 0.7
    worst = 0.0
    for alpha_deg in ALPHAS:
        alpha = math.radians(alpha_deg)
        phi, grid, packing, e = cap_scene(dim, alpha, CAP_SPACING[dim])
        for theta_deg in THETAS:
            theta = math.radians(theta_deg)
            f = grain_forces(phi, grid, packing, pc, gamma, theta_deg)
            pressure, tension, tension_scale, fraction = closed_form(dim, alpha, theta, pc, gamma)
            pressure_error = np.linalg.norm(f.pressure[0] - pressure * e) / abs(pressure)
            # the tension vanishes where theta = alpha: measure it against the size of its two parts
            tension_error = np.linalg.norm(f.tension[0] - tension * e) / tension_scale
            print(f"{dim}D alpha {alpha_deg:5.1f} theta {theta_deg:4.1f}: pressure {100 * pressure_error:.3f} %, "
                  f"tension {100 * tension_error:.3f} %, r {f.gas_fraction[0]:.4f} vs {fraction:.4f}")
            assert pressure_error < CAP_TOLERANCE
            assert tension_error < CAP_TOLERANCE
            assert abs(f.gas_fraction[0] - fraction) < CAP_TOLERANCE * fraction
            assert np.allclose(f.gas_direction[0], -e, atol=CAP_TOLERANCE)
            assert np.allclose(f.total, f.pressure + f.tension)
            worst = max(worst, pressure_error, tension_error)
    print(f"{dim}D worst closed-form error {100 * worst:.3f} %")


def test_cap_forces_vary_smoothly_as_the_grain_moves_across_a_cell():
    # voxel counting would jump by a node's worth of surface (~5 % of the cap force here) as the
    # grain moves; the surface quadrature with a smoothed indicator must not
    alpha, theta, pc, gamma = math.radians(50.0), math.radians(40.0), 2.0, 1.0
    pressure, tension, scale, _ = closed_form(2, alpha, theta, pc, gamma)
    errors = []
    for shift in np.linspace(0.0, 1.0, 11):
        centre = np.array([0.3, 0.7]) * shift * CAP_SPACING[2]
        phi, grid, packing, e = cap_scene(2, alpha, CAP_SPACING[2], centre=centre, e=[0.6, 0.8])
        f = grain_forces(phi, grid, packing, pc, gamma, 40.0)
        errors.append(np.linalg.norm(f.total[0] - (pressure + tension) * e) / (abs(pressure) + scale))
    print("relative error over one cell of motion:", np.round(errors, 5))
    assert max(errors) < 0.002   # a fifth of the closed-form tolerance, at every offset


# --- 2. force balance --------------------------------------------------------------------------

def bubble_scene(dim, theta, spacing, rho=1.0):
    """A gas ball of radius rho cut by grains placed so that it meets each at contact angle theta.

    A grain of radius R at distance sqrt(R^2 + rho^2 + 2 R rho cos(theta)) from the ball's centre
    meets its surface at theta through water (the construction of lsmpqs.throats).  Pc = gamma (d - 1) / rho.
    """
    centre = np.array([0.031, -0.017, 0.011][:dim])
    if dim == 2:
        radii = np.array([0.6, 0.9, 0.75, 1.1])
        angles = np.radians([15.0, 100.0, 200.0, 290.0])
        directions = np.column_stack([np.cos(angles), np.sin(angles)])
    else:
        radii = np.array([0.6, 0.9, 0.75, 1.1, 0.8])
        directions = np.array([[1, 0.2, 0.1], [-0.3, 1, 0.2], [-0.8, -0.5, 0.3], [0.2, -0.6, -1], [0.1, 0.3, 1]])
        directions = directions / np.linalg.norm(directions, axis=1)[:, None]
    distance = np.sqrt(radii ** 2 + rho ** 2 + 2.0 * radii * rho * math.cos(theta))
    packing = Packing(centre + distance[:, None] * directions, radii, [[-3.2] * dim, [3.2] * dim])
    grid = Grid.for_box(packing.box, spacing)
    ball = np.linalg.norm(node_coordinates(grid) - centre, axis=-1) - rho
    return masked(packing, grid, ball), grid, packing, (dim - 1) / rho


@pytest.mark.parametrize("dim, spacings", [(2, (0.05, 0.025)), (3, (0.1, 0.05))])
def test_grains_cutting_a_spherical_bubble_feel_no_net_force(dim, spacings):
    # Each grain's pressure force is balanced by the tension at its own contact line
    # (F = [-2 Pc R sin(alpha) + 2 gamma sin(theta - alpha)] e = 0 in 2D with R sin(alpha) =
    # rho sin(theta - alpha)), so |F_i| / |pressure_i| measures the integration error; it must
    # fall with the grid spacing.
    theta = math.radians(45.0)
    residuals = []
    for spacing in spacings:
        phi, grid, packing, pc = bubble_scene(dim, theta, spacing)
        f = grain_forces(phi, grid, packing, pc, 1.0, 45.0)
        residual = np.linalg.norm(f.total, axis=1) / np.linalg.norm(f.pressure, axis=1)
        total = np.linalg.norm(f.total.sum(axis=0)) / np.linalg.norm(f.pressure, axis=1).max()
        print(f"{dim}D spacing {spacing}: |F_i| / |pressure_i| = {np.round(residual, 4)}, |sum F| / max = {total:.4f}")
        assert (f.gas_fraction > 0.02).all()
        residuals.append(residual.max())
    # measured: 2D 3.8 % -> 0.9 %, 3D 4.8 % -> 1.4 % (second order in 2D)
    assert residuals[1] < 0.5 * residuals[0]
    assert residuals[1] < 0.02


def pore_ring(gaps=(0.4, 0.5, 0.45, 0.6, 0.5)):
    """Five disks around a pore (radii 0.8-1.1, gaps 0.4-0.6) and a wall of disks sealing the inlet face x-.

    The centres lie at one distance D from the pore centre, chosen so that
    consecutive disks leave the given gaps.  Throat half-gaps 0.2-0.3: entry
    curvatures above 3.3, so gas filling the pore rests at C = 2.5.
    """
    radii = np.array([1.0, 0.8, 1.1, 0.9, 1.0])
    chords = radii + np.roll(radii, -1) + np.asarray(gaps)
    distance = brentq(lambda d: (2.0 * np.arcsin(chords / (2.0 * d))).sum() - 2.0 * np.pi,
                      chords.max() / 2.0 + 1e-9, 10.0)
    angles = 0.3 + np.concatenate([[0.0], np.cumsum(2.0 * np.arcsin(chords / (2.0 * distance)))[:-1]])
    ring = distance * np.column_stack([np.cos(angles), np.sin(angles)])
    half = 3.5
    wall_y = np.linspace(-half, half, 8)   # radius 0.8 every 1.0: the face is inside the wall disks
    wall = np.column_stack([np.full(len(wall_y), -half), wall_y])
    return Packing(np.vstack([ring, wall]), np.concatenate([radii, np.full(len(wall_y), 0.8)]),
                   [[-half, -half], [half, half]])


@pytest.mark.filterwarnings("ignore:the inlet face")   # the inlet is sealed on purpose
@pytest.mark.parametrize("theta", [0.0, 30.0])
def test_forces_on_a_trapped_bubble_computed_by_pqs_sum_to_zero(theta):
    # Gas put in the pore grows to rest at C = 2.5 with a meniscus meeting the disks at theta in each
    # throat (entries above 3 at 30 degrees); it touches no box face and no other grain, so the forces
    # on the five ring disks sum to zero.  What is left measures the solver's menisci and the force
    # integration together.
    packing = pore_ring()
    curvature = 2.5
    imbalance = []
    for voxels in (12, 24):
        probe = PQSSolver(packing, voxels)
        bubble = np.linalg.norm(node_coordinates(probe.grid), axis=-1) - 0.5
        solver = PQSSolver(packing, voxels, initial_gas=bubble, contact_angle=theta)
        record = solver.equilibrate(curvature)
        assert record.converged
        labels, count = ndimage.label(solver.phi < 0)
        assert count == 1, "the bubble must be the only gas"
        f = grain_forces(solver.phi, solver.grid, packing, curvature, 1.0, contact_angle=theta)
        assert (f.gas_fraction[:5] > 0.1).all() and (f.gas_fraction[5:] == 0).all()
        assert (f.total[5:] == 0).all()
        largest = np.linalg.norm(f.total, axis=1).max()
        imbalance.append(np.linalg.norm(f.total.sum(axis=0)) / largest)
        print(f"{voxels} nodes per radius 0.8: |sum F| / max |F_i| = {imbalance[-1]:.4f}, "
              f"r = {np.round(f.gas_fraction[:5], 3)}")
    # measured 4.8 % at 12 and 1.6 % at 24 nodes per smallest radius at theta = 0, 3.0 % and 1.8 % at 30,
    # where the menisci converge to first order only (docs/physics.md, "Contact angle in the interface")
    assert imbalance[1] < 0.03
    assert imbalance[1] < (0.6 if theta == 0 else 0.75) * imbalance[0]


# --- contacts and mirror faces ----------------------------------------------------------------

def test_overlapping_grains_in_gas_feel_pressure_only_on_their_exposed_surface():
    # Two overlapping disks wholly in gas: on each the pressure acts on the exposed arc, the net
    # force 2 Pc R sin(beta) toward the other disk (beta the half-angle of the hidden arc); no
    # contact line, so no tension, which tests the correction to the cos(theta) identity at the rim.
    radii = np.array([1.0, 0.7])
    separation = 1.4
    packing = Packing([[0.0, 0.0], [separation, 0.0]], radii, [[-1.5, -1.5], [2.5, 1.5]])
    grid = Grid.for_box(packing.box, 0.025)
    phi = masked(packing, grid, np.full(grid.shape, -1.0))
    pc, gamma = 2.0, 1.0
    f = grain_forces(phi, grid, packing, pc, gamma, 30.0)
    half_chord = math.sqrt(radii[0] ** 2 - ((separation ** 2 + radii[0] ** 2 - radii[1] ** 2)
                                            / (2 * separation)) ** 2)
    expected = 2.0 * pc * half_chord
    print("pressure", f.pressure, "expected", expected, "tension", f.tension)
    assert np.allclose(f.pressure, [[expected, 0.0], [-expected, 0.0]], atol=0.01 * expected)
    assert np.abs(f.tension).max() < 0.01 * gamma * radii.sum()
    hidden = [math.asin(half_chord / r) / math.pi for r in radii]
    assert np.allclose(f.gas_fraction, 1.0 - np.array(hidden), atol=0.01)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_grain_on_a_mirror_face_sees_the_mirror_image_of_the_gas(dim):
    # The half box with the grain centred on its face y = 0 stands for the full box (docs/physics.md,
    # levelset.padded): the same gas cap, symmetric about the face, gives the same force.
    spacing = 0.05 if dim == 2 else 0.1
    alpha = math.radians(70.0)   # the cap; the contact angle is 30 degrees
    e = np.array([0.8, 0.0, 0.6][:dim])
    results = []
    for lower in (-1.3, 0.0):
        box = np.array([[-1.3, lower, -1.3][:dim], [1.3] * dim])
        centre = np.array([0.0137, 0.0, 0.0071][:dim])
        packing = Packing([centre], [1.0], box)
        grid = Grid.for_box(box, spacing)
        plane = math.cos(alpha) - (node_coordinates(grid) - centre) @ e
        results.append(grain_forces(masked(packing, grid, plane), grid, packing, 2.0, 1.0, 30.0))
    full, half = results
    print("full box", full.total, "half box", half.total)
    assert np.allclose(half.total, full.total, atol=1e-3 * np.linalg.norm(full.total))
    assert abs(half.gas_fraction[0] - full.gas_fraction[0]) < 1e-3
