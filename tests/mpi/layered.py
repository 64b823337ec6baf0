"""Layered anisotropy (paper eq. 8) and director evolution (eq. 1):
- aniso_mms: velocity rate >= 1.9, pressure rate >= 0.9 over 16^2..128^2 for eta/eta_s = 10 and
  1000 (2 ranks), errors agreeing with 1 rank;
- aniso_shear with a frozen director: sigma_xy and sigma_xx equal the closed forms to 1e-8
  relative for theta = 0, 15, ..., 90 degrees;
- aniso_shear with an evolving director (RK4, 2 ranks): after shear strain 5 every particle has
  cot(theta) = cot(theta0) - strain to 1e-10 (theta from the y axis; the benchmark's layer
  angle from the shear direction is 180 - theta), for theta0 = 30 and 90 degrees."""
import math
import os

from lamina_test import run, slope, check, finish, SOURCE

sizes = [16, 32, 64, 128]
for ratio in (10, 1000):
    base = ["-scene", "aniso_mms", "-aniso_mms_ratio", ratio, "-stokes_ksp_rtol", "1e-9", "-stokes_ksp_max_it", 3000]
    errs = {n: run(base + ["-mx", n, "-my", n], ranks=2)["diagnostics"] for n in sizes}
    for n in sizes:
        print(f"ratio {ratio} {n:4d}: u_L2 {errs[n]['u_L2']:.4e} p_L2 {errs[n]['p_L2']:.4e}")
    su = slope([1.0 / n for n in sizes], [errs[n]["u_L2"] for n in sizes])
    sp = slope([1.0 / n for n in sizes], [errs[n]["p_L2"] for n in sizes])
    check(su >= 1.9, f"ratio {ratio}: velocity slope {su:.3f} >= 1.9")
    check(sp >= 0.9, f"ratio {ratio}: pressure slope {sp:.3f} >= 0.9")
    one = run(base + ["-mx", 32, "-my", 32, "-stokes_ksp_rtol", "1e-12"], ranks=1)["diagnostics"]
    two = run(base + ["-mx", 32, "-my", 32, "-stokes_ksp_rtol", "1e-12"], ranks=2)["diagnostics"]
    rel = max(abs(one[k] - two[k]) / one[k] for k in ("u_L2", "p_L2"))
    check(rel < 1e-7, f"ratio {ratio}: 1 vs 2 ranks agree ({rel:.1e})")

eta, eta_s = 10.0, 1.0
for theta in (0, 15, 30, 45, 60, 75, 90):
    d = run(["-scene", "aniso_shear", "-mx", 8, "-my", 8, "-aniso_shear_theta", theta, "-aniso_shear_eta", eta,
             "-aniso_shear_eta_s", eta_s, "-director_fixed", "-stokes_ksp_rtol", "1e-12"], ranks=2)["diagnostics"]
    t = math.radians(theta)
    sxy = eta - (eta - eta_s) * math.cos(2 * t) ** 2
    sxx = -0.5 * (eta - eta_s) * math.sin(4 * t)
    exy = abs(d["sigma_xy"] - sxy) / abs(sxy)
    exx = abs(d["sigma_xx"] - sxx) / max(abs(sxx), abs(sxy))  # sxx vanishes at 0, 45, 90 degrees
    check(exy < 1e-8 and exx < 1e-8, f"theta {theta}: sigma_xy {d['sigma_xy']:.10f} ({exy:.1e}), sigma_xx {d['sigma_xx']:.10f} ({exx:.1e})")

mumps = os.path.join(SOURCE, "input", "solvers", "mumps.opts")
for theta0 in (30, 90):
    # A direct solve: the velocity gradient is exact to round-off, so what is measured is the
    # director integration (RK4 on the material-line normal is exact for this flow).
    r = run(["-scene", "aniso_shear", "-mx", 8, "-my", 8, "-aniso_shear_theta", theta0, "-advection", "rk4",
             "-max_steps", 100000, "-max_time", 5, "-options_file", mumps], ranks=2)
    d = r["diagnostics"]
    expected = math.degrees(math.atan2(1, 1 / math.tan(math.radians(theta0)) - 5)) if theta0 != 90 else math.degrees(math.atan2(1, -5))
    print(f"theta0 {theta0}: theta_final {d['theta_final']:.10f} (expected {expected:.10f}), cot error {d['cot_theta_error']:.1e}")
    check(abs(d["strain"] - 5) < 1e-12 and d["cot_theta_error"] < 1e-10, f"theta0 {theta0}: cot(theta) = cot(theta0) - 5 to {d['cot_theta_error']:.1e}")
    check(abs(d["theta_final"] - expected) < 1e-8, f"theta0 {theta0}: mean director angle {d['theta_final']:.8f}")
    check(r["particles_lost"] == 0, f"theta0 {theta0}: no particle lost")
finish()
