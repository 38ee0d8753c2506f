#!/usr/bin/env python3
"""Renders one ParaView frame of a run folder to PNG with VTK's own reader (pip install vtk).

    python3 scripts/render_frame.py out/quick [FRAME] [OUT.png]

FRAME is the frame number (default: the last in vtk/series.pvd). The grains are coloured by
their lateral displacement since the shaking began (mm, model), on a scale symmetric about
zero. Rendering is off-screen, so it needs no display.
"""
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy

run = sys.argv[1]
frames = sorted({int(d.get("file").split("_")[-1].split(".")[0])
                 for d in ET.parse(f"{run}/vtk/series.pvd").getroot().iter("DataSet")})
frame = int(sys.argv[2]) if len(sys.argv) > 2 else frames[-1]
out = sys.argv[3] if len(sys.argv) > 3 else f"{run}/vtk/frame_{frame:06d}.png"


def reader(part):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(f"{run}/vtk/{part}_{frame:06d}.vtu")
    r.Update()
    return r


grains = reader("grains").GetOutput()
# Lateral displacement in mm as a cell scalar.
ux = vtk_to_numpy(grains.GetCellData().GetArray("displacement"))[:, 0] * 1e3
arr = numpy_to_vtk(ux.copy(), deep=1)
arr.SetName("ux_mm")
grains.GetCellData().AddArray(arr)
g = grains
lo, hi = g.GetCellData().GetArray("ux_mm").GetRange()
span = max(abs(lo), abs(hi), 1e-6)
geo = vtk.vtkGeometryFilter()
geo.SetInputData(g)
gm = vtk.vtkDataSetMapper()
gm.SetInputConnection(geo.GetOutputPort())
gm.SetScalarModeToUseCellFieldData()
gm.SelectColorArray("ux_mm")
gm.SetScalarRange(-span, span)
lut = vtk.vtkLookupTable()
lut.SetHueRange(0.667, 0.0)
lut.Build()
gm.SetLookupTable(lut)
ga = vtk.vtkActor()
ga.SetMapper(gm)

ren = vtk.vtkRenderer()
ren.SetBackground(1, 1, 1)
ren.AddActor(ga)
bar = vtk.vtkScalarBarActor()
bar.SetLookupTable(lut)
bar.SetTitle("u_x since shaking began\n(mm, model)")
bar.GetTitleTextProperty().SetColor(0, 0, 0)
bar.GetLabelTextProperty().SetColor(0, 0, 0)
bar.SetOrientationToVertical()
bar.SetPosition(0.8, 0.1)
bar.SetWidth(0.12)
bar.SetHeight(0.8)
bar.UnconstrainedFontSizeOn()
bar.GetTitleTextProperty().SetFontSize(18)
bar.GetLabelTextProperty().SetFontSize(16)
ren.AddViewProp(bar)

win = vtk.vtkRenderWindow()
win.SetOffScreenRendering(1)
win.AddRenderer(ren)
win.SetSize(1000, 800)
cam = ren.GetActiveCamera()
cam.SetViewUp(0, 0, 1)
cam.SetPosition(1, -1.6, 0.5)
cam.SetFocalPoint(0, 0, 0)
ren.ResetCamera()
ren.SetViewport(0.0, 0.0, 1.0, 1.0)
cam.Zoom(1.1)
# Leave the right fifth to the colour bar.
cam.SetWindowCenter(0.2, 0.0)
win.Render()
shot = vtk.vtkWindowToImageFilter()
shot.SetInput(win)
shot.Update()
png = vtk.vtkPNGWriter()
png.SetFileName(out)
png.SetInputConnection(shot.GetOutputPort())
png.Write()
print(out)
