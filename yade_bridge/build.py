"""An lsmpqs Packing and a Scene -> YADE's O.materials, O.bodies, O.engines, in 2D or 3D.

Grains go in a box of six ``aabbWalls`` on the packing's box (ids 0..5:
xmin, xmax, ymin, ymax, zmin, zmax, TriaxialStressController's default
ids), grains from id 6 on, in packing order.

- 3D: spheres, free in all six degrees of freedom; forces in newtons.
- 2D: the packing's disks (x-y) become a layer of spheres with out-of-plane
  motion blocked (``blockedDOFs = 'zXY'``).  The z walls stand at
  z = +-1.05 r_max and touch no grain; the distance between them,

      depth = 2 * 1.05 * r_max,

  is *the* out-of-plane thickness of the layer: a wall stress is a wall
  force over (wall length * depth), and a 2D force per unit depth f (N/m)
  acts on a sphere as f * depth (N).  :func:`layer_depth` computes it,
  :func:`grain_bodies` reads it back from a built or loaded simulation.

Only what the scene's effects call for is built (docs/physics.md, "Effects"):

- mobility 'fixed' or 'kinematic': bodies only, O.engines empty -- lsmpqs
  moves kinematic grains itself, and nothing ever steps the DEM;
- no cohesion: one FrictMat for the grains, ScGeom + FrictPhys +
  ``Law2_ScGeom_FrictPhys_CundallStrack``; no CohFrictMat, no cohesive law;
- cohesion: one CohFrictMat per grain with normalCohesion = shearCohesion =
  C_i (``Scene.cohesion_of``: c0 r_ref / R_i, r_ref = smallest radius unless
  the scene names one), ScGeom6D + ``Ip2_CohFrictMat_CohFrictMat_CohFrictPhys``
  + ``Law2_ScGeom6D_CohFrictPhys_CohesionMoment``.  YADE's pair rule makes a
  bond of strength min(C_1, C_2) min(R_1, R_2)^2 (N, normal and shear alike),
  i.e. c0 r_ref min(R_1, R_2)^2 / max(R_1, R_2) under inverse-radius scaling.
  Bonds form only when :func:`bond_contacts` is called (after compaction);
  walls are FrictMat, so grain-wall contacts never bond;
- no gravity: ``NewtonIntegrator.gravity`` is zero and there is no GravityEngine
  (none is ever used: gravity, when on, is NewtonIntegrator's);
- no friction: friction angle 0 at grain contacts.  Walls are frictionless.

Importing this module imports yade: inside ``yade -x`` it is already there;
from a plain ``/usr/bin/python3`` Debian's yade directory is put on sys.path
and OMP_NUM_THREADS defaults to 1 before the import.
"""
from dataclasses import dataclass
import json
import math
import os
import sys

import numpy as np

YADE_PY = "/usr/lib/x86_64-linux-gnu/yade-double/py"


def _import_yade():
    if "yade" not in sys.modules:
        os.environ.setdefault("OMP_NUM_THREADS", "1")  # read once, when yade's libraries load
        try:
            import yade  # noqa: F401
        except ImportError:
            sys.path.append(YADE_PY)
    import yade
    import yade.wrapper
    from yade import utils
    return yade, yade.wrapper, utils


yade, W, utils = _import_yade()
O = W.Omega()

from lsmpqs.scene import Scene, SceneError  # noqa: E402

DEPTH_FACTOR = 1.05
WALL_IDS = {"xmin": 0, "xmax": 1, "ymin": 2, "ymax": 3, "zmin": 4, "zmax": 5}
FIRST_GRAIN_ID = 6
TAG = "lsmpqs_grains"  # O.tags key: JSON of the scene, depth and grain ids (saved by O.save)


@dataclass(frozen=True)
class GrainBodies:
    """What was built: the scene, the 2D layer's out-of-plane depth (m; None in 3D), the grain body ids."""

    scene: Scene
    depth: object
    grain_ids: tuple

    @property
    def dim(self):
        return self.scene.dimension


