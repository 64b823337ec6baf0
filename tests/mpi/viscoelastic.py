"""Maxwell visco-elasticity with a corotational rate (paper eq. 2, 5, 9-12):
- ve_buildup: the discrete stress is 2 eta D (1 - r^n), r = eta / (eta + mu dt_e), to 1e-10, and
  the error against 2 eta D (1 - exp(-mu t / eta)) falls with dt_e at slope >= 0.9;
- ve_shear, Jaumann, isotropic eta = mu = 100, V = 0.05, h = 1, dt_e = 0.01 (2 ranks): sigma_xy(t)
  within 1% of the closed form for t <= 1, within 1e-3 for 5 < t <= 20 (where a law without the
  corotation is 2.5e-3 off), and the steady value 4.9875 at late time;
- ve_shear, director rate, n = (0, 1): sigma_xy = eta_s g (1 - exp(-mu_s t / eta_s)) (1%),
  sigma_xx = 0 (1e-6); frozen n = (1, 0) (W^n = 2 W): within 1% of an independent 0-D ODE
  integrated here by RK4 with a tiny step;
- the blended update (dt = dt_e / 10 < dt_e), Jaumann ve_shear with eta = mu = V = h = 1 on a
  4 x 8 mesh (1 and 2 ranks): sigma_xx(1) converges to the exact Maxwell value (0.245837, RK4
  here) at first order in dt_e (slope >= 0.9) with error < 0.03 at dt_e = 0.2; the earlier blend,
  which turned the stress at chi W, gave 0.1932 there (error 0.053) and converged to 0.2264;
- the stored stress is deviatoric (paper eq. 12): in paper case 3 at 64 x 32 after 10 steps
  (2 ranks) |s11 + s22| over the layer's particles stays at round-off of the deviator's rms
  (before: 3% of it from the discrete divergence, 95% after the burst);
- ve_shear on the 4 x 8 periodic mesh with the MUMPS preset (a singular matrix: two pressure
  modes) runs all 100 steps and agrees with the iterative solver; before null-pivot detection
  (ICNTL(24)) step 20 returned the null modes at 1e15 and diverged;
- monolithic corotation (-corotation_coupling monolithic, the spin linearised into the matrix):
  paper case 3 at 64 x 32, 8 steps (2 ranks): the same fold amplitude as the fixed-point
  correctors to 1e-7, in fewer correctors per step (at most 4 against 7; the fixed point's
  count grows every step as the layer's compressive stress builds);
- De = eta V / (mu h) from 0.05 to 50: finite stresses, corrector iterations bounded."""
import math
import os
import tempfile

import h5py
import numpy as np

from lamina_test import SOURCE, run, slope, check, finish

# Build-up: discrete recurrence and convergence to the continuous solution.
eta, mu, rate = 1.0, 1.0, 0.01
exp_errors, dts = [], [0.2, 0.1, 0.05, 0.025]
for dt in dts:
    steps = int(round(2.0 / dt))
    g = run(["-scene", "ve_buildup", "-mx", 4, "-my", 4, "-dt_elastic", dt, "-max_steps", steps, "-ve_buildup_eta", eta, "-ve_buildup_mu", mu,
             "-ve_buildup_rate", rate, "-stokes_ksp_rtol", "1e-12"])["diagnostics"]
    limit, r = g["viscous_limit"], g["r"]
    disc = max(abs(s - limit * (1 - r ** n)) / limit for n, s in enumerate(g["sigma_xx"]))
    cont = max(abs(s - limit * (1 - math.exp(-mu * t / eta))) / limit for t, s in zip(g["time"], g["sigma_xx"]))
    exp_errors.append(cont)
    print(f"dt_e {dt}: discrete error {disc:.2e}, against exp {cont:.3e}")
    check(disc < 1e-10, f"dt_e {dt}: sigma_xx = 2 eta D (1 - r^n) to {disc:.1e}")
s = slope(dts, exp_errors)
check(s >= 0.9, f"error against the exponential falls at slope {s:.3f} >= 0.9")

