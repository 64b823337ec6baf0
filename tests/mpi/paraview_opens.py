"""ParaView 5.11 (pvbatch) opens the XDMF of a 2-rank run and sees the mesh as a structured grid
in the x-y plane with a 2-component nodal velocity and a cell pressure that match the HDF5 data."""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

from lamina_test import command, ENV, SOURCE, check, finish

if not shutil.which("pvbatch"):
    print("pvbatch not found: skipped")
    sys.exit(77)

def paraview_report(args, out, name):
    """Runs lamina on 2 ranks into `out`, opens out/<name>.xdmf in pvbatch, returns its report."""
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run(command(args + ["-output_dir", out], 2), env=ENV, check=True, capture_output=True)
    proc = subprocess.run(["pvbatch", os.path.join(SOURCE, "scripts", "paraview_check.py"), f"{out}/{name}.xdmf"],
                          capture_output=True, text=True, timeout=300)
    lines = [l for l in proc.stdout.splitlines() if l.startswith("PARAVIEW_REPORT ")]
    check(len(lines) == 1, f"pvbatch read the {name} run")
    return json.loads(lines[0][len("PARAVIEW_REPORT "):]) if lines else None

out = "pv_out"
report = paraview_report(["-scene", "solcx", "-mx", 24, "-my", 16], out, "solcx")
if report:
    block = report["blocks"][0]
    with h5py.File(f"{out}/solcx_00000.h5") as h5:
        vel, p = h5["/fields/velocity"][...], h5["/fields/pressure"][...]
    check(block["points"] == 25 * 17 and block["cells"] == 24 * 16, f"points {block['points']}, cells {block['cells']}")
    check(np.allclose(block["bounds"], [0, 1, 0, 1, 0, 0]), f"bounds in the x-y plane: {block['bounds']}")
    v = block["point_arrays"].get("velocity", {})
    check(v.get("components") == 2, "velocity: nodal, 2 components")
    check(abs(v.get("range", [0, 0])[1] - np.sqrt((vel ** 2).sum(axis=2)).max()) < 1e-12, "velocity magnitude range matches HDF5")
    pr = block["cell_arrays"].get("pressure", {})
    check(np.allclose(pr.get("range", [0, 0]), [p.min(), p.max()], rtol=1e-12), "cell pressure range matches HDF5")
# Particles: a Polyvertex grid beside the mesh in every step, one vertex cell per particle.
out = "pv_particles"
report = paraview_report(["-scene", "rayleigh_taylor", "-mx", 16, "-my", 16, "-rayleigh_taylor_end_time", 20, "-output_every", 5], out,
                         "rayleigh_taylor")
if report:
    grids = {b["class"]: b for b in report["blocks"]}
    part = grids.get("vtkUnstructuredGrid", {})
    with h5py.File(sorted(f for f in os.listdir(out) if f.endswith(".h5"))[-1] and
                   os.path.join(out, sorted(f for f in os.listdir(out) if f.endswith(".h5"))[-1])) as h5:
        n, material = h5["/particles/position"].shape[0], h5["/particles/material"][...]
    check(len(report["times"]) >= 3, f"time steps seen: {report['times']}")
    check(part.get("points") == n and part.get("cells") == n, f"particles: {part.get('points')} points, {part.get('cells')} cells, {n} in HDF5")
    check(part.get("point_arrays", {}).get("material", {}).get("range") == [material.min(), material.max()],
          "particle material range matches HDF5")
    check("vtkStructuredGrid" in grids, "mesh grid present beside the particles")
# Periodic mesh with directors: the closing node column is present, the director is a
# 2-component particle vector.
out = "pv_periodic"
report = paraview_report(["-scene", "aniso_shear", "-mx", 12, "-my", 6], out, "aniso_shear")
if report:
    grids = {b["class"]: b for b in report["blocks"]}
    mesh = grids.get("vtkStructuredGrid", {})
    check(mesh.get("points") == 13 * 7 and mesh.get("cells") == 12 * 6 and np.allclose(mesh.get("bounds", [])[:2], [0, 1]),
          f"periodic mesh: {mesh.get('points')} points, {mesh.get('cells')} cells, x bounds {mesh.get('bounds', [])[:2]}")
    director = grids.get("vtkUnstructuredGrid", {}).get("point_arrays", {}).get("director", {})
    check(director.get("components") == 2, f"particle director: {director}")
# Shortening box: the last step's mesh spans the shortened box (walls at 0.2 and 1.8 after 20%).
out = "pv_fold"
report = paraview_report(["-scene", "fold", "-mx", 24, "-my", 14, "-max_shortening", 0.2, "-dt_max", 0.004, "-courant", 1,
                          "-output_every", 10], out, "fold")
if report:
    grids = {b["class"]: b for b in report["blocks"]}
    mesh = grids.get("vtkStructuredGrid", {})
    check(len(report["times"]) == 2 and np.allclose(mesh.get("bounds", [])[:4], [0.2, 1.8, 0, 1.2]),
          f"fold: {len(report['times'])} steps, last mesh bounds {mesh.get('bounds', [])[:4]}")
finish()
