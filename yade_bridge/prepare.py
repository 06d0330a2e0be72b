"""Sample preparation: a loose cloud of grains, settled by gravity, compacted to a target stress.

The protocol of the report's dynamic model (docs/physics.md, "Dynamic coupled
model"), for a 2D or 3D sample (the scene's dimension) built by
:mod:`yade_bridge.build`, y up:

1. cloud: ``n_grains`` disks (2D: ``SpherePack.makeCloud`` with z = 0) or
   spheres (3D), radii uniform in [r_min, 2 r_min] (rMean 1.5 r_min,
   rRelFuzz 1/3), in a box of fixed walls, wide enough that the compacted
   sample is about ``aspect`` times as high as wide (in 3D the box is as
   deep as it is wide);
2. settle under gravity along -y.  Real gravity is negligible at this scale
   (rho g H is about 1 Pa) and takes millions of steps, so gravity is scaled
   by ``gravity_scale`` for this stage only (logged); settled means the
   unbalanced force is below ``settle_tolerance`` and the fastest grain would
   take more than 1e5 steps to move its own radius;
3. compact, drained (no pore pressure: the DEM stress is the effective
   stress) and oedometric: lateral walls fixed, the top wall servo-controlled
   by ``TriaxialStressController(stressMask=2, goal2=-sigma_v)``, under the
   scene's own gravity (zero when the scene has none).  The lateral stress is
   whatever the packing gives (K0 = sigma_h / sigma_v, reported);
4. bond: if the scene has cohesion, every grain-grain contact is bonded
   (``build.bond_contacts``), then the sample is brought back to equilibrium.

The servo stays in O.engines (label 'triax', holding sigma_v) in the
prepared sample; remove it for a fixed top wall.

The sample is saved with ``O.save`` in ``cache_dir`` and loaded from there
next time (:mod:`yade_bridge.sample_cache`: the file's name, and when a file
is not used).  ``O.load`` does not restore a simulation bit for bit (the run
goes on differently from the state in memory), so a freshly prepared sample
is saved and loaded back too: the run always continues from the saved state,
and gives the same numbers whether the sample was prepared or loaded.  The
engines (and O.dt) are rebuilt from the scene after every load, never taken
from the file.

Stresses are those of :func:`yade_bridge.dem_state.wall_stresses` (Pa,
compression positive).
"""
from dataclasses import dataclass, field
import json
import math
import os
import tempfile
import time

import numpy as np

from . import build as _build
from .build import O, W, WALL_IDS, grain_bodies, utils, vector3
from .dem_state import DEMBlowUp, check_blowup, current_packing, max_speed, unbalanced_force, wall_stresses
from .sample_cache import cache_path, partial_path, read_sample, tag_sample
from lsmpqs.packing import Packing
from lsmpqs.scene import SceneError

STANDARD_GRAVITY = 9.81
DT_FRACTION = 0.5  # O.dt = DT_FRACTION * PWaveTimeStep(), as build_grains sets it
DENSE_FRACTION = {2: 0.82, 3: 0.60}  # area / volume fraction of a compacted packing, for sizing the box
CLOUD_FRACTION = {2: 0.4, 3: 0.3}  # default fraction of the loose cloud (makeCloud fails above ~0.5 / ~0.35)
MAX_STRESS_STRAIN = 0.01  # sigma_v / young above this: contacts overlap too much for a sound DEM sample
SETTLE_STEPS_PER_RADIUS = 1e5  # settled: the fastest grain would take this many steps to move its radius
_RECORDED = ("sigma_v", "sigma_h", "lateral_ratio", "bonds", "steps", "seconds")  # Sample fields kept in the file


class PreparationError(RuntimeError):
    """Preparation could not reach its targets."""


