"""pc_sw.csv and the ParaView time value in SI units: Pc = gamma C / length unit (Young-Laplace, docs/physics.md)."""
import csv
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from lsmpqs import Packing
from lsmpqs.io import RunFile
from lsmpqs.outputs import PC_SW_COLUMNS, write_case_outputs, write_pc_sw
from lsmpqs.run import drain

PACKING = Packing([[0.0, 0.0], [0.0, 2.6]], [1.0, 1.0], [[-3.0, 0.0], [3.0, 2.6]])
LENGTH_UNIT, GAMMA = 2e-6, 0.072   # m, N/m
ROUNDING = 1e-5                    # the CSV keeps six significant digits


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("outputs")
    return folder, {name: drain(PACKING, np.array(schedule), 6, str(folder / f"{name}.h5"), progress=False)
                    for name, schedule in (("first", [2.0, 3.0]), ("second", [2.5]))}


def test_pc_sw_rows_are_the_run_files_steps_in_si(runs, tmp_path):
    folder, results = runs
    with open(write_pc_sw(tmp_path / "pc_sw.csv", results, LENGTH_UNIT, GAMMA), newline="") as table:
        rows = list(csv.reader(table))
    assert tuple(rows[0]) == PC_SW_COLUMNS
    expected = []
    for name, run in results.items():
        with RunFile.open(run.path, "r") as run_file:
            steps = run_file.steps()
        expected += [(name, c, sw, p) for c, sw, p in zip(steps["curvature"], steps["water_saturation"],
                                                          steps["percolated"])]
    assert len(rows) - 1 == len(expected) == 3
    for row, (name, c, sw, percolated) in zip(rows[1:], expected):
        assert row[0] == name
        assert float(row[1]) == pytest.approx(c / LENGTH_UNIT, rel=ROUNDING)
        assert float(row[2]) == pytest.approx(GAMMA * c / LENGTH_UNIT, rel=ROUNDING)
        assert float(row[2]) / float(row[1]) == pytest.approx(GAMMA, rel=2 * ROUNDING)
        assert float(row[3]) == pytest.approx(sw, abs=1e-6) and int(row[4]) == int(percolated)


def test_the_paraview_time_value_is_pc_in_pascals(runs, tmp_path):
    pytest.importorskip("vtkmodules")
    _, results = runs
    written = write_case_outputs(results, str(tmp_path), LENGTH_UNIT, GAMMA, log=print)
    assert str(tmp_path / "pc_sw.csv") in written
    with RunFile.open(results["first"].path, "r") as run:
        pc = GAMMA * run.steps()["curvature"] / LENGTH_UNIT
    for collection in ("gas.pvd", "grains.pvd"):
        path = tmp_path / "paraview" / "first" / collection
        assert str(path) in written
        times = [float(d.get("timestep")) for d in ElementTree.parse(path).getroot().iter("DataSet")]
        np.testing.assert_allclose(times, pc, rtol=1e-12)


@pytest.mark.parametrize("unit, gamma", [(0.0, GAMMA), (LENGTH_UNIT, -1.0), (np.nan, GAMMA), (LENGTH_UNIT, np.inf)])
def test_units_that_cannot_be_are_refused_before_anything_is_written(runs, tmp_path, unit, gamma):
    _, results = runs
    with pytest.raises(ValueError, match="must be finite and positive"):
        write_case_outputs(results, str(tmp_path), unit, gamma)
    assert list(tmp_path.iterdir()) == []
