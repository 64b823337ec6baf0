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
The fold's mechanics (its first solve against scripts/growth_rate.py) are tests/mpi/fold_growth.py."""
from lamina_test import run, check, finish, slope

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
