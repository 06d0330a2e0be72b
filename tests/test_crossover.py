"""The crossover sweep (``cases/crossover.py``): its table, its gathering, and a real SLURM job array.

The gathering is checked on outcomes written by hand, where the entry
curvature, the fracturing numbers and the crossover are known exactly; the
sweep itself runs as users run it on a cluster: a one-node SLURM cluster
started from Debian's packages (``tests/slurm_cluster.py``), a two-task
array of the smoke setting (r_min 1 and 100 micrometres at 10 kPa), one
task stopped and the array resubmitted.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "cases"))

import _crossover  # noqa: E402
import crossover  # noqa: E402

GAMMA, C_ENTRY = 0.05, 4.0


def finish(run, verdict, c_entry=C_ENTRY, cohesion=0.0):
    """Write the outcome.json of a finished run of cases/fracture.py (the fields gather reads) for a table line."""
    r_min, sigma_v = run["r_min"], run["sigma_v"]
    os.makedirs(run["out"])
    variant = {"reach": 3.0, "gas_area": 20.0, "skeleton_length": 10.0, "width": 2.0, "max_displacement": 1.0,
               "median_displacement": 0.1, "uplift": 0.2, "c_move": 1.0, "pc_move": GAMMA / r_min,
               "c_percolation": c_entry, "pc_percolation": None if c_entry is None else GAMMA * c_entry / r_min,
               "water_saturation": 0.5, "steps": 4, "time": {"interface": 1.0, "forces": 0.0, "dem": 1.0, "io": 0.0}}
    parameters = dict(run, gamma=GAMMA, c0=1e4)
    with open(os.path.join(run["out"], "outcome.json"), "w") as handle:
        json.dump({"parameters": parameters, "sample": {"sigma_v": sigma_v, "sigma_h": 0.7 * sigma_v,
                                                        "cohesion_of_r_min": cohesion},
                   "outcome": {"fixed": variant, "movable": variant, "verdict": verdict}}, handle)


def sweep_of(folder, r_min):
    """The table of a sweep over ``r_min`` (micrometres) at 10 kPa, one seed; its runs by r_min."""
    path, _ = crossover.write_table(folder, "quick", r_min=r_min, sigma_v=[1e4], seeds=[1])
    return path, {round(run["r_min"] * 1e6): run for run in _crossover.read_table(path)}


def test_the_quick_table_has_a_line_per_radius_stress_and_seed_and_tasks_map_to_its_lines(tmp_path):
    path, count = crossover.write_table(tmp_path / "map", "quick")
    runs = _crossover.read_table(path)
    quick = crossover.SETTINGS["quick"]
    assert count == len(runs) == len(quick["r_min"]) * len(quick["sigma_v"]) * len(quick["seeds"]) == 48
    assert {(round(run["r_min"] * 1e6, 9), run["sigma_v"], run["seed"]) for run in runs} == \
        {(r, s, seed) for r in quick["r_min"] for s in quick["sigma_v"] for seed in quick["seeds"]}
    assert all(run["resume"] == 1 and run["out"].startswith(str(tmp_path)) for run in runs)
    assert len({run["out"] for run in runs}) == len(runs) and len({run["cache"] for run in runs}) == 1
    # yade-batch counts lines from 1 with the comment and the header: the first run is line 3
    assert crossover.data_lines(path) == list(range(3, 3 + count))
    path, count = crossover.write_table(tmp_path / "few", "quick", r_min=[2.0], sigma_v=[5e3], seeds=[7])
    assert count == 1 and _crossover.read_table(path)[0]["r_min"] == 2e-6


def test_gather_measures_the_entry_and_puts_the_crossover_between_the_last_fracturing_and_first_invading_run(
        tmp_path):
    # sigma'_v = 10 kPa, C_e = 4: N_f = 0.2 / (r_min 1e4) = 20 / r_min[um]; fracturing up to 10 um
    table, runs = sweep_of(tmp_path, [1, 3, 10, 30, 100, 300])
    for r, verdict in {1: "fracturing", 10: "fracturing", 30: "capillary invasion", 100: "capillary invasion"}.items():
        finish(runs[r], verdict)
    finish(runs[300], "no invasion", c_entry=None)   # its fixed gas never spanned; r = 3 um never ran
    assert _crossover.gather(str(tmp_path), table) == 0
    with open(tmp_path / "crossover.csv") as handle:
        rows = {round(float(row["r_min_m"]) * 1e6): row for row in csv.DictReader(handle)}
    assert sorted(rows) == [1, 10, 30, 100, 300]
    assert float(rows[10]["N_f"]) == pytest.approx(GAMMA * C_ENTRY / (10e-6 * 1e4), rel=1e-12)
    assert rows[300]["c_entry_from"] == "sweep median" and float(rows[300]["c_entry"]) == C_ENTRY
    assert float(rows[1]["max_displacement_m"]) == pytest.approx(1e-6)  # 1 r_min, in metres
    ((sigma, seed, low, high, found),) = _crossover.crossovers(gathered(table))
    assert (low, high) == pytest.approx((20 / 30, 20 / 10)) and found == pytest.approx(np.sqrt(low * high))
    assert (tmp_path / "crossover_map.png").exists() and (tmp_path / "fracturing_number.png").exists()


def test_cohesion_lowers_the_fracturing_number_and_an_overlap_has_no_crossover(tmp_path):
    table, runs = sweep_of(tmp_path, [10, 30])
    finish(runs[10], "capillary invasion", cohesion=1e4)
    finish(runs[30], "fracturing", cohesion=1e4 / 3)  # fractures at the smaller N_f: no clean crossover
    rows = gathered(table)
    assert rows[0]["N_fc"] == pytest.approx(rows[0]["N_f"] / 2)
    ((_, _, low, high, found),) = _crossover.crossovers(rows)
    assert found is None and low > high


def gathered(table):
    """The rows gather makes of a table's finished runs, fracturing numbers filled in, by r_min."""
    rows = []
    for run in _crossover.read_table(table):
        path = os.path.join(run["out"], "outcome.json")
        if os.path.exists(path):
            with open(path) as handle:
                rows.append(_crossover.run_row(json.load(handle)))
    _crossover.add_fracturing_numbers(rows)
    return sorted(rows, key=lambda row: row["r_min_m"])


