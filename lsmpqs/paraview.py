"""ParaView export of a run file: the gas on the grid and the grains, one file each per stored step.

``export(run, out_dir)`` (or ``python -m lsmpqs paraview RUN.h5 --out DIR``)
writes, for every step whose phi the run file stored (every
``field_stride`` steps):

``gas_NNNN.vti``
    The grid, point data ``phi`` (phi < 0 is gas), ``psi`` (psi > 0 is
    solid) and ``phase`` (``PHASES``: 0 grain, 1 water, 2 trapped water,
    3 gas connected to its source, 4 cut-off gas).
``grains_NNNN.vtu``
    One vertex per grain at its centre, point data named as YADE's
    ``VTKRecorder`` names them where it has a name: ``radii``, ``id``,
    ``forceVec``, ``forceLen``; and ``displacementVec``, ``displacementLen``
    (since the start of the run), ``gas_fraction`` (gas-covered fraction of
    the surface), as far as the run file holds them.

and ``gas.pvd``, ``grains.pvd``: collections whose time value is the step's
curvature (times ``time_scale``), so that one ParaView time slider runs both.
In an imbibition run the curvature falls step by step, and the slider runs
from the last step to the first.  ``state.vti`` holds the saved state of the
last completed step (what a resume starts from): phi, psi, phase, the
trapping locks ``water_lock`` and ``gas_lock``, and ``gas_source`` when the
run has an injection region.  The locks are infinite where nothing is
locked; VTK readers do not take infinities, so they are written as
-/+ ``lock_sentinel`` (the box diagonal, larger than any level-set value),
said in the field data ``note``.  Every file carries the step's curvature,
water saturation and percolation as field data.  2D runs are written as one
node layer at z = 0.  Lengths are in the packing's unit.

The phases are recomputed from the stored phi with the solver's own
connectivity rules (``lsmpqs.connectivity``): water with no path to the
outlet is "trapped water" and gas with no path to the gas source is
"cut-off gas".
"""
import os
import xml.etree.ElementTree as ElementTree

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints, vtkStringArray
from vtkmodules.vtkCommonDataModel import VTK_VERTEX, vtkCellArray, vtkImageData, vtkUnstructuredGrid
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter, vtkXMLUnstructuredGridWriter

from .connectivity import gas_connected_to_inlet, water_connected_to_outlet
from .geometry import mask_level_set
from .pqs import BUFFER
from .results import Results

PHASES = ("grain", "water", "trapped water", "gas", "cut-off gas")
GRAIN, WATER, TRAPPED_WATER, GAS, CUT_OFF_GAS = range(len(PHASES))
STEP_SCALARS = ("curvature", "water_saturation", "percolated")


def export(run, out_dir, time_scale=1.0):
    """Write the ParaView files of a run file into ``out_dir`` (created if missing).

    Parameters
    ----------
    run : str or path
        Run file (HDF5, ``lsmpqs.io``).
    out_dir : str or path
        Folder for the files (module doc); existing files of the same names are overwritten.
    time_scale : float
        Time value of a step = its curvature times this (e.g. the interfacial
        tension, for a capillary pressure slider).

    Returns
    -------
    dict
        ``steps``: the exported step indices; ``gas``, ``grains``: the two
        .pvd paths; ``state``: the state file's path, or None when the run
        has no completed step.
    """
    os.makedirs(out_dir, exist_ok=True)
    results = Results.read(run)
    fields = results.fields()
    source = results.source_nodes(fields.get("gas_source"))
    band_reach = (results.settings.band_width + BUFFER) * results.grid.spacing  # as PQSSolver masks psi
    gas_files, grain_files, times = [], [], []
    for step in results.snapshot_steps:
        scalars = _step_scalars(results, step)
        times.append(scalars["curvature"] * time_scale)
        scalars["TimeValue"] = times[-1]
        packing = results.packing_at(step)
        phi = results.phi(step)
        psi = mask_level_set(packing, results.grid, reach=max(band_reach, float(packing.radii.max())))
        gas_files.append(f"gas_{step:04d}.vti")
        _write(vtkXMLImageDataWriter(), os.path.join(out_dir, gas_files[-1]), _image(
            results.grid, {"phi": phi, "psi": psi, "phase": phase_labels(phi, psi, source, results.outlet)},
            scalars))
        grain_files.append(f"grains_{step:04d}.vtu")
        _write(vtkXMLUnstructuredGridWriter(), os.path.join(out_dir, grain_files[-1]),
               _grain_points(packing, _grain_arrays(results, step, packing), scalars))
    state = None
    if len(results.curvature):
        state = os.path.join(out_dir, "state.vti")
        _write(vtkXMLImageDataWriter(), state, _state_image(results, fields, source))
    written = {"steps": results.snapshot_steps, "gas": os.path.join(out_dir, "gas.pvd"),
               "grains": os.path.join(out_dir, "grains.pvd"), "state": state}
    _write_collection(written["gas"], gas_files, times)
    _write_collection(written["grains"], grain_files, times)
    return written


def phase_labels(phi, psi, source, outlet):
    """``PHASES`` index of every grid node.

    Parameters
    ----------
    phi, psi : ndarray
        Interface and grain level sets (phi < 0 gas, psi > 0 solid).
    source : ndarray of bool
        Nodes gas is connected to (inlet face, injection region).
    outlet : tuple
        Outlet face (axis, side).

    Returns
    -------
    ndarray of uint8, the shape of phi
    """
    gas = phi < 0
    pore = psi < 0
    water = ~gas & pore
    labels = np.full(phi.shape, GRAIN, dtype=np.uint8)
    labels[water] = WATER
    labels[water & ~water_connected_to_outlet(water, outlet, pore)] = TRAPPED_WATER
    connected = gas_connected_to_inlet(gas, source)
    labels[gas & connected] = GAS
    labels[gas & ~connected] = CUT_OFF_GAS
    return labels


