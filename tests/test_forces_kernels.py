"""The kernels of lsmpqs.forces against slow numpy and scipy references; the same bits on any BLAS thread count."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy import ndimage

from lsmpqs import Grid
from lsmpqs import forces
from lsmpqs.forces import quadrature, sampling
from lsmpqs.geometry import mask_level_set

from force_scenes import cap_scene


# --- kernels against slow numpy references ---------------------------------------------------

@pytest.mark.parametrize("dim", [2, 3])
def test_fold_and_multilinear_match_scipy_with_mirror_boundaries(dim):
    rng = np.random.default_rng(3)
    shape = (7, 6, 5)[:dim]
    grid = Grid(shape, 0.3, (0.2, -0.1, 0.4)[:dim])
    values = rng.normal(size=shape)
    points = np.asarray(grid.origin) + rng.uniform(-1.5, 1.0, (200, dim)) * (np.array(shape) - 1) * 0.3 * 1.5
    u = np.empty(dim)
    sign = np.empty(dim)
    ours = []
    for p in points:
        sampling.fold_into_grid(p, np.array(grid.origin), grid.spacing, np.array(shape), u, sign)
        ours.append(sampling.multilinear(values.ravel(), np.array(shape), u))
    reference = ndimage.map_coordinates(values, grid.to_voxel(points).T, order=1, mode="mirror")
    assert np.allclose(ours, reference, atol=1e-12)


def slow_unmasked_excess(phi, psi, tolerance, layers):
    excess = phi - psi
    known = np.abs(excess) > tolerance
    for _ in range(layers):
        new, new_known = excess.copy(), known.copy()
        for index in zip(*np.nonzero(~known)):
            candidates = []
            for axis in range(phi.ndim):
                for side in (-1, 1):
                    near, far = list(index), list(index)
                    last = phi.shape[axis] - 1
                    for item, step in ((near, side), (far, 2 * side)):
                        q = index[axis] + step
                        item[axis] = -q if q < 0 else (2 * last - q if q > last else q)
                    if known[tuple(near)] and known[tuple(far)]:
                        candidates.append(2 * excess[tuple(near)] - excess[tuple(far)])
            if candidates:
                new[index] = min(np.mean(candidates), 0.0)
                new_known[index] = True
        excess, known = new, new_known
    return excess


def test_unmasked_excess_matches_a_slow_reference():
    phi, grid, packing, _ = cap_scene(2, math.radians(60.0), 0.1)
    psi = mask_level_set(packing, grid, reach=1.0)
    fast = sampling.unmasked_excess(phi.ravel(), psi.ravel(), np.array(grid.shape), 1e-9, 2).reshape(grid.shape)
    slow = slow_unmasked_excess(phi, psi, 1e-9, 2)
    assert np.allclose(fast, slow, atol=1e-12)
    assert (fast <= phi - psi + 1e-12).all()       # masked nodes only ever get gas values


def test_surface_sampling_matches_a_numpy_reference():
    # g at the quadrature points: e read with scipy at the two shells, F and S in numpy
    phi, grid, packing, _ = cap_scene(2, math.radians(50.0), 0.05)
    dx = grid.spacing
    psi = mask_level_set(packing, grid, reach=1.0)
    shape = np.array(grid.shape)
    excess = sampling.unmasked_excess(phi.ravel(), psi.ravel(), shape, forces.MASK_TOLERANCE * dx,
                                    forces.UNMASK_LAYERS)
    normals, _ = quadrature.unit_sphere_quadrature(2, 400)
    m = len(normals)
    gas, exposure, density, gradient = np.empty(m), np.empty(m), np.empty(m), np.empty((m, 2))
    contact = forces._contact_parameters(dx)
    shells = np.array(forces.SHELLS) * dx
    sampling.sample_surface(excess, shape, np.array(grid.origin), dx, packing.centres, packing.radii, 0,
                          np.array([0]), normals, shells, contact, forces.EXPOSURE_WIDTH * dx, forces.STEP * dx,
                          False, False, gas, exposure, density, gradient)
    e1, e2 = (ndimage.map_coordinates(excess.reshape(grid.shape),
                                      grid.to_voxel(packing.centres[0] + (1.0 + d) * normals).T, order=1,
                                      mode="mirror") for d in shells)
    d1, d2 = shells
    rising = e2 >= e1
    surface = np.where(rising, (d2 * e1 - d1 * e2) / (d2 - d1), e2)
    rise = np.where(rising, d1 * (e2 - e1) / (d2 - d1), 0.0)
    film, slope, floor, width = contact
    f = d1 * (surface - film * np.exp(-(rise / (slope * d1)) ** 2)) / (rise + floor)
    x = np.clip(f / width, -1.0, 1.0)
    expected = 1.0 - 0.5 * (1.0 + x + np.sin(np.pi * x) / np.pi)
    assert np.allclose(gas, expected, atol=1e-10)
    assert (exposure == 1.0).all()


def test_forces_give_the_same_bits_whatever_the_blas_thread_count():
    # the kinematic rule amplifies the last bits of a force into a different run: the quadrature sums
    # were BLAS products once, which OpenBLAS splits over its threads above 9216 elements and adds in
    # another order, so a run changed with OMP_NUM_THREADS (and with the machine's core count).  The
    # scene: 31 spheres of a dense pack cut by a wavy interface, 5 nodes per radius (4608 points each)
    if (os.cpu_count() or 1) < 2:
        pytest.skip("one core: BLAS runs on one thread whatever it is told")
    script = """
import hashlib, math, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from force_scenes import masked
from msp import node_coordinates
from lsmpqs import Grid, forces
from lsmpqs.generators import random_close_packing
packing = random_close_packing(4.0, 3, solid_fraction=0.6, seed=1)
grid = Grid.for_box(packing.box, 0.2)
x = node_coordinates(grid)
phi = masked(packing, grid, x[..., 0] - 2.0 + 0.4 * np.sin(2.1 * x[..., 1]) * np.cos(1.7 * x[..., 2]))
f = forces.grain_forces(phi, grid, packing, 3.0, 0.7, 30.0)
print(hashlib.sha1(f.total.tobytes() + f.gas_direction.tobytes()).hexdigest())
"""
    digests = []
    for threads in ("1", "2"):
        env = dict(os.environ, OMP_NUM_THREADS=threads, OPENBLAS_NUM_THREADS=threads)
        done = subprocess.run([sys.executable, "-c", script, os.path.dirname(os.path.abspath(__file__))],
                              env=env, capture_output=True, text=True, check=True)
        digests.append(done.stdout.strip())
    assert digests[0] == digests[1]