def vector3(vector):
    """A 2D or 3D vector as YADE's three components (a 2D one lies in the x-y plane)."""
    return tuple(float(v) for v in vector) + (0.0,) * (3 - len(vector))


def layer_depth(radii):
    """Out-of-plane thickness of a 2D layer of spheres: 2 * 1.05 * max radius (same unit as radii)."""
    return 2.0 * DEPTH_FACTOR * float(np.max(radii))


def build_grains(packing, scene, damping=0.2, dt_fraction=0.5):
    """Replace the current simulation by ``packing`` under ``scene``.

    Parameters
    ----------
    packing : lsmpqs.Packing
        Disks in the x-y plane (2D) or spheres (3D), in metres; the walls
        stand on ``packing.box`` (in 2D, and at +-depth/2 along z).
    scene : lsmpqs.scene.Scene
        Of the packing's dimension.  Mobility 'dem' needs young and density (Scene checks).
    damping : float
        NewtonIntegrator's numerical (Cundall) damping.
    dt_fraction : float
        O.dt = dt_fraction * PWaveTimeStep() ('dem' only).

    Returns
    -------
    GrainBodies
    """
    if scene.dimension != packing.dim:
        raise SceneError(f"a {packing.dim}D packing needs a scene of dimension {packing.dim}, got "
                         f"{scene.dimension}")
    inside = np.all((packing.centres >= packing.box[0]) & (packing.centres <= packing.box[1]), axis=1)
    if not inside.all():
        i = int(np.argmin(inside))
        raise SceneError(f"grain {i} has its centre {packing.centres[i].tolist()} outside the box "
                         f"{packing.box.tolist()}: the walls stand on the box faces")
    O.reset()
    wall_material, grain_materials = _materials(packing, scene)
    if packing.dim == 2:
        depth = layer_depth(packing.radii)
        (x0, y0), (x1, y1) = packing.box
        corners = [(x0, y0, -depth / 2), (x1, y1, depth / 2)]
        centres = [(x, y, 0.0) for x, y in packing.centres.tolist()]
    else:
        depth = None
        corners = [tuple(corner) for corner in packing.box.tolist()]
        centres = [tuple(c) for c in packing.centres.tolist()]
    wall_ids = O.bodies.append(utils.aabbWalls(corners, thickness=0, material=wall_material))
    assert list(wall_ids) == list(range(FIRST_GRAIN_ID)), wall_ids
    grains = []
    for centre, r, material in zip(centres, packing.radii.tolist(), grain_materials):
        b = utils.sphere(centre, r, material=material)
        if packing.dim == 2:
            b.state.blockedDOFs = "zXY"
        grains.append(b)
    grain_ids = tuple(O.bodies.append(grains))
    O.engines = engines(scene, damping)
    if scene.mobility == "dem":
        O.dt = dt_fraction * utils.PWaveTimeStep()
    O.tags[TAG] = json.dumps({"scene": scene.to_attrs(), "depth": depth,
                              "grain_ids": [grain_ids[0], grain_ids[-1] + 1]})
    return GrainBodies(scene, depth, grain_ids)


def grain_bodies():
    """The GrainBodies of the current simulation (after :func:`build_grains`, or after O.load of a built one)."""
    if TAG not in O.tags.keys():
        raise RuntimeError(f"this simulation was not built by yade_bridge.build_grains (no {TAG} tag)")
    info = json.loads(O.tags[TAG])
    first, end = info["grain_ids"]
    return GrainBodies(Scene.from_attrs(info["scene"]), info["depth"], tuple(range(first, end)))


