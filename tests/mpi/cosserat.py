"""Cosserat simple shear (paper Fig. 7; benchmarks.md section 4), director frozen at n = (1,0),
8 x 12 elements, 16 particles each, direct solve (input/solvers/mumps.opts):
- eta/eta_s = 2, t/h = 0.2: for P_bar = 1e-2 ... 1e6 (one per decade) the one-point V_bar is within
  1e-3 of the closed form; full integration departs from it and tends to 0 (locking);
- eta/eta_s = 100: one-point within 2e-3 of the closed form (about 0.0587); V_bar and the centre
  rotation converge at second order over my = 12, 24, 48 (P_bar = 1 and 100);
- 1 and 2 ranks agree; without couple stresses the dof count is the plain Stokes one;
- visco-elastic bending (paper eq. C.7, doc/theory.md §9): Maxwell layer with one relaxation time
  alpha = eta/mu = 1 for every mode (normal, layer shear, bending), P_bar = 1e8 (the constraint
  limit), traction tau = 1e-6 (rotations of the stress negligible), dt = dt_e = 0.25: by the
  correspondence principle the first two solves (zero stress) give V_bar = (alpha + dt_e)/dt_e = 5
  times the viscous one and every later solve the viscous one, to 1e-8, on 1 and 2 ranks. With
  the bending stiffness kept viscous (as before issue 14; P_bar 1e6) the first solve gave 3.28 times and the
  later ones drifted (1.74, 1.24, 1.08 times the viscous V_bar);
- couple stresses only where a material has them: in Fig. 6b at 64 x 32 the rotation phi3 is
  exactly 0 at every node whose elements hold no layer particle (held by the Stokes system), and
  not 0 in the layer, on 1 and 2 ranks."""
import os

from lamina_test import run, check, finish, slope, SOURCE

mumps = os.path.join(SOURCE, "input", "solvers", "mumps.opts")
# The LU residual floor grows with P (conditioning ~ P): rtol 1e-6 is what a direct solve reaches at P_bar = 1e6.
base = ["-scene", "cosserat_shear", "-mx", 8, "-my", 12, "-director_fixed", "-options_file", mumps, "-stokes_ksp_rtol", "1e-6"]
full_values = []
for e in range(-2, 7):
    P = 10.0 ** e
    one = run(base + ["-cosserat_shear_penalty_bar", P, "-cosserat_penalty_quadrature", "one_point"])["diagnostics"]
    full = run(base + ["-cosserat_shear_penalty_bar", P, "-cosserat_penalty_quadrature", "full"])["diagnostics"]
    full_values.append(full["V_bar"])
    print(f"P_bar 1e{e:+d}: closed {one['V_bar_closed_form']:.6f}  one-point {one['V_bar']:.6f}  full {full['V_bar']:.6f}")
    check(abs(one["V_bar"] - one["V_bar_closed_form"]) < 1e-3, f"P_bar 1e{e}: one-point within 1e-3 ({abs(one['V_bar'] - one['V_bar_closed_form']):.1e})")
    # The rotation at the layer centre (a 12-element discretisation of a boundary layer).
    check(abs(one["phi_bar"] - one["phi_bar_closed_form"]) < 0.02 * max(abs(one["phi_bar_closed_form"]), 0.01),
          f"P_bar 1e{e}: one-point phi_bar {one['phi_bar']:.5f} vs {one['phi_bar_closed_form']:.5f}")
check(all(b < a for a, b in zip(full_values[2:], full_values[3:])) and full_values[-1] < 1e-3,
      f"full integration locks: V_bar falls to {full_values[-1]:.1e} as P_bar grows")