@pytest.mark.yade
def test_a_slurm_array_runs_the_smoke_map_resumes_a_stopped_task_and_skips_finished_ones(tmp_path):
    from slurm_cluster import one_node_cluster
    missing = [tool for tool in ("yade", "munged", "slurmctld", "slurmd", "sbatch") if shutil.which(tool) is None]
    assert not missing, f"{missing} not installed: docker/install.sh installs yade, slurm-wlm and munge"
    sweep = tmp_path / "sweep"
    crossover.write_table(sweep, "smoke")
    logs = sweep / "logs"
    with one_node_cluster(tmp_path / "cluster") as cluster:
        env = cluster.env
        def submit(*options):
            done = subprocess.run(["sbatch", "--parsable", *options, "--array=1-2", f"--output={logs}/%A_%a.log",
                                   "cases/crossover.sbatch", str(sweep)], cwd=REPO, env=env, capture_output=True,
                                  text=True, timeout=60)
            assert done.returncode == 0, done.stdout + done.stderr
            return done.stdout.strip().split(";")[0]

        # the first array: task 1 is stopped (scancel) once its second step is done
        os.makedirs(logs)
        job = submit()
        first_log = logs / f"{job}_1.log"
        deadline = time.monotonic() + 300
        while "[  2/3]" not in (first_log.read_text() if first_log.exists() else ""):
            assert time.monotonic() < deadline, "task 1 did not complete its second step in 300 s"
            time.sleep(0.5)
        subprocess.run(["scancel", f"{job}_1"], env=env, check=True)
        _wait_until_done(job, env)
        assert not (sweep / "runs" / "r1um-s10kPa-seed1" / "outcome.json").exists(), first_log.read_text()
        assert (sweep / "runs" / "r100um-s10kPa-seed1" / "outcome.json").exists()
        finished = (sweep / "runs" / "r100um-s10kPa-seed1" / "outcome.json").stat().st_mtime

        # resubmitted: task 1 goes on from its second step, task 2 is skipped
        again = submit("--wait")
        resumed, skipped = (logs / f"{again}_1.log").read_text(), (logs / f"{again}_2.log").read_text()
        assert "resumed after step 2" in resumed and "outcome: fracturing" in resumed, resumed[-3000:]
        assert "finished already" in skipped and "prepare:" not in skipped, skipped[-3000:]
        assert (sweep / "runs" / "r100um-s10kPa-seed1" / "outcome.json").stat().st_mtime == finished
    done = subprocess.run([sys.executable, "cases/crossover.py", "gather", str(sweep)], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    with open(sweep / "crossover.csv") as handle:
        rows = {row["description"]: row for row in csv.DictReader(handle)}
    # 1 um: Pc 25-75 kPa against 10 kPa, the grains give way; 100 um: Pc below 1 kPa, under the pores' entry
    assert {name: row["verdict"] for name, row in rows.items()} == \
        {"r1um-s10kPa-seed1": "fracturing", "r100um-s10kPa-seed1": "no invasion"}
    assert float(rows["r1um-s10kPa-seed1"]["max_displacement_per_r_min"]) > 0.5
    assert all(daemon.poll() is not None for daemon in cluster.daemons.values()), "daemons still running"


def _wait_until_done(job, env, timeout=300):
    deadline = time.monotonic() + timeout
    while subprocess.run(["squeue", "-h", "-j", job], env=env, capture_output=True, text=True).stdout.strip():
        assert time.monotonic() < deadline, f"job {job} still queued or running after {timeout} s"
        time.sleep(0.5)
