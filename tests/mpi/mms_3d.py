"""The 3-D mesh and Stokes path (issue 24, the dimension as a parameter; issue 28's first must-show):
- the 3-D manufactured solution of the mms scene (-mz > 0: hexahedral Q1-P0 on a 3-D DMDA, free
  slip with the exact traction, eta = R^((x+y+z)/3), R = 100) converges over 8^3, 16^3, 32^3 at
  velocity L2 slope >= 1.9 and pressure L2 slope >= 0.9;
- 1, 2 and 4 ranks (4 oversubscribed, a 3-D process grid) give the same errors at 8^3 and 16^3
  to the solver tolerance (-stokes_ksp_rtol 1e-12: 3-D Q1-P0's weakly controlled pressure modes
  leave the pressure of a looser solve off by about the tolerance times their inverse inf-sup
  constant: at 1e-10, 3e-5 of p_L2 at 16^3);
- the HDF5 + XDMF output holds the hexahedral grid (nodes (nz, ny, nx, 3), pressure (mz, my, mx)),
  its nodal velocity is the exact one to the discretisation error, and ParaView (pvbatch, when
  present) opens it as a structured grid of mx my mz cells with a 3-component velocity;
- the 3-D sinker sinks along -z, and its vrms agrees between q1p0 and q2p1 at the same nodes;
- bad input: -mz < 0, a 2-D-only scene, the 2-D-only laminate average: one line naming
  the option."""
import json
import math
import os
import shutil
import subprocess
import tempfile

import h5py
import numpy as np

from lamina_test import ENV, SOURCE, check, command, finish, run, slope

BASE = ["-scene", "mms"]


def mms(m, ranks=1, rtol=1e-10):
    return run(BASE + ["-mx", m, "-my", m, "-mz", m, "-stokes_ksp_rtol", rtol], ranks=ranks)["diagnostics"]


meshes = (8, 16, 32)
for ranks in (1, 2):
    d = [mms(m, ranks) for m in meshes]
    u, p = [x["u_L2"] for x in d], [x["p_L2"] for x in d]
    su, sp = slope([1 / m for m in meshes], u), slope([1 / m for m in meshes], p)
    print(f"{ranks} rank(s): u_L2 " + ", ".join(f"{e:.4e}" for e in u) + f" (slope {su:.2f}); p_L2 " + ", ".join(f"{e:.4e}" for e in p) +
          f" (slope {sp:.2f})")
    check(su >= 1.9, f"{ranks} rank(s): velocity L2 slope {su:.2f} >= 1.9")
    check(sp >= 0.9, f"{ranks} rank(s): pressure L2 slope {sp:.2f} >= 0.9")
# The same discrete solution on 1, 2 and 4 ranks (4: a 3-D process grid), to a tight tolerance.
for m in (8, 16):
    ref = mms(m, 1, 1e-12)
    for ranks in (2, 4):
        other = mms(m, ranks, 1e-12)
        du, dp = abs(ref["u_L2"] - other["u_L2"]) / ref["u_L2"], abs(ref["p_L2"] - other["p_L2"]) / ref["p_L2"]
        check(du < 1e-6 and dp < 1e-6, f"{m}^3: 1 and {ranks} ranks agree (u {du:.1e}, p {dp:.1e})")

# The memory estimate counts a hexahedron's matrix entries (doc/performance.md).
for extra in ([], ["-element", "q2p1", "-mx", 12, "-my", 12, "-mz", 12]):
    mem = run(BASE + ["-mx", 24, "-my", 24, "-mz", 24] + extra, ranks=2)["memory_bytes"]
    check(mem["peak_per_rank"] < mem["estimate_per_rank"] < 2.5 * mem["peak_per_rank"],
          f"3-D {' '.join(map(str, extra)) or 'q1p0 24^3'}: memory estimate {mem['estimate_per_rank'] / 1e6:.0f} MB per rank, peak {mem['peak_per_rank'] / 1e6:.0f} MB")

