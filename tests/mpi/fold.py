"""Shortening box and fold scene.
- Kinematics: every material the same compressible isotropic one (no mechanical contrast), the
  interfaces seeded with A cos(q x): the exact flow is u = -(V/L)(x - L/2), v = 0, so the tracer
  lines keep their heights, the amplitude stays A to round-off, the seeded cosine mode keeps its
  index m = q L0 / pi with a_m = A over the shrinking length, and the run stops at exactly 40%
  shortening with the shortening series n V dt / L0; 1 and 2 ranks. The tracers move through the
  velocity frozen at the start of each step, which is first order in time when the field itself
  changes (here V / L(t)): the x positions drift by O(dt), so a_m must converge to A linearly in
  dt (dt = 0.004, 0.002, 0.001); with -time_order 2 (explicit midpoint in time) quadratically.
- Case 1 (the default materials) at 48 x 30 on 1 and 2 ranks: the amplitude series of the three
  lines agree to 1e-4 relative over 20 steps and no particle is lost.
- Layer-fitted meshes (-fold_layer_elements N): the layer's interfaces are element lines, N equal
  elements h / N across it, the rest growing geometrically (one ratio per side) from h / N to the
  walls; 1 and 2 ranks give the same first solve; a count that does not fit -my, or one combined
  with -grid_ratio_y, is one error line.
The fold's mechanics (its first solve against scripts/growth_rate.py) are tests/mpi/fold_growth.py."""
import glob
import os
import subprocess
import tempfile

import h5py
import numpy as np

from lamina_test import run, check, finish, slope, command, ENV

with tempfile.TemporaryDirectory() as tmp:
    fitted = ["-scene", "fold", "-mx", 32, "-my", 40, "-fold_layer_elements", 8, "-fold_layer_mesh", "flat", "-max_steps", 0, "-output_every", 1]
    growth = []
    for ranks in (1, 2):
        out = os.path.join(tmp, f"fit{ranks}")
        growth.append(run(fitted + ["-output_dir", out], ranks=ranks)["diagnostics"]["growth_rate"][0])
    with h5py.File(sorted(glob.glob(os.path.join(tmp, "fit2", "*.h5")))[0]) as f:
        y = np.unique(f["mesh/coordinates"][()].reshape(-1, 2)[:, 1])
    a, b, h = 0.6 - 0.06, 0.6 + 0.06, 0.12  # the default layer: centre 0.6, thickness 0.12
    ia, ib = int(np.argmin(abs(y - a))), int(np.argmin(abs(y - b)))
    sizes = np.diff(y)
    below, above = sizes[:ia][::-1], sizes[ib:]
    check(len(y) == 41 and abs(y[ia] - a) < 1e-14 and abs(y[ib] - b) < 1e-14 and ib - ia == 8,
          f"fitted lines: the interfaces {y[ia]:.15f}, {y[ib]:.15f} are element lines, 8 elements across")
    check(np.allclose(sizes[ia:ib], h / 8, rtol=1e-12) and len(below) == 16 and len(above) == 16, "fitted lines: h / 8 inside, 16 elements each side")
    ratios = np.concatenate([below[1:] / below[:-1], above[1:] / above[:-1]])
    check(abs(below[0] - h / 8) < 1e-12 and abs(above[0] - h / 8) < 1e-12 and np.allclose(ratios, ratios[0], rtol=1e-9) and ratios[0] > 1,
          f"fitted lines: geometric growth from h / 8 at the interfaces to the walls (ratio {ratios[0]:.6f})")
    check(abs(growth[0] - growth[1]) < 1e-6 * abs(growth[0]), f"fitted mesh: first-solve growth rate on 1 and 2 ranks {growth[0]:.8f}, {growth[1]:.8f}")
    for args, names in (([-1], ["-fold_layer_elements"]), ([8, "-my", 41], ["-my", "-fold_layer_elements"]), ([8, "-grid_ratio_y", 2], ["-grid_ratio_y"])):
        p = subprocess.run(command(["-scene", "fold", "-mx", 32, "-my", 40, "-max_steps", 0, "-output_every", 0, "-fold_layer_elements"] + args), env=ENV,
                           capture_output=True, text=True)
        errors = [l for l in (p.stdout + p.stderr).splitlines() if "lamina: error:" in l]
        check(p.returncode != 0 and len(errors) == 1 and all(n in errors[0] for n in names), f"refused: {errors}")