@dataclass(frozen=True)
class Preparation:
    """Parameters of the preparation protocol (module docstring).

    Parameters
    ----------
    n_grains : int
    r_min : float
        Smallest radius, m; radii are uniform in [r_min, 2 r_min].
    seed : int
        makeCloud's seed (non-negative: the sample is reproducible).
    sigma_v : float
        Target vertical effective stress, Pa (compression positive).
    aspect : float
        Height / width of the compacted sample, roughly.
    cloud_fraction : float or None
        Area (2D) or volume (3D) fraction of the loose cloud; None:
        ``CLOUD_FRACTION`` of the scene's dimension (makeCloud fails above
        about 0.5 in 2D, 0.35 in 3D).
    gravity_scale : float
        Gravity while settling, in units of 9.81 m/s^2.
    damping : float
        NewtonIntegrator damping.
    settle_tolerance : float
        Settled: unbalanced force below this, and the fastest grain would take
        over 1e5 steps to move by its radius.  A settling pile keeps creeping
        by small slips, so this is looser than the compaction's.
    equilibrium_tolerance, stress_tolerance : float
        Compacted: unbalanced force below ``equilibrium_tolerance`` and the
        top wall's stress within ``stress_tolerance`` (relative) of sigma_v.
    max_steps : int
        Steps allowed per stage before PreparationError.
    """

    n_grains: int = 300
    r_min: float = 1e-6
    seed: int = 1
    sigma_v: float = 1e4
    aspect: float = 1.0
    cloud_fraction: float = None
    gravity_scale: float = 1000.0
    damping: float = 0.2
    settle_tolerance: float = 0.05
    equilibrium_tolerance: float = 0.01
    stress_tolerance: float = 0.01
    max_steps: int = 2_000_000

    def __post_init__(self):
        if self.n_grains < 2:
            raise ValueError(f"n_grains must be at least 2, got {self.n_grains}")
        if self.seed < 0:
            raise ValueError(f"seed must be non-negative (makeCloud draws a random seed for negative ones, "
                             f"and the cache key would not name the sample), got {self.seed}")
        for name in ("r_min", "sigma_v", "aspect", "gravity_scale", "settle_tolerance", "equilibrium_tolerance",
                     "stress_tolerance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.cloud_fraction is not None and not 0 < self.cloud_fraction < 0.6:
            raise ValueError(f"cloud_fraction must lie in (0, 0.6), got {self.cloud_fraction}")


@dataclass
class Sample:
    """A prepared sample, loaded in O.

    ``packing`` is the packing (m, 2D or 3D) with the box on the walls; ``sigma_v``,
    ``sigma_h`` (Pa) and ``lateral_ratio`` (K0 = sigma_h / sigma_v) are
    measured at the end of preparation; ``bonds`` the number of cohesive
    bonds; ``depth`` the 2D layer's thickness (m; None in 3D); ``path`` the cache file;
    ``steps`` and ``seconds`` per stage of the preparation that made it
    (``from_cache`` says whether this call only loaded it).
    """

    packing: Packing
    sigma_v: float
    sigma_h: float
    lateral_ratio: float
    depth: object
    bonds: int
    path: str
    from_cache: bool
    steps: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)


def prepare_sample(scene, preparation=Preparation(), cache_dir=None, log=print):
    """The prepared sample for ``scene``: loaded from ``cache_dir`` or made, saved and loaded back.

    Parameters
    ----------
    scene : lsmpqs.scene.Scene
        Mobility 'dem' (a fixed-grain baseline runs on the packing of the
        sample its DEM scene prepared).
    preparation : Preparation
    cache_dir : str or None
        Where samples are kept; None: neither read nor write a cache (the
        sample still goes through a temporary file, so that the run is the
        same as with a cache).
    log : callable or None
        Called with one line per stage, and with the reason a cache file is
        not used.

    Returns
    -------
    Sample

    Raises
    ------
    PreparationError
        When the preparation does not reach its targets or the DEM blows up
        during it (the message names the setting to change).
    """
    if scene.mobility != "dem":
        raise SceneError(f"prepare_sample needs a scene with mobility 'dem', got {scene.mobility!r}: prepare the "
                         "sample with the DEM scene, then run the fixed or kinematic scene on its packing")
    log = log or (lambda line: None)
    path = None if cache_dir is None else cache_path(cache_dir, scene, preparation)
    if path is not None and os.path.exists(path):
        sample = _load(path, scene, preparation, log)
        if sample is not None:
            log(f"prepare: loaded {path}")
            return sample
    made = _make(scene, preparation, log)
    tag_sample({k: getattr(made, k) for k in _RECORDED}, scene, preparation)
    partial = partial_path(path or os.path.join(tempfile.gettempdir(), "lsmpqs-sample.yade.gz"))
    try:
        O.save(partial)
        sample = _load(partial, scene, preparation, log)  # go on from the saved state, as a cached run does
        if sample is None:
            raise RuntimeError(f"the sample just saved to {partial} does not load back")
        if path is not None:
            os.replace(partial, path)
            log(f"prepare: saved {path}")
    finally:
        if os.path.exists(partial):
            os.remove(partial)
    sample.path, sample.from_cache = path, False
    return sample


