"""Fletcher thick-plate growth rate (benchmarks.md section 5), scene fletcher, R = 100, default
solver (FGMRES + Schur + BoomerAMG) on 2 ranks:
- for lambda/H = 10, 15, 20, 25 at 16 x 32, 32 x 64, 64 x 128 elements (the default my/8 across
  the layer: refining -mx -my alone refines the layer; a fixed 8 made q settle at +0.12%)
  the relative error of q falls with a slope >= 1.8 in h and is within 0.3% at 64 x 128 (the
  issue asks 3%);
- the error has the sign and size of a discretisation error: below 3% at the coarsest mesh too;
- 1 and 2 ranks agree to solver tolerance (rtol 1e-12: 1e-7 relative);
- the solve starts from the background pure shear (Scene::backgroundFlow), so -stokes_ksp_rtol
  acts on the perturbation, 1e-3 of the flow, that q measures: at the default rtol 1e-8, q is
  within 1e-6 of q at rtol 1e-12 (measured 7e-9 at 32 x 64; solving from zero it was off by
  ~3e-5 on 2 ranks, and by 29% at rtol 1e-5). The convergence study keeps rtol 1e-11."""
from lamina_test import run, check, finish, slope, SOURCE

sizes = [32, 64, 128]
for lam in [10, 15, 20, 25]:
    errors = []
    for my in sizes:
        # -mx -my alone: the layer's share, -my / 8 elements, refines with them (the default)
        d = run(["-scene", "fletcher", "-fletcher_lambda", lam, "-mx", my // 2, "-my", my, "-stokes_ksp_rtol", 1e-11], ranks=2)["diagnostics"]
        errors.append(abs(d["q_relative_error"]))
        print(f"lambda/H {lam}  {my // 2} x {my}: q {d['q']:.4f}  thick plate {d['q_thick_plate']:.4f}  error {d['q_relative_error']:+.5f}")
    s = slope([1.0 / m for m in sizes], errors)
    check(errors[-1] < 3e-3, f"lambda/H {lam}: within 0.3% at 64 x 128 ({errors[-1]:.2e})")
    check(errors[0] < 3e-2, f"lambda/H {lam}: within 3% at 16 x 32 ({errors[0]:.2e})")
    check(s > 1.8, f"lambda/H {lam}: error slope {s:.2f}")
tight = ["-scene", "fletcher", "-mx", 32, "-my", 64, "-fletcher_layer_elements", 8, "-stokes_ksp_rtol", 1e-12]
one, two = run(tight, ranks=1)["diagnostics"], run(tight, ranks=2)["diagnostics"]
check(abs(one["q"] - two["q"]) < 1e-7 * abs(one["q"]), f"1 vs 2 ranks: q {one['q']:.8f} / {two['q']:.8f}")
default = run(tight[:-2], ranks=2)["diagnostics"]
check(abs(default["q"] - two["q"]) < 1e-6 * abs(two["q"]),
      f"default rtol: q {default['q']:.10f} against {two['q']:.10f} at rtol 1e-12 ({abs(default['q'] / two['q'] - 1):.1e} relative)")
# A layered layer (eta = 10, eta_s = 1 = matrix, layering parallel to the interfaces) has no
# short-wavelength cutoff (doc/paper-comparison.md, mesh dependence): q keeps rising as the
# wavelength shrinks, while the isotropic thick-plate rate for R = 10 falls to ~0.
mumps = ["-options_file", SOURCE + "/input/solvers/mumps.opts"]
qs = []
for lam in [20, 5, 1, 0.5]:
    d = run(["-scene", "fletcher", "-fletcher_R", 10, "-fletcher_eta_s", 1, "-fletcher_lambda", lam, "-fletcher_depth", max(1, 2 / lam),
             "-mx", 64, "-my", 128, "-fletcher_layer_elements", 32] + mumps)["diagnostics"]
    qs.append(d["q"])
    print(f"layered eta/eta_s = 10, lambda/H {lam}: q {d['q']:.3f}  (isotropic R = 10 thick plate {d['q_thick_plate']:.3f})")
check(all(b > a for a, b in zip(qs, qs[1:])) and qs[-1] > 20, f"layered layer: q rises as lambda shrinks ({', '.join(f'{q:.2f}' for q in qs)})")
finish()
