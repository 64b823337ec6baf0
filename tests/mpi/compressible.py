"""A compressible layer (bulk viscosity kappa) under uniaxial shortening: div v = -p / kappa in
every element of the layer and div v = 0 in the incompressible one, to solver tolerance, on 1
and 2 ranks; the layer absorbs all the area the moving wall removes (mean div v = -V / 0.5)."""
from lamina_test import run, check, finish

for ranks in (1, 2):
    for kappa in (1, 100):
        d = run(["-scene", "compressible_layer", "-mx", 32, "-my", 32, "-mat_0_bulk_viscosity", kappa,
                 "-stokes_ksp_rtol", "1e-12"], ranks=ranks)["diagnostics"]
        print(f"[{ranks}] kappa {kappa}: {d}")
        check(d["compressible_residual"] < 1e-8, f"[{ranks}] kappa {kappa}: div v + p/kappa = 0 per element ({d['compressible_residual']:.1e})")
        check(d["incompressible_divergence"] < 1e-8, f"[{ranks}] kappa {kappa}: div v = 0 above ({d['incompressible_divergence']:.1e})")
        check(abs(d["layer_mean_divergence"] + 2) < 1e-6, f"[{ranks}] kappa {kappa}: layer mean div v = -2 ({d['layer_mean_divergence']:.8f})")
# An isotropic viscosity contrast of 1e6 between the two layers still converges. The residual
# norm is dominated by the stiff layer's rows (|b| ~ 1e7): rtol 1e-13 brings the soft layer's
# constraint residual to ~3e-8.
r = run(["-scene", "compressible_layer", "-mx", 64, "-my", 64, "-mat_1_eta", "1e6", "-stokes_ksp_rtol", "1e-13",
         "-stokes_ksp_max_it", 3000], ranks=2)
d = r["diagnostics"]
check(d["compressible_residual"] < 1e-7 and d["incompressible_divergence"] < 1e-6,
      f"contrast 1e6: converged in {r['stokes_iterations']} iterations, residuals {d['compressible_residual']:.1e}, "
      f"{d['incompressible_divergence']:.1e}")
finish()
