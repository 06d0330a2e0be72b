"""Narrow band bookkeeping and the steady-state measure of interface motion."""
import numpy as np
from numba import njit


@njit(cache=True)
def nodes_within(phi, candidates, limit):
    """The candidate nodes with |phi| < limit, in order."""
    count = 0
    for j in range(candidates.shape[0]):
        if abs(phi[candidates[j]]) < limit:
            count += 1
    out = np.empty(count, dtype=np.int64)
    count = 0
    for j in range(candidates.shape[0]):
        if abs(phi[candidates[j]]) < limit:
            out[count] = candidates[j]
            count += 1
    return out


@njit(cache=True)
def nodes_near(phi, candidates, limit, reach, strides):
    """The candidate nodes with |phi| < limit, and those up to ``reach`` nodes from them along an axis.

    Reinitialisation works on these, so that nodes holding the far value
    (|phi| = limit) next to an advancing interface get their distance.
    """
    marked = np.zeros(phi.shape[0], dtype=np.bool_)
    for j in range(candidates.shape[0]):
        p = candidates[j]
        if abs(phi[p]) < limit:
            marked[p] = True
            for k in range(strides.shape[0]):
                for step in range(1, reach + 1):
                    marked[p + step * strides[k]] = True
                    marked[p - step * strides[k]] = True
    count = 0
    for j in range(candidates.shape[0]):
        if marked[candidates[j]]:
            count += 1
    out = np.empty(count, dtype=np.int64)
    count = 0
    for j in range(candidates.shape[0]):
        if marked[candidates[j]]:
            out[count] = candidates[j]
            count += 1
    return out


@njit(cache=True, inline="always")
def _crossing(a, b):
    """Where the linear interpolant from a (at 0) to b (at 1) is zero, clipped to [-1, 2]."""
    if a == b:
        return 0.5
    return min(max(a / (a - b), -1.0), 2.0)


@njit(cache=True)
def interface_displacement(before, after, nodes, strides, lower, upper, spacing):
    """Largest normal motion of the free zero level set between two fields, in node spacings.

    For every grid edge from a node in ``nodes`` that the interface crosses in
    either field, compare where the linear interpolant crosses zero.  Unlike
    the change of phi itself, this ignores the spreading of level sets next to
    a curved interface, which is not motion of the interface.  The shift along
    the edge is weighted by the edge's share of the gradient, |phi_q - phi_p| /
    spacing (at most 1): on an edge nearly parallel to the interface, or where
    phi is nearly flat (a sub-voxel film next to a grain), a tiny change of
    phi moves the crossing a long way along the edge but the interface hardly
    at all.  Edges with a node held at a lock (gas against a grain, trapped
    phases, the reservoir) are not free interface and are skipped.
    """
    worst = 0.0
    for j in range(nodes.shape[0]):
        p = nodes[j]
        if after[p] <= lower[p] or after[p] >= upper[p]:
            continue
        for k in range(strides.shape[0]):
            q = p + strides[k]
            if before[p] * before[q] > 0.0 and after[p] * after[q] > 0.0:
                continue
            if after[q] <= lower[q] or after[q] >= upper[q]:
                continue
            share = min(1.0, 0.5 * (abs(after[q] - after[p]) + abs(before[q] - before[p])) / spacing)
            worst = max(worst, share * abs(_crossing(after[p], after[q]) - _crossing(before[p], before[q])))
    return worst


@njit(cache=True)
def clamp_nodes(phi, nodes, lower, upper, limit):
    """phi = clip(phi, -limit, limit), then lower <= phi <= upper, on the given nodes."""
    for j in range(nodes.shape[0]):
        p = nodes[j]
        value = min(max(phi[p], -limit), limit)
        phi[p] = max(min(value, upper[p]), lower[p])


@njit(cache=True)
def gradient_drift(phi, reference, nodes, strides, lower, upper, spacing):
    """Mean growth of | |grad phi| - 1 | since ``reference``, over free nodes within one spacing of the interface.

    Tells when phi has drifted far enough from a signed distance to need
    reinitialisation (``reference`` is the field right after the last one).
    Nodes held at a lock in ``phi``, or next to one (where phi has a kink
    that no reinitialisation removes), are skipped; both fields are measured
    on the same nodes, since the first time step after a reinitialisation
    clamps many nodes next to grains, and a mean over the few nodes left
    would not be comparable with one over all of them.
    """
    total = 0.0
    count = 0
    for j in range(nodes.shape[0]):
        p = nodes[j]
        value = phi[p]
        if abs(value) >= spacing or value <= lower[p] or value >= upper[p]:
            continue
        norm_sq = 0.0
        reference_sq = 0.0
        kinked = False
        for k in range(strides.shape[0]):
            s = strides[k]
            for q in (p + s, p - s):
                if phi[q] <= lower[q] or phi[q] >= upper[q]:
                    kinked = True
            slope = 0.5 * (phi[p + s] - phi[p - s])
            norm_sq += slope * slope
            slope = 0.5 * (reference[p + s] - reference[p - s])
            reference_sq += slope * slope
        if kinked:
            continue
        total += abs(np.sqrt(norm_sq) / spacing - 1.0) - abs(np.sqrt(reference_sq) / spacing - 1.0)
        count += 1
    return total / count if count else 0.0
