"""Particles in 3-D (issue 24, the dimension as a parameter, step 4; issue 28's particle must-show):
the rotation scene with -mz > 0 turns a ball of particles (radius 0.45) once about the cube's
diagonal through its centre, a flow that crosses rank faces, edges and the corner at the centre
of a 2 x 2 x 2 process grid.
- 0 particles lost on 1, 2, 4 and 8 ranks (4 and 8 oversubscribed; 8: a 2 x 2 x 2 grid), the
  same count everywhere, migrations on every rank count above 1, and the same position and
  director errors (each particle's path does not depend on the decomposition);
- the rigid rotation is linear in x, so trilinear interpolation is exact and the errors are the
  time integrator's: RK2 second order and RK4 fourth order in dt (Courant 0.8, 0.4, 0.2), for the
  positions and for the director (eq. 1 in 3-D, m' = -L^T m, against R(angle) e_z);
- the moment-correcting weights integrate 1 and x, y, z exactly (errors at round-off);
- the XDMF particle grid is a Polyvertex with XYZ geometry and a 3-component director, opened
  by ParaView (pvbatch, when present) with one point per particle."""
import json
import os
import shutil
import subprocess
import tempfile

import h5py

from lamina_test import ENV, SOURCE, check, command, finish, run, slope

BASE = ["-scene", "rotation", "-mx", 8, "-my", 8, "-mz", 8]

runs = {n: run(BASE, ranks=n) for n in (1, 2, 4, 8)}
ref = runs[1]
for n, r in runs.items():
    d = r["diagnostics"]
    print(f"{n} rank(s): {r['particles_final']} particles, lost {r['particles_lost']}, migrated {r['particles_migrated']}, "
          f"position error {d['position_error']:.6e}, director error {d['director_error']:.6e}")
    check(r["particles_lost"] == 0 and r["particles_final"] == ref["particles_final"] == ref["particles_initial"] - ref["particles_removed"],
          f"{n} rank(s): no particle lost ({r['particles_final']} of {ref['particles_final']})")
    check(n == 1 or r["particles_migrated"] > 10000, f"{n} rank(s): particles crossed ranks ({r['particles_migrated']} migrations)")
    for key in ("position_error", "director_error"):
        check(abs(d[key] - ref["diagnostics"][key]) <= 1e-12, f"{n} rank(s): {key} as on 1 rank ({d[key]:.6e})")
w = ref["particle_weights"]
check(w["area_error"] < 1e-12 and w["moment_error"] < 1e-12, f"weights: volume error {w['area_error']:.1e}, moment error {w['moment_error']:.1e}")

courants = (0.8, 0.4, 0.2)
for scheme, order in (("rk2", 2), ("rk4", 4)):
    d = [run(BASE + ["-courant", c, "-advection", scheme], ranks=2)["diagnostics"] for c in courants]
    for key in ("position_error", "director_error"):
        e = [x[key] for x in d]
        s = slope(courants, e)
        print(f"{scheme} {key}: " + ", ".join(f"{x:.3e}" for x in e) + f" (slope {s:.2f})")
        check(order - 0.2 <= s <= order + 0.3, f"{scheme}: {key} of order {order} in dt (slope {s:.2f})")

with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "out")
    subprocess.run(command(BASE + ["-output_dir", out, "-output_every", 50], 2), env=ENV, check=True, capture_output=True)
    last = sorted(f for f in os.listdir(out) if f.endswith(".h5"))[-1]
    with h5py.File(os.path.join(out, last)) as h5:
        pos, director = h5["/particles/position"][...], h5["/particles/director"][...]
    check(pos.shape == (ref["particles_final"], 3) and director.shape == pos.shape, f"particle datasets {pos.shape}, {director.shape}")
    xdmf = open(os.path.join(out, "rotation.xdmf")).read()
    check('TopologyType="Polyvertex"' in xdmf and f'Dimensions="{pos.shape[0]} 3" NumberType="Float" Precision="8" Format="HDF">{last}:/particles/position' in xdmf,
          "XDMF: a Polyvertex particle grid with 3-component positions")
    if shutil.which("pvbatch"):
        proc = subprocess.run(["pvbatch", os.path.join(SOURCE, "scripts", "paraview_check.py"), os.path.join(out, "rotation.xdmf")], capture_output=True, text=True,
                              timeout=300)
        lines = [l for l in proc.stdout.splitlines() if l.startswith("PARAVIEW_REPORT ")]
        blocks = {b["class"]: b for b in json.loads(lines[0][len("PARAVIEW_REPORT "):])["blocks"]} if lines else {}
        part = blocks.get("vtkUnstructuredGrid", {})
        check(part.get("points") == pos.shape[0] and part.get("point_arrays", {}).get("director", {}).get("components") == 3,
              f"ParaView: {part.get('points')} particles with a 3-component director")
        check(blocks.get("vtkStructuredGrid", {}).get("cells") == 512, "ParaView: the 8^3 mesh beside them")
    else:
        print("pvbatch not found: the ParaView check skipped")
finish()
