"""The headline case's smoke setting, run as users run it: ``yade -x cases/fracture.py``, in a subprocess.

The 3D case (``cases/fracture3d.py``) runs its smoke and its hard-end
lines through the same loop: outcome fields, run files and stability.

Asserts the report's outcome (docs/physics.md, "Dynamic coupled model"): with
fixed grains the gas stays near the pores it was put in; with movable
grains at r_min = 1 micrometre (gas pressure far above the 10 kPa
confining stress) a pathway opens by grain displacement and the gas reaches
further.  Also: the fixed variant never stepped the DEM, the run files say
which effects were on, a run on the cached sample gives the same files and
per-step numbers as the run that prepared it, a run that is stopped and
resumed (on a sample it prepared itself) the same files again, and a DEM
failure, in the run or in the preparation, is an outcome 'failed' with a
non-zero exit, not a physical result.
"""
import json
import os
import re
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from lsmpqs.io import RunFile

pytestmark = pytest.mark.yade

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SMOKE_LINE = 7          # the 'smoke' line of cases/fracture.table and cases/fracture3d.table
RESUME_LINE = 11        # the smoke setting with resume = 1
TIMINGS = ("seconds",)  # datasets whose names end so are wall times, which differ run to run


def run_case(workdir, batch, case="fracture"):
    """``yade -x cases/CASE.py`` in ``workdir`` with YADE_BATCH=``batch`` (TABLE:LINE)."""
    if shutil.which("yade") is None:
        pytest.skip("yade is not installed (docker/install.sh installs it)")
    env = dict(os.environ, YADE_BATCH=batch, OMP_NUM_THREADS="1")
    return subprocess.run(["yade", "-x", f"{REPO}/cases/{case}.py"], cwd=workdir, env=env,
                          capture_output=True, text=True, timeout=600)


def run_smoke(workdir, line=SMOKE_LINE, name="fracture-smoke", case="fracture"):
    done = run_case(workdir, f"{REPO}/cases/{case}.table:{line}", case)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done.stdout, os.path.join(workdir, "runs", name)


def step_rows(out):
    """The printed per-step rows without their wall-time column."""
    rows = []
    for line in out.splitlines():
        if line.startswith("[") and "]" in line:
            head, rest = line.split("]", 1)
            tokens = rest.split()
            rows.append(" ".join([head] + tokens[:11] + tokens[12:]))
    return rows


def smoke_table(path, **columns):
    """A one-line table (line 2) of the smoke setting with ``columns`` overridden (Python expressions)."""
    row = {"description": "variant", "n_grains": "60", "r_min": "1e-6", "voxels_per_r_min": "4", "c_start": "0.5",
           "c_stop": "1.5", "c_step": "0.5", "max_dem_steps": "30000", "out": "'runs/variant'"}
    row.update(columns)
    path.write_text("  ".join(row) + "\n" + "  ".join(row.values()) + "\n")
    return f"{path}:2"


def assert_fields_sound(path):
    """After grains moved by the DEM: phi finite, no gas in grains, Sw in [0, 1], positions finite."""
    with h5py.File(path, "r") as run:
        phi, psi = run["fields/phi"][...], run["fields/psi"][...]
        assert np.isfinite(phi).all() and np.isfinite(run["steps/centres"][...]).all()
        assert not ((phi < 0) & (psi > 0)).any(), "gas inside a grain"
        sw = run["steps/water_saturation"][...]
        assert ((0 <= sw) & (sw <= 1)).all()


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    return run_smoke(tmp_path_factory.mktemp("fracture"))


def test_fixed_grains_hold_the_gas_movable_grains_open_a_path(smoke):
    out, _ = smoke
    # neither gas spans by the last step (C r_min 1.5), so that is where they are compared
    assert "check: fixed grains keep the gas near its start (reach < 2.0 r_min) at C r_min 1.5: yes" in out, out
    assert "check: movable grains take the gas further (> 2.0 r_min beyond fixed) at C r_min 1.5: yes" in out, out
    assert re.search(r"check: the grains lift the overburden \(top fifth up by > 0.5 r_min, now [0-9.]+\) "
                     r"at C r_min 1.5: yes", out), out
    assert "outcome: fracturing" in out, out


