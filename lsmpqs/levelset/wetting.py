"""Contact angle: phi continued into the grains so that its level sets meet the grain surface at theta.

At a zero contact angle the grains are an obstacle (phi >= psi, ``lsmpqs.pqs``)
and the interface meets them tangentially.  For 0 < theta < 90 degrees the
interface's level set is instead continued into the grains by the wetting
condition of Liu, Krishnan, Marella & Udaykumar (2005) and Jettestuen,
Helland & Prodanovic (2013):

    n_s . grad phi = cos(theta) |grad phi|   in the solid,

n_s = grad psi / |grad psi| the unit normal into the solid and phi > 0 water,
so that at the grain surface the interface normal (towards water) makes the
angle theta with n_s, theta measured through water.  The condition is the
steady state of

    phi_tau + v . grad phi = 0,  v = n_s - cos(theta) grad phi / |grad phi|,

(the Hamiltonian n_s . p - cos(theta) |p| is homogeneous of degree one, so
it equals v . p).  Along n_s, v has the component 1 - cos(theta) n_s . n_phi,
which is sin^2(theta) > 0 at the steady state: information flows from the
pore space into the grain, and the pore nodes' stencils, which reach a few
nodes into the grains, see an interface that continues through the grain
surface at the angle theta.
"""
import math

import numpy as np
from numba import njit, prange

from .advance import BLOCK
from .stencils import ENO2, one_sided_differences

EXTENSION_DTAU = 0.25  # pseudo-time step of the continuation, in node spacings (|v| <= 2)


def solid_normals(psi_padded, nodes, strides):
    """Unit normals into the solid (central differences of psi) at the flat indices ``nodes``, (n, d)."""
    flat = psi_padded.ravel()
    normals = np.empty((nodes.size, strides.size))
    for k, s in enumerate(strides):
        normals[:, k] = 0.5 * (flat[nodes + s] - flat[nodes - s])
    length = np.linalg.norm(normals, axis=1)
    return normals / np.where(length > 0, length, 1.0)[:, None]


@njit(cache=True, parallel=True)
def continue_into_solid(phi, scratch, nodes, normals, strides, cos_theta, iterations):
    """``iterations`` pseudo-time steps of phi_tau + v . grad phi = 0 on the solid ``nodes`` (in place).

    ``scratch`` is a field of phi's size; each step reads phi and writes the
    nodes' new values to ``scratch``, then copies them back (Jacobi), so the
    result does not depend on the order of the nodes or the thread count.
    Differences are ENO2, upwinded along each component of v.
    """
    count = nodes.shape[0]
    dim = strides.shape[0]
    for _ in range(iterations):
        for block in prange((count + BLOCK - 1) // BLOCK):
            for j in range(block * BLOCK, min(count, (block + 1) * BLOCK)):
                p = nodes[j]
                norm_sq = 0.0
                for k in range(dim):
                    slope = 0.5 * (phi[p + strides[k]] - phi[p - strides[k]])
                    norm_sq += slope * slope
                norm = math.sqrt(norm_sq)
                rate = 0.0
                for k in range(dim):
                    s = strides[k]
                    v = normals[j, k]
                    if norm > 1e-12:
                        v -= cos_theta * 0.5 * (phi[p + s] - phi[p - s]) / norm
                    backward, forward = one_sided_differences(phi, p, s, ENO2)
                    rate -= v * (backward if v > 0.0 else forward)
                scratch[p] = phi[p] + EXTENSION_DTAU * rate
        for j in prange(count):
            phi[nodes[j]] = scratch[nodes[j]]
