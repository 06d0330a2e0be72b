"""Typed numerical settings of the PQS solver.

One explanation for all options lives here; the command line, the run file
and the cases all pass a ``SolverSettings``.  Unknown keys are errors, never
silently ignored.  Physical effects are not numerics: trapping, for one, is
the scene's (``Scene.trapping``) and is given to ``PQSSolver`` beside these.
"""
from dataclasses import asdict, dataclass, fields

from .levelset import RUNGE_KUTTA_STAGES, SCHEMES


@dataclass(frozen=True)
class SolverSettings:
    """How the interface is evolved to rest at each curvature.

    Parameters
    ----------
    scheme : {'weno5', 'eno2'}
        Upwind scheme of the driving term.
    runge_kutta : {2, 3}
        Order of the TVD Runge-Kutta time stepping.
    cfl : float
        Time step dt = cfl / (|C| / dx + 2 d / dx^2) (``levelset.cfl_time_step``).
        The default 1 is inside the explicit limit: the central-difference
        curvature term's largest eigenvalue is about 4 (d - 1) / dx^2 (it
        diffuses along the interface only), so dt = dx^2 / (2 d) is 2/3 of
        the Runge-Kutta limit in 3D and 1/2 in 2D.  0.5 halves the step and
        doubles the cost with the same converged answers
        (``benchmarks/accuracy_cost.py``).
    band_width : float
        Half-width of the narrow band of evolved nodes, in node spacings.
    narrow_band : bool
        Evolve only the band (True) or every node (False, same answer, slower).
    reinit_iterations : int
        Pseudo-time steps of each reinitialisation to a signed distance.
    speed_tolerance : float
        The interface is at rest when its fastest point moves slower than this
        fraction of the speed the driving curvature alone would give (b C).
        This is what separates a meniscus creeping through a throat just above
        its entry curvature from one at rest.
    saturation_tolerance : float
        ...and when the water saturation changes by less than this between checks.
    max_time_steps : int or None
        Time steps allowed at one curvature before the step is reported as not
        converged.  None (default): 300 voxels_per_radius^2, since the explicit
        step scales with the spacing squared; well above what the converged
        steps of ``benchmarks/accuracy_cost.py`` take (its
        ``max_steps_per_vpr2`` column).
    morphological_start : bool
        Start each drainage step from the gas plus every ball of the meniscus
        radius that can slide there from the gas (see ``lsmpqs.morphology``),
        and repeat this whenever the interface is found sweeping through a
        pore: Haines jumps then take a few relaxation checks instead of a long
        explicit march.  Off: the interface marches from where it rested.
    """

    scheme: str = "weno5"
    runge_kutta: int = 2
    cfl: float = 1.0
    band_width: float = 5.0
    narrow_band: bool = True
    reinit_iterations: int = 8
    speed_tolerance: float = 1e-2
    saturation_tolerance: float = 1e-4
    max_time_steps: int = None
    morphological_start: bool = True

    def __post_init__(self):
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {sorted(SCHEMES)}, got '{self.scheme}'")
        if self.runge_kutta not in RUNGE_KUTTA_STAGES:
            raise ValueError(f"runge_kutta must be one of {sorted(RUNGE_KUTTA_STAGES)}, got {self.runge_kutta}")
        if not 0 < self.cfl <= 1:
            raise ValueError(f"cfl must be in (0, 1], got {self.cfl}")
        if self.band_width < 4:
            raise ValueError(f"band_width must be at least 4 node spacings (the stencils reach 3), got {self.band_width}")
        for name in ("speed_tolerance", "saturation_tolerance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.reinit_iterations < 1 or (self.max_time_steps is not None and self.max_time_steps < 1):
            raise ValueError("reinit_iterations and max_time_steps must be at least 1")

    @classmethod
    def from_dict(cls, values):
        """Settings from a mapping; unknown keys are an error that lists the known ones."""
        known = {f.name for f in fields(cls)}
        unknown = set(values) - known
        if unknown:
            raise ValueError(f"unknown solver settings {sorted(unknown)}; known: {sorted(known)}")
        return cls(**values)

    def to_dict(self):
        return asdict(self)
