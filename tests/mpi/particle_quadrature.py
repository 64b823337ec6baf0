"""Particles as quadrature points: the moment-correcting weights sum to each element's area and
integrate linear functions exactly (jittered layout), and mms assembled on 4 x 4 jittered
particles per element keeps a velocity L2 rate >= 1.8 over 16^2 ... 128^2, on 1 and 2 ranks."""
from lamina_test import run, slope, check, finish

opts = ["-scene", "mms", "-quadrature", "particles", "-particles_per_cell_dim", 4, "-particles_jitter", 0.5,
        "-stokes_ksp_rtol", "1e-10"]
sizes = [16, 32, 64, 128]
errors = {}
for n in sizes:
    r = run(opts + ["-mx", n, "-my", n])
    w = r["particle_weights"]
    errors[n] = r["diagnostics"]["u_L2"]
    print(f"{n:4d} u_L2 {errors[n]:.4e} p_L2 {r['diagnostics']['p_L2']:.4e} weights {w}")
    check(w["area_error"] < 1e-13, f"{n}^2: weights sum to the element area ({w['area_error']:.1e})")
    check(w["moment_error"] < 1e-13 and w["fallback_elements"] == 0, f"{n}^2: first moments exact ({w['moment_error']:.1e})")
s = slope([1.0 / n for n in sizes], [errors[n] for n in sizes])
check(s >= 1.8, f"velocity L2 slope with particle quadrature {s:.3f} >= 1.8")
tight = opts + ["-mx", 32, "-my", 32, "-stokes_ksp_rtol", "1e-13"]
one, two = (run(tight, ranks=k)["diagnostics"]["u_L2"] for k in (1, 2))
check(abs(two - one) / one < 1e-8, f"1 vs 2 ranks agree ({abs(two - one) / one:.1e})")
finish()