def test_run_files_record_effects_and_the_fixed_variant_has_no_dem(smoke):
    out, folder = smoke
    with h5py.File(os.path.join(folder, "fixed.h5"), "r") as fixed, \
            h5py.File(os.path.join(folder, "movable.h5"), "r") as movable:
        assert "dem" not in fixed.attrs["effects"] and "dem_steps" not in fixed["steps"]
        assert np.all(fixed["steps/centres"][...] == fixed["steps/centres"][0]), "fixed grains moved"
        assert "dem" in movable.attrs["effects"] and "cohesion" in movable.attrs["effects"]
        assert movable["steps/dem_steps"][...].sum() > 0
        # the smoke's first two steps end at DEM equilibrium; its opening step (C r_min 1.5, grains pushed
        # 4-5 r_min) ends on its last round with the grains still being pushed
        settled = movable["steps/settled"][...]
        assert settled.tolist() == [True, True, False], settled
    (last_row,) = [line for line in out.splitlines() if line.startswith("[  3/3]")]
    assert last_row.endswith("GRAINS STILL MOVING"), last_row
    assert_fields_sound(os.path.join(folder, "movable.h5"))
    for figure in ("capillary_curves.png", "gas_configurations.png", "grain_displacements.png", "capillary_curves.pdf",
                   "gas_configurations.pdf"):
        assert os.path.getsize(os.path.join(folder, figure)) > 10_000


def test_pc_sw_and_paraview_files_are_the_run_files_steps_in_pascals(smoke):
    """pc_sw.csv: Pc = gamma C / r_min (gamma 0.05 N/m, r_min 1 micrometre, the smoke line), Sw as stored."""
    _, folder = smoke
    with open(os.path.join(folder, "pc_sw.csv")) as table:
        header, *rows = [line.strip().split(",") for line in table]
    assert header == ["variant", "C (1/m)", "Pc (Pa)", "Sw", "percolated", "converged"]
    for name in ("fixed", "movable"):
        mine = [row for row in rows if row[0] == name]
        with RunFile.open(os.path.join(folder, f"{name}.h5"), "r") as run:
            steps = run.steps()
        curvature, saturation = steps["curvature"], steps["water_saturation"]
        assert len(mine) == len(curvature) > 0
        np.testing.assert_allclose([float(row[2]) for row in mine], 0.05 * curvature / 1e-6, rtol=1e-5)
        np.testing.assert_allclose([float(row[3]) for row in mine], saturation, atol=1e-6)
        for collection in ("gas.pvd", "grains.pvd"):
            assert os.path.exists(os.path.join(folder, "paraview", name, collection))


def assert_same_files(first, second):
    for name in ("fixed.h5", "movable.h5"):
        with h5py.File(os.path.join(first, name), "r") as a, h5py.File(os.path.join(second, name), "r") as b:
            for group in ("steps", "fields"):
                assert set(a[group]) == set(b[group])
                for key in a[group]:
                    if not key.endswith(TIMINGS):
                        assert np.array_equal(a[group][key][...], b[group][key][...]), f"{name} {group}/{key}"


def test_a_cached_sample_gives_the_same_steps_as_a_freshly_prepared_one(smoke, tmp_path):
    """The fixture's run prepared its sample; this one loads it from a copy of that cache."""
    fresh_out, fresh = smoke
    shutil.copytree(os.path.join(os.path.dirname(fresh), "cache"), tmp_path / "runs" / "cache")
    out, cached = run_smoke(tmp_path)
    assert "prepare: saved" in fresh_out and "prepare: loaded" not in fresh_out, fresh_out
    assert "prepare: loaded" in out and "prepare: saved" not in out, out
    assert step_rows(out) == step_rows(fresh_out) and len(step_rows(out)) == 3, (out, fresh_out)
    assert_same_files(fresh, cached)