def _step_scalars(results, step):
    scalars = {name: float(results.steps[name][step]) for name in STEP_SCALARS if name in results.steps}
    scalars["step"] = step
    return scalars


def _grain_arrays(results, step, packing):
    """Per-grain point data of ``step``, named as YADE names them where it has a name."""
    steps = results.steps
    arrays = {"radii": packing.radii, "id": np.arange(packing.n_grains, dtype=np.int32)}
    displacement = packing.centres - results.packing.centres
    arrays["displacementVec"], arrays["displacementLen"] = displacement, np.linalg.norm(displacement, axis=1)
    if "forces" in steps and len(steps["forces"]) > step:
        force = steps["forces"][step]
        arrays["forceVec"], arrays["forceLen"] = force, np.linalg.norm(force, axis=1)
    if "gas_fraction" in steps and len(steps["gas_fraction"]) > step:
        arrays["gas_fraction"] = steps["gas_fraction"][step]
    return arrays


def _state_image(results, fields, source):
    """The saved state of the last completed step, infinite lock values replaced by sentinels."""
    lower, upper = results.packing.box
    sentinel = float(np.linalg.norm(np.asarray(upper) - np.asarray(lower)))
    phi, psi = fields["phi"], fields["psi"]
    arrays = {"phi": phi, "psi": psi, "phase": phase_labels(phi, psi, source, results.outlet)}
    for name in ("water_lock", "gas_lock") + (("gas_source",) if "gas_source" in fields else ()):
        arrays[name] = np.clip(fields[name], -sentinel, sentinel)
    scalars = _step_scalars(results, len(results.curvature) - 1) | {"lock_sentinel": sentinel}
    note = (f"water_lock = -{sentinel:.6g} and gas_lock = +{sentinel:.6g} (lock_sentinel, the box "
            "diagonal) stand for -inf and +inf: no lock on that node")
    return _image(results.grid, arrays, scalars, note)


def _three(vectors):
    """(N, d) -> (N, 3), zero z for 2D."""
    vectors = np.asarray(vectors, dtype=float)
    if vectors.shape[1] == 3:
        return vectors
    return np.hstack([vectors, np.zeros((len(vectors), 3 - vectors.shape[1]))])


def _vtk_array(name, values):
    values = np.asarray(values)
    if values.dtype == bool:
        values = values.astype(np.uint8)
    if values.ndim == 2:
        values = _three(values)
    array = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
    array.SetName(name)
    return array


def _add_field_data(dataset, scalars, note=None):
    for name, value in scalars.items():
        dataset.GetFieldData().AddArray(_vtk_array(name, np.array([value], dtype=float)))
    notes = vtkStringArray()
    notes.SetName("phase_names")
    for name in PHASES:
        notes.InsertNextValue(name)
    dataset.GetFieldData().AddArray(notes)
    if note:
        text = vtkStringArray()
        text.SetName("note")
        text.InsertNextValue(note)
        dataset.GetFieldData().AddArray(text)


def _image(grid, arrays, scalars, note=None):
    """vtkImageData of node arrays on ``grid`` (x fastest, as VTK orders points)."""
    image = vtkImageData()
    pad = 3 - grid.dim
    image.SetDimensions(*(tuple(grid.shape) + (1,) * pad))
    image.SetSpacing(grid.spacing, grid.spacing, grid.spacing)
    image.SetOrigin(*(tuple(grid.origin) + (0.0,) * pad))
    for name, values in arrays.items():
        if not np.isfinite(values).all():
            raise ValueError(f"{name} has non-finite values, which VTK readers do not take")
        image.GetPointData().AddArray(_vtk_array(name, np.ravel(values, order="F")))
    image.GetPointData().SetActiveScalars("phase")
    _add_field_data(image, scalars, note)
    return image


def _grain_points(packing, arrays, scalars):
    """vtkUnstructuredGrid of one vertex per grain centre with per-grain point data."""
    n = packing.n_grains
    points = vtkPoints()
    points.SetData(_vtk_array("centres", _three(packing.centres)))
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(np.arange(n + 1, dtype=np.int64), deep=True),
                  numpy_to_vtkIdTypeArray(np.arange(n, dtype=np.int64), deep=True))
    grains = vtkUnstructuredGrid()
    grains.SetPoints(points)
    grains.SetCells(VTK_VERTEX, cells)
    for name, values in arrays.items():
        grains.GetPointData().AddArray(_vtk_array(name, values))
    grains.GetPointData().SetActiveScalars("radii")
    _add_field_data(grains, scalars)
    return grains


def _write(writer, path, dataset):
    writer.SetFileName(str(path))
    writer.SetInputData(dataset)
    writer.SetDataModeToAppended()
    writer.SetCompressorTypeToZLib()
    if writer.Write() != 1:
        raise OSError(f"VTK could not write {path}")


def _write_collection(path, files, times):
    """A ParaView data collection (.pvd): ``files`` (relative to it) at ``times``.

    VTK has no writer of this index file (ParaView's reader reads it), so it
    is built with ElementTree; the data files themselves come from VTK's writers.
    """
    root = ElementTree.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    collection = ElementTree.SubElement(root, "Collection")
    for name, time in zip(files, times):
        ElementTree.SubElement(collection, "DataSet", timestep=repr(float(time)), group="", part="0", file=name)
    ElementTree.indent(root)
    ElementTree.ElementTree(root).write(path, xml_declaration=True, encoding="utf-8")
