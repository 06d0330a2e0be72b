"""Run files: the documented schema, bit-for-bit determinism, resume after a stop, imbibition from a file."""
import json

import h5py
import numpy as np
import pytest

from lsmpqs import write_text
from lsmpqs.cli import main
from lsmpqs.grains import FixedGrains, KinematicGrains
from lsmpqs.kinematic import KinematicRule
from lsmpqs.io import STEP_FIELDS, RunFile, RunFileError
from lsmpqs import PQSSolver, SolverSettings, curvature_schedule
from lsmpqs.run import drain, imbibe, resume, run_schedule, solver_at_end
from lsmpqs.scene import Scene
from lsmpqs.throats import half_throat_2d

TIMINGS = {"wall_seconds", "levelset_seconds", "reinit_seconds", "connectivity_seconds", "forces_seconds",
           "motion_seconds"}
KINEMATIC = ["--grains", "kinematic", "--k0", "0.05"]
ARGS = ["--box", "-1.5,0,1.5,1.2", "--curvature", "4.4:5.2:0.2", "--voxels-per-radius", "10", "--quiet"]


def _drain_cli(tmp_path, name, *extra):
    packing = tmp_path / "throat.txt"
    write_text(packing, half_throat_2d())
    out = tmp_path / name
    assert main(["drain", str(packing), *ARGS, "--out", str(out), *extra]) == 0
    return out


def _contents(path):
    with h5py.File(path, "r") as f:
        steps = {k: f["steps"][k][...] for k in f["steps"] if k not in TIMINGS}
        fields = {k: f["fields"][k][...] for k in f["fields"]}
    return steps, fields


def test_run_file_schema(tmp_path):
    out = _drain_cli(tmp_path, "run.h5")
    with h5py.File(out, "r") as f:
        for name in ("curvature", "water_saturation", "percolated", "interface_area", "time_steps",
                     "wall_seconds"):
            assert f["steps"][name].shape == (5,)
        assert f["steps/percolated"].dtype == bool
        assert f["fields/phi"].shape == f["fields/psi"].shape == tuple(f.attrs["shape"])
        assert f.attrs["spacing"] == 0.1 and np.allclose(f.attrs["origin"], [-1.5, 0.0])
        assert np.allclose(f["steps/curvature"][...], [4.4, 4.6, 4.8, 5.0, 5.2])
        assert f["steps/centres"].shape == f["steps/forces"].shape == (5, 1, 2)
        assert f["steps/gas_fraction"].shape == f["steps/moved"].shape[:1] + (1,)
        sw = f["steps/water_saturation"][...]
    assert np.all(np.diff(sw) <= 1e-9), "drainage must not gain water"
    assert 0.0 <= sw.min() and sw.max() <= 1.0


def test_same_input_same_output_bit_for_bit(tmp_path):
    first, second = _contents(_drain_cli(tmp_path, "a.h5")), _contents(_drain_cli(tmp_path, "b.h5"))
    for part_a, part_b in zip(first, second):
        assert part_a.keys() == part_b.keys()
        for name in part_a:
            assert np.array_equal(part_a[name], part_b[name]), name


@pytest.mark.parametrize("grains, extra", [(FixedGrains(), []),
                                           (KinematicGrains(rule=KinematicRule(0.05)), KINEMATIC),
                                           (KinematicGrains(rule=KinematicRule(0.05, vacated_space="water")),
                                            KINEMATIC + ["--vacated-space", "water"])])
def test_resume_continues_a_stopped_run_exactly(tmp_path, grains, extra):
    schedule = curvature_schedule(4.4, 5.2, 0.2, +1)
    whole = _contents(_drain_cli(tmp_path, "whole.h5", *extra))
    if extra:
        assert whole[0]["moved"].sum() > 0, "the kinematic run moved no grain: the test checks nothing"
    # a run stopped after two of its five steps ...
    path = tmp_path / "stopped.h5"
    solver = PQSSolver(half_throat_2d(), 10)
    with RunFile.create(path, solver, "drainage", schedule, grains=grains) as run_file:
        run_schedule(solver, schedule[:2], run_file, progress=False, grains=grains)
    # ... continued by --resume reaches the same end, bit for bit
    packing = tmp_path / "throat.txt"
    assert main(["drain", str(packing), *ARGS, "--out", str(path), "--resume", *extra]) == 0
    resumed = _contents(path)
    for name in whole[0]:
        assert np.array_equal(whole[0][name], resumed[0][name]), name
    for name in whole[1]:
        assert np.array_equal(whole[1][name], resumed[1][name]), name
    # resuming a complete run does nothing but hand back its results
    results = resume(path, progress=False)
    assert results.completed and np.array_equal(results.water_saturation, resumed[0]["water_saturation"])
    assert all(np.array_equal(a[name], b[name]) for a, b in zip(resumed, _contents(path)) for name in a)


def test_resume_refuses_another_schedule(tmp_path, capsys):
    out = _drain_cli(tmp_path, "run.h5")
    args = [a if a != "4.4:5.2:0.2" else "4.4:6:0.2" for a in ARGS]
    assert main(["drain", str(tmp_path / "throat.txt"), *args, "--out", str(out), "--resume"]) == 2
    assert "another curvature schedule" in capsys.readouterr().err


def test_imbibition_from_a_run_file(tmp_path):
    out = _drain_cli(tmp_path, "run.h5")
    assert main(["imbibe", str(out), "--curvature", "5:3:-1", "--quiet"]) == 0
    with h5py.File(tmp_path / "run-imbibition.h5", "r") as f:
        assert f.attrs["process"] == "imbibition"
        assert np.allclose(f["steps/curvature"][...], [5.0, 4.0, 3.0])
        assert set(STEP_FIELDS) <= set(f["steps"])


def test_a_run_file_with_trapping_among_its_settings_and_no_scene_keeps_its_trapping(tmp_path):
    """Files written before trapping was the scene's alone hold it in their settings and may have no scene.

    Such a file is read with its own trapping (here False, not the default),
    continues with it, and hands it on to an imbibition run file; any other
    unknown setting is still an error.
    """
    path = tmp_path / "old.h5"
    drain(half_throat_2d(), [4.4], 10, str(path), Scene("fixed", 2), progress=False)
    with h5py.File(path, "r+") as f:
        settings = json.loads(f.attrs["settings"])
        assert "trapping" not in settings, "a new file keeps trapping in its scene only"
        f.attrs["settings"] = json.dumps(settings | {"trapping": False})
        del f.attrs["scene"]
    with RunFile.open(path, "r") as run_file:
        assert run_file.trapping() is False and run_file.settings() == SolverSettings()
        assert solver_at_end(run_file).trapping is False
    imbibed = imbibe(str(path), [4.4, 4.0], str(tmp_path / "imbibed.h5"), progress=False)
    assert imbibed.completed and imbibed.scene is None and imbibed.trapping is False
    with h5py.File(path, "r+") as f:
        f.attrs["settings"] = json.dumps(settings | {"trapping": False, "trap": False})
    with RunFile.open(path, "r") as run_file, pytest.raises(RunFileError, match=r"unknown solver settings \['trap'\]"):
        run_file.settings()


def test_a_scene_and_a_solver_that_disagree_on_trapping_make_no_run_file(tmp_path):
    solver = PQSSolver(half_throat_2d(), 10, trapping=False)
    with pytest.raises(ValueError, match="the scene has trapping=True and the solver trapping=False"):
        RunFile.create(tmp_path / "run.h5", solver, "drainage", [4.4], FixedGrains(), scene=Scene("fixed", 2))
    assert not (tmp_path / "run.h5").exists()