def test_a_stopped_run_resumes_to_the_same_files(smoke, tmp_path):
    """Killed after its second step, then resumed: the DEM state is reloaded, its forces re-applied."""
    env = dict(os.environ, YADE_BATCH=f"{REPO}/cases/fracture.table:{SMOKE_LINE}", OMP_NUM_THREADS="1")
    run = subprocess.Popen(["yade", "-x", f"{REPO}/cases/fracture.py"], cwd=tmp_path, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in run.stdout:
        if line.startswith("[  2/3]"):
            run.kill()
            break
    run.wait(timeout=60)
    out, folder = run_smoke(tmp_path, RESUME_LINE)
    assert "resumed after step 2" in out, out
    assert_same_files(smoke[1], folder)
    assert without_times(outcome_of(folder)) == without_times(outcome_of(smoke[1]))
    again = run_case(tmp_path, f"{REPO}/cases/fracture.table:{RESUME_LINE}")   # finished: nothing to do
    assert again.returncode == 0 and "finished already" in again.stdout, again.stdout[-3000:]
    assert "prepare:" not in again.stdout and "[  1/3]" not in again.stdout, again.stdout[-3000:]


def outcome_of(folder):
    with open(os.path.join(folder, "outcome.json")) as handle:
        return json.load(handle)


def without_times(outcome):
    """The outcome of a run without its wall times and its resume switch (they differ between the two runs)."""
    outcome = json.loads(json.dumps(outcome))
    for variant in ("fixed", "movable"):
        del outcome["outcome"][variant]["time"]
    del outcome["parameters"]["resume"]
    return outcome


def test_capillary_forces_far_above_the_confining_stress_stay_finite(tmp_path):
    """At r_min = 0.1 micrometre the gas pressure is 250-750 kPa against 10 kPa.

    The run either completes or stops with a clear message (a grain leaving the
    flow domain, a DEM blow-up), keeping every completed step; nothing is NaN.
    Run with ``progress = 'on'``: each DEM round prints as it ends, before its step's row.
    """
    table = smoke_table(tmp_path / "tiny.table", r_min="1e-7", out="'runs/fracture-tiny'", progress="'on'")
    done = run_case(tmp_path, table)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    out, folder = done.stdout, os.path.join(tmp_path, "runs", "fracture-tiny")
    assert "outcome:" in out or "stopped at C r" in out, out
    if "stopped at C r" in out:  # the fixed variant goes on alone to its percolation or the schedule's end
        assert "the fixed variant goes on to its percolation" in out, out[-3000:]
        with RunFile.open(os.path.join(folder, "fixed.h5"), "r") as fixed, \
                RunFile.open(os.path.join(folder, "movable.h5"), "r") as movable:
            steps = fixed.steps()
            assert len(steps["curvature"]) > len(movable.steps()["curvature"])
            assert steps["percolated"][-1] or len(steps["curvature"]) == len(fixed.schedule)
    rounds = [line for line in out.splitlines() if "DEM round" in line]
    assert rounds and out.index(rounds[0]) < out.index("[  1/"), out[-3000:]
    assert_fields_sound(os.path.join(folder, "movable.h5"))


def test_a_dem_blow_up_is_a_failed_run(smoke, tmp_path):
    """gamma = 50 N/m: gas pressures of 25 MPa on the smoke sample (loaded from the fixture's cache)."""
    cache = os.path.join(os.path.dirname(smoke[1]), "cache")
    done = run_case(tmp_path, smoke_table(tmp_path / "blowup.table", gamma="50", cache=repr(cache)))
    out = done.stdout
    assert done.returncode != 0, out[-3000:]
    assert "prepare: loaded" in out, out
    assert "outcome: failed (movable grains: at C r = " in out and "DEM blow-up" in out, out
    assert "outcome: no invasion" not in out and "Traceback" not in done.stderr, out + done.stderr[-3000:]
    movable = os.path.join(tmp_path, "runs", "variant", "movable.h5")
    with h5py.File(movable, "r") as run:
        assert "DEM blow-up" in run.attrs["failure"]
    assert_fields_sound(movable)  # the steps before the blow-up are whole


def test_a_preparation_blow_up_names_the_setting_to_change(tmp_path):
    """Young's modulus 100 Pa under sigma_v = 10 kPa, on 40 grains (fewer do not fit makeCloud's box)."""
    done = run_case(tmp_path, smoke_table(tmp_path / "soft.table", n_grains="40", young="1e2"))
    out = done.stdout
    assert done.returncode != 0, out[-3000:]
    assert "outcome: failed (sample preparation blew up during settling" in out, out
    assert "raise young to at least 1e+06 Pa" in out, out
    assert "Traceback" not in done.stderr + out, done.stderr[-3000:]


@pytest.fixture(scope="module")
def smoke_3d(tmp_path_factory):
    return run_smoke(tmp_path_factory.mktemp("fracture3d"), SMOKE_LINE, "fracture3d-smoke", "fracture3d")


def test_the_3d_case_writes_its_outcome_and_run_files_of_spheres(smoke_3d):
    """The 3D smoke (30 spheres): an outcome with its checks, 3D fields, forces in newtons, fixed grains unmoved."""
    out, folder = smoke_3d
    assert re.search(r"^outcome: (fracturing|capillary invasion|no invasion)$", out, re.M), out
    assert out.count("check: ") == 3, out
    outcome = outcome_of(folder)
    assert outcome["sample"]["sigma_v"] == pytest.approx(1e4, rel=0.02)
    for name in ("fixed", "movable"):
        measured = outcome["outcome"][name]
        # 3D measures are volumes (r_min^3) and cross-sections, not areas and widths
        assert {"gas_volume", "section", "envelope_volume", "envelope_section", "trapped_volume"} <= set(measured)
        assert not {"gas_area", "width", "trapped_area"} & set(measured)
    with h5py.File(os.path.join(folder, "fixed.h5"), "r") as fixed, \
            h5py.File(os.path.join(folder, "movable.h5"), "r") as movable:
        assert fixed["fields/phi"].ndim == 3 and movable["steps/centres"].shape[1:] == (30, 3)
        assert np.all(fixed["steps/centres"][...] == fixed["steps/centres"][0]), "fixed grains moved"
        assert "dem" not in fixed.attrs["effects"] and "dem" in movable.attrs["effects"]
        assert movable["steps/dem_steps"][...].sum() > 0
    assert_fields_sound(os.path.join(folder, "movable.h5"))
    for figure in ("capillary_curves.png", "gas_configurations.png", "grain_displacements.png"):
        assert os.path.getsize(os.path.join(folder, figure)) > 10_000
    for name in ("fixed", "movable"):
        assert os.path.exists(os.path.join(folder, "paraview", name, "gas.pvd"))


def test_the_3d_case_stays_finite_far_above_the_confining_stress(tmp_path):
    """The 3D table's 'tiny' line, r_min = 0.1 micrometre: gas pressures of 0.5-1.5 MPa against 10 kPa."""
    done = run_case(tmp_path, f"{REPO}/cases/fracture3d.table:9", "fracture3d")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    out = done.stdout
    assert "outcome:" in out or "stopped at C r" in out, out
    assert "Traceback" not in done.stderr + out, done.stderr[-3000:]
    assert_fields_sound(os.path.join(tmp_path, "runs", "fracture3d-tiny", "movable.h5"))


@pytest.mark.parametrize("case", ["fracture", "fracture3d"])
def test_a_case_closes_yades_servers_before_it_loads_yade(case):
    """``yade -x cases/CASE.py`` opens a TCP prompt and an XML-RPC server; the script's first action closes them."""
    with open(os.path.join(REPO, "cases", f"{case}.py")) as script:
        text = script.read()
    assert text.index("noremote.close_servers()") < text.index("import yade_bridge.build"), case
