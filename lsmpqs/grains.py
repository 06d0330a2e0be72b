"""What the grains do after the interface has come to rest at a curvature.

A grain model has one method, ``settle(solver, curvature, record)``: it is
called with the solver at rest at ``curvature`` and the ``StepRecord`` of
that equilibration, lets the grains respond (or not), re-equilibrates the
interface where they moved, and returns the step's combined record and a
``GrainStep``.  ``FixedGrains`` and ``KinematicGrains`` live here; the DEM
model in ``yade_bridge.coupling`` follows the same protocol.

Forces are always reported at the converged interface of the final grain
positions of the step, so a run-file row's centres and forces describe the
same state.
"""
from dataclasses import dataclass, field, fields, replace
import json
import time

import numpy as np

from .forces import grain_forces
from .kinematic import KinematicRule

SUMMED = ("time_steps", "node_updates", "wall_seconds", "levelset_seconds", "reinit_seconds",
          "connectivity_seconds")


@dataclass(frozen=True)
class GrainStep:
    """Per-grain results of one curvature step.

    Attributes
    ----------
    centres : ndarray, shape (N, d)
        Grain centres at the end of the step.
    forces : ndarray, shape (N, d)
        Gas-pressure plus surface-tension force on each grain (packing units;
        per unit depth in 2D) at the step's converged interface.
    gas_fraction : ndarray, shape (N,)
        Gas-covered fraction of each grain's surface.
    moved : int
        Grain moves made during the step (summed over re-equilibrations).
    forces_seconds, motion_seconds : float
        Time spent integrating forces and moving grains (rule or DEM).
    extras : dict of str to float
        Further per-step numbers a grain model reports (the DEM's steps and
        wall stresses, say); each becomes a ``/steps/<name>`` dataset.
    """

    centres: np.ndarray
    forces: np.ndarray
    gas_fraction: np.ndarray
    moved: int
    forces_seconds: float = 0.0
    motion_seconds: float = 0.0
    extras: dict = field(default_factory=dict)


def combine(first, second):
    """One StepRecord for two equilibrations at the same curvature (counts and times add up)."""
    summed = {name: getattr(first, name) + getattr(second, name) for name in SUMMED}
    return replace(second, converged=first.converged and second.converged, **summed)


@dataclass(frozen=True)
class FixedGrains:
    """Grains held in place; forces are measured but not applied.

    Parameters
    ----------
    gamma : float
        Interfacial tension (force per length); Pc = gamma C.  With the
        default 1 the forces are in units of gamma times the packing's length.
    contact_angle : float
        Through water, in radians.
    """

    gamma: float = 1.0
    contact_angle: float = 0.0
    name = "fixed"

    def forces(self, solver, curvature):
        return grain_forces(solver.phi, solver.grid, solver.packing, pc=self.gamma * curvature, gamma=self.gamma,
                            contact_angle=self.contact_angle)

    def settle(self, solver, curvature, record):
        tick = time.perf_counter()
        forces = self.forces(solver, curvature)
        seconds = time.perf_counter() - tick
        return record, GrainStep(solver.packing.centres.copy(), forces.total, forces.gas_fraction, 0, seconds)

    def to_json(self):
        return json.dumps({"name": self.name, "gamma": self.gamma, "contact_angle": self.contact_angle})


@dataclass(frozen=True)
class KinematicGrains(FixedGrains):
    """The report's kinematic rule (``lsmpqs.kinematic``), applied once per curvature step.

    After the interface rests, grains touching gas step away from it; psi is
    rebuilt, the interface re-equilibrated at the same curvature, and the
    forces measured there.
    """

    rule: KinematicRule = None
    name = "kinematic"

    def __post_init__(self):
        if self.rule is None:
            raise ValueError("kinematic grains need a KinematicRule (k0, rigid fraction)")

    def settle(self, solver, curvature, record):
        tick = time.perf_counter()
        forces = self.forces(solver, curvature)
        forces_seconds = time.perf_counter() - tick
        tick = time.perf_counter()
        centres, moved = self.rule.move(solver.packing, forces.gas_fraction, forces.gas_direction)
        motion_seconds = time.perf_counter() - tick
        if moved.any():
            tick = time.perf_counter()
            solver.move_grains(centres, self.rule.vacated_space)
            motion_seconds += time.perf_counter() - tick
            record = combine(record, solver.equilibrate(curvature))
            tick = time.perf_counter()
            forces = self.forces(solver, curvature)
            forces_seconds += time.perf_counter() - tick
        return record, GrainStep(solver.packing.centres.copy(), forces.total, forces.gas_fraction,
                                 int(moved.sum()), forces_seconds, motion_seconds)

    def to_json(self):
        return json.dumps({"name": self.name, "gamma": self.gamma, "contact_angle": self.contact_angle,
                           "k0": self.rule.k0, "rigid_fraction": self.rule.rigid_fraction,
                           "pinned": list(self.rule.pinned), "vacated_space": self.rule.vacated_space})


def from_json(text):
    """The grain model a run file stored with ``to_json``."""
    spec = json.loads(text)
    name = spec.pop("name")
    if name == "fixed":
        return FixedGrains(**spec)
    if name == "kinematic":
        # run files written before vacated_space was a choice used "touching"
        rule = KinematicRule(spec.pop("k0"), spec.pop("rigid_fraction"), tuple(spec.pop("pinned")),
                             spec.pop("vacated_space", "touching"))
        return KinematicGrains(rule=rule, **spec)
    raise ValueError(f"run file grain model '{name}' cannot be continued by lsmpqs alone")


GRAIN_FIELDS = [f.name for f in fields(GrainStep) if f.name != "extras"]
