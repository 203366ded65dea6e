#!/usr/bin/python3
"""Renders a snapshot headless with VTK: the beads as spheres, the intact
bonds as tubes coloured by their stretch, the breaks so far as red points.

    xvfb-run -a /usr/bin/python3 python/render_snapshot.py RUN_DIR INDEX OUT.png

Needs Debian's python3-vtk9 (and xvfb where there is no display)."""

import pathlib
import sys

import vtk


def reader(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(path))
    r.Update()
    return r


def main():
    run, k, out = pathlib.Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    snap = run / "snapshots"
    beads = reader(snap / f"snap_{k:04d}.vtu")
    bonds = reader(snap / f"snap_{k:04d}_bonds.vtu")
    breaks = reader(snap / f"snap_{k:04d}_breaks.vtu")

    # Beads: spheres scaled by their diameter, translucent grey.
    sphere = vtk.vtkSphereSource()
    sphere.SetThetaResolution(12)
    sphere.SetPhiResolution(8)
    sphere.SetRadius(0.5)
    beads.GetOutput().GetPointData().SetActiveScalars("diameter")
    glyph = vtk.vtkGlyph3D()
    glyph.SetInputConnection(beads.GetOutputPort())
    glyph.SetSourceConnection(sphere.GetOutputPort())
    glyph.SetScaleModeToScaleByScalar()
    glyph.SetScaleFactor(1.0)
    bead_mapper = vtk.vtkPolyDataMapper()
    bead_mapper.SetInputConnection(glyph.GetOutputPort())
    bead_mapper.ScalarVisibilityOff()
    bead_actor = vtk.vtkActor()
    bead_actor.SetMapper(bead_mapper)
    bead_actor.GetProperty().SetColor(0.8, 0.8, 0.82)
    bead_actor.GetProperty().SetOpacity(0.12)

    # Bonds: lines coloured by stretch (blue compressed, red stretched).
    geometry = vtk.vtkGeometryFilter()
    geometry.SetInputConnection(bonds.GetOutputPort())
    tubes = vtk.vtkTubeFilter()
    tubes.SetInputConnection(geometry.GetOutputPort())
    tubes.SetRadius(0.06)
    tubes.SetNumberOfSides(8)
    bonds.GetOutput().GetCellData().SetActiveScalars("stretch")
    stretch = bonds.GetOutput().GetCellData().GetArray("stretch").GetRange()
    limit = max(abs(stretch[0]), abs(stretch[1]), 1e-12)
    lut = vtk.vtkLookupTable()
    lut.SetHueRange(0.667, 0.0)
    lut.SetTableRange(-limit, limit)
    lut.Build()
    bond_mapper = vtk.vtkPolyDataMapper()
    bond_mapper.SetInputConnection(tubes.GetOutputPort())
    bond_mapper.SetScalarModeToUseCellFieldData()
    bond_mapper.SelectColorArray("stretch")
    bond_mapper.SetLookupTable(lut)
    bond_mapper.SetScalarRange(-limit, limit)
    bond_actor = vtk.vtkActor()
    bond_actor.SetMapper(bond_mapper)

    # Breaks: small red spheres at the midpoints.
    small = vtk.vtkSphereSource()
    small.SetRadius(0.18)
    break_glyph = vtk.vtkGlyph3D()
    break_glyph.SetInputConnection(breaks.GetOutputPort())
    break_glyph.SetSourceConnection(small.GetOutputPort())
    break_glyph.SetScaleModeToDataScalingOff()
    break_mapper = vtk.vtkPolyDataMapper()
    break_mapper.SetInputConnection(break_glyph.GetOutputPort())
    break_mapper.ScalarVisibilityOff()
    break_actor = vtk.vtkActor()
    break_actor.SetMapper(break_mapper)
    break_actor.GetProperty().SetColor(0.1, 0.1, 0.1)

    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle("bond stretch (D)")
    bar.SetNumberOfLabels(5)
    bar.SetWidth(0.12)
    bar.SetHeight(0.5)
    bar.GetTitleTextProperty().SetColor(0, 0, 0)
    bar.GetLabelTextProperty().SetColor(0, 0, 0)
    title = vtk.vtkTextActor()
    strain = float(open(snap / "index.csv").read().splitlines()[k + 1].split(",")[2])
    title.SetInput(f"{run.name}: snapshot {k}, strain {strain:.3f}; "
                   f"{bonds.GetOutput().GetNumberOfCells()} intact bonds, "
                   f"{breaks.GetOutput().GetNumberOfPoints()} breaks (black)")
    title.GetTextProperty().SetColor(0, 0, 0)
    title.GetTextProperty().SetFontSize(16)
    title.SetPosition(10, 10)

    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    for a in (bead_actor, bond_actor, break_actor):
        ren.AddActor(a)
    ren.AddActor2D(bar)
    ren.AddActor2D(title)
    cam = ren.GetActiveCamera()
    cam.SetViewUp(0, 0, 1)
    cam.SetPosition(1, -3, 0.6)
    cam.SetFocalPoint(0, 0, 0)
    ren.ResetCamera()
    cam.Zoom(1.3)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(900, 900)
    win.Render()
    shot = vtk.vtkWindowToImageFilter()
    shot.SetInput(win)
    shot.Update()
    png = vtk.vtkPNGWriter()
    png.SetFileName(out)
    png.SetInputConnection(shot.GetOutputPort())
    png.Write()
    print(f"render_snapshot: wrote {out}")


if __name__ == "__main__":
    main()
