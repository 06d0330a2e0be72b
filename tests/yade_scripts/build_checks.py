"""YADE-side checks for tests/test_yade_build.py, one per process.

Run as ``/usr/bin/python3 build_checks.py CHECK [WORKDIR]`` with the repository
on PYTHONPATH; prints one line ``RESULT <json>`` for the test to assert on.
"""
import dataclasses
import json
import math
import os
import shutil
import sys

import numpy as np

from lsmpqs.packing import Packing
from lsmpqs.scene import Scene
from yade_bridge import build as B
from yade_bridge import dem_state as D
from yade_bridge import prepare as P
from yade_bridge import sample_cache as C

W, O = B.W, B.O
MATERIAL = dict(gamma=0.05, young=1e8, density=2650.0)


def small_packing():
    """A 4 x 3 block of touching disks (overlap 1 % of the smaller radius), radii in [1, 2] micrometres."""
    rng = np.random.default_rng(4)
    radii = rng.uniform(1e-6, 2e-6, 12)
    centres, x, y = [], 0.0, 0.0
    for row in range(3):
        x = 0.0
        for col in range(4):
            k = 4 * row + col
            if col:
                x += 0.99 * (radii[k - 1] + radii[k])
            centres.append((x, y))
        y += 2 * 0.99 * 2e-6
    centres = np.array(centres) + 2e-6
    return Packing(centres, radii, ((0, 0), centres.max(axis=0) + 2e-6))


def describe(built):
    newton = B.find_engine(W.NewtonIntegrator)
    return {
        "names": B.engine_names(),
        "materials": sorted({type(m).__name__ for m in O.materials}),
        "n_materials": len(O.materials),
        "gravity": list(newton.gravity) if newton else None,
        "n_bodies": len(O.bodies), "grain_ids": [built.grain_ids[0], built.grain_ids[-1]],
        "blocked": sorted({O.bodies[i].state.blockedDOFs for i in built.grain_ids}),
        "depth": built.depth, "r_max": max(O.bodies[i].shape.radius for i in built.grain_ids),
        "z_walls": [O.bodies[4].state.pos[2], O.bodies[5].state.pos[2]],
        "dt": O.dt, "iter": O.iter,
        "layer_depth_from_tags": B.grain_bodies().depth,
    }


def check_fixed(workdir):
    built = B.build_grains(small_packing(), Scene("fixed", 2))
    out = describe(built)
    out["mobility"] = B.grain_bodies().scene.mobility
    return out


def check_kinematic(workdir):
    return describe(B.build_grains(small_packing(), Scene("kinematic", 2, k0=2.0)))


def check_frictional(workdir):
    built = B.build_grains(small_packing(), Scene("dem", 2, **MATERIAL, friction=True, friction_angle=30.0))
    out = describe(built)
    out["pwave_dt"] = W.Omega().dt / (0.5 * B.utils.PWaveTimeStep())
    out["grain_friction"] = math.degrees(O.bodies[built.grain_ids[0]].material.frictionAngle)
    out["wall_friction"] = O.bodies[0].material.frictionAngle
    O.run(20, True)
    out["phys"] = sorted({type(i.phys).__name__ for i in O.interactions if i.isReal})
    return out


def check_gravity(workdir):
    return describe(B.build_grains(small_packing(), Scene("dem", 2, **MATERIAL, gravity=True,
                                                         gravity_vector=(0.0, -9.81))))


