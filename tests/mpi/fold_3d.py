"""The fold scene in 3-D (issue 28): case 1 of the paper (layered layer eta/eta_M = 10,
eta/eta_s = 10, incompressible and compressible matrix) in a box shortened along x, z vertical,
y walls fixed (plane strain), particles carrying materials and 3-D directors, tracer surfaces.
- a cylindrical fold on one element along y is the 2-D fold extruded: over 5 steps its growth
  rate, mid-surface amplitude and grid-scale roughness equal the 2-D scene's to 1e-9 (rtol
  1e-12) on 1 and 2 ranks.
  This checks, in 3-D, the compressible matrix, the layered law from the particles' 3-D
  directors, the director ODE, the particle quadrature, the shortening box and the tracer
  surfaces with their spectrum;
- a dome fold (q = q_y = 2 pi on a 2 x 2 plan, 16 x 16 x 8) grows its seeded mode (4, 4), the
  same on 1, 2 and 4 ranks (a 3-D process grid) to 1e-8, with no particle lost;
- constriction and parting y walls (-fold_V_y 5, -5): the mesh follows the y walls exactly, no
  particle is lost, and the dome's first-solve seed response rises when they close and falls
  when they part, linearly in V_y (the first solve is linear in the wall data);
- the series CSV names the 3-D modes a<m>_<n>;
- bad input: -fold_width without -mz, a negative -fold_q_y, a couple-stress layer in 3-D
  (-mat_2_thickness): one line naming the option."""
import os
import subprocess
import tempfile

import h5py

from lamina_test import ENV, check, command, finish, lamina_lines, run

TIGHT = ["-stokes_ksp_rtol", 1e-12, "-max_steps", 5]


def fold(args, ranks=2):
    return run(["-scene", "fold"] + [str(a) for a in args], ranks=ranks)


def worst(a, b):
    return max(abs(x / y - 1) for x, y in zip(a, b))


flat_run = fold(["-mx", 32, "-my", 16] + TIGHT)
flat = flat_run["diagnostics"]
for ranks in (1, 2):
    r = fold(["-mx", 32, "-my", 1, "-mz", 16, "-fold_width", 0.0625] + TIGHT, ranks)
    d = r["diagnostics"]
    dg, da = worst(d["growth_rate"], flat["growth_rate"]), worst(d["amplitude"]["mid"], flat["amplitude"]["mid"])
    print(f"cylindrical 32 x 1 x 16, {ranks} rank(s): growth rate {d['growth_rate'][-1]:.9f} (2-D {flat['growth_rate'][-1]:.9f}), "
          f"amplitude {d['amplitude']['mid'][-1]:.9e} (2-D {flat['amplitude']['mid'][-1]:.9e})")
    check(dg < 1e-9 and da < 1e-9 and r["particles_lost"] == 0,
          f"cylindrical 3-D fold = 2-D fold over 5 steps, {ranks} rank(s): growth rate {dg:.1e}, amplitude {da:.1e}, lost {r['particles_lost']}")
    dr = worst(r["roughness"], flat_run["roughness"])
    check(dr < 1e-9, f"cylindrical, {ranks} rank(s): the grid-scale roughness is the 2-D one ({r['roughness'][-1]:.6f}, {dr:.1e})")

DOME = ["-mx", 16, "-my", 16, "-mz", 8, "-fold_width", 2, "-fold_q_y", 2, "-max_steps", 3, "-stokes_ksp_rtol", 1e-12]
ref = None
for ranks in (1, 2, 4):
    r = fold(DOME, ranks)
    d = r["diagnostics"]
    print(f"dome 16 x 16 x 8, {ranks} rank(s): growth rate " + ", ".join(f"{g:.6f}" for g in d["growth_rate"]) +
          f"; dominant mode ({d['dominant_mode'][-1]:.0f}, {d['dominant_mode_y'][-1]:.0f}); iterations {r['stokes_iterations']}")
    check(d["dominant_mode"][-1] == 4 and d["dominant_mode_y"][-1] == 4 and d["seeded_mode"] == 4 and d["seeded_mode_y"] == 4,
          f"dome, {ranks} rank(s): the seeded mode (4, 4) dominates")
    check(r["particles_lost"] == 0 and r["particles_final"] == r["particles_initial"] - r["particles_removed"] + r["particles_added"],
          f"dome, {ranks} rank(s): no particle lost ({r['particles_final']})")
    ref = ref or d
    check(worst(d["growth_rate"], ref["growth_rate"]) < 1e-8, f"dome, {ranks} rank(s): growth rate as on 1 rank ({worst(d['growth_rate'], ref['growth_rate']):.1e})")

# Constriction (-fold_V_y > 0) and parting y walls (< 0): the mesh follows the y walls, and the
# first solve is linear in the wall velocities, so the dome's seed response is q(0) +- c V_y,
# larger when the y walls close (they load the layer along y) and smaller when they part.
with tempfile.TemporaryDirectory() as tmp:
    seed, width = {}, {}
    for vy in (5, 0, -5):
        out = os.path.join(tmp, f"vy{vy}")
        r = fold(DOME[:-4] + ["-fold_V_y", vy, "-max_steps", 5, "-stokes_ksp_rtol", 1e-12, "-output_dir", out, "-output_every", 5])
        with h5py.File(os.path.join(out, "fold_00005.h5")) as h5:
            y = h5["/mesh/coordinates"][..., 1]
        seed[vy], width[vy] = r["diagnostics"]["seed_response"][0], (y.max() - y.min(), 2 - vy * r["time"])
        check(abs(width[vy][0] - width[vy][1]) < 1e-12 and r["particles_lost"] == 0,
              f"-fold_V_y {vy}: the box is {width[vy][0]:.6f} wide after 5 steps (2 - V_y t = {width[vy][1]:.6f}), no particle lost")
    print("dome seed response at V_y = 5, 0, -5: " + ", ".join(f"{seed[v]:.6f}" for v in (5, 0, -5)))
    check(seed[5] > seed[0] > seed[-5] and abs(seed[5] + seed[-5] - 2 * seed[0]) < 1e-8 * seed[0],
          f"dome: the y walls' load raises the seed response when they close and lowers it when they part, linearly "
          f"({seed[5] + seed[-5] - 2 * seed[0]:.1e})")

with tempfile.TemporaryDirectory() as tmp:
    csv = os.path.join(tmp, "series.csv")
    fold(["-mx", 8, "-my", 8, "-mz", 8, "-fold_width", 2, "-fold_q_y", 2, "-max_steps", 1, "-fold_modes", 3, "-fold_modes_y", 1, "-fold_csv", csv])
    header = open(csv).readline().strip().split(",")
    check(header[-6:] == ["a1_0", "a2_0", "a3_0", "a1_1", "a2_1", "a3_1"], f"series CSV: 3-D mode columns {header[-6:]}")

for args, needle in ((["-mx", 8, "-my", 8, "-fold_width", 1], "-fold_width"), (["-mz", 4, "-fold_q_y", -1], "-fold_q_y"),
                     (["-mz", 4, "-mat_2_thickness", 0.12], "-mz")):
    p = subprocess.run(command(["-scene", "fold"] + [str(a) for a in args] + ["-output_every", 0], 1), env=ENV, capture_output=True, text=True)
    lines = lamina_lines(p.stdout + p.stderr)
    check(p.returncode != 0 and len(lines) == 1 and needle in lines[0] and lines[0].startswith("lamina: error:"), f"bad input {' '.join(map(str, args))}: {lines[:1]}")
finish()
