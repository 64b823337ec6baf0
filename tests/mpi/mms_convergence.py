"""mms: velocity L2 rate >= 1.9 and pressure rate >= 0.9 over 16^2..128^2 (fitted slopes), and
1-rank / 2-rank errors agreeing to 1e-8 relative."""
from lamina_test import run, slope, check, finish

TIGHT = ["-stokes_ksp_rtol", "1e-12", "-stokes_ksp_max_it", "2000"]
sizes = [16, 32, 64, 128]
results = {n: run(["-scene", "mms", "-mx", n, "-my", n] + TIGHT)["diagnostics"] for n in sizes}
for n in sizes:
    print(f"{n:4d}  u_L2 {results[n]['u_L2']:.6e}  p_L2 {results[n]['p_L2']:.6e}")
hs = [1.0 / n for n in sizes]
su = slope(hs, [results[n]["u_L2"] for n in sizes])
sp = slope(hs, [results[n]["p_L2"] for n in sizes])
check(su >= 1.9, f"velocity L2 slope {su:.3f} >= 1.9")
check(sp >= 0.9, f"pressure L2 slope {sp:.3f} >= 0.9")
for n in (32, 64):
    two = run(["-scene", "mms", "-mx", n, "-my", n] + TIGHT, ranks=2)["diagnostics"]
    for key in ("u_L2", "p_L2"):
        rel = abs(two[key] - results[n][key]) / results[n][key]
        check(rel < 1e-8, f"{n}^2 {key}: 1 vs 2 ranks differ by {rel:.2e} relative (< 1e-8)")
# Graded tensor-product mesh (element sizes vary 3x in x, 1/0.3x in y): rates hold.
gsizes = [16, 32, 64]
gerr = [run(["-scene", "mms", "-mx", n, "-my", n, "-grid_ratio_x", 3, "-grid_ratio_y", 0.3] + TIGHT)["diagnostics"]
        for n in gsizes]
gu = slope([1.0 / n for n in gsizes], [e["u_L2"] for e in gerr])
gp = slope([1.0 / n for n in gsizes], [e["p_L2"] for e in gerr])
check(gu >= 1.9 and gp >= 0.9, f"graded mesh: velocity slope {gu:.3f} >= 1.9, pressure {gp:.3f} >= 0.9")

# The pressure null space (constant + Q1-P0 checkerboard of the enclosed box) is a true kernel.
import subprocess
from lamina_test import command, ENV
for ranks in (1, 2):
    proc = subprocess.run(command(["-scene", "mms", "-mx", 12, "-my", 10, "-output_every", 0, "-stokes_test_nullspace"], ranks),
                          env=ENV, capture_output=True, text=True)
    check(proc.returncode == 0 and "pressure null space verified" in proc.stdout, f"[{ranks}] null space in the kernel")
finish()