A = 0.05 * 0.12
same = ["-scene", "fold", "-mx", 32, "-my", 20, "-particles_per_cell_dim", 3, "-fold_q", 2,
        "-mat_1_bulk_viscosity", 1, "-mat_2_bulk_viscosity", 1, "-mat_2_eta", 1, "-mat_2_eta_s", 1,
        "-courant", 1, "-stokes_ksp_rtol", 1e-10]
drifts = []
for dt in [0.004, 0.002, 0.001]:
    d = run(same + ["-dt_max", dt])["diagnostics"]
    drifts.append(max(abs(a - A) for a in d["spectrum"][f"mode_{d['seeded_mode']}"]) / A)
rate = slope([0.004, 0.002, 0.001], drifts)
print("seeded mode drift for dt 0.004, 0.002, 0.001:", ", ".join(f"{x:.2e}" for x in drifts))
check(0.8 < rate < 1.2 and drifts[-1] < 1e-3, f"seeded mode a_m -> A at first order in dt (slope {rate:.2f})")
drifts2 = []
for dt in [0.004, 0.002, 0.001]:
    d = run(same + ["-dt_max", dt, "-time_order", 2])["diagnostics"]
    drifts2.append(max(abs(a - A) for a in d["spectrum"][f"mode_{d['seeded_mode']}"]) / A)
rate2 = slope([0.004, 0.002, 0.001], drifts2)
print("-time_order 2: seeded mode drift for dt 0.004, 0.002, 0.001:", ", ".join(f"{x:.2e}" for x in drifts2))
check(1.8 < rate2 < 2.2, f"-time_order 2 (a second solve at t + dt/2, the walls and mesh there): second order in dt (slope {rate2:.2f})")
for ranks in [1, 2]:
    s = run(same + ["-dt_max", 0.004], ranks=ranks)
    d = s["diagnostics"]
    amp = d["amplitude"]["mid"] + d["amplitude"]["top"] + d["amplitude"]["bottom"]
    drift = max(abs(a - A) for a in amp) / A
    check(drift < 1e-6, f"{ranks} rank(s): homogeneous flow keeps the seeded amplitude ({drift:.1e} relative)")
    check(d["seeded_mode"] == 4 and d["dominant_mode"] == [4] * len(d["dominant_mode"]), f"{ranks} rank(s): mode 4 dominates throughout")
    short = d["shortening"]
    steps = [n * 10 * 0.004 / 2 for n in range(len(short))]
    check(abs(s["shortening"] - 0.4) < 1e-12 and max(abs(a - b) for a, b in zip(short, steps)) < 1e-12,
          f"{ranks} rank(s): shortening series n V dt / L0, final {s['shortening']:.15f}")
    check(s["particles_lost"] == 0 and s["particles_clamped"] == 0, f"{ranks} rank(s): no particle lost or clamped")

case1 = ["-scene", "fold", "-mx", 48, "-my", 30, "-max_steps", 20]
one, two = run(case1, ranks=1), run(case1, ranks=2)
worst = 0
for line in ["bottom", "mid", "top"]:
    a, b = one["diagnostics"]["amplitude"][line], two["diagnostics"]["amplitude"][line]
    worst = max(worst, max(abs(x - y) / abs(x) for x, y in zip(a, b)))
check(len(one["diagnostics"]["amplitude"]["mid"]) == 21, "case 1: 21 observed steps")
check(worst < 1e-4, f"case 1: amplitude series on 1 and 2 ranks agree ({worst:.1e} relative)")
g = one["diagnostics"]["amplitude"]["mid"]
check(g[-1] > g[0], f"case 1: the fold grows ({g[0]:.5f} -> {g[-1]:.5f})")
check(one["particles_lost"] == 0 and two["particles_lost"] == 0, "case 1: no particle lost on 1 or 2 ranks")
finish()
