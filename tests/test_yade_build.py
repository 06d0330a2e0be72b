"""yade_bridge: engines built per scene, sample preparation, no network servers.

Each YADE check runs in its own /usr/bin/python3 process (tests/yade_scripts/
build_checks.py), so a YADE abort fails one test, not the session.
"""
import json
import os
import socket
import socketserver
import subprocess
import sys
import threading

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SCRIPTS = os.path.join(HERE, "yade_scripts")
DEBIAN_PYTHON = "/usr/bin/python3"
YADE_PY = "/usr/lib/x86_64-linux-gnu/yade-double/py"
YADE = "/usr/bin/yade"

needs_yade = pytest.mark.skipif(not (os.path.isdir(YADE_PY) and os.path.exists(DEBIAN_PYTHON)),
                                reason="Debian's YADE is not installed")
SMOKE_STRESS_TOLERANCE = 0.02  # preparation stops within 1 % of sigma_v; allow 2 %
SIGMA_V = 1e4


def _env():
    env = dict(os.environ, OMP_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join([REPO] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


def run_check(name, workdir, *args, timeout=120):
    proc = subprocess.run([DEBIAN_PYTHON, os.path.join(SCRIPTS, "build_checks.py"), name, str(workdir)]
                          + [str(a) for a in args],
                          capture_output=True, text=True, env=_env(), cwd=str(workdir), timeout=timeout)
    assert proc.returncode == 0, (f"check {name} exited with {proc.returncode}:\n"
                                  f"{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    lines = [line for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    assert lines, f"check {name} printed no RESULT:\n{proc.stdout[-2000:]}"
    return json.loads(lines[-1][len("RESULT "):])


COHESIVE = {"CohFrictMat", "Ip2_CohFrictMat_CohFrictMat_CohFrictPhys", "Law2_ScGeom6D_CohFrictPhys_CohesionMoment"}
FRICTIONAL = ["ForceResetter", "InsertionSortCollider", "Bo1_Sphere_Aabb", "Bo1_Box_Aabb", "InteractionLoop",
              "Ig2_Sphere_Sphere_ScGeom", "Ig2_Box_Sphere_ScGeom", "Ip2_FrictMat_FrictMat_FrictPhys",
              "Law2_ScGeom_FrictPhys_CundallStrack", "NewtonIntegrator"]


def _layer_checks(r):
    assert r["n_bodies"] == 6 + 12 and r["grain_ids"] == [6, 17]
    assert r["blocked"] == ["zXY"]
    assert r["depth"] == pytest.approx(2 * 1.05 * r["r_max"], rel=1e-12)
    assert r["z_walls"] == pytest.approx([-r["depth"] / 2, r["depth"] / 2], rel=1e-12)
    assert r["layer_depth_from_tags"] == r["depth"]


@pytest.mark.yade
@needs_yade
@pytest.mark.parametrize("mobility", ["fixed", "kinematic", "fixed_3d"])
def test_grains_not_moved_by_the_dem_get_no_engines(mobility, tmp_path):
    r = run_check(mobility, tmp_path)
    assert r["names"] == [] and r["gravity"] is None
    assert r["iter"] == 0
    if mobility != "fixed_3d":
        _layer_checks(r)


@pytest.mark.yade
@needs_yade
def test_frictional_scene_without_cohesion_or_gravity(tmp_path):
    r = run_check("frictional", tmp_path)
    assert r["names"] == FRICTIONAL
    assert not COHESIVE & set(r["names"] + r["materials"]) and "GravityEngine" not in r["names"]
    assert r["materials"] == ["FrictMat"] and r["n_materials"] == 2  # walls, grains
    assert r["gravity"] == [0.0, 0.0, 0.0]
    assert r["grain_friction"] == pytest.approx(30.0) and r["wall_friction"] == 0.0
    assert r["pwave_dt"] == pytest.approx(1.0)  # O.dt is half PWaveTimeStep
    assert r["phys"] == ["FrictPhys"]
    _layer_checks(r)


@pytest.mark.yade
@needs_yade
def test_gravity_is_newtons_and_only_when_asked(tmp_path):
    r = run_check("gravity", tmp_path)
    assert r["gravity"] == [0.0, -9.81, 0.0]
    assert "GravityEngine" not in r["names"] and r["names"] == FRICTIONAL


@pytest.mark.yade
@needs_yade
def test_cohesion_builds_the_cohesive_law_and_bonds_by_the_pair_rule(tmp_path):
    r = run_check("cohesion", tmp_path)
    assert COHESIVE <= set(r["names"] + r["materials"])
    assert "Law2_ScGeom_FrictPhys_CundallStrack" in r["names"]  # grain-wall contacts
    assert r["n_materials"] == 1 + 12  # walls + one CohFrictMat per grain
    assert r["cohesion_error"] < 1e-12 and r["shear_cohesion_error"] < 1e-12  # C_i = c0 r_min / R_i
    assert r["bonds"] == 9  # the three rows of four touching disks
    assert r["pair_rule_error"] < 1e-12  # bond = min(C1, C2) min(R1, R2)^2
    assert r["wall_bonds"] == 0
    assert r["set_cohesion_now_after"] == [False]


@pytest.mark.yade
@needs_yade
def test_bonding_without_cohesion_is_an_error(tmp_path):
    assert "the scene has no cohesion" in run_check("no_cohesion_bond", tmp_path)["error"]


@pytest.mark.yade
@needs_yade
def test_blowup_is_detected(tmp_path):
    r = run_check("blowup", tmp_path)
    assert r["sound"] is None
    assert "nan" in r["nan"]
    assert "outside the walls" in r["outside"]
    assert "of the smallest radius per time step" in r["runaway"]


@pytest.mark.yade
@needs_yade
def test_a_3d_packing_is_free_spheres_between_six_walls_on_its_box(tmp_path):
    r = run_check("frictional_3d", tmp_path)
    assert r["names"] == FRICTIONAL and r["gravity"] == [0.0, -9.81, 0.0]
    assert not COHESIVE & set(r["names"] + r["materials"])
    assert r["blocked"] == [""] and r["depth"] is None and r["layer_depth_from_tags"] is None
    assert r["box"] == r["packing_box"] and r["z_walls"] == [r["box"][0][2], r["box"][1][2]]
    assert r["positions_shape"] == [8, 3]
    assert r["stress_keys"] == ["sigma_h", "sigma_v", "xmax", "xmin", "ymax", "ymin", "zmax", "zmin"]


@pytest.mark.yade
@needs_yade
def test_fluid_forces_reach_yade_in_newtons_in_2d_and_3d(tmp_path):
    r = run_check("force_units", tmp_path)
    # the same numbers multiplied by one factor: only rounding may differ
    assert r["error_2d"] < 1e-12 and r["error_3d"] < 1e-12
    assert r["out_of_plane_2d"] == 0.0


@pytest.mark.yade
@needs_yade
def test_a_3d_sample_is_compacted_to_the_target_and_its_wall_stresses_are_yades(tmp_path):
    r = run_check("prepare_3d", tmp_path)
    assert r["dim"] == 3 and r["n_grains"] == 30 and r["depth"] is None and r["inside"]
    assert r["sigma_v"] == pytest.approx(SIGMA_V, rel=SMOKE_STRESS_TOLERANCE)
    # TriaxialStressController's own measure (force over the wall's current area) agrees with ours on every axis
    for name in ("ymax", "xmin", "zmin"):
        assert r["ours"][name] == pytest.approx(r["triax"][name], rel=5e-3), name
    assert r["ours"]["sigma_h"] == pytest.approx(np.mean([r["ours"][k] for k in ("xmin", "xmax", "zmin", "zmax")]))


def _stress_checks(r):
    assert r["sigma_v"] == pytest.approx(SIGMA_V, rel=SMOKE_STRESS_TOLERANCE)
    assert r["ours"]["ymax"] == pytest.approx(SIGMA_V, rel=SMOKE_STRESS_TOLERANCE)
    # 60 grains between fixed walls: K0 scatters with the seed (0.74-1.14 measured)
    assert 0.5 < r["k0"] < 1.5
    # TriaxialStressController's own measure (force / area with its depth) agrees with ours
    assert r["triax_top"] == pytest.approx(r["ours"]["ymax"], rel=5e-3)
    assert r["triax_left"] == pytest.approx(r["ours"]["xmin"], rel=5e-3)
    assert r["n_grains"] == 60 and 1e-6 <= r["r_range"][0] and r["r_range"][1] <= 2e-6
    assert r["depth"] == pytest.approx(2 * 1.05 * r["r_range"][1], rel=0.02)
    assert not r["from_cache"] and r["reloaded_from_cache"] and r["reload_same_centres"]
    assert r["reload_stresses"] == [r["sigma_v"], r["sigma_h"]] and r["reload_names"] == r["names"]
    assert r["reload_seconds"] < 1.0
    assert r["after_reload_step"]["sigma_v"] == pytest.approx(SIGMA_V, rel=SMOKE_STRESS_TOLERANCE)
    assert "TriaxialStressController" in r["names"]
    # a freshly prepared sample and the cached one go on to the same positions, bit for bit
    assert r["continued_alike"] and r["continued_moved"] > 0


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    """The smoke sample, prepared once (no cohesion): the check's results and its cache folder."""
    if not (os.path.isdir(YADE_PY) and os.path.exists(DEBIAN_PYTHON)):
        pytest.skip("Debian's YADE is not installed")
    folder = tmp_path_factory.mktemp("prepared")
    return run_check("prepare", folder), folder


@pytest.mark.yade
@needs_yade
def test_smoke_preparation_reaches_the_target_stress_and_is_cached(prepared):
    r, _ = prepared
    _stress_checks(r)
    assert not COHESIVE & set(r["names"]) and r["bonds"] == 0


@pytest.mark.yade
@needs_yade
def test_a_cache_file_of_another_seed_is_refused_and_rebuilt(prepared, tmp_path):
    r = run_check("cache_other_seed", tmp_path, prepared[1])
    assert not r["from_cache"] and r["seed1_from_cache"]
    assert any(r["path"] in line and "preparation.seed 1 (asked 2)" in line and "preparing the sample again" in line
               for line in r["lines"]), r["lines"]
    assert not r["same_as_seed1"]
    assert r["again_from_cache"] and r["stored_seed"] == 2  # the rebuilt seed-2 sample replaced the copy


@pytest.mark.yade
@needs_yade
def test_a_truncated_cache_file_is_reported_by_name_and_rebuilt(prepared, tmp_path):
    r = run_check("cache_truncated", tmp_path, prepared[1])
    assert not r["from_cache"] and r["cached_from_cache"]
    assert any(r["path"] in line and "damaged" in line and "preparing the sample again" in line
               for line in r["lines"]), r["lines"]
    assert r["rebuilt_same"]  # the preparation is deterministic: the rebuilt sample is the lost one
    assert r["again_from_cache"]  # and it replaced the truncated file


@pytest.mark.yade
@needs_yade
def test_engines_of_a_cache_file_are_never_run(prepared, tmp_path):
    r = run_check("cache_pyrunner", tmp_path, prepared[1])
    assert r["ran_as_loaded"], "control: the tampered file's PyRunner should run when its engines are used"
    assert r["from_cache"] and not r["ran_in_case"]
    assert "PyRunner" not in r["names"] and r["names"] == prepared[0]["names"]
    assert any("PyRunner" in line and "not used" in line for line in r["lines"]), r["lines"]
    first, second = r["temporary_names"]
    assert first != second and first.endswith(".yade.gz")


@pytest.mark.yade
@needs_yade
def test_smoke_preparation_with_cohesion_bonds_after_compaction(tmp_path):
    r = run_check("prepare_cohesive", tmp_path)
    _stress_checks(r)
    assert COHESIVE - {"CohFrictMat"} <= set(r["names"])
    assert r["bonds"] > 60  # a connected 60-grain packing has more contacts than grains
    assert "bond" in r["steps"]


@pytest.mark.yade
@pytest.mark.skipif(not os.path.exists(YADE), reason="yade is not installed")
def test_noremote_keeps_yade_from_opening_ports(tmp_path):
    # run from tmp_path so the package is found through PYTHONPATH, as it would be installed
    proc = subprocess.run([YADE, "-L", "yade_bridge.noremote", "-x", os.path.join(SCRIPTS, "ports.py")],
                          capture_output=True, text=True, env=_env(), cwd=str(tmp_path), timeout=60)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "PORTS_AT_START []" in proc.stdout, proc.stdout
    assert "OMP_NUM_THREADS 1" in proc.stdout
    assert "TCP python prompt on" not in proc.stderr + proc.stdout


def test_close_servers_shuts_servers_down_and_frees_their_ports():
    sys.path.insert(0, REPO)
    from yade_bridge.noremote import close_servers
    server = socketserver.ThreadingTCPServer(("127.0.0.1", 0), socketserver.BaseRequestHandler)
    port = server.server_address[1]
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    idle = socketserver.TCPServer(("127.0.0.1", 0), socketserver.BaseRequestHandler)  # never served
    closed = close_servers()
    assert ("127.0.0.1", port) in closed and idle.server_address in closed
    thread.join(2)
    assert not thread.is_alive()
    with pytest.raises(ConnectionRefusedError):
        socket.create_connection(("127.0.0.1", port), timeout=1)
    assert close_servers() == []