# Jaumann simple shear, closed form.
eta = mu = 100.0
V, h = 0.05, 1.0
r = run(["-scene", "ve_shear", "-mx", 4, "-my", 4, "-stress_rate", "jaumann", "-max_time", 20, "-stokes_ksp_rtol", "1e-10"], ranks=2)
d = r["diagnostics"]
C1 = -V ** 2 * eta ** 2 * mu / (mu ** 2 * h ** 2 + V ** 2 * eta ** 2)
C2 = -V * h * eta * mu ** 2 / (mu ** 2 * h ** 2 + V ** 2 * eta ** 2)
exact = lambda t: math.exp(-mu * t / eta) * (C2 * math.cos(V * t / h) - C1 * math.sin(V * t / h)) - C2
err = max(abs(sv - exact(t)) / abs(exact(t)) for t, sv in zip(d["time"], d["sigma_xy"]) if 0 < t <= 1 + 1e-12)
at1 = [sv for t, sv in zip(d["time"], d["sigma_xy"]) if abs(t - 1) < 1e-9][0]
print(f"jaumann: sigma_xy(1) = {at1:.7f} (closed form {exact(1):.7f}), max error t <= 1 {err:.2e}, final {d['sigma_xy'][-1]:.7f}")
check(err < 0.01, f"Jaumann sigma_xy(t) within 1% for t <= 1 ({err:.2%})")
# Where the corotation shows: for 5 < t <= 20 the law without it (eta V/h (1 - exp(-t))) is 2.5e-3
# off the closed form; the run must be within 1e-3 (measured 1.7e-4).
late = max(abs(sv - exact(t)) / abs(exact(t)) for t, sv in zip(d["time"], d["sigma_xy"]) if 5 < t <= 20 + 1e-12)
check(late < 1e-3, f"Jaumann sigma_xy(t) within 1e-3 for 5 < t <= 20, where dropping the corotation errs by 2.5e-3 ({late:.1e})")
check(abs(d["sigma_xy"][-1] - 4.9875312) / 4.9875312 < 1e-3, f"late-time sigma_xy {d['sigma_xy'][-1]:.6f} near 4.9875")
check(max(r["picard_iterations"]) <= 3, f"corrector iterations {max(r['picard_iterations'])}")
# Predictor only (-picard_max_it 0, the corotation with the previous step's spin): here the
# spin is steady, so the answer must equal the corrected one up to the solver tolerance.
p0 = run(["-scene", "ve_shear", "-mx", 4, "-my", 4, "-stress_rate", "jaumann", "-max_time", 20, "-stokes_ksp_rtol", "1e-10",
          "-picard_max_it", 0], ranks=2)
diff = max(abs(a - b) for a, b in zip(p0["diagnostics"]["sigma_xy"], d["sigma_xy"])) / max(abs(b) for b in d["sigma_xy"])
check(max(p0["picard_iterations"]) == 0 and diff < 1e-6, f"predictor only: same Jaumann series ({diff:.1e}), no correctors")

# Director rate, n = (0, 1): no rotation; layered eta_s = 10, mu_s = 10.
etaS, muS, g_rate = 10.0, 10.0, V / h
d = run(["-scene", "ve_shear", "-mx", 4, "-my", 4, "-ve_shear_eta_s", etaS, "-ve_shear_mu_s", muS, "-ve_shear_theta", 0,
         "-max_time", 3, "-stokes_ksp_rtol", "1e-12"], ranks=2)["diagnostics"]
err = max(abs(sv - etaS * g_rate * (1 - math.exp(-muS * t / etaS))) / (etaS * g_rate) for t, sv in zip(d["time"], d["sigma_xy"]) if t > 0)
sxx = max(abs(v) for v in d["sigma_xx"]) / (etaS * g_rate)
check(err < 0.01, f"n = (0,1): sigma_xy = eta_s g (1 - exp(-mu_s t/eta_s)) within {err:.2%}")
check(sxx < 1e-6, f"n = (0,1): sigma_xx = 0 ({sxx:.1e} of the shear stress)")

