#!/usr/bin/env python3
"""3-D fold and sinker solver benchmark (issue 28; results in doc/performance.md, "3-D").

For the 3-D fold (case 1, a 2 x 2 plan with the seed cos(2 pi x) cos(pi y), plane strain) at
16 x 16 x 8, 32 x 32 x 16 and 64 x 64 x 32 it records the first solve's outer iterations, the
Stokes solve seconds and the peak memory per rank, with the default solver and with the velocity
multigrid preset (input/solvers/multigrid.opts). In the same interleaved rounds it times one
BoomerAMG CG solve of a Q1 vector Laplacian on the same grid (lamina_bench_vector_laplacian),
with the BoomerAMG options Lamina gives its velocity block; the Stokes time is the solve stage
(its KSP and AMG set-ups included), the Laplacian's its KSPSetUp + PCSetUp + KSPSolve.
It also records the 3-D sinker's iterations at contrast 1e2, 1e4, 1e6 on 16^3 and 32^3.
Medians over --repeat rounds (A B C A B C ...) on 2 ranks.

    scripts/bench/fold_3d.py [--repeat 3] [--sizes 16,32,64] [--no-sinker]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from common import BUILD, ENV, LAMINA, ROOT, run_logged  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--repeat", type=int, default=3)
ap.add_argument("--sizes", default="16,32,64")
ap.add_argument("--ranks", type=int, default=2)
ap.add_argument("--no-sinker", action="store_true")
a = ap.parse_args()
MG = ["-options_file", os.path.join(ROOT, "input", "solvers", "multigrid.opts")]
# The BoomerAMG options Lamina gives its velocity block (StokesSystem's defaults), so that the
# vector Laplacian's cycle is the same as the Stokes solve's.
AMG = ["-pc_hypre_boomeramg_coarsen_type", "HMIS", "-pc_hypre_boomeramg_interp_type", "ext+i", "-pc_hypre_boomeramg_P_max", "4",
       "-pc_hypre_boomeramg_agg_nl", "1", "-pc_hypre_boomeramg_agg_num_paths", "2", "-pc_hypre_boomeramg_strong_threshold", "0.35"]


def lamina(args):
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        cmd = ["mpiexec", "-n", str(a.ranks), LAMINA] + [str(x) for x in args] + ["-output_every", "0", "-summary", summary]
        p = subprocess.run(cmd, env=ENV, capture_output=True, text=True)
        if p.returncode != 0 or not os.path.exists(summary):
            return None
        return json.load(open(summary))


def fold_args(n):
    return ["-scene", "fold", "-mx", n, "-my", n, "-mz", n // 2, "-fold_width", 2, "-fold_q_y", 1, "-max_steps", 0]


print(f"## 3-D fold, first solve, {a.ranks} ranks, medians of {a.repeat}")
print("| mesh | solver | iterations | Stokes solve [s] | peak memory per rank [MB] | vector Laplacian AMG solve [s] (its) | ratio |")
print("|---|---|---|---|---|---|---|")
for n in [int(s) for s in a.sizes.split(",")]:
    rows = {"default": [], "multigrid": [], "vlap": []}
    for _ in range(a.repeat):
        for name, extra in (("default", []), ("multigrid", MG)):
            s = lamina(fold_args(n) + extra)
            rows[name].append((s["stokes_iterations"][0], s["wall_seconds"]["solve"], s["memory_bytes"]["peak_per_rank"] / 1e6) if s else None)
        out, wall, ev, top = run_logged([os.path.join(BUILD, "lamina_bench_vector_laplacian"), "-mx", str(n), "-my", str(n), "-mz", str(n // 2),
                                         "-lx", "2", "-ly", "2", "-lz", "1.2"] + AMG, a.ranks)
        its = int(re.search(r"iterations (\d+)", out).group(1))
        rows["vlap"].append((its, top.get("KSPSetUp", 0.0) + top.get("PCSetUp", 0.0) + top.get("KSPSolve", 0.0)))
    vl = statistics.median(r[1] for r in rows["vlap"])
    for name in ("default", "multigrid"):
        ok = [r for r in rows[name] if r]
        if not ok:
            print(f"| {n} x {n} x {n // 2} | {name} | fail | | | | |")
            continue
        its, t, mem = (statistics.median(r[k] for r in ok) for k in range(3))
        print(f"| {n} x {n} x {n // 2} | {name} | {its:.0f} | {t:.2f} | {mem:.0f} | {vl:.3f} ({rows['vlap'][0][0]}) | {t / vl:.1f} |")

if not a.no_sinker:
    print(f"\n## 3-D sinker, iterations ({a.ranks} ranks)")
    print("| mesh | contrast | default | multigrid |")
    print("|---|---|---|---|")
    for n in (16, 32):
        for c in (1e2, 1e4, 1e6):
            got = []
            for extra in ([], MG):
                s = lamina(["-scene", "sinker", "-mx", n, "-my", n, "-mz", n, "-sinker_eta1", c] + extra)
                got.append(str(s["stokes_iterations"][0]) if s and s["status"] == "complete" else "fail")
            print(f"| {n}^3 | {c:.0e} | {got[0]} | {got[1]} |")
