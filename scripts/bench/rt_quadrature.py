#!/usr/bin/python3
"""Speed/accuracy of the quadrature choices on Rayleigh-Taylor (64^2, 16 particles per element,
2 ranks, end time 240, rtol 1e-6): Gauss + element average, Gauss + nearest particle, particles
as quadrature points with the default iterative solver and with MUMPS."""
import json
import os
import subprocess
import tempfile
import time

from common import ENV, LAMINA, ROOT

cases = [("gauss, average", ["-quadrature", "gauss", "-gauss_property", "average"]),
         ("gauss, nearest", ["-quadrature", "gauss", "-gauss_property", "nearest"]),
         ("particles, iterative", ["-quadrature", "particles", "-stokes_ksp_max_it", "5000"]),
         ("particles, MUMPS LU", ["-quadrature", "particles", "-options_file",
                                  os.path.join(ROOT, "input", "solvers", "mumps.opts")])]
print("| quadrature | vrms_max | t_vrms_max | its median / max | wall [s] |")
print("|---|---|---|---|---|")
for name, opts in cases:
    with tempfile.TemporaryDirectory() as tmp:
        s = os.path.join(tmp, "s.json")
        t0 = time.perf_counter()
        subprocess.run(["mpiexec", "-n", "2", LAMINA, "-scene", "rayleigh_taylor", "-mx", "64", "-my", "64",
                        "-output_every", "0", "-stokes_ksp_rtol", "1e-6", "-rayleigh_taylor_end_time", "240", "-summary", s] + opts,
                       env=ENV, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        d = json.load(open(s))
    g, its = d["diagnostics"], sorted(d["stokes_iterations"])
    print(f"| {name} | {g['vrms_max']:.5e} ({100 * (g['vrms_max'] / 3.0916e-3 - 1):+.2f}%) | "
          f"{g['t_vrms_max']:.2f} ({100 * (g['t_vrms_max'] / 208.99 - 1):+.2f}%) | {its[len(its) // 2]} / {its[-1]} | {wall:.2f} |")