def _materials(packing, scene):
    """Wall material id and one grain material id per grain."""
    if scene.mobility != "dem":
        # geometry only: never stepped, so the material constants play no part
        inert = O.materials.append(W.FrictMat(label="inert"))
        return inert, [inert] * packing.n_grains
    common = dict(young=scene.young, poisson=scene.poisson, density=scene.density)
    friction = math.radians(scene.friction_angle) if scene.friction else 0.0
    walls = O.materials.append(W.FrictMat(frictionAngle=0.0, label="walls", **common))
    if not scene.cohesion:
        grains = O.materials.append(W.FrictMat(frictionAngle=friction, label="grains", **common))
        return walls, [grains] * packing.n_grains
    cohesion = scene.cohesion_of(packing.radii)
    ids = [O.materials.append(W.CohFrictMat(frictionAngle=friction, isCohesive=True, normalCohesion=c,
                                            shearCohesion=c, momentRotationLaw=False, fragile=True, **common))
           for c in cohesion.tolist()]
    return walls, ids


def engines(scene, damping=0.2):
    """The engine list the scene's effects call for (empty unless mobility is 'dem')."""
    if scene.mobility != "dem":
        return []
    if scene.cohesion:
        geometry = [W.Ig2_Sphere_Sphere_ScGeom6D(), W.Ig2_Box_Sphere_ScGeom6D()]
        physics = [W.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(label="cohesive_ip"),
                   W.Ip2_FrictMat_FrictMat_FrictPhys()]
        laws = [W.Law2_ScGeom6D_CohFrictPhys_CohesionMoment(label="cohesive_law"),
                W.Law2_ScGeom_FrictPhys_CundallStrack()]
    else:
        geometry = [W.Ig2_Sphere_Sphere_ScGeom(), W.Ig2_Box_Sphere_ScGeom()]
        physics = [W.Ip2_FrictMat_FrictMat_FrictPhys()]
        laws = [W.Law2_ScGeom_FrictPhys_CundallStrack()]
    gravity = vector3(scene.gravity_vector) if scene.gravity else (0.0, 0.0, 0.0)
    return [
        W.ForceResetter(),
        W.InsertionSortCollider([W.Bo1_Sphere_Aabb(), W.Bo1_Box_Aabb()], label="collider"),
        W.InteractionLoop(geometry, physics, laws, label="interactions"),
        W.NewtonIntegrator(damping=damping, gravity=gravity, label="newton"),
    ]


def engine_names(engine_list=None):
    """Class names of the engines and their functors, in order (default: O.engines).

    An InteractionLoop is followed by its Ig2, Ip2 and Law2 functors, a
    collider by its Bo1 functors.
    """
    names = []
    for e in (O.engines if engine_list is None else engine_list):
        names.append(type(e).__name__)
        if isinstance(e, W.InteractionLoop):
            for dispatcher in (e.geomDispatcher, e.physDispatcher, e.lawDispatcher):
                names += [type(f).__name__ for f in dispatcher.functors]
        elif isinstance(e, W.Collider) and hasattr(e, "boundDispatcher"):
            names += [type(f).__name__ for f in e.boundDispatcher.functors]
    return names


def find_engine(kind, engine_list=None):
    """The one engine of class ``kind`` (a wrapper class) in O.engines, or None."""
    found = [e for e in (O.engines if engine_list is None else engine_list) if isinstance(e, kind)]
    if len(found) > 1:
        raise RuntimeError(f"{len(found)} engines of class {kind.__name__} in O.engines")
    return found[0] if found else None


def bond_contacts():
    """Bond every grain-grain contact now (two DEM steps); returns the number of bonds.

    Needs a scene with cohesion (a cohesive Ip2 among the engines).
    """
    loop = find_engine(W.InteractionLoop)
    ip2 = [f for f in (loop.physDispatcher.functors if loop else [])
           if isinstance(f, W.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys)]
    if not ip2:
        raise SceneError("bond_contacts: the scene has no cohesion (no cohesive Ip2 functor among the engines)")
    # YADE bonds in the step after the flag is set and clears the flag itself on the step
    # after that (clearing it by hand would keep the next setCohesionNow from working)
    ip2[0].setCohesionNow = True
    O.step()
    O.step()
    if ip2[0].setCohesionNow:
        raise RuntimeError("bond_contacts: YADE did not clear setCohesionNow; new contacts would bond too")
    return sum(1 for i in O.interactions
               if i.isReal and isinstance(i.phys, W.CohFrictPhys) and i.phys.cohesionBroken is False)
