#!/usr/bin/python3
"""Fletcher benchmark (scene fletcher, R = 100, lambda/H = 20): growth-rate error against wall
time, for the peers' comparison in doc/performance.md (LaMEM 2.2: -0.30% in 3.9 s on 1 rank;
pTatin3d: -0.34% in 13.0 s / 7.2 s on 1 / 2 ranks).

  scripts/bench/fletcher.py [--repeats 5] [--ranks 1,2] [--sizes 32,48,64,96,128]

For each resolution (mx = my/2, my/8 elements across the layer) and solver (amg: the default
FGMRES + Schur + BoomerAMG, rtol 1e-8; amg_rtol1e-10; mumps: input/solvers/mumps.opts) prints the unknowns, q, its error, the
iterations and the median over the repeats of the process wall time (mpiexec start to exit,
what a user waits for) and of Lamina's own total."""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

from common import ROOT, LAMINA, ENV


def once(args, ranks):
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        cmd = ["mpiexec", "-n", str(ranks), LAMINA] + [str(a) for a in args] + ["-summary", summary, "-output_every", "0"]
        t0 = time.perf_counter()
        subprocess.run(cmd, env=ENV, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        with open(summary) as f:
            return wall, json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--sizes", default="32,48,64,96,128")
    ap.add_argument("--solvers", default="amg,amg_rtol1e-10,mumps")
    a = ap.parse_args()
    # q is a perturbation 1e-3 of the background flow: the default rtol 1e-8 leaves ~3e-4 of it.
    solvers = {"amg": [], "amg_rtol1e-10": ["-stokes_ksp_rtol", "1e-10"],
               "mumps": ["-options_file", os.path.join(ROOT, "input", "solvers", "mumps.opts")]}
    solvers = {k: solvers[k] for k in a.solvers.split(",")}
    print("| ranks | solver | elements | unknowns | q | error | its | wall (process) [s] | wall (Lamina total) [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for ranks in [int(r) for r in a.ranks.split(",")]:
        for name, opts in solvers.items():
            for my in [int(s) for s in a.sizes.split(",")]:
                args = ["-scene", "fletcher", "-mx", my // 2, "-my", my, "-fletcher_layer_elements", my // 8] + opts
                walls, totals, s = [], [], None
                for _ in range(a.repeats):
                    w, s = once(args, ranks)
                    walls.append(w)
                    totals.append(s["wall_seconds"]["total"])
                d = s["diagnostics"]
                print(f"| {ranks} | {name} | {my // 2} x {my} | {s['dofs']} | {d['q']:.3f} | {100 * d['q_relative_error']:+.3f}% | "
                      f"{s['stokes_iterations'][0]} | {statistics.median(walls):.2f} | {statistics.median(totals):.3f} |", flush=True)


if __name__ == "__main__":
    main()
