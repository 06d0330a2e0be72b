"""Scene: which effects a run simulates, and the physical parameters they need.

Only what a scene asks for is built and computed (docs/physics.md, "Effects").
An effect asked for without the parameters it needs is an error that says
what to add; nothing is filled in silently.  Parameters of effects that are
off are kept (so one set of material constants can serve a sweep over
effects) but are not used.

Units are SI where a parameter is physical (N/m, Pa, kg/m^3, m/s^2,
degrees for angles); ``k0`` is a length in the packing's unit, as in
``lsmpqs.kinematic``.
"""
from dataclasses import dataclass, fields
import json
import math
import numbers

from .vacated import VACATED_SPACE

MOBILITIES = ("fixed", "kinematic", "dem")
COHESION_SCALINGS = ("inverse_radius", "uniform")
# boolean effects, in the order effects() lists them
_SWITCHES = ("gas_pressure", "surface_tension", "gravity", "friction", "cohesion", "trapping")
_SEQUENCES = ("gravity_vector", "pinned")  # stored as JSON lists in HDF5 attributes


class SceneError(ValueError):
    """A scene that asks for an effect without what the effect needs."""


@dataclass(frozen=True)
class Scene:
    """What a run simulates.

    Parameters
    ----------
    mobility : {'fixed', 'kinematic', 'dem'}
        Grains held fixed (ordinary LSMPQS), moved by the kinematic rule, or
        moved by YADE to mechanical equilibrium under the fluid forces.
    dimension : {2, 3}
        2: disks (forces per unit depth; in YADE a layer of spheres), 3: spheres.
    gas_pressure, surface_tension : bool
        The two terms of the fluid force on a grain.  Either needs ``gamma``
        when the forces are computed in newtons (mobility 'dem'), surface
        tension always does (it integrates gamma along contact lines).
    gravity : bool
        Body force on the grains (mobility 'dem'); needs ``gravity_vector``.
    friction : bool
        Coulomb friction at grain contacts (mobility 'dem'); needs ``friction_angle``.
    cohesion : bool
        Cohesive bonds between touching grains (mobility 'dem'); needs ``c0``.
    trapping : bool
        Water cut off from the outlet stays water, and gas cut off from every
        gas source stays gas (``PQSSolver(trapping=...)``).
    contact_angle : float
        theta through water, degrees, in [0, 90) for drainage; 0 is perfect wetting.
        Counted as an effect when not zero.
    gamma : float
        Gas/water interfacial tension, N/m (0.05 in the report).
    friction_angle : float
        Grain-grain friction angle, degrees.  Walls are frictionless.
    c0 : float
        Cohesion (bond stress, Pa) of a grain of radius ``cohesion_radius``.
    cohesion_scaling : {'inverse_radius', 'uniform'}
        'inverse_radius': grain i has C_i = c0 * cohesion_radius / R_i;
        'uniform': C_i = c0.
    cohesion_radius : float or None
        Reference radius of ``c0``; None means the packing's smallest radius.
    young : float
        Young's modulus of the grains (contact stiffness), Pa; needed by 'dem'.
    poisson : float
        YADE's ratio of shear to normal contact stiffness.
    density : float
        Grain density, kg/m^3; needed by 'dem' (masses).
    gravity_vector : tuple of float
        Acceleration, m/s^2, one component per dimension (in 2D, in the x-y plane).
    k0 : float
        Kinematic step length (packing units); needed by 'kinematic'.
    rigid_fraction : float
        R_f of the kinematic rule: centres stay R_f (r_i + r_j) apart.
    pinned : tuple of int
        Grains the kinematic rule never moves (indices into the packing).
    vacated_space : {'touching', 'water'}
        What fills the space a moved grain vacated (``lsmpqs.vacated``).
    """

    mobility: str
    dimension: int
    gas_pressure: bool = True
    surface_tension: bool = False
    gravity: bool = False
    friction: bool = False
    cohesion: bool = False
    trapping: bool = True
    contact_angle: float = 0.0
    gamma: float = None
    friction_angle: float = None
    c0: float = None
    cohesion_scaling: str = "inverse_radius"
    cohesion_radius: float = None
    young: float = None
    poisson: float = 0.5
    density: float = None
    gravity_vector: tuple = None
    k0: float = None
    rigid_fraction: float = 0.8
    pinned: tuple = ()
    vacated_space: str = "touching"

    def __post_init__(self):
        if self.gravity_vector is not None:
            try:
                g = tuple(float(v) for v in self.gravity_vector)
            except (TypeError, ValueError):
                raise SceneError(f"gravity_vector must be a sequence of numbers, got {self.gravity_vector!r}") from None
            object.__setattr__(self, "gravity_vector", g)
        try:
            object.__setattr__(self, "pinned", tuple(int(i) for i in self.pinned))
        except (TypeError, ValueError):
            raise SceneError(f"pinned must be a sequence of grain indices, got {self.pinned!r}") from None
        _check(self)

    def effects(self):
        """Names of the effects that are on, in a fixed order.

        The mobility counts when grains move ('kinematic' or 'dem'; 'fixed' is
        the absence of it); the contact angle when it is not zero.
        """
        on = [] if self.mobility == "fixed" else [self.mobility]
        on += [name for name in _SWITCHES if getattr(self, name)]
        if self.contact_angle != 0:
            on.append("contact_angle")
        return on

    def solver_settings(self, **numerics):
        """The solver's ``SolverSettings`` of the numerical options ``numerics``.

        Trapping is an effect of the scene, so it is not among ``numerics``:
        the solver takes it as ``PQSSolver(trapping=scene.trapping)``.
        """
        from .settings import SolverSettings

        if "trapping" in numerics:
            raise SceneError("trapping is an effect of the scene: set Scene(trapping=...), not a solver setting")
        return SolverSettings(**numerics)

    def fixed_grains(self):
        """The grains of this scene held in place (``lsmpqs.grains.FixedGrains``), forces measured.

        gamma, the contact angle (degrees) and which force terms are computed
        are the scene's; with no gamma the forces are in units of gamma.  A
        scene with grains that move has this as its fixed-grain reference.
        """
        from .grains import FixedGrains

        return FixedGrains(1.0 if self.gamma is None else self.gamma, self.contact_angle, self.gas_pressure,
                           self.surface_tension)

    def grain_model(self):
        """The grain model lsmpqs runs for this scene's mobility (``lsmpqs.grains``).

        'fixed': ``fixed_grains()``; 'kinematic': the report's rule with the
        scene's k0, rigid fraction, pinned grains and vacated space.  The
        DEM ('dem') runs inside YADE (``yade_bridge.coupling.DemGrains``).
        """
        from .grains import KinematicGrains
        from .kinematic import KinematicRule

        fixed = self.fixed_grains()
        if self.mobility == "fixed":
            return fixed
        if self.mobility == "dem":
            raise SceneError("mobility 'dem' moves grains in YADE: run it with yade_bridge (cases/fracture.py)")
        return KinematicGrains(fixed.gamma, fixed.contact_angle, fixed.gas_pressure, fixed.surface_tension,
                               rule=KinematicRule(self.k0, self.rigid_fraction, self.pinned, self.vacated_space))

    def cohesion_of(self, radii):
        """Bond stress C_i (Pa) of grains of the given radii (an array or a number).

        Needs ``cohesion`` on.  With no ``cohesion_radius`` the smallest of
        ``radii`` is the reference, so pass all the packing's radii.
        """
        if not self.cohesion:
            raise SceneError("cohesion_of: this scene has cohesion off")
        import numpy as np
        radii = np.asarray(radii, dtype=float)
        if self.cohesion_scaling == "uniform":
            return np.full_like(radii, self.c0)
        reference = self.cohesion_radius if self.cohesion_radius is not None else radii.min()
        return self.c0 * reference / radii

    def to_attrs(self):
        """A flat dict of str/int/float/bool values for HDF5 attributes (None is left out)."""
        attrs = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            attrs[f.name] = json.dumps(list(value)) if f.name in _SEQUENCES else value
        return attrs

    @classmethod
    def from_attrs(cls, attrs):
        """The scene written by :meth:`to_attrs` (accepts h5py attrs and numpy scalars)."""
        known = {f.name: f for f in fields(cls)}
        unknown = set(attrs) - set(known)
        if unknown:
            raise SceneError(f"unknown scene attributes {sorted(unknown)}; known: {sorted(known)}")
        values = {}
        for name, value in attrs.items():
            if hasattr(value, "item"):  # numpy scalar
                value = value.item()
            if isinstance(value, bytes):
                value = value.decode()
            if name in _SEQUENCES:
                value = tuple(json.loads(value))
            values[name] = value
        return cls(**values)

    def to_json(self):
        return json.dumps(self.to_attrs(), sort_keys=True)

    @classmethod
    def from_json(cls, text):
        return cls.from_attrs(json.loads(text))