check(full_values[4] < 0.5 * 0.7697, "full integration departs from the closed form at P_bar = 100")
r = run(base + ["-cosserat_shear_eta_ratio", 100, "-cosserat_shear_penalty_bar", 1e4])["diagnostics"]
print(f"eta/eta_s = 100: one-point {r['V_bar']:.6f}, closed {r['V_bar_closed_form']:.6f}")
check(abs(r["V_bar"] - r["V_bar_closed_form"]) < 2e-3, f"eta/eta_s = 100: one-point within 2e-3 ({abs(r['V_bar'] - r['V_bar_closed_form']):.1e})")
# Mesh convergence across the layer (the closed form's boundary layers resolved): second order in
# V_bar and in the centre rotation phi_bar (measured 2.00 for P_bar = 1 and 100).
for P in (1, 100):
    errs = {"V_bar": [], "phi_bar": []}
    for my in (12, 24, 48):
        d = run(["-scene", "cosserat_shear", "-mx", 4, "-my", my, "-director_fixed", "-options_file", mumps, "-stokes_ksp_rtol", "1e-10",
                 "-cosserat_shear_eta_ratio", 100, "-cosserat_shear_penalty_bar", P])["diagnostics"]
        for key in errs:
            errs[key].append(abs(d[key] - d[key + "_closed_form"]))
    for key, e in errs.items():
        s = slope([1 / 12, 1 / 24, 1 / 48], e)
        print(f"P_bar {P}: {key} errors " + ", ".join(f"{x:.2e}" for x in e) + f", slope {s:.2f}")
        check(1.9 < s < 2.1, f"P_bar {P}, eta/eta_s = 100: {key} converges at second order over my = 12, 24, 48 (slope {s:.2f})")
two = run(base + ["-cosserat_shear_eta_ratio", 100, "-cosserat_shear_penalty_bar", 1e4], ranks=2)["diagnostics"]
check(abs(two["V_bar"] - r["V_bar"]) < 1e-8, f"1 vs 2 ranks agree ({abs(two['V_bar'] - r['V_bar']):.1e})")
plain = run(["-scene", "aniso_shear", "-mx", 8, "-my", 12, "-director_fixed"])
cos = run(base + ["-cosserat_shear_penalty_bar", 1])
pen = run(base + ["-cosserat_shear_penalty_bar", 1, "-cosserat_penalty_form", "penalty"])
check(plain["dofs"] == 8 * 13 * 2 + 8 * 12, f"dofs without couple stresses: {plain['dofs']} (plain Stokes)")
check(pen["dofs"] == 8 * 13 * 3 + 8 * 12 and cos["dofs"] == 8 * 13 * 3 + 8 * 12 * 2,
      f"dofs with the rotation: {pen['dofs']} (penalty form), {cos['dofs']} (mixed: + one multiplier per element)")
check(abs(pen["diagnostics"]["V_bar"] - cos["diagnostics"]["V_bar"]) < 1e-9, "penalty and mixed forms give the same V_bar")
# Rotating director (Figs 8, 9): the layers rotate with the shear, the layer stiffens and V_bar
# falls; at the start and at large strain the uniform-director approximation (D.5) holds.
evolving = [a for a in base if a != "-director_fixed"]
d = run(evolving + ["-cosserat_shear_eta_ratio", 100, "-cosserat_shear_penalty_bar", 1e3, "-max_steps", 100000, "-max_time", 40,
                "-dt_max", 1] + ["-stokes_ksp_rtol", "1e-8"], ranks=2)["diagnostics"]
sp, vb, un = d["sin_phi0"], d["V_bar_series"], d["V_bar_uniform_director"]
check(all(b < a for a, b in zip(sp, sp[1:])) and sp[-1] < -0.5, f"director rotates: sin(phi0) 0 -> {sp[-1]:.3f}")
check(all(b <= a + 1e-12 for a, b in zip(vb, vb[1:])), f"V_bar falls as the layers rotate: {vb[0]:.4f} -> {vb[-1]:.4f}")
check(abs(vb[0] - un[0]) / un[0] < 0.01 and abs(vb[-1] - un[-1]) / un[-1] < 0.05,
      f"uniform-director approximation at the start ({vb[0]:.5f} vs {un[0]:.5f}) and the end ({vb[-1]:.5f} vs {un[-1]:.5f})")
