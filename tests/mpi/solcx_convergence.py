"""solcx (eta1/eta0 = 1e6): errors against the exact reference converge at the Q1-P0 rates,
on 2 ranks, and agree with 1 rank."""
from lamina_test import run, slope, check, finish

TIGHT = ["-stokes_ksp_rtol", "1e-10"]
sizes = [32, 64, 128]
results = {n: run(["-scene", "solcx", "-mx", n, "-my", n] + TIGHT, ranks=2) for n in sizes}
for n in sizes:
    d = results[n]["diagnostics"]
    print(f"{n:4d}  u_L2 {d['u_L2']:.6e}  p_L2 {d['p_L2']:.6e}  its {results[n]['stokes_iterations']}")
hs = [1.0 / n for n in sizes]
su = slope(hs, [results[n]["diagnostics"]["u_L2"] for n in sizes])
sp = slope(hs, [results[n]["diagnostics"]["p_L2"] for n in sizes])
check(su >= 1.9, f"velocity L2 slope {su:.3f} >= 1.9")
check(sp >= 0.9, f"pressure L2 slope {sp:.3f} >= 0.9")
one = run(["-scene", "solcx", "-mx", 64, "-my", 64] + TIGHT, ranks=1)["diagnostics"]
for key in ("u_L2", "p_L2"):
    rel = abs(one[key] - results[64]["diagnostics"][key]) / one[key]
    check(rel < 1e-6, f"64^2 {key}: 1 vs 2 ranks differ by {rel:.2e} relative (< 1e-6)")
# Iterations at the benchmark tolerance (rtol 1e-6) stay flat with resolution.
its = {n: run(["-scene", "solcx", "-mx", n, "-my", n, "-stokes_ksp_rtol", "1e-6"], ranks=2)["stokes_iterations"][0]
       for n in sizes}
print("iterations at rtol 1e-6:", its)
check(max(its.values()) <= 25 and max(its.values()) - min(its.values()) <= 5, f"flat outer iterations {its}")
finish()