def _check(s):
    if s.mobility not in MOBILITIES:
        raise SceneError(f"mobility must be one of {list(MOBILITIES)}, got {s.mobility!r}")
    if s.dimension not in (2, 3):
        raise SceneError(f"dimension must be 2 or 3, got {s.dimension!r}")
    for name in _SWITCHES:
        if not isinstance(getattr(s, name), bool):
            raise SceneError(f"{name} must be True or False, got {getattr(s, name)!r}")
    _positive(s, "gamma", "c0", "cohesion_radius", "young", "density", "k0")
    if not (_finite(s.contact_angle) and 0 <= s.contact_angle < 90):
        raise SceneError(f"contact_angle is theta through water in degrees, in [0, 90); got {s.contact_angle!r}")
    if s.friction_angle is not None and not (_finite(s.friction_angle) and 0 <= s.friction_angle < 90):
        raise SceneError(f"friction_angle must be in [0, 90) degrees, got {s.friction_angle!r}")
    if not (_finite(s.poisson) and s.poisson > 0):
        raise SceneError(f"poisson (shear/normal stiffness ratio) must be positive, got {s.poisson!r}")
    if not (_finite(s.rigid_fraction) and 0 < s.rigid_fraction <= 1):
        raise SceneError(f"rigid_fraction R_f must lie in (0, 1], got {s.rigid_fraction!r}")
    if s.vacated_space not in VACATED_SPACE:
        raise SceneError(f"vacated_space must be one of {list(VACATED_SPACE)}, got {s.vacated_space!r}")
    if s.cohesion_scaling not in COHESION_SCALINGS:
        raise SceneError(f"cohesion_scaling must be one of {list(COHESION_SCALINGS)}, got {s.cohesion_scaling!r}")
    if s.gravity_vector is not None:
        g = s.gravity_vector
        if len(g) != s.dimension or not all(_finite(v) for v in g):
            raise SceneError(f"gravity_vector needs {s.dimension} finite components (m/s^2), got {g!r}")

    for effect in ("friction", "cohesion", "gravity"):
        if getattr(s, effect) and s.mobility != "dem":
            raise SceneError(
                f"{effect} acts on grains only in the DEM: it needs mobility 'dem', "
                f"this scene has mobility {s.mobility!r}")

    # each effect and what it needs
    needs = []
    if s.surface_tension:
        needs.append(("surface_tension", "gamma", "the interfacial tension in N/m, e.g. gamma=0.05"))
    if s.mobility == "dem":
        needs.append(("mobility 'dem'", "young", "Young's modulus in Pa: the contact stiffness"))
        needs.append(("mobility 'dem'", "density", "grain density in kg/m^3"))
        if s.gas_pressure:
            needs.append(("gas_pressure with mobility 'dem'", "gamma",
                          "the interfacial tension in N/m, to turn curvature into a pressure Pc = gamma C"))
    if s.mobility == "kinematic":
        needs.append(("mobility 'kinematic'", "k0", "the kinematic step length, in packing units"))
    if s.friction:
        needs.append(("friction", "friction_angle", "the grain friction angle in degrees"))
    if s.cohesion:
        needs.append(("cohesion", "c0", "the bond stress in Pa of a grain of radius cohesion_radius"))
    if s.gravity:
        needs.append(("gravity", "gravity_vector", "the acceleration in m/s^2, e.g. (0, -9.81)"))
    for effect, name, what in needs:
        if getattr(s, name) is None:
            raise SceneError(f"{effect} needs {name}: {what}")


def _finite(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _positive(s, *names):
    for name in names:
        value = getattr(s, name)
        if value is not None and not (_finite(value) and value > 0):
            raise SceneError(f"{name} must be a positive number, got {value!r}")
