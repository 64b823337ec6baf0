"""Particle advection (scene rotation, no Stokes solve): RK2/RK4 position and director error
slopes in dt (a rigid rotation: L is not nilpotent, so the director ODE shows the order; measured
2.00 and 4.00), one RK4
revolution within 1e-6 of an element size, and on 1, 2, 4 ranks the same answer with no particle
lost while they cross rank boundaries; the same for a periodic shear that wraps them 3 times.
Time order in a flow that changes: a rigid rotation spinning up, omega (1 + t), one revolution of
omega with RK4: the step-start velocity (-time_order 1) errs at slope 1 in dt (measured 1.00:
0.0141, 0.0071, 0.0035 at dt 0.01, 0.005, 0.0025), the explicit midpoint (-time_order 2, a second
velocity at t + dt/2) at slope 2 (2.00: 1.87e-3, 4.67e-4, 1.17e-4); the directors' angle errors
likewise; 2 ranks give the 1-rank answer."""
from lamina_test import run, slope, check, finish

base = ["-scene", "rotation", "-mx", 16, "-my", 16]
dts = [0.02, 0.01, 0.005]
for scheme, least in (("rk2", 1.9), ("rk4", 3.8)):
    runs = [run(base + ["-advection", scheme, "-dt", dt])["diagnostics"] for dt in dts]
    for key in ("position_error", "director_error"):
        # The rotation's velocity gradient is not nilpotent, so the directors' RK order shows.
        errors = [d[key] for d in runs]
        s = slope(dts, errors)
        print(scheme, key, ["%.3e" % e for e in errors])
        check(s >= least, f"{scheme}: {key} slope {s:.3f} >= {least}")

spin = base + ["-advection", "rk4", "-rotation_spin_up", 1]
dts = [0.01, 0.005, 0.0025]
for order, lo, hi in ((1, 0.9, 1.1), (2, 1.9, 2.2)):
    runs = [run(spin + ["-time_order", order, "-dt", dt])["diagnostics"] for dt in dts]
    for key in ("position_error", "director_error"):
        errors = [d[key] for d in runs]
        s = slope(dts, errors)
        print(f"spin-up, -time_order {order}, {key}:", ["%.3e" % e for e in errors])
        check(lo <= s <= hi, f"spin-up, -time_order {order}: {key} slope {s:.3f} in [{lo}, {hi}]")
    errors = [d["position_error"] for d in runs]
    two = run(spin + ["-time_order", order, "-dt", dts[-1]], ranks=2)["diagnostics"]["position_error"]
    check(abs(two - errors[-1]) <= 1e-12, f"spin-up, -time_order {order}: 2 ranks give the 1-rank error ({two:.6e})")

reference = None
for ranks in (1, 2, 4):
    r = run(["-scene", "rotation", "-mx", 32, "-my", 32, "-advection", "rk4"], ranks=ranks)
    d = r["diagnostics"]
    print(f"[{ranks}] rigid: error/h {d['position_error_per_element']:.3e}, migrated {r['particles_migrated']}, "
          f"final {r['particles_final']}")
    check(d["position_error_per_element"] < 1e-6, f"[{ranks}] one RK4 revolution within 1e-6 element sizes")
    check(r["particles_lost"] == 0 and r["particles_final"] == r["particles_initial"] - r["particles_removed"],
          f"[{ranks}] no particle lost (the disc cut is the only deletion)")
    # Each particle of the disc crosses every rank boundary through the centre twice a revolution.
    check(ranks == 1 or r["particles_migrated"] >= 1.5 * r["particles_final"],
          f"[{ranks}] particles crossed rank boundaries ({r['particles_migrated']} rank changes, "
          f"{r['particles_migrated'] / r['particles_final']:.1f} per particle)")
    if reference is None:
        reference = d["position_error"]
    check(abs(d["position_error"] - reference) <= 1e-12, f"[{ranks}] same error as on 1 rank")

    s = run(["-scene", "rotation", "-rotation_flow", "shear", "-rotation_revolutions", 3, "-mx", 24, "-my", 16,
             "-advection", "rk4"], ranks=ranks)
    print(f"[{ranks}] shear: error {s['diagnostics']['position_error']:.3e}, migrated {s['particles_migrated']}")
    check(s["particles_lost"] == 0 and s["particles_final"] == s["particles_initial"], f"[{ranks}] periodic shear: no particle lost")
    check(s["diagnostics"]["position_error"] < 1e-10, f"[{ranks}] periodic shear: positions exact after 3 wraps")
    check(ranks == 1 or s["particles_migrated"] > s["particles_final"], f"[{ranks}] periodic shear: particles changed rank")
# Tensor-product (graded) mesh: element sizes vary 4x in x and 4x (decreasing) in y.
graded = None
for ranks in (1, 2, 4):
    g = run(["-scene", "rotation", "-mx", 32, "-my", 32, "-grid_ratio_x", 4, "-grid_ratio_y", 0.25,
             "-advection", "rk4"], ranks=ranks)
    print(f"[{ranks}] graded mesh: error {g['diagnostics']['position_error']:.3e}, migrated {g['particles_migrated']}")
    check(g["particles_lost"] == 0, f"[{ranks}] graded mesh: no particle lost")
    graded = graded if graded is not None else g["diagnostics"]["position_error"]
    check(abs(g["diagnostics"]["position_error"] - graded) <= 1e-12 and graded < 1e-9,
          f"[{ranks}] graded mesh: same small error as on 1 rank")
# 4 x 1 ranks, periodic: points leaving the last rank through the seam land on rank 0.
s4 = run(["-scene", "rotation", "-rotation_flow", "shear", "-rotation_revolutions", 2, "-mx", 32, "-my", 8,
          "-advection", "rk4", "-nodal_da_processors_x", 4, "-nodal_da_processors_y", 1], ranks=4)
check(s4["particles_lost"] == 0 and s4["particles_migrated"] > s4["particles_final"],
      f"[4 x 1] periodic seam: no particle lost, {s4['particles_migrated']} rank changes")
finish()
