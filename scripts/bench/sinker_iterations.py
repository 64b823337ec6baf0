#!/usr/bin/python3
"""Solver robustness: outer FGMRES iterations and solve time of the sinker for viscosity ratios
eta1/eta0 = 1, 1e2, 1e4, 1e6 at 64^2, 128^2, 256^2 (default solver, rtol 1e-6), plus the
iterations of an exact inner Schur solve (LU on the velocity block, GMRES on S preconditioned by
the -M/eta matrix) that isolate the quality of the Schur preconditioner from the AMG's.
Usage: scripts/bench/sinker_iterations.py [--ranks N] [-- extra lamina options]"""
import re
import subprocess
import sys

from common import ENV, LAMINA, run_logged

args = sys.argv[1:]
extra = args[args.index("--") + 1:] if "--" in args else []
ranks = int(args[args.index("--ranks") + 1]) if "--ranks" in args else 1
sizes = [64, 128, 256]
ratios = ["1", "1e2", "1e4", "1e6"]
base = ["-scene", "sinker", "-output_every", "0", "-stokes_ksp_rtol", "1e-6", "-stokes_ksp_max_it", "2000"]
print(f"ranks {ranks}; options: {' '.join(base + extra)} -mx N -my N -sinker_eta1 R")
print("| eta1/eta0 | " + " | ".join(f"{n}^2 its (solve s)" for n in sizes) + " | exact-A00 Schur its " +
      " / ".join(f"{n}^2" for n in sizes[:2]) + " |")
print("|---|" + "---|" * (len(sizes) + 1))
for r in ratios:
    cells = []
    for n in sizes:
        out, wall, ev, top = run_logged([LAMINA] + base + ["-mx", str(n), "-my", str(n), "-sinker_eta1", r] + extra, ranks)
        its = int(re.search(r"its\s+(\d+)", out).group(1))
        cells.append(f"{its} ({top.get('KSPSolve', 0) + top.get('PCSetUp', 0) + top.get('KSPSetUp', 0):.2f})")
    schur = []
    for n in sizes[:2]:
        cmd = ["mpiexec", "-n", "1", LAMINA] + base + ["-mx", str(n), "-my", str(n), "-sinker_eta1", r,
               "-stokes_fieldsplit_u_pc_type", "lu", "-stokes_pc_fieldsplit_schur_fact_type", "full",
               "-stokes_fieldsplit_p_ksp_type", "gmres", "-stokes_fieldsplit_p_ksp_gmres_restart", "1000",
               "-stokes_fieldsplit_p_ksp_rtol", "1e-6", "-stokes_fieldsplit_p_ksp_converged_reason"]
        out = subprocess.run(cmd, env=ENV, capture_output=True, text=True).stdout
        m = re.search(r"fieldsplit_p_ solve converged due to \S+ iterations (\d+)", out)
        schur.append(m.group(1) if m else "?")
    print(f"| {r} | " + " | ".join(cells) + " | " + " / ".join(schur) + " |")
