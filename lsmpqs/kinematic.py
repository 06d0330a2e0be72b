"""The kinematic grain-displacement rule of the 2008 report (section 3).

After each converged curvature step every grain touching gas steps away
from it by

    d_i = 4 r_i (1 - r_i) k0 f_i,

r_i the gas-covered fraction of its surface and f_i the unit vector of the
integral of -n_s over the gas-covered part (``forces.GrainForces``).  A grain
half covered moves farthest; a grain wholly in gas or in water does not move.
A move is refused if the new centre would come closer than
``rigid_fraction * (r_i + r_j)`` to any other centre, or would leave the box.

Move order: grains are moved one at a time, largest step first (ties by
grain index), each checked against the positions the others have at that
moment, so the outcome depends only on the input.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .vacated import check_vacated_space


@dataclass(frozen=True)
class KinematicRule:
    """Parameters of the rule.

    Parameters
    ----------
    k0 : float
        Largest step, in the packing's length unit (reached at r = 1/2).
    rigid_fraction : float
        R_f: centres stay at least R_f (r_i + r_j) apart (0.8 in most of the report).
    pinned : tuple of int
        Indices of grains that never move (e.g. a boundary row).
    vacated_space : {"touching", "water"}
        What fills the space a grain leaves (``PQSSolver.move_grains``): the
        fluid that touched the grain there, or water.
    """

    k0: float
    rigid_fraction: float = 0.8
    pinned: tuple = ()
    vacated_space: str = "touching"

    def __post_init__(self):
        if not (np.isfinite(self.k0) and self.k0 > 0):
            raise ValueError(f"k0 must be a positive length, got {self.k0}")
        if not 0 < self.rigid_fraction <= 1:
            raise ValueError(f"the rigid fraction R_f must lie in (0, 1], got {self.rigid_fraction}")
        object.__setattr__(self, "pinned", tuple(int(i) for i in self.pinned))
        check_vacated_space(self.vacated_space)

    def steps(self, gas_fraction, gas_direction):
        """The proposed displacement of every grain, (N, d); zero for pinned grains."""
        r = np.asarray(gas_fraction, dtype=float)
        step = (4.0 * r * (1.0 - r) * self.k0)[:, None] * np.asarray(gas_direction, dtype=float)
        step[list(self.pinned)] = 0.0
        return step

    def move(self, packing, gas_fraction, gas_direction):
        """New centres after one application of the rule, and a mask of the grains that moved.

        Parameters
        ----------
        packing : Packing
        gas_fraction : ndarray, shape (N,)
        gas_direction : ndarray, shape (N, d)
            Unit vectors away from the gas (zero where a grain touches no gas).

        Returns
        -------
        centres : ndarray, shape (N, d)
        moved : ndarray of bool, shape (N,)
        """
        step = self.steps(gas_fraction, gas_direction)
        length = np.linalg.norm(step, axis=1)
        centres = packing.centres.copy()
        moved = np.zeros(packing.n_grains, dtype=bool)
        radii = packing.radii
        # a neighbour can block a move only if its old centre lies this close to the mover's:
        # both may have moved by up to the longest step
        reach = self.rigid_fraction * 2.0 * radii.max() + 2.0 * length.max(initial=0.0)
        tree = cKDTree(packing.centres)
        lower, upper = packing.box
        for i in sorted(np.flatnonzero(length > 0), key=lambda i: (-length[i], i)):
            target = centres[i] + step[i]
            if (target < lower).any() or (target > upper).any():
                continue
            others = [j for j in tree.query_ball_point(packing.centres[i], reach) if j != i]
            gaps = np.linalg.norm(centres[others] - target, axis=1) - self.rigid_fraction * (radii[i] + radii[others])
            if len(others) and gaps.min() < 0:
                continue
            centres[i] = target
            moved[i] = True
        return centres, moved
