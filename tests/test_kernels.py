"""Each numba kernel against a slow numpy reference or an analytic value on a small grid."""
import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from lsmpqs import Grid, Packing
from lsmpqs.geometry import mask_level_set
from lsmpqs.levelset import (PaddedLayout, cfl_time_step, curvature_at, interface_displacement, pqs_stage,
                             reinitialise_step, subcell_distances)
from lsmpqs.levelset.band import nodes_within
from lsmpqs.levelset.stencils import ENO2, WENO5
from lsmpqs.morphology import distance_to_zeros


def _sphere_field(dim, n=33, radius=0.6):
    """Signed distance to a circle/sphere of ``radius`` centred in [-1, 1]^dim, padded."""
    grid = Grid((n,) * dim, 2.0 / (n - 1), (-1.0,) * dim)
    axes = np.meshgrid(*[grid.axis_coordinates(k) for k in range(dim)], indexing="ij")
    layout = PaddedLayout(grid.shape)
    return grid, layout, layout.pad(np.sqrt(sum(a ** 2 for a in axes)) - radius)


def test_mask_level_set_matches_brute_force():
    rng = np.random.default_rng(1)
    centres, radii = rng.uniform(0, 4, (12, 3)), rng.uniform(0.3, 0.8, 12)
    packing = Packing(centres, radii, [[0, 0, 0], [4, 4, 4]])
    grid = Grid.for_box(packing.box, 0.1)
    reach = 0.5
    psi = mask_level_set(packing, grid, reach)
    axes = np.meshgrid(*[grid.axis_coordinates(k) for k in range(3)], indexing="ij")
    nodes = np.stack(axes, axis=-1)
    depth = radii - np.linalg.norm(nodes[..., None, :] - centres, axis=-1)
    assert np.allclose(psi, np.maximum(depth.max(axis=-1), -reach), atol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_curvature_of_circle_and_sphere(dim):
    grid, layout, phi = _sphere_field(dim)
    near = np.abs(layout.interior(phi)) < grid.spacing
    nodes = layout.interior_index.reshape(grid.shape)[near]
    kappa = curvature_at(phi.ravel(), nodes, layout.strides, grid.spacing)
    radius = 0.6 + layout.interior(phi)[near]
    # central differences of an exact distance function: second order, ~1 % at dx/R = 0.1
    assert np.allclose(kappa, (dim - 1) / radius, rtol=0.01)


def test_curvature_is_exact_for_a_quadratic_field():
    # central differences reproduce the first and second derivatives of a quadratic exactly,
    # so the kernel must match div(grad phi / |grad phi|) evaluated analytically
    grid = Grid((9, 8, 7), 0.1, (0, 0, 0))
    layout = PaddedLayout(grid.shape)
    x, y, z = np.meshgrid(*[grid.axis_coordinates(k) for k in range(3)], indexing="ij")
    field = layout.pad(0.3 * x ** 2 + 0.2 * y * z + 0.5 * z ** 2 + x)
    kappa = curvature_at(field.ravel(), layout.interior_index, layout.strides, grid.spacing).reshape(grid.shape)
    gx, gy, gz = 0.6 * x + 1.0, 0.2 * z, 0.2 * y + z
    hxx, hzz, hyz = 0.6, 1.0, 0.2
    norm_sq = gx ** 2 + gy ** 2 + gz ** 2
    exact = (norm_sq * (hxx + hzz) - (gx ** 2 * hxx + gz ** 2 * hzz + 2 * gy * gz * hyz)) / norm_sq ** 1.5
    inside = (slice(1, -1),) * 3  # the mirror ghosts are not the quadratic's continuation
    assert np.allclose(kappa[inside], exact[inside], rtol=1e-9)


@pytest.mark.parametrize("scheme", [ENO2, WENO5])
def test_circle_grows_and_shrinks_at_its_curvature(scheme):
    # phi_t + (C - kappa)|grad phi| = 0: a circle of radius R is at rest at C = 1/R,
    # grows for C > 1/R and shrinks for C < 1/R; over a short time its radius changes at (C - 1/R).
    grid, layout, phi0 = _sphere_field(2, n=65)
    unlocked_low, unlocked_high = np.full_like(phi0, -np.inf).ravel(), np.full_like(phi0, np.inf).ravel()
    band = layout.interior_index
    for curvature, sign in ((1 / 0.6, 0), (3.0, -1), (0.5, +1)):
        phi, spare = phi0.copy(), phi0.copy()
        dt = cfl_time_step(curvature, grid.spacing, 2, 0.5)
        steps = 40
        for _ in range(steps):
            layout.fill_ghosts(phi)
            pqs_stage(phi.ravel(), phi.ravel(), spare.ravel(), 0.0, band, layout.strides, grid.spacing, dt,
                      curvature, scheme, unlocked_low, unlocked_high)
            phi, spare = spare, phi
        centre = layout.interior(phi)[32, 32:]
        crossing = np.nonzero(centre >= 0)[0][0]
        radius = grid.spacing * (crossing - 1 + centre[crossing - 1] / (centre[crossing - 1] - centre[crossing]))
        expected = 0.6 + (curvature - 1 / 0.6) * steps * dt
        assert abs(radius - expected) < 0.1 * grid.spacing, (curvature, radius, expected)


@pytest.mark.parametrize("shape", [(40, 53), (21, 30, 17)])
def test_distance_to_zeros_is_scipys_distance_transform_bit_for_bit(shape):
    # the morphological start's distances; computed from scipy's feature transform to save its temporaries
    from scipy import ndimage
    rng = np.random.default_rng(3)
    for empty_fraction in (0.01, 0.3, 0.95):
        mask = rng.random(shape) >= empty_fraction
        assert np.array_equal(distance_to_zeros(mask, 0.0731), ndimage.distance_transform_edt(mask, sampling=0.0731))


def test_reinitialisation_restores_distance_and_keeps_the_interface():
    grid, layout, exact = _sphere_field(2, n=65)
    inner = layout.interior(exact)
    distorted = layout.pad(inner * (1.5 + 0.4 * np.tanh(4 * inner)))
    nodes = layout.interior_index
    near = np.empty(nodes.size, dtype=np.bool_)
    distance = np.empty(nodes.size)
    subcell_distances(distorted.ravel(), nodes, layout.strides, near, distance)
    phi, spare = distorted.copy(), distorted.copy()
    for _ in range(30):
        layout.fill_ghosts(phi)
        reinitialise_step(phi.ravel(), spare.ravel(), distorted.ravel(), nodes, near, distance, layout.strides,
                          grid.spacing, 0.3 * grid.spacing, WENO5)
        phi, spare = spare, phi
    band = np.abs(inner) < 4 * grid.spacing
    # second order: a twentieth of a node spacing on this circle (kappa dx = 0.05); the distortion was 0.5 dx
    assert np.abs(layout.interior(phi) - inner)[band].max() < 0.1 * grid.spacing
    moved = interface_displacement(distorted.ravel(), phi.ravel(), nodes, layout.strides,
                                   np.full(phi.size, -np.inf), np.full(phi.size, np.inf), grid.spacing)
    assert moved < 0.02


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("scheme", [ENO2, WENO5])
def test_kernels_in_runs_give_each_node_its_own_value_bit_for_bit(dim, scheme):
    # pqs_stage and reinitialise_step take their nodes in runs of consecutive flat indices, one
    # axis at a time, so that LLVM vectorises WENO5; a node must get the same bits as when it is
    # the only node of a call: runs broken by gaps in the band and, in reinitialisation, by a
    # change of the upwind side (the sign of phi0)
    grid, layout, phi = _sphere_field(dim, n=15 if dim == 3 else 41)
    rng = np.random.default_rng(5)
    noisy = (phi + 0.05 * grid.spacing * rng.standard_normal(phi.shape)).ravel()
    band = nodes_within(noisy, layout.interior_index, 3 * grid.spacing)
    band = band[rng.random(band.size) > 0.1]  # gaps inside the runs
    near, distance = np.empty(band.size, dtype=np.bool_), np.empty(band.size)
    subcell_distances(noisy, band, layout.strides, near, distance)
    low, high = np.full(noisy.size, -np.inf), np.full(noisy.size, np.inf)

    def stage(nodes, out, curvature):
        pqs_stage(noisy, noisy, out, 0.5, nodes, layout.strides, grid.spacing, 1e-4, curvature, scheme, low, high)

    def reinitialise(nodes, out, j):
        reinitialise_step(noisy, out, noisy, nodes, near[j], distance[j], layout.strides, grid.spacing,
                          0.3 * grid.spacing, scheme)

    for curvature in (2.0, -2.0):
        together, alone = noisy.copy(), noisy.copy()
        stage(band, together, curvature)
        for j in range(band.size):
            stage(band[j:j + 1], alone, curvature)
        assert np.array_equal(together, alone) and not np.array_equal(together, noisy), curvature
    together, alone = noisy.copy(), noisy.copy()
    reinitialise(band, together, slice(None))
    for j in range(band.size):
        reinitialise(band[j:j + 1], alone, slice(j, j + 1))
    assert np.array_equal(together, alone) and not np.array_equal(together, noisy)


def test_parallel_kernels_give_the_same_bits_on_any_number_of_threads():
    # pqs_stage and reinitialise_step split their nodes into blocks run in parallel; each node
    # reads only the source field, so the result must not depend on the thread count (run files
    # are bit-for-bit reproducible on machines with different core counts)
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has one thread here: nothing to compare")
    grid, layout, phi = _sphere_field(3, n=41)
    noisy = phi + 0.01 * grid.spacing * np.random.default_rng(3).standard_normal(phi.shape)
    band = layout.interior_index  # 41^3 nodes: many blocks
    low, high = np.full(noisy.size, -np.inf), np.full(noisy.size, np.inf)
    results = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        out = noisy.ravel().copy()
        pqs_stage(noisy.ravel(), noisy.ravel(), out, 0.5, band, layout.strides, grid.spacing, 1e-4, 2.0, WENO5,
                  low, high)
        near, distance = np.empty(band.shape[0], dtype=np.bool_), np.empty(band.shape[0])
        subcell_distances(noisy.ravel(), band, layout.strides, near, distance)
        reinitialised = noisy.ravel().copy()
        reinitialise_step(noisy.ravel(), reinitialised, noisy.ravel(), band, near, distance, layout.strides,
                          grid.spacing, 0.3 * grid.spacing, WENO5)
        results.append(np.concatenate([out, reinitialised]))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert not np.array_equal(results[0], np.concatenate([noisy.ravel()] * 2))
    assert np.array_equal(results[0], results[1])


def test_parallel_kernels_do_not_run_on_tbb_unless_asked():
    # lsmpqs puts OpenMP before TBB in numba's threading-layer priority: TBB's launches made the
    # kernels several times slower than one thread on two cores. A user's own choice is kept.
    probe = ("import lsmpqs, numpy as np\nfrom lsmpqs.levelset import PaddedLayout, pqs_stage\n"
             "from lsmpqs.levelset.stencils import WENO5\n"
             "layout = PaddedLayout((8, 8))\nphi = np.zeros(int(np.prod(layout.padded_shape)))\n"
             "free = np.full(phi.size, np.inf)\nband = layout.interior_index\n"
             "pqs_stage(phi, phi, phi.copy(), 0.5, band, layout.strides, 0.1, 1e-4, 1.0, WENO5, -free, free)\n"
             "import numba; print(numba.threading_layer())")
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    layer = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
    assert layer.stdout.strip() in ("omp", "workqueue")
    chosen = subprocess.run([sys.executable, "-c", probe], env=env | {"NUMBA_THREADING_LAYER": "workqueue"},
                            capture_output=True, text=True, check=True)
    assert chosen.stdout.strip() == "workqueue"
