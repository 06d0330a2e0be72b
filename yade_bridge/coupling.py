"""The coupled DEM-LSMPQS step (report section 4), as an lsmpqs grain model.

``DemGrains`` is a mover of ``lsmpqs.step.curvature_step``: with the
interface at rest at curvature C, the step repeats

1. per-grain fluid forces from the interface (``lsmpqs.forces``) in
   newtons (in 2D per unit depth, times the layer depth), applied with
   ``O.forces.setPermF`` (in 2D the out-of-plane components zero:
   unbalancedForce counts them although blockedDOFs ignore them);
2. the DEM, in chunks, until the unbalanced force is below
   ``unbalanced_tolerance`` and the wall stresses hold (changed by less than
   ``stress_tolerance`` over the last chunk); or until some grain has moved
   ``round_displacement`` since the round began, so that the interface
   follows the grains in steps it can track (gas pressure above the
   confining stress keeps pushing grains: a fracture opens round by round);
   or until ``max_dem_steps`` (reported in the step's ``dem_capped``);
3. the grain positions back to lsmpqs (``propose``), psi rebuilt, the
   interface re-equilibrated at the same C,

until no grain moved more than ``move_tolerance`` (in units of the smallest
radius) in a round, or after ``max_rounds`` rounds.  A step whose last
round did not end on the DEM's equilibrium (but on ``round_displacement``
or ``max_dem_steps``) is recorded as not settled (the step's ``settled``
extra): its grains were still being pushed when it ended.  Past the
pressure at which the gas opens the sample there may be no equilibrium to
reach, and the grains then move by the rounds' displacement limits rather
than by the pressure increment.

Units: lsmpqs works in ``length_unit`` metres (the cases use r_min), YADE in
metres, with Pc = gamma C, C in 1/length_unit.  A 2D force per unit depth
is scale-free in this convention (gamma times a function of the geometry),
so forces per depth in N/m come straight from lsmpqs; a 3D force is gamma
times a length, so lsmpqs's is in newtons per metre of ``length_unit`` and
is multiplied by ``length_unit``.
"""
from dataclasses import dataclass

import numpy as np

from lsmpqs.forces import grain_forces

from .build import O, grain_bodies, utils, vector3
from .dem_state import check_blowup, positions, wall_stresses


