"""What the grains do after the interface has come to rest at a curvature: the grain models.

A grain model is a mover for ``lsmpqs.step.curvature_step``, the loop every
run goes through: ``forces(solver, curvature)`` at the interface at rest,
``propose(packing, forces, round)`` new centres from them (or None: the
grains stay), at most ``max_rounds`` times a step, and ``report(start,
centres)`` what the step did (grains moved, extras for the run file).
``FixedGrains`` and ``KinematicGrains`` live here; the DEM model is
``yade_bridge.coupling.DemGrains``.
"""
from dataclasses import dataclass
import json
import math

import numpy as np

from .forces import grain_forces
from .kinematic import KinematicRule


@dataclass(frozen=True)
class FixedGrains:
    """Grains held in place; forces are measured but not applied.

    Parameters
    ----------
    gamma : float
        Interfacial tension (force per length); Pc = gamma C.  With the
        default 1 the forces are in units of gamma times the packing's length.
    contact_angle : float
        Through water, in degrees.
    gas_pressure, surface_tension : bool
        Which terms of the fluid force are computed (``grain_forces``).
    """

    gamma: float = 1.0
    contact_angle: float = 0.0
    gas_pressure: bool = True
    surface_tension: bool = True
    name = "fixed"
    max_rounds = 0                # fixed grains are never asked to move
    vacated_space = "touching"

    def forces(self, solver, curvature):
        return grain_forces(solver.phi, solver.grid, solver.packing, pc=self.gamma * curvature, gamma=self.gamma,
                            contact_angle=self.contact_angle, gas_pressure=self.gas_pressure,
                            surface_tension=self.surface_tension)

    def propose(self, packing, forces, round_index):
        return None

    def report(self, start, centres):
        """Grains whose centre the step changed, and no extras."""
        return int(np.any(centres != start, axis=1).sum()), {}

    def to_json(self):
        return json.dumps(self._spec())

    def _spec(self):
        return {"name": self.name, "gamma": self.gamma, "contact_angle_degrees": self.contact_angle,
                "gas_pressure": self.gas_pressure, "surface_tension": self.surface_tension}


@dataclass(frozen=True)
class KinematicGrains(FixedGrains):
    """The report's kinematic rule (``lsmpqs.kinematic``), applied once per curvature step.

    After the interface rests, grains touching gas step away from it; psi is
    rebuilt, the interface re-equilibrated at the same curvature, and the
    forces measured there.
    """

    rule: KinematicRule = None
    name = "kinematic"
    max_rounds = 1                # the rule is applied once per curvature step

    def __post_init__(self):
        if self.rule is None:
            raise ValueError("kinematic grains need a KinematicRule (k0, rigid fraction)")

    @property
    def vacated_space(self):
        return self.rule.vacated_space

    def propose(self, packing, forces, round_index):
        centres, moved = self.rule.move(packing, forces.gas_fraction, forces.gas_direction)
        return centres if moved.any() else None

    def _spec(self):
        return super()._spec() | {"k0": self.rule.k0, "rigid_fraction": self.rule.rigid_fraction,
                                  "pinned": list(self.rule.pinned), "vacated_space": self.rule.vacated_space}


def from_json(text):
    """The grain model a run file stored with ``to_json``."""
    spec = json.loads(text)
    name = spec.pop("name")
    # run files written when the grain models took radians stored "contact_angle"
    spec["contact_angle"] = spec.pop("contact_angle_degrees") if "contact_angle_degrees" in spec \
        else math.degrees(spec.pop("contact_angle", 0.0))
    if name == "fixed":
        return FixedGrains(**spec)
    if name == "kinematic":
        # run files written before vacated_space was a choice used "touching"
        rule = KinematicRule(spec.pop("k0"), spec.pop("rigid_fraction"), tuple(spec.pop("pinned")),
                             spec.pop("vacated_space", "touching"))
        return KinematicGrains(rule=rule, **spec)
    raise ValueError(f"run file grain model '{name}' cannot be continued by lsmpqs alone")