def _load(path, scene, preparation, log):
    """The sample in ``path`` loaded into O with engines and O.dt rebuilt, or None (why is logged)."""
    records = read_sample(path, scene, preparation, log)
    if records is None:
        return None
    made, info = records
    # the cached sample may have been made by a scene with other non-mechanical settings
    info["scene"] = scene.to_attrs()
    O.tags[_build.TAG] = json.dumps(info)
    found = _build.engine_names()
    O.engines = _engines(scene, preparation)
    O.dt = DT_FRACTION * utils.PWaveTimeStep()
    if found != _build.engine_names():
        log(f"prepare: the engines stored in {path} ({', '.join(found)}) are not used: rebuilt from the scene")
    return Sample(current_packing(), made["sigma_v"], made["sigma_h"], made["lateral_ratio"], grain_bodies().depth,
                  made["bonds"], path, True, made["steps"], made["seconds"])


def _servo(p):
    """The oedometric servo: lateral walls fixed (zero strain rate along x and z), the top wall holding sigma_v."""
    return W.TriaxialStressController(internalCompaction=False, thickness=0, stressMask=2, goal1=0,
                                      goal2=-p.sigma_v, goal3=0, max_vel=0.05, wall_bottom_activated=False,
                                      wall_left_activated=False, wall_back_activated=False, label="triax")


def _engines(scene, p):
    """The prepared sample's engines: the scene's, the servo before the integrator."""
    engines = _build.engines(scene, p.damping)
    return engines[:-1] + [_servo(p)] + engines[-1:]


def _make(scene, p, log):
    """The sample made by the protocol's stages (module docstring) in a new simulation, not yet saved."""
    advice = _blowup_advice(scene, p)
    steps, seconds = {}, {}
    started = time.perf_counter()  # the settling time includes making the cloud
    built, footprint = _cloud(scene, p, log)
    steps["settle"], seconds["settle"] = _settle(built, footprint, p, advice, log, started)
    steps["compact"], seconds["compact"] = _compact(scene, built, p, advice, log)
    bonds = 0
    if scene.cohesion:
        bonds, steps["bond"], seconds["bond"] = _bond(built, p, advice, log)
    s = wall_stresses()
    return Sample(current_packing(), s["sigma_v"], s["sigma_h"], s["sigma_h"] / s["sigma_v"], built.depth,
                  bonds, None, False, steps, seconds)


def _cloud(scene, p, log):
    """Stage 1: a loose cloud of grains, r_max clear of the walls; (GrainBodies, the base's area or 2D width times depth)."""
    from yade import pack
    dim = scene.dimension
    r_max = 2 * p.r_min
    # the mean disk area pi E[r^2] or sphere volume 4/3 pi E[r^3], r uniform in [r_min, 2 r_min]
    mean_size = math.pi * 7.0 / 3.0 * p.r_min ** 2 if dim == 2 else 5.0 * math.pi * p.r_min ** 3
    width = (p.n_grains * mean_size / (DENSE_FRACTION[dim] * p.aspect)) ** (1.0 / dim)
    fraction = p.cloud_fraction or CLOUD_FRACTION[dim]
    height = p.n_grains * mean_size / (fraction * width ** (dim - 1))
    upper = (width, height, 0.0 if dim == 2 else width)
    # makeCloud keeps every sphere wholly between the corners; the 2D cloud (the report's samples) keeps
    # its centres a further r_max off the walls
    inset = (r_max, r_max, 0.0) if dim == 2 else (0.0, 0.0, 0.0)
    cloud = pack.SpherePack()
    placed = cloud.makeCloud(inset, tuple(u - i for u, i in zip(upper, inset)), rMean=1.5 * p.r_min,
                             rRelFuzz=1.0 / 3.0, num=p.n_grains, seed=p.seed)
    if placed != p.n_grains:
        raise PreparationError(f"makeCloud placed {placed} of {p.n_grains} grains: lower cloud_fraction "
                               f"({fraction})")
    centres = np.array([c for c, r in cloud])[:, :dim]
    radii = np.array([r for c, r in cloud])
    built = _build.build_grains(Packing(centres, radii, ((0.0,) * dim, upper[:dim])), scene, damping=p.damping,
                                dt_fraction=DT_FRACTION)
    extent = " x ".join(f"{u:.3g}" for u in upper[:dim]) + (f" m, depth {built.depth:.3g}" if dim == 2 else "")
    log(f"prepare: {p.n_grains} {'disks' if dim == 2 else 'spheres'}, r in [{radii.min():.3g}, {radii.max():.3g}] m, "
        f"box {extent} m, dt {O.dt:.3g} s")
    return built, width * (built.depth if dim == 2 else width)