@dataclass(frozen=True)
class CouplingSettings:
    """Tolerances of the coupled step (module docstring).

    Parameters
    ----------
    unbalanced_tolerance : float
        DEM equilibrium: ``utils.unbalancedForce()`` below this.
    stress_tolerance : float
        ...and the wall stresses changed by less than this fraction over the last chunk.
    round_displacement : float
        A round ends once a grain has moved this far (smallest DEM grain radii).
    chunk : int
        DEM steps between equilibrium checks.
    max_dem_steps : int
        DEM steps allowed per round before the round is reported as capped.
    move_tolerance : float
        Grains and interface have stopped changing when no grain moved more
        than this, in smallest DEM grain radii, during one round.
    max_rounds : int
        DEM / interface rounds allowed per curvature step.
    """

    unbalanced_tolerance: float = 0.01
    stress_tolerance: float = 0.01
    round_displacement: float = 0.5
    chunk: int = 2000
    max_dem_steps: int = 100_000
    move_tolerance: float = 0.02
    max_rounds: int = 4

    def __post_init__(self):
        for name in ("unbalanced_tolerance", "stress_tolerance", "round_displacement", "move_tolerance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        for name in ("chunk", "max_dem_steps", "max_rounds"):
            if not getattr(self, name) >= 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")


class DemGrains:
    """Grains moved by YADE to mechanical equilibrium under the fluid forces.

    Parameters
    ----------
    scene : lsmpqs.scene.Scene
        Mobility 'dem'; its ``gamma``, ``contact_angle`` (degrees) and the
        ``gas_pressure`` / ``surface_tension`` switches set the forces.
    length_unit : float
        Metres per lsmpqs length unit.
    settings : CouplingSettings
    """

    name = "dem"
    vacated_space = "touching"  # what fills the space a grain leaves (PQSSolver.move_grains)

    def __init__(self, scene, length_unit, settings=CouplingSettings()):
        if scene.mobility != "dem":
            raise ValueError(f"DemGrains needs a scene with mobility 'dem', got {scene.mobility!r}")
        self.scene = scene
        self.length_unit = float(length_unit)
        self.settings = settings
        self.bodies = grain_bodies()
        self.r_min = min(O.bodies[i].shape.radius for i in self.bodies.grain_ids) / self.length_unit
        self.log = None  # a print-like callable told of every DEM round as it ends (progress)
        # of the step in progress (propose, report); settled: its last round ended on the DEM's equilibrium
        self._dem_steps, self._capped, self._rounds, self._settled = 0, False, 0, False

    def forces(self, solver, curvature):
        s = self.scene
        return grain_forces(solver.phi, solver.grid, solver.packing, pc=s.gamma * curvature, gamma=s.gamma,
                            contact_angle=s.contact_angle, gas_pressure=s.gas_pressure,
                            surface_tension=s.surface_tension)

    @property
    def max_rounds(self):
        return self.settings.max_rounds

    def propose(self, packing, forces, round_index):
        """Apply ``forces``, run one DEM round; the grain centres, or None when none moved ``move_tolerance``."""
        if round_index == 0:
            self._dem_steps, self._capped, self._rounds = 0, False, 0
        self._rounds += 1
        self._settled = False
        self.apply(forces.total)
        steps, ended = self._run_round()
        self._dem_steps += steps
        self._capped |= ended == "cap"
        centres = positions(self.bodies.grain_ids, self.bodies.dim) / self.length_unit
        moved = np.linalg.norm(centres - packing.centres, axis=1) / self.r_min
        if self.log is not None:
            self.log(f"  ... DEM round {self._rounds}/{self.settings.max_rounds}: {steps} DEM steps"
                     f"{' (capped)' if ended == 'cap' else ''}, grains moved up to {moved.max():.3f} r_min")
        self._settled = ended == "equilibrium"
        return None if moved.max() < self.settings.move_tolerance else centres

    def report(self, start, centres):
        """Grains displaced more than ``move_tolerance`` over the step, the DEM's steps and the wall stresses."""
        stresses = wall_stresses(self.bodies)
        displacement = np.linalg.norm(centres - start, axis=1) / self.r_min
        extras = {"dem_steps": int(self._dem_steps), "dem_capped": bool(self._capped), "rounds": int(self._rounds),
                  "settled": bool(self._settled),
                  "max_displacement": float(displacement.max()), "median_displacement": float(np.median(displacement)),
                  "sigma_v": float(stresses["sigma_v"]), "sigma_h": float(stresses["sigma_h"])}
        return int((displacement > self.settings.move_tolerance).sum()), extras

    def apply(self, forces):
        """Permanent forces in newtons on every grain, from lsmpqs's (module docstring: units).

        O.save does not keep permanent forces: call this again after O.load.
        """
        to_newtons = self.bodies.depth if self.bodies.dim == 2 else self.length_unit
        for body, force in zip(self.bodies.grain_ids, forces.tolist()):
            O.forces.setPermF(body, vector3([f * to_newtons for f in force]))

    def _run_round(self):
        """DEM steps until equilibrium, the round's displacement or the cap; (steps, which of the three ended it)."""
        cfg = self.settings
        ids = self.bodies.grain_ids
        start = positions(ids, self.bodies.dim)
        limit = cfg.round_displacement * self.r_min * self.length_unit
        stresses = self._stresses()
        taken = 0
        while taken < cfg.max_dem_steps:
            O.run(cfg.chunk, True)
            taken += cfg.chunk
            check_blowup(self.bodies)
            previous, stresses = stresses, self._stresses()
            steady = np.all(np.abs(stresses - previous) <= cfg.stress_tolerance * np.abs(previous).max())
            if utils.unbalancedForce() < cfg.unbalanced_tolerance and steady:  # NaN (no contacts) fails
                return taken, "equilibrium"
            if np.linalg.norm(positions(ids, self.bodies.dim) - start, axis=1).max() > limit:
                return taken, "displacement"
        return taken, "cap"

    def _stresses(self):
        s = wall_stresses(self.bodies)
        return np.array([s["sigma_v"], s["sigma_h"]])

    def to_json(self):
        return self.scene.to_json()
