#!/usr/bin/python3
"""The regularised visco-elastic folds with the Maxwell spin constraint (issue 22; doc/theory.md
§9, §12): case3_cs and case4_cs with their input files unchanged.
- dt = dt_e series (dt0 = 4e-4 / k, k = 1, 2, 4, 8) at 64 x 32 and 128 x 64: mid-line A/A0 at 4, 10
  and 20% shortening and the ratios of successive differences (0.5 for first order);
- the mesh: 128 x 64 against 256 x 128 at 10% (dt0);
- the penalty: P_bar = 1e3, 1e4, 1e8 and the exact constraint at 10% (64 x 32, dt0);
- the bending-aware load monitor's largest ratio over each run.
Prints a Markdown report (doc/verification.md takes its numbers) and writes the JSON beside it.
Run: scripts/spin_constraint_study.py [--quick] [-o output/spin_constraint]   (about an hour on
2 cores; --quick: 64 x 32 only, no mesh pair, about 12 minutes)"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAMINA = os.environ.get("LAMINA", os.path.join(ROOT, "build", "lamina"))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
DT0 = 4e-4


def run(case, mx, my, shortening, k=1, extra=(), ranks=2):
    dt = DT0 / k
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        args = ["mpiexec", "-n", str(ranks), LAMINA, "-options_file", os.path.join(ROOT, "input", "paper", case + ".opts"), "-mx", mx, "-my", my,
                "-max_shortening", shortening, "-dt_max", dt, "-dt_elastic", dt, "-output_every", 0, "-summary", summary] + list(extra)
        proc = subprocess.run([str(a) for a in args], env=ENV, capture_output=True, text=True)
        if proc.returncode != 0:
            sys.exit(proc.stdout + proc.stderr)
        s = json.load(open(summary))
    d = s["diagnostics"]
    A = np.array(d["amplitude"]["mid"])
    return {"shortening": d["shortening"], "amplification": list(A / A[0]), "load_ratio": s.get("elastic_load_ratio", []),
            "warning_step": s.get("internal_buckling", {}).get("step", -1), "seconds": s.get("wall_time", 0)}


def at(r, e):
    return float(np.interp(e, r["shortening"], r["amplification"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("-o", "--output", default=os.path.join(ROOT, "output", "spin_constraint"))
    a = ap.parse_args()
    os.makedirs(a.output, exist_ok=True)
    meshes = [(64, 32)] if a.quick else [(64, 32), (128, 64)]
    final = 0.2
    stops = [e for e in (0.04, 0.1, 0.2) if e <= final]
    result = {"dt": {}, "mesh": {}, "penalty": {}}
    lines = ["# Spin constraint study (scripts/spin_constraint_study.py)", ""]
    lines += ["## dt = dt_e series (dt0 = 4e-4 / k): mid-line A/A0, ratio of successive differences", "",
              "| case | mesh | at | A/A0, k = 1, 2, 4, 8 | ratios | largest load / P_c |", "|---|---|---|---|---|---|"]
    for case in ("case3_cs", "case4_cs"):
        for mx, my in meshes:
            runs = [run(case, mx, my, final, k) for k in (1, 2, 4, 8)]
            result["dt"][f"{case}_{mx}x{my}"] = runs
            for e in stops:
                v = [at(r, e) for r in runs]
                d = np.diff(v)
                ratios = d[1:] / d[:-1]
                load = max(max(r["load_ratio"][: int(round(e / 0.002 * k)) + 1] or [0]) for r, k in zip(runs, (1, 2, 4, 8)))
                lines.append(f"| {case} | {mx} x {my} | {e:.0%} | {', '.join(f'{x:.5f}' for x in v)} | {', '.join(f'{x:.2f}' for x in ratios)} | {load:.3f} |")
            print("\n".join(lines[-len(stops):]), flush=True)
    if not a.quick:
        lines += ["", "## Mesh at 10% (dt0)", "", "| case | 128 x 64 | 256 x 128 | difference |", "|---|---|---|---|"]
        for case in ("case3_cs", "case4_cs"):
            coarse, fine = at(run(case, 128, 64, 0.1), 0.1), at(run(case, 256, 128, 0.1), 0.1)
            result["mesh"][case] = [coarse, fine]
            lines.append(f"| {case} | {coarse:.5f} | {fine:.5f} | {abs(fine / coarse - 1):.2%} |")
            print(lines[-1], flush=True)
    lines += ["", "## Penalty at 10% (64 x 32, dt0)", "", "| case | P_bar = 1e3 | 1e4 | 1e8 | exact | spread |", "|---|---|---|---|---|---|"]
    for case in ("case3_cs", "case4_cs"):
        v = [at(run(case, 64, 32, 0.1, extra=["-fold_penalty", p]), 0.1) for p in (1e3, 1e4, 1e8)]
        v.append(at(run(case, 64, 32, 0.1, extra=["-mat_2_spin_constraint", "exact"]), 0.1))
        result["penalty"][case] = v
        lines.append(f"| {case} | {' | '.join(f'{x:.5f}' for x in v)} | {(max(v) - min(v)) / min(v):.2%} |")
        print(lines[-1], flush=True)
    open(os.path.join(a.output, "report.md"), "w").write("\n".join(lines) + "\n")
    json.dump(result, open(os.path.join(a.output, "study.json"), "w"))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
