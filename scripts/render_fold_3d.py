"""Renders a 3-D fold (the fold scene with -mz) from its XDMF output with ParaView: the layer's
particles (material 2), coloured by a director component, at the last output step (or -t TIME),
from an oblique view and from above. Prints a JSON report (layer points, bounds, director range)
so scripts and tests can check what was drawn.
Usage: xvfb-run -a -s "-screen 0 1600x1200x24" pvbatch scripts/render_fold_3d.py RUN/fold.xdmf OUT_PREFIX [component: X|Y|Z, default X]
       [vertical exaggeration, default 3]
Writes OUT_PREFIX_oblique.png and OUT_PREFIX_top.png (pvbatch renders through X: without a
display, run it under xvfb-run)."""
import json
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, GetScalarBar, MergeBlocks, OpenDataFile, Render,
                             ResetCamera, SaveScreenshot, Show, Threshold, UpdatePipeline, servermanager)

path, prefix = sys.argv[1], sys.argv[2]
component = sys.argv[3] if len(sys.argv) > 3 else "X"
exaggeration = float(sys.argv[4]) if len(sys.argv) > 4 else 3.0
reader = OpenDataFile(path)
times = list(getattr(reader, "TimestepValues", []) or [])
t = times[-1] if times else 0.0
# Only the particle grid has a point array "material": the threshold keeps the layer's points.
layer = Threshold(Input=reader, Scalars=["POINTS", "material"], LowerThreshold=1.5, UpperThreshold=2.5)
merged = MergeBlocks(Input=layer)
UpdatePipeline(time=t, proxy=merged)
data = servermanager.Fetch(merged)
director = data.GetPointData().GetArray("director")
index = "XYZ".index(component)
report = {"time": t, "layer_points": data.GetNumberOfPoints(), "bounds": list(data.GetBounds()),
          "director_range": list(director.GetRange(index)) if director else None, "images": []}
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1200, 800]
view.UseColorPaletteForBackground = 0  # 5.11: else the palette overrides Background
view.Background = [1, 1, 1]
view.OrientationAxesVisibility = 1
view.ViewTime = t
display = Show(merged, view)
display.SetRepresentationType("Points")
display.PointSize = 2
display.Scale = [1, 1, exaggeration]
ColorBy(display, ("POINTS", "director", component))
lut = GetColorTransferFunction("director")
lut.ApplyPreset("Cool to Warm", True)
display.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.TitleColor = bar.LabelColor = [0, 0, 0]
bar.Title = f"director {component}"
bar.ComponentTitle = ""
view.OrientationAxesLabelColor = [0, 0, 0]
b = report["bounds"]
centre = [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) * exaggeration]
size = max(b[1] - b[0], b[3] - b[2])
for name, offset, up in (("oblique", (1.2, -1.6, 1.1), (0, 0, 1)), ("top", (0, 0, 2.5), (0, 1, 0))):
    view.CameraFocalPoint = centre
    view.CameraPosition = [centre[i] + size * offset[i] for i in range(3)]
    view.CameraViewUp = list(up)
    ResetCamera()
    Render()
    out = f"{prefix}_{name}.png"
    SaveScreenshot(out, view, ImageResolution=[1200, 800])
    report["images"].append(out)
print("RENDER_REPORT " + json.dumps(report))
