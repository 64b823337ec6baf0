#!/usr/bin/python3
"""Deborah-number sweep De = eta V / (mu h) = 0.05 ... 50 on a sheared layered slab (ve_shear,
eta = 100, eta_s = 10, director at 30 degrees evolving, director stress rate, dt_e = 0.02,
t = 0 ... 2, 16 x 16 elements, 2 ranks): final stresses (finite?), corrector iterations per step
(max / mean), Stokes iterations, wall time."""
import json
import math
import os
import subprocess
import tempfile
import time

from common import ENV, LAMINA

print("| De | mu | sigma_xy(2) | sigma_xx(2) | corrector its max / mean | Stokes its per step (mean) | wall [s] |")
print("|---|---|---|---|---|---|---|")
for De in (0.05, 0.1, 0.5, 1, 5, 10, 50):
    mu = 100.0 * 0.05 / De
    with tempfile.TemporaryDirectory() as tmp:
        s = os.path.join(tmp, "s.json")
        t0 = time.perf_counter()
        subprocess.run(["mpiexec", "-n", "2", LAMINA, "-scene", "ve_shear", "-mx", "16", "-my", "16", "-ve_shear_mu", str(mu),
                        "-ve_shear_eta_s", "10", "-ve_shear_theta", "30", "-max_time", "2", "-dt_elastic", "0.02",
                        "-output_every", "0", "-summary", s], env=ENV, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        d = json.load(open(s))
    g, pic, its = d["diagnostics"], d["picard_iterations"], d["stokes_iterations"]
    print(f"| {De} | {mu:.3g} | {g['sigma_xy'][-1]:.5g} | {g['sigma_xx'][-1]:.5g} | {max(pic)} / {sum(pic) / len(pic):.2f} | "
          f"{sum(its) / len(its):.1f} | {wall:.2f} |")