def check_cohesion(workdir):
    packing = small_packing()
    scene = Scene("dem", 2, **MATERIAL, friction=True, friction_angle=30.0, cohesion=True, c0=1e5)
    built = B.build_grains(packing, scene)
    out = describe(built)
    expected = scene.cohesion_of(packing.radii)
    got = [O.bodies[i].material.normalCohesion for i in built.grain_ids]
    shear = [O.bodies[i].material.shearCohesion for i in built.grain_ids]
    out["cohesion_error"] = float(np.max(np.abs(np.array(got) / expected - 1)))
    out["shear_cohesion_error"] = float(np.max(np.abs(np.array(shear) / expected - 1)))
    out["bonds"] = B.bond_contacts()
    # YADE's pair rule: bond strength min(C1, C2) min(R1, R2)^2, normal and shear
    errors, wall_bonds = [], 0
    for i in O.interactions:
        if not i.isReal:
            continue
        if i.id1 < B.FIRST_GRAIN_ID or i.id2 < B.FIRST_GRAIN_ID:
            wall_bonds += isinstance(i.phys, W.CohFrictPhys)
            continue
        b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
        rule = (min(b1.material.normalCohesion, b2.material.normalCohesion)
                * min(b1.shape.radius, b2.shape.radius) ** 2)
        errors.append(max(abs(i.phys.normalAdhesion / rule - 1), abs(i.phys.shearAdhesion / rule - 1)))
    out["pair_rule_error"] = max(errors)
    out["wall_bonds"] = wall_bonds
    out["set_cohesion_now_after"] = [f.setCohesionNow for f in B.find_engine(W.InteractionLoop).physDispatcher.functors
                                     if isinstance(f, W.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys)]
    return out


def check_no_cohesion_bond(workdir):
    B.build_grains(small_packing(), Scene("dem", 2, **MATERIAL))
    try:
        B.bond_contacts()
    except Exception as e:  # noqa: BLE001
        return {"error": f"{type(e).__name__}: {e}"}
    return {"error": None}


SMOKE = P.Preparation(n_grains=60, gravity_scale=1e4, seed=1)
CONTINUE_STEPS = 300  # DEM steps run on from a prepared sample, to compare a fresh and a cached one


def smoke_scene(cohesion=False):
    return Scene("dem", 2, **MATERIAL, friction=True, friction_angle=30.0, cohesion=cohesion,
                 c0=1e5 if cohesion else None)


def check_prepare(workdir, cohesion=False):
    scene = smoke_scene(cohesion)
    import time
    started = time.perf_counter()
    sample = P.prepare_sample(scene, SMOKE, cache_dir=workdir)
    made = time.perf_counter() - started
    out = {"sigma_v": sample.sigma_v, "sigma_h": sample.sigma_h, "k0": sample.lateral_ratio, "steps": sample.steps,
           "seconds": made, "bonds": sample.bonds, "from_cache": sample.from_cache, "depth": sample.depth,
           "n_grains": sample.packing.n_grains, "r_range": [sample.packing.radii.min(), sample.packing.radii.max()],
           "names": B.engine_names(), "path": sample.path}
    centres = sample.packing.centres.copy()
    start = O.iter
    # forces are not saved with the sample, and the (rebuilt) triaxial controller measures the
    # stress in the steps that start at a multiple of computeStressStrainInterval: after such a
    # step, some steps on, its measure agrees with wall_stresses (same depth)
    triax = B.find_engine(W.TriaxialStressController)
    O.run(CONTINUE_STEPS, True)
    while (O.iter - 1) % triax.computeStressStrainInterval:
        O.run(1, True)
    out["triax_top"] = -triax.stress(B.WALL_IDS["ymax"])[1]
    out["triax_left"] = -triax.stress(B.WALL_IDS["xmin"])[0]
    out["ours"] = D.wall_stresses()
    continued = O.iter - start
    fresh_after = D.positions()
    started = time.perf_counter()
    again = P.prepare_sample(scene, SMOKE, cache_dir=workdir)
    out["reload_seconds"] = time.perf_counter() - started
    out["reloaded_from_cache"] = again.from_cache
    out["reload_same_centres"] = bool(np.array_equal(again.packing.centres, centres))
    out["reload_stresses"] = [again.sigma_v, again.sigma_h]
    out["reload_names"] = B.engine_names()
    O.run(continued, True)
    out["after_reload_step"] = D.wall_stresses()
    out["continued_alike"] = bool(np.array_equal(D.positions(), fresh_after))
    out["continued_moved"] = float(np.abs(D.positions() - centres).max())
    return out


