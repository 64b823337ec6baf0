"""The documented output command leaves out/solcx_00000.h5, out/solcx.xdmf and out/s.json; the
datasets read back with h5py with the documented shapes, the XDMF references resolve, and the
files from 1 and 2 ranks hold the same field."""
import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET

import h5py
import numpy as np

from lamina_test import command, ENV, check, finish

fields = {}
for ranks in (1, 2):
    out = f"out{ranks}"
    shutil.rmtree(out, ignore_errors=True)
    args = ["-scene", "solcx", "-mx", "32", "-my", "32", "-output_dir", out, "-summary", f"{out}/s.json",
            "-stokes_ksp_rtol", "1e-12"]
    proc = subprocess.run(command(args, ranks), env=ENV, capture_output=True, text=True)
    check(proc.returncode == 0, f"{ranks} rank(s): lamina exits 0")
    check(f"{out}/solcx.xdmf" in proc.stdout, f"{ranks} rank(s): progress output names the XDMF")
    for name in ("solcx_00000.h5", "solcx.xdmf", "s.json"):
        check(os.path.isfile(os.path.join(out, name)), f"{ranks} rank(s): {out}/{name} exists")
    check(not [f for f in os.listdir(out) if f.endswith(".tmp")], f"{ranks} rank(s): no temporary files left")
    summary = json.load(open(f"{out}/s.json"))
    for key in ("scene", "ranks", "mx", "my", "dofs", "steps", "time", "particles_initial", "particles_final",
                "particles_lost", "stokes_iterations", "wall_seconds", "diagnostics"):
        check(key in summary, f"summary has key {key}")
    check(summary["ranks"] == ranks and summary["dofs"] == 33 * 33 * 2 + 32 * 32, "summary ranks and dofs")
    with h5py.File(f"{out}/solcx_00000.h5", "r") as h5:
        coords, vel, p = h5["/mesh/coordinates"][...], h5["/fields/velocity"][...], h5["/fields/pressure"][...]
        check(coords.shape == (33, 33, 2), f"/mesh/coordinates shape {coords.shape}")
        check(vel.shape == (33, 33, 2), f"/fields/velocity shape {vel.shape}")
        check(p.shape == (32, 32), f"/fields/pressure shape {p.shape}")
        xs = np.linspace(0, 1, 33)
        check(np.allclose(coords[5, :, 0], xs) and np.allclose(coords[:, 7, 1], xs),
              "coordinates are [ny][nx][2] with x varying along the last axis")
        check(np.all(vel[:, 0, 0] == 0) and np.all(vel[:, -1, 0] == 0) and np.all(vel[0, :, 1] == 0)
              and np.all(vel[-1, :, 1] == 0), "free slip: normal velocity is zero on every wall")
        check(abs(p.mean()) < 1e-12, "pressure has zero mean")
        for attr in ("time", "step", "shortening"):
            check(attr in h5.attrs, f"root attribute {attr}")
        fields[ranks] = (vel, p)
    # Every DataItem of the XDMF names an existing dataset of the declared shape.
    root = ET.parse(f"{out}/solcx.xdmf").getroot()
    items = root.findall(".//DataItem")
    check(len(items) == 3, "XDMF: geometry, velocity and pressure items")
    for item in items:
        fname, path = item.text.strip().split(":")
        dims = tuple(int(d) for d in item.get("Dimensions").split())
        with h5py.File(os.path.join(out, fname), "r") as h5:
            check(path in h5 and h5[path].shape == dims, f"XDMF item {path} {dims} resolves")
dv = np.abs(fields[1][0] - fields[2][0]).max() / np.abs(fields[1][0]).max()
dp = np.abs(fields[1][1] - fields[2][1]).max() / np.abs(fields[1][1]).max()
check(dv < 1e-7 and dp < 1e-7, f"1 vs 2 ranks: velocity differs {dv:.1e}, pressure {dp:.1e} (relative max)")
finish()