# Frozen n = (1, 0): compare with the 0-D ODE  ds/dt = C_e (D - C_v^-1 s) + W^n s - s W^n, W^n_12 = g.
eta, etaS, mu, muS = 100.0, 10.0, 100.0, 10.0
d = run(["-scene", "ve_shear", "-mx", 4, "-my", 4, "-ve_shear_eta_s", etaS, "-ve_shear_mu_s", muS, "-ve_shear_theta", 90,
         "-director_fixed", "-max_time", 3, "-stokes_ksp_rtol", "1e-12"], ranks=2)["diagnostics"]
Cv, Ce = np.diag([2 * eta, 2 * eta, etaS]), np.diag([2 * mu, 2 * mu, muS])  # n = (1,0): Lambda = diag(0, 0, 1/2)
Dv, w = np.array([0, 0, g_rate]), g_rate


def rhs(s):
    rot = np.array([2 * w * s[2], -2 * w * s[2], w * (s[1] - s[0])])
    return Ce @ (Dv - np.linalg.solve(Cv, s)) + rot


s, t, dt, ref = np.zeros(3), 0.0, 1e-4, {}
times = [round(tt, 9) for tt in d["time"]]
for k in range(int(3 / dt) + 1):
    ref[round(t, 9)] = s.copy()
    k1 = rhs(s); k2 = rhs(s + dt / 2 * k1); k3 = rhs(s + dt / 2 * k2); k4 = rhs(s + dt * k3)
    s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    t = (k + 1) * dt
scale = max(abs(ref[tt][2]) for tt in times if tt in ref)
exy = max(abs(sv - ref[tt][2]) for tt, sv in zip(times, d["sigma_xy"]) if tt in ref and tt > 0.05) / scale
exx = max(abs(sv - ref[tt][0]) for tt, sv in zip(times, d["sigma_xx"]) if tt in ref and tt > 0.05) / scale
print(f"n = (1,0) frozen: sigma_xy(3) {d['sigma_xy'][-1]:.6f} vs ODE {ref[3.0][2]:.6f}; sigma_xx(3) {d['sigma_xx'][-1]:.6f} vs {ref[3.0][0]:.6f}")
check(exy < 0.01 and exx < 0.01, f"n = (1,0) frozen: within 1% of the 0-D ODE (xy {exy:.2%}, xx {exx:.2%})")

# Blended update (dt < dt_e) against the exact Jaumann Maxwell simple shear at t = 1.
def maxwell_shear(alpha, g=1.0, T=1.0, n=20000):
    w = g / 2  # s_dot = W s - s W - (s - 2 eta D) / alpha with eta = 1, 2 D12 = g
    f = lambda s: np.array([2 * w * s[2], -2 * w * s[2], w * (s[1] - s[0])]) - (s - np.array([0, 0, g])) / alpha
    s, hh = np.zeros(3), T / n
    for _ in range(n):
        k1 = f(s); k2 = f(s + hh / 2 * k1); k3 = f(s + hh / 2 * k2); k4 = f(s + hh * k3)
        s = s + hh / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return s


exact_xx = maxwell_shear(1.0)[0]
for ranks in (1, 2):
    errs, dtes = [], [0.2, 0.1, 0.05]
    for dte in dtes:
        d = run(["-scene", "ve_shear", "-mx", 4, "-my", 8, "-ve_shear_V", 1, "-ve_shear_eta", 1, "-ve_shear_mu", 1, "-stress_rate", "jaumann",
                 "-dt_elastic", dte, "-dt", dte / 10, "-stokes_ksp_rtol", "1e-12"], ranks=ranks)["diagnostics"]
        errs.append(abs(d["sigma_xx"][-1] - exact_xx))
        print(f"blend, {ranks} rank(s), dt_e {dte}: sigma_xx(1) = {d['sigma_xx'][-1]:.6f} (exact {exact_xx:.6f})")
    s = slope(dtes, errs)
    check(errs[0] < 0.03 and s >= 0.9, f"blend, {ranks} rank(s): sigma_xx(1) error {errs[0]:.4f} at dt_e 0.2, slope {s:.2f} >= 0.9 in dt_e")

