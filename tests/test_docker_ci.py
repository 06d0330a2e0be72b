"""The CI image path (.ci/image.sh) runs what the Dockerfile runs, and nothing the Dockerfile runs is left out.

Fast, no network, no root: reads the files and asks ``bash .ci/image.sh --print`` what it would
run in the clean root file system.
"""
import importlib.util
import json
import os
import re
import shutil
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HANDLED = {"FROM", "WORKDIR", "COPY", "RUN", "ENV", "CMD"}   # what .ci/image.sh carries out

spec = importlib.util.spec_from_file_location("ci_image", os.path.join(REPO, ".ci", "image.py"))
ci_image = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ci_image)


def logical_lines(path):
    """The Dockerfile's instructions, read here without .ci/image.py (comments out, continuations joined)."""
    text = re.sub(r"\\\n", " ", open(path).read())
    return [line.strip() for line in text.splitlines() if line.strip() and not line.strip().startswith("#")]


def print_steps(repo=REPO):
    done = subprocess.run(["bash", os.path.join(repo, ".ci", "image.sh"), "--print"],
                          capture_output=True, text=True, timeout=60)
    return done.returncode, done.stdout, done.stderr


def scratch_repo(tmp_path, extra_lines=()):
    """The parts of the repo .ci/image.sh --print reads, with lines added to the Dockerfile."""
    for sub in (".ci", "docker"):
        shutil.copytree(os.path.join(REPO, sub), tmp_path / sub)
    with open(tmp_path / "docker" / "Dockerfile", "a") as f:
        f.write("".join(line + "\n" for line in extra_lines))
    return str(tmp_path)


def test_ci_path_runs_every_step_of_the_dockerfile():
    lines = logical_lines(os.path.join(REPO, "docker", "Dockerfile"))
    words = [line.split(None, 1)[0].upper() for line in lines]
    assert set(words) <= HANDLED, f"the CI path does not carry out {set(words) - HANDLED}"
    rc, out, err = print_steps()
    assert rc == 0, err
    printed = out.splitlines()
    runs = [line.split(None, 1)[1] for line in lines if line.upper().startswith("RUN ")]
    assert runs and [p[4:] for p in printed if p.startswith("RUN ")] == [" ".join(r.split()) for r in runs]
    workdir = next(line.split(None, 1)[1] for line in lines if line.upper().startswith("WORKDIR "))
    assert f"WORKDIR {workdir}" in printed
    for line in lines:
        if line.upper().startswith("ENV "):
            for pair in line.split()[1:]:
                assert f"ENV {pair}" in printed
    cmd = json.loads(next(line.split(None, 1)[1] for line in reversed(lines) if line.upper().startswith("CMD ")))
    assert printed[-1] == "SMOKE bash docker/smoke.sh " + " ".join(cmd)
    assert "COPY . ." in lines and lines[0] == "FROM debian:bookworm"


def test_a_step_added_to_the_dockerfile_is_run_by_ci_or_refused(tmp_path):
    rc, out, err = print_steps(scratch_repo(tmp_path / "run", ["RUN apt-get install -y extra-tool"]))
    assert rc == 0, err
    assert "RUN apt-get install -y extra-tool" in out.splitlines()
    for i, line in enumerate(("ADD https://example.org/x /x", "ENTRYPOINT [\"yade\"]", "USER nobody",
                              "RUN [\"true\"]", "FROM debian:trixie", "CMD make fracture")):
        rc, out, err = print_steps(scratch_repo(tmp_path / f"refused{i}", [line]))
        assert rc != 0 and "[.ci/image.py]" in err and not out.strip(), (line, out, err)


def test_smoke_script_runs_the_smoke_line_and_existing_tests():
    text = open(os.path.join(REPO, "docker", "smoke.sh")).read()
    assert 'cases/fracture.table:$line' in text
    table = open(os.path.join(REPO, "cases", "fracture.table")).read().splitlines()
    assert [i for i, row in enumerate(table, 1) if row.split()[:1] == ["smoke"]], "no smoke line in the table"
    fast = re.search(r"FAST_TESTS=\(([^)]*)\)", text).group(1).split()
    assert fast and all(os.path.exists(os.path.join(REPO, f)) for f in fast), fast
    assert "tests/test_docker_ci.py" in fast


def test_dockerignore_keeps_the_sources_and_drops_local_state():
    ignore = open(os.path.join(REPO, ".dockerignore")).read()
    kept = ["pyproject.toml", "Makefile", "docker/install.sh", "docker/smoke.sh", "lsmpqs/__init__.py",
            "yade_bridge/build.py", "cases/fracture.table", "tests/test_kernels.py", ".ci/image.sh"]
    local = [".git/HEAD", "runs/fracture/a.h5", ".venv-pypi/bin/python", ".numba-cache-pypi/x.nbi",
             "lsmpqs/__pycache__/a.pyc", "lsmpqs_yade.egg-info/PKG-INFO", ".pytest_cache/README.md"]
    assert ci_image.dockerignored(kept + local, ignore) == set(local)


def test_dockerignore_patterns():
    ignore = "runs/\n**/*.h5\n.venv*\n!keep/**/*.h5\n"
    assert ci_image.dockerignored(["runs/a", "a/b/c.h5", "c.h5", ".venv-x/y", "keep/d/e.h5", "myruns/x"],
                                  ignore) == {"runs/a", "a/b/c.h5", "c.h5", ".venv-x/y"}


def test_mirror_and_sources_come_from_the_apt_configuration(tmp_path):
    (tmp_path / "sources.list.d").mkdir()
    (tmp_path / "sources.list").write_text("# comment\ndeb [arch=amd64] http://mirror.example/debian bookworm main contrib\n"
                                           "deb-src http://mirror.example/debian bookworm main\n")
    (tmp_path / "sources.list.d" / "debian.sources").write_text(
        "Types: deb\nURIs: http://deb.example/debian-security\nSuites: bookworm-security\nComponents: main\n\n"
        "Types: deb\nURIs: http://off.example/debian\nSuites: bookworm-updates\nComponents: main\nEnabled: no\n")
    (tmp_path / "sources.list.d" / "other.sources").write_text(
        "Types: deb\nURIs: https://vendor.example/apt\nSuites: nodistro\nComponents: main\n")
    assert ci_image.mirror("bookworm", str(tmp_path)) == "http://mirror.example/debian"
    assert ci_image.sources("bookworm", str(tmp_path)) == [
        ("http://mirror.example/debian", "bookworm", ["main", "contrib"]),
        ("http://deb.example/debian-security", "bookworm-security", ["main"])]
    with pytest.raises(LookupError):
        ci_image.mirror("trixie", str(tmp_path))


def test_ci_runs_the_image_path_and_the_full_suite():
    run = open(os.path.join(REPO, ".ci", "run")).read()
    assert ".ci/image.sh" in run and "make test" in run
    workflow = open(os.path.join(REPO, ".github", "workflows", "ci.yml")).read()
    assert "docker build -f docker/Dockerfile" in workflow and "make test" in workflow