# Visco-elastic bending: the correspondence principle of a one-relaxation-time Maxwell body.
maxwell = ["-scene", "cosserat_shear", "-mx", 8, "-my", 12, "-director_fixed", "-cosserat_shear_penalty_bar", 1e8, "-cosserat_shear_tau", 1e-6,
           "-dt_elastic", 0.25, "-dt", 0.25, "-max_steps", 4, "-stokes_ksp_rtol", "1e-12"]
viscous = run(maxwell + ["-cosserat_shear_mu", 0])["diagnostics"]["V_bar"]
for ranks in (1, 2):
    series = run(maxwell + ["-cosserat_shear_mu", 2], ranks=ranks)["diagnostics"]["V_bar_series"]
    ratios = [v / viscous for v in series]
    expect = [5, 5, 1, 1, 1]
    err = max(abs(r - e) / e for r, e in zip(ratios, expect))
    check(err < 1e-8, f"[{ranks}] Maxwell bending: V_bar / viscous = {', '.join(f'{r:.9f}' for r in ratios)} (5, 5, 1, 1, 1 to {err:.1e})")

# Rotation only where the material has couple stresses.
import tempfile

import h5py
import numpy as np

for ranks in (1, 2):
    with tempfile.TemporaryDirectory() as out:
        run(["-options_file", os.path.join(SOURCE, "input/paper/uniform/fig6b.opts"), "-mx", 64, "-my", 32, "-max_steps", 0, "-output_dir", out,
             "-output_every", 1], ranks=ranks)
        with h5py.File(os.path.join(out, "fold_00000.h5"), "r") as h5:
            phi = h5["fields/rotation"][...].reshape(33, 65)
            y = h5["mesh/coordinates"][...].reshape(33, 65, 2)[:, 0, 1]
            pos, mat = h5["particles/position"][...].reshape(-1, 2), h5["particles/material"][...].ravel()
    layer = pos[mat == 2][:, 1]
    dy = y[1] - y[0]
    outside = [j for j in range(33) if y[j] < layer.min() - dy - 1e-12 or y[j] > layer.max() + dy + 1e-12]
    inside = [j for j in range(33) if layer.min() <= y[j] <= layer.max()]
    check(np.abs(phi[outside]).max() == 0 and np.abs(phi[inside]).max() > 0,
          f"[{ranks}] Fig. 6b: phi3 = 0 on the {len(outside)} node rows away from the layer, up to {np.abs(phi[inside]).max():.3g} in it")

# The default AMG solver with the one-point penalty in mixed form converges for any penalty.
for ranks in (1, 2):
    its = {}
    for e in (0, 2, 4, 6, 8):
        r = run(["-scene", "cosserat_shear", "-mx", 8, "-my", 12, "-director_fixed", "-cosserat_shear_penalty_bar", 10.0 ** e,
                 "-stokes_ksp_rtol", "1e-8"], ranks=ranks)
        its[e] = r["stokes_iterations"][0]
        check(abs(r["diagnostics"]["V_bar"] - r["diagnostics"]["V_bar_closed_form"]) < 1e-3,
              f"[{ranks}] AMG, P_bar 1e{e}: V_bar {r['diagnostics']['V_bar']:.6f} in {its[e]} iterations")
    check(max(its.values()) <= 100, f"[{ranks}] AMG iterations bounded over P_bar 1 ... 1e8: {its}")
# The nested (velocity | rotation) BoomerAMG preset at the largest penalty.
nested = os.path.join(SOURCE, "input", "solvers", "cosserat_fieldsplit.opts")
r = run(["-scene", "cosserat_shear", "-mx", 8, "-my", 12, "-director_fixed", "-cosserat_shear_penalty_bar", 1e8, "-options_file", nested], ranks=2)
check(abs(r["diagnostics"]["V_bar"] - r["diagnostics"]["V_bar_closed_form"]) < 1e-3 and r["stokes_iterations"][0] <= 100,
      f"nested AMG preset, P_bar 1e8: {r['stokes_iterations'][0]} iterations")
finish()