# The output: the hexahedral grid, read back, and opened by ParaView.
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "out")
    subprocess.run(command(BASE + ["-stokes_ksp_rtol", 1e-10, "-mx", 12, "-my", 8, "-mz", 6, "-output_dir", out], 2), env=ENV, check=True, capture_output=True)
    with h5py.File(os.path.join(out, "mms_00000.h5")) as h5:
        X, V, P = h5["/mesh/coordinates"][...], h5["/fields/velocity"][...], h5["/fields/pressure"][...]
    check(X.shape == (7, 9, 13, 3) and V.shape == (7, 9, 13, 3) and P.shape == (6, 8, 12), f"dataset shapes {X.shape}, {V.shape}, {P.shape}")
    x, y, z = (X[..., k] for k in range(3))
    check(np.allclose(x[0, 0, :], np.linspace(0, 1, 13)) and np.allclose(z[:, 0, 0], np.linspace(0, 1, 7)), "node coordinates in natural order")
    pi = math.pi
    exact = np.stack([np.sin(pi * x) * np.cos(pi * y) * np.cos(pi * z), np.cos(pi * x) * np.sin(pi * y) * np.cos(pi * z),
                      -2 * np.cos(pi * x) * np.cos(pi * y) * np.sin(pi * z)], axis=-1)
    err = np.abs(V - exact).max()
    check(err < 0.1, f"nodal velocity against the exact one: max error {err:.3e} (12 x 8 x 6)")
    xdmf = open(os.path.join(out, "mms.xdmf")).read()
    check('TopologyType="3DSMesh" Dimensions="7 9 13"' in xdmf and 'GeometryType="XYZ"' in xdmf, "XDMF: a 3DSMesh with XYZ geometry")
    if shutil.which("pvbatch"):
        proc = subprocess.run(["pvbatch", os.path.join(SOURCE, "scripts", "paraview_check.py"), os.path.join(out, "mms.xdmf")], capture_output=True, text=True,
                              timeout=300)
        lines = [l for l in proc.stdout.splitlines() if l.startswith("PARAVIEW_REPORT ")]
        block = json.loads(lines[0][len("PARAVIEW_REPORT "):])["blocks"][0] if lines else {}
        check(block.get("cells") == 12 * 8 * 6 and block.get("points") == 13 * 9 * 7, f"ParaView: {block.get('cells')} cells, {block.get('points')} points")
        check(np.allclose(block.get("bounds", []), [0, 1, 0, 1, 0, 1]), f"ParaView bounds {block.get('bounds')}")
        check(block.get("point_arrays", {}).get("velocity", {}).get("components") == 3, "ParaView: a 3-component nodal velocity")
        pr = block.get("cell_arrays", {}).get("pressure", {}).get("range", [0, 0])
        check(np.allclose(pr, [P.min(), P.max()], rtol=1e-12), "ParaView: the cell pressure range matches HDF5")
    else:
        print("pvbatch not found: the ParaView check skipped")

# The 3-D sinker (gravity along -z, the last axis): the block sinks straight down (the velocity
# at the centre node along -z, the other components at round-off), and the two elements agree
# on vrms at the same velocity nodes (q1p0 16^3, q2p1 8^3, contrast 100) within 3%.
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "sinker")
    subprocess.run(command(["-scene", "sinker", "-mx", 8, "-my", 8, "-mz", 8, "-element", "q2p1", "-output_dir", out], 2), env=ENV, check=True, capture_output=True)
    with h5py.File(os.path.join(out, "sinker_00000.h5")) as h5:
        centre = h5["/fields/velocity"][8, 8, 8]
    check(centre[2] < 0 and max(abs(centre[0]), abs(centre[1])) < 1e-8 * abs(centre[2]), f"3-D sinker: centre velocity {centre} points along -z")
a1 = run(["-scene", "sinker", "-mx", 16, "-my", 16, "-mz", 16], ranks=2)["diagnostics"]["vrms"]
a2 = run(["-scene", "sinker", "-mx", 8, "-my", 8, "-mz", 8, "-element", "q2p1"], ranks=2)["diagnostics"]["vrms"]
check(abs(a1 - a2) < 0.03 * a2, f"3-D sinker vrms: q1p0 16^3 {a1:.5e}, q2p1 8^3 {a2:.5e}")

# Bad input: one line naming the option, non-zero exit.
for args, option in (([ "-scene", "mms", "-mz", -1], "-mz"), (["-scene", "solcx", "-mz", 4], "-mz"),
                     (["-scene", "mms", "-mz", 4, "-quadrature", "particles", "-gauss_property", "laminate"], "-gauss_property")):
    proc = subprocess.run(command(args + ["-output_every", 0], 1), env=ENV, capture_output=True, text=True)
    lines = [l for l in (proc.stdout + proc.stderr).splitlines() if l.startswith("lamina: error")]
    check(proc.returncode != 0 and len(lines) == 1 and option in lines[0],
          f"{' '.join(map(str, args))}: refused naming {option} ({lines[:1]})")
finish()
