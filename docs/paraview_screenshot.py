"""The README's ParaView screenshot, rendered off-screen with VTK from the files ``lsmpqs paraview`` wrote.

Without ``--run`` a small drainage is run first (the 2D section of
``cases/kinematic_section.py`` at its smoke resolution, movable grains,
k0 = 0.1), then exported; the step shown is the first one whose gas spans
the sample (or the last).  Gas and water phases from ``gas_NNNN.vti``,
the meniscus as the contour phi = 0, the grains from ``grains_NNNN.vtu`` as
disks of their ``radii`` coloured by ``displacementLen``.

    python3 docs/paraview_screenshot.py [--run RUN.h5] [--out docs/figures/paraview_export.png]

Off-screen rendering: the PyPI ``vtk`` wheel falls back to EGL (Mesa) when
there is no display; Debian's ``python3-vtk9`` renders through X only, so
run it under ``xvfb-run -a`` on a machine without a display.
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ElementTree

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkLookupTable
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPlane
from vtkmodules.vtkFiltersCore import vtkContourFilter
from vtkmodules.vtkFiltersSources import vtkPlaneSource, vtkRegularPolygonSource
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLUnstructuredGridReader
from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
from vtkmodules.vtkRenderingCore import (vtkActor, vtkActor2D, vtkDataSetMapper, vtkGlyph3DMapper,
                                         vtkPolyDataMapper, vtkPolyDataMapper2D, vtkRenderer, vtkRenderWindow,
                                         vtkTextActor, vtkWindowToImageFilter)
import vtkmodules.vtkRenderingFreeType  # noqa: F401  (text)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the render window)

from lsmpqs.paraview import PHASES, export

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Okabe-Ito colours, apart for colour-blind readers: grain grey, water sky blue, trapped water blue,
# gas orange, cut-off gas reddish purple
PHASE_COLOURS = ((0.80, 0.80, 0.80), (0.34, 0.71, 0.91), (0.0, 0.45, 0.70), (0.90, 0.62, 0.0), (0.80, 0.47, 0.65))


def demo_run(path):
    """Drain the smoke-sized 2D section with movable grains into run file ``path``."""
    sys.path.insert(0, os.path.join(REPO, "cases"))
    from _setup import reaching_plane
    from lsmpqs.generators import cross_section, random_close_packing, remove_near
    from lsmpqs import curvature_schedule
    from lsmpqs.run import drain
    from lsmpqs.scene import Scene

    side = 10.0
    spheres = random_close_packing(side, 3, solid_fraction=0.62, seed=7)
    section = cross_section(reaching_plane(spheres, side / 2.0), side / 2.0, min_radius=0.4)
    packing, _ = remove_near(section, [0.0, side / 2.0], 3)
    drain(packing, curvature_schedule(2.48, 6.08, 0.4, +1), 8.0, path, Scene("kinematic", 2, k0=0.1))


def _read(reader_class, path):
    reader = reader_class()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def _field(dataset, name):
    return float(vtk_to_numpy(dataset.GetFieldData().GetArray(name))[0])


def _node_pixels(image, name):
    """Each node of ``image`` as a pixel of its own (a cell centred on it) holding the node's ``name``.

    Drawn on the nodes themselves, a categorical array would be interpolated
    between neighbouring nodes (between gas 3 and grain 0 through 1 and 2).
    """
    dims, spacing, origin = image.GetDimensions(), image.GetSpacing(), image.GetOrigin()
    pixels = vtkImageData()
    pixels.SetDimensions(*(n + 1 if n > 1 else 1 for n in dims))
    pixels.SetSpacing(*spacing)
    pixels.SetOrigin(*(o - s / 2 if n > 1 else o for o, s, n in zip(origin, spacing, dims)))
    pixels.GetCellData().AddArray(image.GetPointData().GetArray(name))
    return pixels


def _legend(renderer, names, colours, corner, size):
    """Coloured squares with their names, from pixel ``corner`` (top left) down, ``size`` pixels a row."""
    x, y = corner
    for row, (name, colour) in enumerate(zip(names, colours)):
        top = y - row * 1.5 * size
        square = vtkPlaneSource()
        square.SetOrigin(x, top - size, 0)
        square.SetPoint1(x + size, top - size, 0)
        square.SetPoint2(x, top, 0)
        mapper = vtkPolyDataMapper2D()
        mapper.SetInputConnection(square.GetOutputPort())
        actor = vtkActor2D()
        actor.SetMapper(mapper)
        actor.GetProperty().SetColor(*colour)
        renderer.AddViewProp(actor)
        text = vtkTextActor()
        text.SetInput(name)
        text.GetTextProperty().SetFontSize(int(size * 0.9))
        text.GetTextProperty().SetColor(0.1, 0.1, 0.1)
        text.GetTextProperty().SetVerticalJustificationToCentered()
        text.SetPosition(x + 1.4 * size, top - size / 2)
        renderer.AddViewProp(text)


def _box_planes(bounds):
    """Clipping planes that keep what lies inside the x and y ``bounds`` of a data set."""
    planes = []
    for axis in (0, 1):
        for side, value in ((1.0, bounds[2 * axis]), (-1.0, bounds[2 * axis + 1])):
            plane = vtkPlane()
            origin, normal = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
            origin[axis], normal[axis] = value, side
            plane.SetOrigin(*origin)
            plane.SetNormal(*normal)
            planes.append(plane)
    return planes


def _bar(lut, title, position, size, labels=5, horizontal=False):
    """A colour bar (or, for a categorical table, a legend) at ``position`` of ``size`` (window fractions)."""
    bar = vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle(title)
    bar.SetNumberOfLabels(labels)
    bar.SetLabelFormat("%.2f")
    bar.SetPosition(*position)
    bar.SetPosition2(*size)
    bar.SetUnconstrainedFontSize(True)
    if horizontal:
        bar.SetOrientationToHorizontal()
    if horizontal:                         # labels below the bar, the title above it
        bar.SetTextPositionToPrecedeScalarBar()
    bar.SetBarRatio(0.3)
    for text in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty(), bar.GetAnnotationTextProperty()):
        text.SetColor(0.1, 0.1, 0.1)
        text.SetFontSize(22)
        text.SetBold(False)
        text.SetItalic(False)
        text.SetShadow(False)
    return bar


def render(gas_file, grains_file, png, size=(1500, 1000)):
    """Write a PNG of one exported step: phases, meniscus, grains by displacement, legend and colour bar."""
    gas = _read(vtkXMLImageDataReader, gas_file)
    grains = _read(vtkXMLUnstructuredGridReader, grains_file)
    renderer = vtkRenderer()
    renderer.SetBackground(1, 1, 1)
    renderer.AddActor(_phase_actor(gas))
    renderer.AddActor(_meniscus_actor(gas))
    moved = _displacement_table(grains)
    for actor in _grain_actors(grains, moved, gas.GetBounds()):
        renderer.AddActor(actor)
    annotations = _annotations(gas, moved, size)
    viewport = (0.0, 0.11, 0.78, 0.93)
    renderer.SetViewport(*viewport)
    annotations.SetLayer(0)
    renderer.SetLayer(1)
    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(*size)
    window.SetNumberOfLayers(2)
    window.AddRenderer(annotations)
    window.AddRenderer(renderer)
    _frame(renderer.GetActiveCamera(), renderer, gas.GetBounds(), viewport, size)
    window.Render()
    shot = vtkWindowToImageFilter()
    shot.SetInput(window)
    shot.Update()
    writer = vtkPNGWriter()
    writer.SetFileName(png)
    writer.SetInputConnection(shot.GetOutputPort())
    writer.Write()


def _phase_actor(gas):
    """The grid nodes as pixels coloured by phase."""
    phases = vtkLookupTable()
    phases.IndexedLookupOn()
    phases.SetNumberOfTableValues(len(PHASES))
    for index, (name, colour) in enumerate(zip(PHASES, PHASE_COLOURS)):
        phases.SetTableValue(index, *colour, 1.0)
        phases.SetAnnotation(index, name)
    image_mapper = vtkDataSetMapper()
    image_mapper.SetInputData(_node_pixels(gas, "phase"))
    image_mapper.SetLookupTable(phases)
    image_mapper.SetColorModeToMapScalars()   # phase is uint8, which VTK would take for colours
    image_mapper.SetScalarModeToUseCellFieldData()
    image_mapper.SelectColorArray("phase")
    image_actor = vtkActor()
    image_actor.SetMapper(image_mapper)
    return image_actor


def _meniscus_actor(gas):
    """The contour phi = 0 as a black line just above the phases."""
    gas.GetPointData().SetActiveScalars("phi")
    meniscus = vtkContourFilter()
    meniscus.SetInputData(gas)
    meniscus.SetValue(0, 0.0)
    meniscus_mapper = vtkPolyDataMapper()
    meniscus_mapper.SetInputConnection(meniscus.GetOutputPort())
    meniscus_mapper.ScalarVisibilityOff()
    meniscus_actor = vtkActor()
    meniscus_actor.SetMapper(meniscus_mapper)
    meniscus_actor.GetProperty().SetColor(0, 0, 0)
    meniscus_actor.GetProperty().SetLineWidth(2)
    meniscus_actor.SetPosition(0, 0, 0.01)
    return meniscus_actor


def _displacement_table(grains):
    """White (unmoved) to dark grey (the largest displacement): apart from every phase colour."""
    displacement = vtk_to_numpy(grains.GetPointData().GetArray("displacementLen"))
    moved = vtkLookupTable()
    moved.SetRange(0.0, max(float(displacement.max()), 1e-12))
    moved.SetHueRange(0.0, 0.0)
    moved.SetSaturationRange(0.0, 0.0)
    moved.SetValueRange(0.97, 0.25)
    moved.Build()
    return moved


def _grain_actors(grains, moved, bounds):
    """The grains as disks filled by displacement, and their outlines."""
    actors = []
    for polygon, z, colour_by in ((True, 0.02, True), (False, 0.03, False)):
        disk = vtkRegularPolygonSource()
        disk.SetNumberOfSides(64)
        disk.SetRadius(1.0)
        disk.SetGeneratePolygon(polygon)
        glyphs = vtkGlyph3DMapper()
        glyphs.SetInputData(grains)
        glyphs.SetSourceConnection(disk.GetOutputPort())
        glyphs.SetScaleArray("radii")
        glyphs.SetScaleModeToScaleByMagnitude()
        glyphs.SetScaleFactor(1.0)
        glyphs.OrientOff()
        for plane in _box_planes(bounds):   # the disks stop at the box faces, as the pore space does
            glyphs.AddClippingPlane(plane)
        if colour_by:
            glyphs.SetLookupTable(moved)
            glyphs.SetScalarModeToUsePointFieldData()
            glyphs.SelectColorArray("displacementLen")
            glyphs.SetScalarRange(moved.GetRange())
        else:
            glyphs.ScalarVisibilityOff()
        actor = vtkActor()
        actor.SetMapper(glyphs)
        actor.SetPosition(0, 0, z)
        if not colour_by:
            actor.GetProperty().SetColor(0.1, 0.1, 0.1)
            actor.GetProperty().SetLineWidth(1.5)
        actors.append(actor)
    return actors


def _annotations(gas, moved, size):
    """The whole window, under the scene: title, legend, colour bar."""
    annotations = vtkRenderer()
    annotations.SetBackground(1, 1, 1)
    names = ("grain (grid nodes)",) + PHASES[1:]
    _legend(annotations, names, PHASE_COLOURS, (0.8 * size[0], 0.75 * size[1]), 26)
    annotations.AddViewProp(_bar(moved, "grain displacement since the start (length unit of the packing)",
                                 (0.1, 0.0), (0.55, 0.11), horizontal=True))
    title = vtkTextActor()
    title.SetInput(f"step {int(_field(gas, 'step'))}:  C = {_field(gas, 'curvature'):.2f} (the ParaView time),  "
                   f"Sw = {_field(gas, 'water_saturation'):.3f};  black line: phi = 0;  gas enters at the left")
    title.GetTextProperty().SetFontSize(22)
    title.GetTextProperty().SetColor(0.1, 0.1, 0.1)
    title.SetPosition(20, size[1] - 45)
    annotations.AddViewProp(title)
    return annotations


def _frame(camera, renderer, bounds, viewport, size):
    """A parallel camera looking down z at the whole box, filling the viewport."""
    camera.ParallelProjectionOn()
    renderer.ResetCamera()
    x0, x1, y0, y1, _, _ = bounds
    camera.SetFocalPoint((x0 + x1) / 2, (y0 + y1) / 2, 0.0)
    camera.SetPosition((x0 + x1) / 2, (y0 + y1) / 2, 10.0 * max(x1 - x0, y1 - y0))
    aspect = (viewport[2] - viewport[0]) * size[0] / ((viewport[3] - viewport[1]) * size[1])
    camera.SetParallelScale(0.52 * max(y1 - y0, (x1 - x0) / aspect))
    renderer.ResetCameraClippingRange()


def shown_step(gas_pvd):
    """(gas file, grains file) of the first step whose gas spans the sample, or of the last step."""
    folder = os.path.dirname(gas_pvd)
    files = [d.get("file") for d in ElementTree.parse(gas_pvd).iter("DataSet")]
    chosen = files[-1]
    for name in files:
        if _field(_read(vtkXMLImageDataReader, os.path.join(folder, name)), "percolated"):
            chosen = name
            break
    return os.path.join(folder, chosen), os.path.join(folder, chosen.replace("gas_", "grains_").replace(".vti", ".vtu"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", help="run file to show (default: make the demo run in runs/paraview_demo)")
    parser.add_argument("--out", default=os.path.join(REPO, "docs", "figures", "paraview_export.png"))
    args = parser.parse_args()
    run = args.run
    if run is None:
        run = os.path.join(REPO, "runs", "paraview_demo", "run.h5")
        if not os.path.exists(run):
            os.makedirs(os.path.dirname(run), exist_ok=True)
            demo_run(run)
    folder = os.path.splitext(run)[0] + "-paraview"
    written = export(run, folder)
    gas_file, grains_file = shown_step(written["gas"])
    render(gas_file, grains_file, args.out)
    print(f"exported {folder}; rendered {os.path.basename(gas_file)} and {os.path.basename(grains_file)} "
          f"to {args.out}")


if __name__ == "__main__":
    main()