# Deviatoric stored stress in the incompressible layer of paper case 3.
with tempfile.TemporaryDirectory() as out:
    run(["-options_file", os.path.join(SOURCE, "input/paper/case3_q10.opts"), "-mx", 64, "-my", 32, "-max_steps", 10,
         "-output_every", 10, "-output_dir", out], ranks=2)
    with h5py.File(os.path.join(out, "fold_00010.h5"), "r") as h5:
        stress, material = h5["particles/stress"][...].reshape(-1, 3), h5["particles/material"][...].ravel()
layer = stress[material == 2]
trace = np.abs(layer[:, 0] + layer[:, 1]).max()
rms = math.sqrt(np.mean(0.25 * (layer[:, 0] - layer[:, 1]) ** 2 + layer[:, 2] ** 2))
check(rms > 1 and trace < 1e-13 * rms, f"case 3: stored stress deviatoric, max |s11 + s22| = {trace:.1e} against deviator rms {rms:.3g}")

# Monolithic against fixed-point correctors.
case3 = ["-options_file", os.path.join(SOURCE, "input/paper/case3_q10.opts"), "-mx", 64, "-my", 32, "-max_steps", 8, "-picard_max_it", 30,
         "-stokes_ksp_rtol", "1e-12"]
fixed = run(case3 + ["-corotation_coupling", "fixed_point"], ranks=2)
newton = run(case3 + ["-corotation_coupling", "monolithic"], ranks=2)
a_fixed, a_newton = fixed["diagnostics"]["amplitude"]["mid"][-1], newton["diagnostics"]["amplitude"]["mid"][-1]
print(f"correctors per step: fixed point {fixed['picard_iterations']}, monolithic {newton['picard_iterations']}")
check(abs(a_newton - a_fixed) < 1e-7 * a_fixed and max(newton["picard_iterations"]) <= 4 < max(fixed["picard_iterations"]),
      f"case 3 64 x 32: monolithic amplitude within {abs(a_newton - a_fixed) / a_fixed:.1e} of the fixed point, correctors "
      f"{max(newton['picard_iterations'])} against {max(fixed['picard_iterations'])}")

# Singular closed-box matrix with a direct solver.
base = ["-scene", "ve_shear", "-mx", 4, "-my", 8, "-stokes_ksp_rtol", "1e-12"]
direct = run(base + ["-options_file", os.path.join(SOURCE, "input/solvers/mumps.opts")])
iterative = run(base)
diff = max(abs(a - b) for a, b in zip(direct["diagnostics"]["sigma_xy"], iterative["diagnostics"]["sigma_xy"])) / abs(iterative["diagnostics"]["sigma_xy"][-1])
check(direct["steps"] == 100 and diff < 1e-8, f"ve_shear 4 x 8, MUMPS: {direct['steps']} steps, sigma_xy within {diff:.1e} of the iterative solver")

# Deborah sweep on a layered, evolving layer: a stability check (finite stresses, bounded
# correctors); the accuracy of the same two-mode law is tests/unit/test_maxwell_modes.cpp and
# the Maxwell row of tests/mpi/fold_growth.py.
for De in (0.05, 0.5, 5, 50):
    mu = 100.0 * 0.05 / (De * 1.0)
    r = run(["-scene", "ve_shear", "-mx", 8, "-my", 8, "-ve_shear_mu", mu, "-ve_shear_eta_s", 10, "-ve_shear_theta", 30,
             "-max_time", 2, "-dt_elastic", 0.02], ranks=2)
    vals = r["diagnostics"]["sigma_xy"] + r["diagnostics"]["sigma_xx"]
    ok = all(v is not None and math.isfinite(v) for v in vals)
    check(ok and max(r["picard_iterations"]) <= 10, f"De {De}: finite, corrector iterations <= {max(r['picard_iterations'])}")
finish()