def _settle(built, footprint, p, advice, log, started):
    """Stage 2: settle under gravity x gravity_scale; (steps, seconds since ``started``)."""
    settle_gravity = p.gravity_scale * STANDARD_GRAVITY
    _build.find_engine(W.NewtonIntegrator).gravity = (0, -settle_gravity, 0)
    log(f"prepare: settling under gravity x {p.gravity_scale:g} ({settle_gravity:.4g} m/s^2)")
    speed_limit = p.r_min / (SETTLE_STEPS_PER_RADIUS * O.dt)

    def settled():
        return (unbalanced_force() < p.settle_tolerance
                and max_speed(built.grain_ids) < speed_limit)

    steps = _run_until(settled, p.max_steps, "settling", built, advice)
    seconds = time.perf_counter() - started
    weight = sum(O.bodies[i].state.mass for i in built.grain_ids) * settle_gravity / footprint
    log(f"prepare: settled in {steps} steps ({seconds:.1f} s), unbalanced force {unbalanced_force():.2g}; "
        f"weight stress on the base {weight:.3g} Pa ({100 * weight / p.sigma_v:.0f} % of sigma_v)")
    return steps, seconds


def _compact(scene, built, p, advice, log):
    """Stage 3: oedometric compaction under the scene's gravity, the top wall on the grains; (steps, seconds)."""
    started = time.perf_counter()
    _build.find_engine(W.NewtonIntegrator).gravity = vector3(scene.gravity_vector) if scene.gravity else (0, 0, 0)
    top = max(O.bodies[i].state.pos[1] + O.bodies[i].shape.radius for i in built.grain_ids)
    O.bodies[WALL_IDS["ymax"]].state.pos = (O.bodies[WALL_IDS["ymax"]].state.pos[0], top,
                                            O.bodies[WALL_IDS["ymax"]].state.pos[2])
    O.engines = O.engines[:-1] + [_servo(p)] + O.engines[-1:]
    steps = _run_until(lambda: _compacted(p), p.max_steps, "compaction", built, advice)
    seconds = time.perf_counter() - started
    s = wall_stresses()
    log(f"prepare: compacted in {steps} steps ({seconds:.1f} s): sigma_v {s['sigma_v']:.5g} Pa, sigma_h "
        f"{s['sigma_h']:.5g} Pa, K0 {s['sigma_h'] / s['sigma_v']:.3f}")
    return steps, seconds


def _bond(built, p, advice, log):
    """Stage 4: every grain-grain contact bonded, then back to equilibrium; (bonds, steps, seconds)."""
    started = time.perf_counter()
    bonds = _build.bond_contacts()
    steps = 2 + _run_until(lambda: _compacted(p), p.max_steps, "equilibrium after bonding", built, advice)
    seconds = time.perf_counter() - started
    s = wall_stresses()
    log(f"prepare: {bonds} bonds; back to equilibrium in {steps} steps: sigma_v {s['sigma_v']:.5g} Pa, sigma_h "
        f"{s['sigma_h']:.5g} Pa")
    return bonds, steps, seconds


def _compacted(p):
    """Compacted: the top wall's stress within ``stress_tolerance`` of sigma_v, the unbalanced force below tolerance.

    The top wall is the one the servo holds; the base carries the grains'
    weight as well, which is a few percent of sigma_v for coarse grains
    under low stress (300 micrometres at 1 kPa: 3 to 8 %), so the mean of the
    two would never reach the target there.
    """
    s = wall_stresses()
    return (abs(s["ymax"] - p.sigma_v) < p.stress_tolerance * p.sigma_v
            and unbalanced_force() < p.equilibrium_tolerance)


def _blowup_advice(scene, p):
    """Which setting to change when the preparation blows up."""
    strain = p.sigma_v / scene.young
    if strain > MAX_STRESS_STRAIN:
        return (f"the grains are too soft for the target stress: sigma_v / young = {strain:.3g} (young "
                f"{scene.young:.3g} Pa), the contact overlap it takes relative to a grain, where a DEM sample "
                f"needs at most {MAX_STRESS_STRAIN:g}: raise young to at least {p.sigma_v / MAX_STRESS_STRAIN:.3g} "
                f"Pa or lower sigma_v")
    return (f"sigma_v / young = {strain:.3g} is small enough, so lower the settling gravity (gravity_scale "
            f"{p.gravity_scale:g}) or raise the damping ({p.damping:g})")


def _run_until(done, max_steps, stage, built, advice="", chunk=1000):
    """Step in chunks until done(); checks for blow-up after each chunk; returns the steps taken.

    A blow-up becomes a PreparationError naming the stage and carrying ``advice``.
    """
    taken = 0
    while taken < max_steps:
        O.run(chunk, True)
        taken += chunk
        try:
            check_blowup(built)
        except DEMBlowUp as error:
            raise PreparationError(f"sample preparation blew up during {stage} ({error}); {advice}") from None
        if done():
            return taken
    raise PreparationError(f"{stage} did not finish in {max_steps} steps (unbalanced force {unbalanced_force():.3g}, "
                           f"stresses {wall_stresses()})")
