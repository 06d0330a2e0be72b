"""The DEM simulation as it stands in O: grain centres, the box, wall stresses, equilibrium and blow-up checks.

Read-only views of a layer built by :mod:`yade_bridge.build` (or loaded
after it was), for the preparation (:mod:`yade_bridge.prepare`) and the
coupled step (:mod:`yade_bridge.coupling`).  Nothing here steps the DEM.

Stresses are compression-positive, in Pa: wall force / (wall length * depth),
depth the layer thickness of :mod:`yade_bridge.build`.
"""
import math

import numpy as np

from .build import O, WALL_IDS, layer, utils
from lsmpqs.packing import Packing


class DEMBlowUp(RuntimeError):
    """The DEM state is not physical: NaN positions, grains out of the box, runaway speeds."""


def positions(grain_ids=None):
    """Grain centres as an (N, 2) array (m), in packing order."""
    ids = layer().grain_ids if grain_ids is None else grain_ids
    return np.array([O.bodies[i].state.pos for i in ids])[:, :2]


def box():
    """The box on the wall faces, ((x0, y0), (x1, y1)) (m)."""
    x0 = O.bodies[WALL_IDS["xmin"]].state.pos[0]
    x1 = O.bodies[WALL_IDS["xmax"]].state.pos[0]
    y0 = O.bodies[WALL_IDS["ymin"]].state.pos[1]
    y1 = O.bodies[WALL_IDS["ymax"]].state.pos[1]
    return np.array([[x0, y0], [x1, y1]])


def current_packing():
    """The grains as an lsmpqs Packing: centres, radii, box on the walls."""
    ids = layer().grain_ids
    return Packing(positions(ids), [O.bodies[i].shape.radius for i in ids], box())


def wall_stresses(depth=None):
    """Compression-positive wall stresses (Pa) from the forces of the last step.

    Keys 'xmin', 'xmax', 'ymin', 'ymax', and 'sigma_v' (mean of ymin, ymax),
    'sigma_h' (mean of xmin, xmax).  Stress = normal force / (length * depth).
    Meaningless right after O.load (forces are not saved): step first.
    """
    depth = layer().depth if depth is None else depth
    (x0, y0), (x1, y1) = box()
    out = {}
    for name, axis, length in (("xmin", 0, y1 - y0), ("xmax", 0, y1 - y0), ("ymin", 1, x1 - x0),
                               ("ymax", 1, x1 - x0)):
        out[name] = abs(O.forces.f(WALL_IDS[name])[axis]) / (length * depth)
    out["sigma_v"] = (out["ymin"] + out["ymax"]) / 2
    out["sigma_h"] = (out["xmin"] + out["xmax"]) / 2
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
    built = built or layer()
    ids = built.grain_ids
    pos = np.array([O.bodies[i].state.pos for i in ids])
    vel = np.array([O.bodies[i].state.vel for i in ids])
    bad = ~np.isfinite(pos).all(axis=1) | ~np.isfinite(vel).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise DEMBlowUp(f"DEM blow-up at iteration {O.iter}: grain {k} (body {ids[k]}) has position "
                        f"{pos[k].tolist()}, velocity {vel[k].tolist()}")
    lo, hi = box()
    outside = ((pos[:, :2] < lo) | (pos[:, :2] > hi)).any(axis=1)
    if outside.any():
        k = int(np.argmax(outside))
        raise DEMBlowUp(f"DEM blow-up at iteration {O.iter}: grain {k} (body {ids[k]}) at {pos[k, :2].tolist()} "
                        f"is outside the walls {lo.tolist()} to {hi.tolist()}")
    r_min = min(O.bodies[i].shape.radius for i in ids)
    speed = np.linalg.norm(vel, axis=1)
    k = int(np.argmax(speed))
    if speed[k] * O.dt > max_step_fraction * r_min:
        raise DEMBlowUp(f"DEM blow-up at iteration {O.iter}: grain {k} (body {ids[k]}) moves {speed[k]:.3g} m/s, "
                        f"{speed[k] * O.dt / r_min:.3g} of the smallest radius per time step "
                        f"(limit {max_step_fraction})")
