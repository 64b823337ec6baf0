"""Opens a Lamina XDMF file in ParaView (run with pvbatch) and prints what ParaView sees, as JSON:
points, cells, bounds, arrays with their component counts and ranges, time steps.
Usage: pvbatch scripts/paraview_check.py FILE.xdmf [OUT.png]"""
import json
import sys

from paraview.simple import OpenDataFile, UpdatePipeline, servermanager, Show, Render, SaveScreenshot, ColorBy, GetActiveViewOrCreate, ResetCamera

path = sys.argv[1]
reader = OpenDataFile(path)
times = list(getattr(reader, "TimestepValues", []) or [])
UpdatePipeline(time=times[-1] if times else 0.0, proxy=reader)
data = servermanager.Fetch(reader)
# A step arrives as a plain dataset or as (nested) multiblocks: mesh and particles.


def leaves(d):
    if d is None:
        return []
    if d.IsA("vtkCompositeDataSet"):
        it, out = d.NewIterator(), []
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            out.append(it.GetCurrentDataObject())
            it.GoToNextItem()
        return out
    return [d]


blocks = leaves(data)
report = {"reader": reader.GetXMLName(), "times": times, "blocks": []}
for b in blocks:
    info = {"class": b.GetClassName(), "points": b.GetNumberOfPoints(), "cells": b.GetNumberOfCells(),
            "bounds": list(b.GetBounds()), "point_arrays": {}, "cell_arrays": {}}
    for kind, attrs in (("point_arrays", b.GetPointData()), ("cell_arrays", b.GetCellData())):
        for i in range(attrs.GetNumberOfArrays()):
            a = attrs.GetArray(i)
            info[kind][a.GetName()] = {"components": a.GetNumberOfComponents(),
                                       "range": list(a.GetRange(-1 if a.GetNumberOfComponents() > 1 else 0))}
    report["blocks"].append(info)
if len(sys.argv) > 2:
    view = GetActiveViewOrCreate("RenderView")
    display = Show(reader, view)
    ColorBy(display, ("CELLS", "pressure"))
    ResetCamera()
    Render()
    SaveScreenshot(sys.argv[2], view, ImageResolution=[600, 600])
print("PARAVIEW_REPORT " + json.dumps(report))