def check_prepare_cohesive(workdir):
    return check_prepare(workdir, cohesion=True)


def _cached_file(folder):
    import glob
    (path,) = glob.glob(os.path.join(folder, "sample-*.yade.gz"))
    return path


def _prepare_logged(scene, preparation, folder):
    lines = []
    sample = P.prepare_sample(scene, preparation, cache_dir=folder, log=lines.append)
    return sample, lines


def check_cache_other_seed(workdir, source):
    """The seed-1 sample copied under the name of seed 2, then seed 2 asked for."""
    scene, seed2 = smoke_scene(), dataclasses.replace(SMOKE, seed=2)
    path = os.path.join(workdir, f"sample-{C.cache_key(scene, seed2)}.yade.gz")
    shutil.copyfile(_cached_file(source), path)
    sample, lines = _prepare_logged(scene, seed2, workdir)
    seed1, _ = _prepare_logged(scene, SMOKE, source)
    again, _ = _prepare_logged(scene, seed2, workdir)
    return {"lines": lines, "from_cache": sample.from_cache, "path": path,
            "same_as_seed1": bool(np.array_equal(sample.packing.centres, seed1.packing.centres)),
            "seed1_from_cache": seed1.from_cache, "again_from_cache": again.from_cache,
            "stored_seed": json.loads(O.tags[C.SAMPLE_TAG])["inputs"]["preparation"]["seed"]}


