"""ParaView export: the files VTK's own readers read back hold the run file's steps, phases and grains."""
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

pytest.importorskip("vtkmodules.vtkIOXML", reason="the ParaView export needs VTK")
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLUnstructuredGridReader

from lsmpqs.cli import main
from lsmpqs.grains import FixedGrains, KinematicGrains
from lsmpqs.io import RunFile
from lsmpqs.kinematic import KinematicRule
from lsmpqs.paraview import CUT_OFF_GAS, GAS, GRAIN, TRAPPED_WATER, WATER, export, phase_labels
from lsmpqs import PQSSolver, curvature_schedule
from lsmpqs.run import run_schedule
from lsmpqs.throats import half_throat_2d

SCHEDULE = curvature_schedule(4.4, 5.2, 0.4, +1)  # the gas percolates at the last step


def _run(path, schedule, grains=FixedGrains(), field_stride=1):
    solver = PQSSolver(half_throat_2d(), 10)
    with RunFile.create(path, solver, "drainage", schedule, grains, field_stride) as run_file:
        run_schedule(solver, schedule, run_file, progress=False, grains=grains)
    return path


@pytest.fixture(scope="module")
def fixed_run(tmp_path_factory):
    """The half throat drained over three curvatures, phi stored every second step, exported by the CLI."""
    folder = tmp_path_factory.mktemp("paraview")
    run = _run(folder / "run.h5", SCHEDULE, field_stride=2)
    assert main(["paraview", str(run), "--out", str(folder / "vtk")]) == 0
    return run, folder / "vtk"


def _read(reader_class, path):
    reader = reader_class()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def _node_array(image, name, shape):
    """A point array of a read-back image on the grid's node shape."""
    assert tuple(image.GetDimensions()[:len(shape)]) == shape
    return vtk_to_numpy(image.GetPointData().GetArray(name)).reshape(shape, order="F")


def _field(dataset, name):
    return vtk_to_numpy(dataset.GetFieldData().GetArray(name))[0]


def _collection(path):
    """(time value, file) of every data set of a .pvd."""
    return [(float(d.get("timestep")), d.get("file")) for d in ElementTree.parse(path).iter("DataSet")]


def test_the_time_values_are_the_curvatures_of_the_stored_steps(fixed_run):
    run, out = fixed_run
    with RunFile.open(run, "r") as f:
        curvature = f.steps()["curvature"]
    for name, stem, suffix in (("gas.pvd", "gas", "vti"), ("grains.pvd", "grains", "vtu")):
        entries = _collection(out / name)
        assert [file for _, file in entries] == [f"{stem}_{s:04d}.{suffix}" for s in (0, 2)]
        assert np.array_equal([time for time, _ in entries], curvature[[0, 2]])
    image = _read(vtkXMLImageDataReader, out / "gas_0002.vti")
    assert _field(image, "TimeValue") == _field(image, "curvature") == curvature[2]


def test_phases_agree_with_the_sign_of_phi(fixed_run):
    run, out = fixed_run
    with RunFile.open(run, "r") as f:
        shape = tuple(f.attrs["shape"])
        psi = f.fields()["psi"]
        stored = {step: f.snapshot(step) for step in f.snapshot_steps()}
    assert sorted(stored) == [0, 2]
    for step, phi in stored.items():
        image = _read(vtkXMLImageDataReader, out / f"gas_{step:04d}.vti")
        assert np.array_equal(_node_array(image, "phi", shape), phi)
        assert np.allclose(_node_array(image, "psi", shape), psi)
        phase = _node_array(image, "phase", shape)
        gas = (phase == GAS) | (phase == CUT_OFF_GAS)
        assert np.array_equal(gas, phi < 0)
        assert np.array_equal((phase == WATER) | (phase == TRAPPED_WATER), (phi >= 0) & (psi < 0))
        assert np.array_equal(phase == GRAIN, psi >= 0)
        assert not (phase == CUT_OFF_GAS).any(), "gas entering from the inlet face cannot be cut off here"
        assert gas.sum() > 0
    first, last = (_node_array(_read(vtkXMLImageDataReader, out / f"gas_{s:04d}.vti"), "phase", shape) for s in (0, 2))
    assert np.count_nonzero(last == GAS) > np.count_nonzero(first == GAS)


