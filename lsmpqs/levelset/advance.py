"""Prescribed-curvature motion: phi_t + b (C - kappa) |grad phi| = 0.

The driving term b C |grad phi| is upwinded (Godunov, ENO2/WENO5 one-sided
differences), the curvature term b kappa |grad phi| uses central differences,
and time advances with TVD (strong-stability-preserving) Runge-Kutta.  After
every stage the field is clamped between two locks, ``lower <= phi <= upper``:
``lower`` keeps gas out of grains (psi) and out of trapped water, ``upper``
keeps the inlet reservoir and trapped gas gas.  b = 1: time is measured in
units of length squared.
"""
import math

import numpy as np
from numba import njit, prange

from .stencils import curvature_and_gradient, upwind_squares

# (weight of the step's starting field) for each stage of SSP Runge-Kutta
RUNGE_KUTTA_STAGES = {2: (0.0, 0.5), 3: (0.0, 0.75, 1.0 / 3.0)}
BLOCK = 4096  # band nodes per parallel work item


def cfl_time_step(curvature, spacing, dim, cfl):
    """dt = cfl / (|C| / dx + 2 b d / dx^2) (b = 1).

    At cfl = 1 this is the forward-Euler limit of the full Laplacian; the
    curvature term only diffuses along the interface, so it is a safe step
    (see ``SolverSettings.cfl``).
    """
    return cfl / (abs(curvature) / spacing + 2.0 * dim / spacing ** 2)


@njit(cache=True, parallel=True)
def pqs_stage(source, base, out, alpha, band, strides, spacing, dt, curvature, scheme, lower, upper):
    """One Runge-Kutta stage on the band nodes.

    ``out[p] = clamp(alpha * base[p] + (1 - alpha) * (source[p] + dt * L(source)[p]))``
    with ``L = -(C - kappa) |grad phi|``.  ``out`` may be ``base`` but not ``source``.
    The curvature is clamped to one per node spacing, the largest a grid resolves.
    Every node depends only on ``source`` and itself, so blocks of the band
    run on all of numba's threads (``NUMBA_NUM_THREADS``) with the same
    result, bit for bit, as one thread.
    """
    inv_dx = 1.0 / spacing
    expanding = curvature > 0.0
    count = band.shape[0]
    for block in prange((count + BLOCK - 1) // BLOCK):
        first, stop = block * BLOCK, min(count, (block + 1) * BLOCK)
        upwind_sq = np.empty(stop - first)
        upwind_squares(source, band, first, stop, strides, scheme, expanding, None, upwind_sq)
        for j in range(first, stop):
            p = band[j]
            kappa, norm = curvature_and_gradient(source, p, strides)
            kappa = min(max(kappa, -1.0), 1.0) * inv_dx
            rate = (-curvature * math.sqrt(upwind_sq[j - first]) + kappa * norm) * inv_dx
            value = alpha * base[p] + (1.0 - alpha) * (source[p] + dt * rate)
            out[p] = max(min(value, upper[p]), lower[p])


@njit(cache=True)
def curvature_at(phi, nodes, strides, spacing):
    """Mean curvature at the given nodes (central differences, 1/length)."""
    out = np.empty(nodes.shape[0])
    for j in range(nodes.shape[0]):
        kappa, _ = curvature_and_gradient(phi, nodes[j], strides)
        out[j] = kappa / spacing
    return out