def check_cache_truncated(workdir, source):
    """The sample file cut to half its length under its own name."""
    scene = smoke_scene()
    original = _cached_file(source)
    path = os.path.join(workdir, os.path.basename(original))
    with open(original, "rb") as whole, open(path, "wb") as cut:
        data = whole.read()
        cut.write(data[:len(data) // 2])
    sample, lines = _prepare_logged(scene, SMOKE, workdir)
    cached, _ = _prepare_logged(scene, SMOKE, source)
    again, _ = _prepare_logged(scene, SMOKE, workdir)
    return {"lines": lines, "from_cache": sample.from_cache, "path": path, "cached_from_cache": cached.from_cache,
            "rebuilt_same": bool(np.array_equal(sample.packing.centres, cached.packing.centres)),
            "again_from_cache": again.from_cache}


def check_cache_pyrunner(workdir, source):
    """The sample file with a PyRunner that creates a file: the case must not run it, O.load as is does."""
    scene = smoke_scene()
    marker = os.path.join(workdir, "pyrunner-ran")
    path = os.path.join(workdir, os.path.basename(_cached_file(source)))
    O.load(_cached_file(source))
    O.engines = O.engines + [W.PyRunner(command=f"open({marker!r}, 'w').close()", iterPeriod=1)]
    O.save(path)
    sample, lines = _prepare_logged(scene, SMOKE, workdir)
    out = {"lines": lines, "from_cache": sample.from_cache, "names": B.engine_names(), "path": path}
    O.run(10, True)
    out["ran_in_case"] = os.path.exists(marker)
    O.load(path)
    O.run(10, True)
    out["ran_as_loaded"] = os.path.exists(marker)  # the control: the file's engines do run the command
    out["temporary_names"] = [C.partial_path(path) for _ in range(2)]
    return out


def check_blowup(workdir):
    built = B.build_grains(small_packing(), Scene("dem", 2, **MATERIAL))
    messages = {"sound": None}
    try:
        D.check_blowup()
    except D.DEMBlowUp as e:
        messages["sound"] = str(e)
    grain = O.bodies[built.grain_ids[3]]
    for name, action in (("nan", lambda: setattr(grain.state, "pos", (math.nan, 0, 0))),
                         ("outside", lambda: setattr(grain.state, "pos", (-1e-5, 3e-6, 0))),
                         ("runaway", lambda: setattr(grain.state, "vel", (1e3, 0, 0)))):
        saved_pos, saved_vel = grain.state.pos, grain.state.vel
        action()
        try:
            D.check_blowup()
            messages[name] = None
        except D.DEMBlowUp as e:
            messages[name] = str(e)
        grain.state.pos, grain.state.vel = saved_pos, saved_vel
    return messages


def small_packing_3d():
    """A 2 x 2 x 2 block of spheres touching their neighbours along the axes (overlap 1 %), radius 1.5 micrometres."""
    r = 1.5e-6
    step = 2 * 0.99 * r
    centres = np.array([(i, j, k) for i in range(2) for j in range(2) for k in range(2)], dtype=float) * step + 2 * r
    return Packing(centres, np.full(8, r), ((0, 0, 0), centres.max(axis=0) + 2 * r))


def check_frictional_3d(workdir):
    packing = small_packing_3d()
    built = B.build_grains(packing, Scene("dem", 3, **MATERIAL, friction=True, friction_angle=30.0, gravity=True,
                                          gravity_vector=(0.0, -9.81, 0.0)))
    out = describe(built)
    out["box"] = D.box().tolist()
    out["packing_box"] = packing.box.tolist()
    out["positions_shape"] = list(D.positions().shape)
    O.run(20, True)
    out["stress_keys"] = sorted(D.wall_stresses())
    return out


def check_fixed_3d(workdir):
    return describe(B.build_grains(small_packing_3d(), Scene("fixed", 3)))


def check_force_units(workdir):
    """DemGrains.apply: lsmpqs forces to newtons, a 2D one times the layer depth, a 3D one times the length unit."""
    from yade_bridge.coupling import DemGrains
    out = {}
    for dim, packing in ((2, small_packing()), (3, small_packing_3d())):
        unit = 1e-6
        scene = Scene("dem", dim, **MATERIAL)
        built = B.build_grains(Packing(packing.centres, packing.radii, packing.box), scene)
        grains = DemGrains(scene, unit)
        forces = np.arange(1.0, 1.0 + packing.n_grains * dim).reshape(packing.n_grains, dim)
        grains.apply(forces)
        O.step()  # permF reads what the step synchronised
        applied = np.array([O.forces.permF(i) for i in built.grain_ids])
        expected = forces * (built.depth if dim == 2 else unit)
        out[f"error_{dim}d"] = float(np.abs(applied[:, :dim] / expected - 1).max())
        out[f"out_of_plane_{dim}d"] = float(np.abs(applied[:, dim:]).max()) if dim == 2 else 0.0
    return out


SMOKE_3D = P.Preparation(n_grains=30, seed=1)


def check_prepare_3d(workdir):
    scene = Scene("dem", 3, **MATERIAL, friction=True, friction_angle=30.0)
    sample = P.prepare_sample(scene, SMOKE_3D, cache_dir=workdir)
    out = {"sigma_v": sample.sigma_v, "sigma_h": sample.sigma_h, "depth": sample.depth,
           "n_grains": sample.packing.n_grains, "dim": sample.packing.dim, "box": sample.packing.box.tolist()}
    triax = B.find_engine(W.TriaxialStressController)
    O.run(CONTINUE_STEPS, True)
    while (O.iter - 1) % triax.computeStressStrainInterval:
        O.run(1, True)
    out["triax"] = {name: -triax.stress(B.WALL_IDS[name])[axis]
                    for name, axis in (("ymax", 1), ("xmin", 0), ("zmin", 2))}
    out["ours"] = D.wall_stresses()
    out["inside"] = bool(np.all((D.positions() > D.box()[0]) & (D.positions() < D.box()[1])))
    return out


if __name__ == "__main__":
    check = globals()[f"check_{sys.argv[1]}"]
    result = check(*(sys.argv[2:] or [None]))
    print("RESULT " + json.dumps(result), flush=True)
