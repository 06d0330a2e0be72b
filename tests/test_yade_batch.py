"""The yade-batch command of docs/fracture_case.md: no web overview, no job servers, logs in the run folder.

yade-batch serves an unauthenticated overview on all interfaces unless
``-L yade_bridge.nohttp`` is given; the control run without it shows the
test can tell.  Each run is a real yade-batch over a one-line table whose job
reports the listening sockets of yade-batch and of itself.
"""
import os
import shutil
import subprocess

import pytest

pytestmark = pytest.mark.yade

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
JOB = os.path.join(HERE, "yade_scripts", "batch_job.py")
README_OPTIONS = ["-L", "yade_bridge.nohttp", "--executable", "yade -L yade_bridge.noremote"]


def run_batch(workdir, options):
    """yade-batch OPTIONS --log runs/batch-@.log on a one-line table; returns (output, the job's log)."""
    if shutil.which("yade-batch") is None:
        pytest.skip("yade is not installed (docker/install.sh installs it)")
    table = workdir / "check.table"
    table.write_text("description  unused\nsockets  1\n")
    os.makedirs(workdir / "runs", exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join([REPO] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    done = subprocess.run(["yade-batch", *options, "--log", "runs/batch-@.log", "-j", "1", str(table), JOB],
                          cwd=workdir, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    log = workdir / "runs" / "batch-sockets.log"
    assert log.exists(), done.stdout[-3000:]
    return done.stdout, log.read_text()


def sockets(log, name):
    (line,) = [line for line in log.splitlines() if line.startswith(name)]
    return line[len(name):].strip()


def test_readme_batch_command_serves_nothing_and_logs_to_the_run_folder(tmp_path):
    out, log = run_batch(tmp_path, README_OPTIONS)
    assert sockets(log, "BATCH_LISTENS") == "[]", log
    assert sockets(log, "JOB_LISTENS") == "[]", log
    assert "shows batch summary" not in out and "overview (http) is not started" in out, out
    assert not list(tmp_path.glob("*.log")), "a log outside the run folder"


def test_without_nohttp_yade_batch_serves_its_overview_on_all_interfaces(tmp_path):
    out, log = run_batch(tmp_path, [])
    listens = sockets(log, "BATCH_LISTENS")
    assert "('00000000', 9" in listens or "('00000000000000000000000000000000', 9" in listens, log
    assert "shows batch summary" in out, out
