"""Results read back from a run file are what the run computed, step for step and bit for bit."""
import numpy as np
import pytest

from lsmpqs import Packing, PQSSolver
from lsmpqs.grains import FixedGrains
from lsmpqs.io import RunFile, RunFileError
from lsmpqs.results import Results
from lsmpqs.run import drain, run_schedule
from lsmpqs.scene import Scene, SceneError

PACKING = Packing([[0.0, 0.0], [0.0, 2.6]], [1.0, 1.0], [[-3.0, 0.0], [3.0, 2.6]])
SCHEDULE = np.array([1.5, 2.5, 3.5])


@pytest.fixture(scope="module")
def drained(tmp_path_factory):
    """A run file written step by step, with the solver and the step records that wrote it."""
    path = str(tmp_path_factory.mktemp("results") / "run.h5")
    solver = PQSSolver(PACKING, 6)
    with RunFile.create(path, solver, "drainage", SCHEDULE, FixedGrains()) as run_file:
        records = run_schedule(solver, SCHEDULE, run_file, progress=False)
    return path, solver, records


def test_drain_returns_the_results_of_its_run_file(drained, tmp_path):
    """drain is the same run as the steps above (the solver is deterministic), handed back as Results."""
    path, _, records = drained
    results = drain(PACKING, SCHEDULE, 6, str(tmp_path / "again.h5"), progress=False)
    assert isinstance(results, Results) and results.path == str(tmp_path / "again.h5")
    assert np.array_equal(results.water_saturation, [r.water_saturation for r in records])
    assert np.array_equal(results.water_saturation, Results.read(path).water_saturation)


def test_per_step_arrays_are_the_step_records(drained):
    path, _, records = drained
    results = Results.read(path)
    assert results.process == "drainage" and results.completed
    assert np.array_equal(results.schedule, SCHEDULE)
    for name in ("curvature", "water_saturation", "interface_area"):
        assert np.array_equal(getattr(results, name), [getattr(r, name) for r in records]), name
    assert np.array_equal(results.percolated, [r.percolated for r in records])
    assert np.array_equal(results.converged, [r.converged for r in records])
    assert results.percolated.dtype == bool
    # fixed grains: every step's centres are the packing's
    assert np.array_equal(results.steps["centres"][-1], PACKING.centres)


def test_fields_grid_and_snapshots_are_the_solvers(drained):
    path, solver, _ = drained
    results = Results.read(path)
    assert results.grid == solver.grid
    assert np.array_equal(results.packing.radii, PACKING.radii)
    assert np.array_equal(results.fields()["phi"], solver.phi)
    # snapshots are stored as float32: the last one is the final phi rounded to float32
    assert np.array_equal(results.phi(len(SCHEDULE) - 1), solver.phi.astype(np.float32))


def test_capillary_pressure_is_young_laplace(drained):
    results = Results.read(drained[0])
    length_unit, gamma = 1e-6, 0.05  # m, N/m
    assert np.allclose(results.capillary_pressure(length_unit, gamma), gamma * SCHEDULE / length_unit, rtol=1e-15)


def test_a_missing_snapshot_or_file_is_a_clear_error(drained, tmp_path):
    with pytest.raises(RunFileError, match="no snapshot of step 7"):
        Results.read(drained[0]).phi(7)
    with pytest.raises((OSError, RunFileError)):
        Results.read(str(tmp_path / "absent.h5"))


def test_the_run_file_stores_the_scene_and_the_solver_follows_it(tmp_path):
    scene = Scene("kinematic", 2, k0=0.05, trapping=False, pinned=(1,), vacated_space="water")
    results = drain(PACKING, SCHEDULE[:1], 6, str(tmp_path / "kinematic.h5"), scene, {"max_time_steps": 4000},
                    progress=False)
    assert results.scene == scene
    assert results.trapping is False and results.settings.max_time_steps == 4000
    with pytest.raises(SceneError, match="the scene is 3D and the packing 2D"):
        drain(PACKING, SCHEDULE, 6, str(tmp_path / "wrong.h5"), Scene("fixed", 3), progress=False)
    assert not (tmp_path / "wrong.h5").exists()
