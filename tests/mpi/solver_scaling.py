"""The default iterative solver on the couple-stress fold (paper Fig. 6b, issue 11): the rotation
in the Schur block with the pressure and the multiplier (RotationSchurPC).
- it converges to the MUMPS solution (velocity to 1e-6 relative at rtol 1e-11);
- first-solve iterations on 1, 2 and 4 ranks (oversubscribed) agree within 1.15x at 64 x 32 and
  128 x 64, and the earlier layout (legacy preset) needs at least 2x more; the growth with the
  mesh (issue 11 asks <= 1.25x from 128 x 64 to 512 x 256) is measured by
  scripts/bench/solver_scaling.py and reported in doc/performance.md, not asserted here;
- on the layered beam without couple stresses (Fig. 6a) the stronger velocity hierarchy
  (input/solvers/strong_amg.opts) needs at most 40 iterations and fewer than the default;
- Rayleigh-Taylor with particle quadrature (paper eq. 13), 48^2, t = 0 ... 60: the default Schur
  preconditioner for particles (LSC) needs a median within 1.5x of Gauss quadrature with the same
  solver options and never stalls (max <= 1.5x its median), where the mass-matrix Schur
  preconditioner stalls (max > 4x the LSC median)."""
import statistics
import os
import subprocess
import tempfile

import h5py
import numpy as np

from lamina_test import run, command, ENV, SOURCE, check, finish

fig6b = ["-options_file", os.path.join(SOURCE, "input", "paper", "uniform", "fig6b.opts"), "-max_steps", 0]
fig6a = ["-options_file", os.path.join(SOURCE, "input", "paper", "fig6a.opts"), "-max_steps", 0]
legacy = ["-options_file", os.path.join(SOURCE, "input", "solvers", "legacy.opts")]
direct = ["-options_file", os.path.join(SOURCE, "input", "solvers", "cosserat_direct.opts")]


def velocity(args, ranks=1):
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run(command(args + ["-output_every", 1, "-output_dir", tmp], ranks), env=ENV, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        with h5py.File(os.path.join(tmp, "fold_00000.h5")) as f:
            return f["fields/velocity"][...]


small = fig6b + ["-mx", 64, "-my", 32]
ref = velocity(small + direct + ["-stokes_ksp_rtol", "1e-10"])
for ranks in (1, 2):
    v = velocity(small + ["-stokes_ksp_rtol", "1e-11", "-stokes_ksp_max_it", 2000], ranks)
    err = np.abs(v - ref).max() / np.abs(ref).max()
    check(err < 1e-6, f"[{ranks}] default solver reaches the MUMPS velocity ({err:.1e})")

its = {}
for mx, my in ((64, 32), (128, 64)):
    for ranks in (1, 2, 4):
        its[mx, ranks] = run(fig6b + ["-mx", mx, "-my", my], ranks)["stokes_iterations"][0]
    counts = [its[mx, r] for r in (1, 2, 4)]
    check(max(counts) <= 1.15 * min(counts), f"{mx} x {my}: iterations on 1, 2, 4 ranks {counts} within 1.15x")
print(f"iterations 64 x 32 -> 128 x 64: {its[64, 1]} -> {its[128, 1]}")
old = run(fig6b + ["-mx", 128, "-my", 64] + legacy)["stokes_iterations"][0]
check(old >= 2 * its[128, 1], f"legacy layout at 128 x 64: {old} iterations, default {its[128, 1]}")
strong = ["-options_file", os.path.join(SOURCE, "input", "solvers", "strong_amg.opts")]
a = run(fig6a + ["-mx", 128, "-my", 64])["stokes_iterations"][0]
b = run(fig6a + ["-mx", 128, "-my", 64] + strong)["stokes_iterations"][0]
check(b <= 40 and b < a, f"fig6a 128 x 64: {b} iterations with strong_amg.opts (<= 40), default {a}")
rt = ["-scene", "rayleigh_taylor", "-mx", 48, "-my", 48, "-particles_per_cell_dim", 4, "-max_time", 60, "-max_steps", 100000,
      "-stokes_ksp_rtol", 1e-6, "-stokes_ksp_max_it", 2000]
particles = run(rt + ["-quadrature", "particles"])["stokes_iterations"]
gauss = run(rt + ["-quadrature", "gauss", "-stokes_schur_pre", "lsc"])["stokes_iterations"]
mass = run(rt + ["-quadrature", "particles", "-stokes_schur_pre", "mass"])["stokes_iterations"]
mp, mg = statistics.median(particles), statistics.median(gauss)
check(mp <= 1.5 * mg, f"RT particles median {mp} vs Gauss {mg} iterations (same solver, <= 1.5x)")
check(max(particles) <= 1.5 * mp, f"RT particles never stall: max {max(particles)}, median {mp}")
check(max(mass) > 4 * mp, f"mass-matrix Schur with particles stalls: max {max(mass)} (median {statistics.median(mass)})")
finish()
