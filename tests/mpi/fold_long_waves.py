"""The long waves of Fig. 6b (doc/paper-comparison.md, "The long waves of Fig. 6b"):
- -fold_long_wave_seed s seeds every cosine mode below the seeded one at s times its amplitude:
  the mid-line's spectrum at the start is s A0 for modes 1 ... m - 1, A0 for mode m and zero
  above, and every particle's director is the normal of that line (against the formula, here);
- the first-order time step seeds the long waves itself: unseeded, the mode-2 coefficient at 5%
  shortening (64 x 32, Q1-P0) is more than five times smaller with -time_order 2 than with 1
  (the frozen step-start velocity moves the material and the walls by different amounts);
- the seeded run gives the same fold on 1 and 2 ranks;
- a seed outside [0, 1], not a finite number, or in 3-D is refused with one line naming the option."""
import csv
import glob
import os
import subprocess
import tempfile

import h5py
import numpy as np

from lamina_test import ENV, SOURCE, check, command, finish, lamina_lines, run

FIG6B = ["-options_file", os.path.join(SOURCE, "input", "paper", "fig6b.opts"), "-mx", 64, "-my", 32, "-gauss_property", "average",
         "-stokes_ksp_rtol", 1e-10]
SEED, A0, MODE, L, Q = 0.01, 0.05 * 0.12, 20, 2.0, 10 * np.pi


def series(path):
    with open(path) as f:
        return list(csv.DictReader(f))


with tempfile.TemporaryDirectory() as tmp:
    out, fold = os.path.join(tmp, "out"), os.path.join(tmp, "fold.csv")
    run(FIG6B + ["-fold_long_wave_seed", SEED, "-max_steps", 0, "-output_dir", out, "-output_every", 1, "-fold_csv", fold], ranks=2)
    start = series(fold)[0]
    a = np.array([float(start[f"a{k}"]) for k in range(1, 41)])
    want = np.array([SEED * A0] * (MODE - 1) + [A0] + [0.0] * (40 - MODE))
    err = np.abs(a - want).max() / A0
    check(err < 1e-6, f"the seeded spectrum: modes 1-19 at {SEED} A0, mode 20 at A0, none above (largest error {err:.1e} A0)")
    with h5py.File(sorted(glob.glob(os.path.join(out, "*_00000.h5")))[0]) as h:
        x, n = h["particles/position"][:, 0], h["particles/director"][:]
    k = np.arange(1, MODE)
    slope = A0 * (-Q * np.sin(Q * x) - SEED * (np.sin(np.outer(x, k) * np.pi / L) * (k * np.pi / L)).sum(axis=1))
    exact = np.stack([-slope, np.ones_like(slope)], axis=1) / np.hypot(slope, 1)[:, None]
    derr = np.abs(n - exact).max()
    check(derr < 1e-12, f"every particle's director is the seeded line's normal ({len(x)} particles, largest error {derr:.1e})")

    def mode2(order):
        path = os.path.join(tmp, f"t{order}.csv")
        run(FIG6B + ["-time_order", order, "-max_shortening", 0.05, "-fold_csv", path], ranks=2)
        return abs(float(series(path)[-1]["a2"])) / A0

    t1, t2 = mode2(1), mode2(2)
    check(t2 < t1 / 5, f"unseeded mode 2 at 5% shortening: {t1:.2e} A0 with -time_order 1, {t2:.2e} A0 with -time_order 2")

    seeded = FIG6B + ["-fold_long_wave_seed", SEED, "-time_order", 2, "-max_steps", 8]
    one, two = run(seeded, ranks=1), run(seeded, ranks=2)
    m1, m2 = one["diagnostics"]["amplitude"]["mid"][-1], two["diagnostics"]["amplitude"]["mid"][-1]
    check(abs(m1 / m2 - 1) < 1e-7, f"8 seeded steps on 1 and 2 ranks: mid-line amplitude {m1:.10f}, {m2:.10f}")
    check(one["particles_lost"] == 0 and two["particles_lost"] == 0, "no particle lost")

for value, extra, why in (("-0.1", [], "must lie in [0, 1]"), ("1.5", [], "must lie in [0, 1]"), ("nan", [], "finite"),
                          ("0.01", ["-mz", 4, "-fold_layer_mesh", "flat"], "2-D only")):
    p = subprocess.run(command(["-scene", "fold", "-mx", 8, "-my", 4, "-fold_long_wave_seed", value] + extra + ["-output_every", 0]), env=ENV,
                       capture_output=True, text=True)
    lines = lamina_lines(p.stderr)
    check(p.returncode != 0 and len(lines) == 1 and "-fold_long_wave_seed" in lines[0] and why in lines[0],
          f"-fold_long_wave_seed {value}{' in 3-D' if extra else ''} refused: {lines}")

finish()
