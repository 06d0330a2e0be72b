"""The DEM simulation as it stands in O: grain centres, the box, wall stresses, equilibrium and blow-up checks.

Read-only views of grains built by :mod:`yade_bridge.build` (or loaded
after they were), in 2D or 3D, for the preparation
(:mod:`yade_bridge.prepare`) and the coupled step
(:mod:`yade_bridge.coupling`).  Nothing here steps the DEM.

Stresses are compression-positive, in Pa: wall force over the wall's area,
in 2D wall length * depth, depth the layer thickness of :mod:`yade_bridge.build`.
"""
import math

import numpy as np

from .build import O, WALL_IDS, grain_bodies, utils
from lsmpqs.packing import Packing


class DEMBlowUp(RuntimeError):
    """The DEM state is not physical: NaN positions, grains out of the box, runaway speeds."""


_AXES = "xyz"


def positions(grain_ids=None, dim=None):
    """Grain centres as an (N, dim) array (m), in packing order (default: the built grains and their dimension)."""
    if grain_ids is None or dim is None:
        built = grain_bodies()
        grain_ids = built.grain_ids if grain_ids is None else grain_ids
        dim = built.dim if dim is None else dim
    return np.array([O.bodies[i].state.pos for i in grain_ids])[:, :dim]


def box(dim=None):
    """The box on the wall faces, (lower corner, upper corner) (m), of ``dim`` axes (default: the built grains')."""
    dim = grain_bodies().dim if dim is None else dim
    return np.array([[O.bodies[WALL_IDS[f"{axis}{end}"]].state.pos[k] for k, axis in enumerate(_AXES[:dim])]
                     for end in ("min", "max")])


def current_packing():
    """The grains as an lsmpqs Packing: centres, radii, box on the walls."""
    built = grain_bodies()
    ids = built.grain_ids
    return Packing(positions(ids, built.dim), [O.bodies[i].shape.radius for i in ids], box(built.dim))


def wall_stresses(built=None):
    """Compression-positive wall stresses (Pa) from the forces of the last step.

    Keys 'xmin', 'xmax', 'ymin', 'ymax' (and 'zmin', 'zmax' in 3D), and
    'sigma_v' (mean of ymin, ymax: y is up), 'sigma_h' (mean of the
    lateral walls').  Stress = normal force / wall area, in 2D wall length
    * layer depth.  Meaningless right after O.load (forces are not saved):
    step first.
    """
    built = built or grain_bodies()
    lower, upper = box(built.dim)
    extent = list(upper - lower) + ([built.depth] if built.dim == 2 else [])
    out = {}
    for k, axis in enumerate(_AXES[:built.dim]):
        area = np.prod(extent[:k] + extent[k + 1:])
        for end in ("min", "max"):
            out[f"{axis}{end}"] = abs(O.forces.f(WALL_IDS[f"{axis}{end}"])[k]) / area
    lateral = [out[f"{axis}{end}"] for axis in _AXES[:built.dim] if axis != "y" for end in ("min", "max")]
    out["sigma_v"] = (out["ymin"] + out["ymax"]) / 2
    out["sigma_h"] = float(np.mean(lateral))
    return out


def unbalanced_force():
    """YADE's ``utils.unbalancedForce()``, infinite instead of NaN before the first contact."""
    u = utils.unbalancedForce()
    return u if u == u else math.inf


def max_speed(ids):
    """The largest speed (m/s) among the bodies ``ids``."""
    return max(O.bodies[i].state.vel.norm() for i in ids)


def check_blowup(built=None, max_step_fraction=0.1):
    """Raise DEMBlowUp if a grain has a NaN position, left the box, or runs away.

    Runaway: a grain moving more than ``max_step_fraction`` of the smallest
    radius in one time step.  Returns None when the state is sound.
    """
    built = built or grain_bodies()
    ids = built.grain_ids
    pos = np.array([O.bodies[i].state.pos for i in ids])
    vel = np.array([O.bodies[i].state.vel for i in ids])
    bad = ~np.isfinite(pos).all(axis=1) | ~np.isfinite(vel).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise DEMBlowUp(f"DEM blow-up at iteration {O.iter}: grain {k} (body {ids[k]}) has position "
                        f"{pos[k].tolist()}, velocity {vel[k].tolist()}")
    lo, hi = box(built.dim)
    inplane = pos[:, :built.dim]
    outside = ((inplane < lo) | (inplane > hi)).any(axis=1)
    if outside.any():
        k = int(np.argmax(outside))
        raise DEMBlowUp(f"DEM blow-up at iteration {O.iter}: grain {k} (body {ids[k]}) at {inplane[k].tolist()} "
                        f"is outside the walls {lo.tolist()} to {hi.tolist()}")
    r_min = min(O.bodies[i].shape.radius for i in ids)
    speed = np.linalg.norm(vel, axis=1)
    k = int(np.argmax(speed))
    if speed[k] * O.dt > max_step_fraction * r_min:
        raise DEMBlowUp(f"DEM blow-up at iteration {O.iter}: grain {k} (body {ids[k]}) moves {speed[k]:.3g} m/s, "
                        f"{speed[k] * O.dt / r_min:.3g} of the smallest radius per time step "
                        f"(limit {max_step_fraction})")