def test_grains_carry_yade_field_names(fixed_run):
    run, out = fixed_run
    with RunFile.open(run, "r") as f:
        radii, centres = f.packing().radii, f.packing().centres
        forces, gas_fraction = f.steps()["forces"][2], f.steps()["gas_fraction"][2]
    grains = _read(vtkXMLUnstructuredGridReader, out / "grains_0002.vtu")
    data = grains.GetPointData()
    assert grains.GetNumberOfPoints() == grains.GetNumberOfCells() == len(radii)
    assert np.array_equal(vtk_to_numpy(data.GetArray("radii")), radii)
    assert np.array_equal(vtk_to_numpy(data.GetArray("id")), np.arange(len(radii)))
    assert np.allclose(vtk_to_numpy(grains.GetPoints().GetData())[:, :2], centres)
    assert np.allclose(vtk_to_numpy(data.GetArray("forceVec"))[:, :2], forces)
    assert np.abs(forces).max() > 0
    assert np.allclose(vtk_to_numpy(data.GetArray("forceLen")), np.linalg.norm(forces, axis=1))
    assert np.allclose(vtk_to_numpy(data.GetArray("gas_fraction")), gas_fraction)
    assert np.array_equal(vtk_to_numpy(data.GetArray("displacementLen")), [0.0])


def test_state_file_holds_the_locks_with_finite_sentinels(fixed_run):
    run, out = fixed_run
    with RunFile.open(run, "r") as f:
        shape = tuple(f.attrs["shape"])
        water_lock, gas_lock = f.fields()["water_lock"], f.fields()["gas_lock"]
        box = f.packing().box
    state = _read(vtkXMLImageDataReader, out / "state.vti")
    sentinel = _field(state, "lock_sentinel")
    assert sentinel == pytest.approx(np.linalg.norm(box[1] - box[0]))
    assert "-inf" in state.GetFieldData().GetAbstractArray("note").GetValue(0)
    for name, saved, sign in (("water_lock", water_lock, -1), ("gas_lock", gas_lock, +1)):
        written = _node_array(state, name, shape)
        assert np.isfinite(written).all()
        assert np.isinf(saved).any()
        assert np.array_equal(written == sign * sentinel, np.isinf(saved))
        assert np.array_equal(written[np.isfinite(saved)], saved[np.isfinite(saved)])


def test_moving_grains_export_their_displacement_and_mask(tmp_path):
    grains = KinematicGrains(rule=KinematicRule(0.05))
    run = _run(tmp_path / "kinematic.h5", [4.4, 4.6], grains=grains)  # the grain moves at both steps
    written = export(run, tmp_path / "vtk")
    with RunFile.open(run, "r") as f:
        start, centres = f.packing().centres, f.steps()["centres"]
        shape, psi = tuple(f.attrs["shape"]), f.fields()["psi"]
    last = written["steps"][-1]
    assert last == len(centres) - 1
    moved = np.linalg.norm(centres[last] - start, axis=1)
    assert moved.max() > 0, "no grain moved: the test checks nothing"
    data = _read(vtkXMLUnstructuredGridReader, tmp_path / "vtk" / f"grains_{last:04d}.vtu").GetPointData()
    assert np.allclose(vtk_to_numpy(data.GetArray("displacementVec"))[:, :2], centres[last] - start)
    assert np.allclose(vtk_to_numpy(data.GetArray("displacementLen")), moved)
    # psi of the moved grains, as the solver masked it after the last step
    image = _read(vtkXMLImageDataReader, tmp_path / "vtk" / f"gas_{last:04d}.vti")
    assert np.allclose(_node_array(image, "psi", shape), psi)


def test_phase_labels_tell_trapped_water_and_cut_off_gas():
    # a channel along x: gas from the inlet (x-) around a water pocket, and a bubble in the outlet's water
    phi = np.ones((16, 3))
    phi[0:8] = -1.0                  # inlet gas, four nodes thick beyond the pocket
    phi[2:4, 1] = 1.0                # the water pocket
    phi[11, 1] = -1.0                # a bubble beyond the gas front
    psi = np.full(phi.shape, -1.0)
    source = np.zeros(phi.shape, dtype=bool)
    source[0] = True
    labels = phase_labels(phi, psi, source, outlet=(0, 1))
    assert (labels[2:4, 1] == TRAPPED_WATER).all()
    assert labels[11, 1] == CUT_OFF_GAS
    assert (labels[0:2] == GAS).all() and (labels[12:] == WATER).all()
    assert np.count_nonzero(labels == TRAPPED_WATER) == 2 and np.count_nonzero(labels == CUT_OFF_GAS) == 1
