"""Reinitialisation to a signed distance: phi_t + sign(phi0) (|grad phi| - 1) = 0.

Nodes next to the interface use the subcell fix of Russo & Smereka (2000):
they relax towards their distance estimate phi0 / |grad phi0| instead of
being upwinded across the interface, so the zero level set stays where it is
to second order.
"""
import math

import numpy as np
from numba import njit, prange

from .advance import BLOCK
from .stencils import upwind_squares


@njit(cache=True)
def subcell_distances(phi0, nodes, strides, near, distance):
    """Mark nodes with a sign change to an axis neighbour and estimate their distance (in node units)."""
    for j in range(nodes.shape[0]):
        p = nodes[j]
        centre = phi0[p]
        is_near = False
        norm_sq = 0.0
        for k in range(strides.shape[0]):
            s = strides[k]
            ahead = phi0[p + s]
            behind = phi0[p - s]
            if centre * ahead < 0.0 or centre * behind < 0.0:
                is_near = True
            slope = max(0.5 * abs(ahead - behind), abs(ahead - centre), abs(centre - behind), 1e-12)
            norm_sq += slope * slope
        near[j] = is_near
        distance[j] = centre / math.sqrt(norm_sq) if is_near else 0.0


@njit(cache=True, parallel=True)
def reinitialise_step(source, out, phi0, nodes, near, distance, strides, spacing, dtau, scheme):
    """One forward-Euler pseudo-time step of reinitialisation on ``nodes``.

    ``distance`` is in node units (from ``subcell_distances``); ``dtau`` in length.
    Each node reads only ``source`` and its own data, so blocks of nodes run
    in parallel with the result of one thread, bit for bit (as ``pqs_stage``).
    """
    inv_dx = 1.0 / spacing
    count = nodes.shape[0]
    for block in prange((count + BLOCK - 1) // BLOCK):
        first, stop = block * BLOCK, min(count, (block + 1) * BLOCK)
        norm_sq = np.empty(stop - first)
        upwind_squares(source, nodes, first, stop, strides, scheme, False, phi0, norm_sq)
        for j in range(first, stop):
            p = nodes[j]
            value = source[p]
            sign = 1.0 if phi0[p] > 0.0 else (-1.0 if phi0[p] < 0.0 else 0.0)
            if near[j]:
                rate = -(sign * abs(value) * inv_dx - distance[j])
            else:
                rate = -sign * (math.sqrt(norm_sq[j - first]) * inv_dx - 1.0)
            out[p] = value + dtau * rate
