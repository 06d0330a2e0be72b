"""Fluid forces on grains (lsmpqs.forces): what is not simulated, the inputs refused and the result's record.

Sources of the checks:
- grains that touch no gas feel exactly nothing;
- the promise (docs/physics.md, "Effects") that a scene computes only the effects it asks for.
"""
import numpy as np
import pytest

from lsmpqs import Grid, Packing
from lsmpqs import forces
from lsmpqs.forces import GrainForces, grain_forces, sampling

from force_scenes import masked
from msp import node_coordinates


# --- what is not simulated -------------------------------------------------------------------

def two_grain_scene():
    """Grain 0 under a gas cap, grain 1 far away in water."""
    box = np.array([[-1.3, -1.3], [4.0, 1.3]])
    packing = Packing([[0.0, 0.0], [2.8, 0.1]], [1.0, 0.9], box)
    grid = Grid.for_box(box, 0.05)
    plane = 0.3 - node_coordinates(grid)[..., 0]     # gas where x > 0.3 ... and beyond grain 0 only:
    plane = np.maximum(plane, node_coordinates(grid)[..., 0] - 1.6)   # gas in the slab 0.3 < x < 1.6
    return masked(packing, grid, plane), grid, packing


def test_grains_not_touching_gas_feel_exactly_nothing():
    phi, grid, packing = two_grain_scene()
    f = grain_forces(phi, grid, packing, 2.0, 1.0, 30.0)
    assert f.gas_fraction[0] > 0.2 and np.linalg.norm(f.total[0]) > 0.1
    assert f.gas_fraction[1] == 0.0
    for field in (f.gas_direction, f.pressure, f.tension, f.total):
        assert (field[1] == 0.0).all()
    all_water = grain_forces(np.abs(phi) + 3 * grid.spacing, grid, packing, 2.0, 1.0, 17.0)   # films 3 dx thick
    for field in (all_water.gas_fraction, all_water.gas_direction, all_water.pressure, all_water.tension):
        assert (field == 0.0).all()


def test_effects_not_asked_for_are_zero_and_not_computed(monkeypatch):
    phi, grid, packing = two_grain_scene()
    calls = []
    real = sampling.sample_surface

    def recording(*args):
        calls.append(args[13:15])          # want_rim, want_line
        return real(*args)

    monkeypatch.setattr(forces, "sample_surface", recording)
    theta = 40.0   # degrees
    both = grain_forces(phi, grid, packing, 2.0, 1.0, theta)
    assert calls[-1] == (True, True)
    no_tension = grain_forces(phi, grid, packing, 2.0, 1.0, theta, surface_tension=False)
    assert calls[-1] == (False, False), "no contact-line integral without surface tension"
    assert (no_tension.tension == 0.0).all()
    assert np.array_equal(no_tension.pressure, both.pressure)
    assert np.array_equal(no_tension.total, no_tension.pressure)
    no_pressure = grain_forces(phi, grid, packing, 2.0, 1.0, theta, gas_pressure=False)
    assert (no_pressure.pressure == 0.0).all()
    assert np.allclose(no_pressure.tension, both.tension, rtol=1e-12, atol=0.0)
    assert np.array_equal(no_pressure.total, no_pressure.tension)
    grain_forces(phi, grid, packing, 2.0, 1.0, 0.0)
    assert calls[-1] == (True, False), "at zero contact angle the tension needs no line integral"
    neither = grain_forces(phi, grid, packing, 2.0, 1.0, theta, gas_pressure=False, surface_tension=False)
    assert (neither.total == 0.0).all()
    assert np.array_equal(neither.gas_fraction, both.gas_fraction)   # the kinematic rule still gets r and f


# --- inputs ---------------------------------------------------------------------------------------

def test_bad_inputs_are_refused_with_clear_messages():
    phi, grid, packing = two_grain_scene()
    with pytest.raises(ValueError, match="shape"):
        grain_forces(phi[:-1], grid, packing, 1.0, 1.0)
    bad = phi.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match=r"not finite at node \(3, 4\)"):
        grain_forces(bad, grid, packing, 1.0, 1.0)
    with pytest.raises(ValueError, match="gamma"):
        grain_forces(phi, grid, packing, 1.0, -0.1)
    with pytest.raises(ValueError, match="pc must be a finite number"):
        grain_forces(phi, grid, packing, np.inf, 1.0)
    with pytest.raises(ValueError, match="degrees, in \\[0, 180\\]"):
        grain_forces(phi, grid, packing, 1.0, 1.0, contact_angle=200.0)
    with pytest.raises(ValueError, match="contact_angle"):
        grain_forces(phi, grid, packing, 1.0, 1.0, contact_angle=-0.1)
    with pytest.raises(ValueError, match="quadrature"):
        grain_forces(phi, grid, packing, 1.0, 1.0, quadrature=0)
    with pytest.raises(ValueError, match="real numbers"):
        grain_forces(phi.astype(complex), grid, packing, 1.0, 1.0)
    with pytest.raises(ValueError, match="2D packing on a 3D grid"):
        grain_forces(np.zeros((5, 5, 5)), Grid((5, 5, 5), 0.5, (0, 0, 0)), packing, 1.0, 1.0)


def test_result_is_a_frozen_record_of_arrays():
    phi, grid, packing = two_grain_scene()
    f = grain_forces(phi, grid, packing, 1.0, 1.0)
    assert isinstance(f, GrainForces)
    assert f.gas_fraction.shape == (2,) and f.total.shape == (2, 2)
    with pytest.raises(AttributeError):
        f.total = None
