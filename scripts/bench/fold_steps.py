#!/usr/bin/python3
"""Wall time per step of a paper fold case (default case 1, q = 2 pi) and its breakdown, for
doc/performance.md.

  scripts/bench/fold_steps.py [--case case1_q2|fig6b|...] [--mx 256 --my 128] [--steps 20] [--repeats 3] [--ranks 1,2]

16 particles per element, output every 10 steps (HDF5 + XDMF of mesh and particles). Reports
the medians over the repeats of Lamina's phase timers per step (assembly, solve, particles =
advection + location + migration + weights + population control, output, diagnostics =
tracers and spectra) and the -log_view stage times, and the Stokes iterations per solve."""
import argparse
import json
import os
import re
import statistics
import subprocess
import tempfile

from common import ROOT, LAMINA, ENV


def stage_times(log):
    """Seconds per stage from -log_view's 'Summary of Stages' table."""
    out, on = {}, False
    for line in log.splitlines():
        if line.startswith("Summary of Stages"):
            on = True
            continue
        if on:
            m = re.match(r"^\s*\d+:\s+(\w[\w ]*?):\s+([0-9.eE+-]+)", line)
            if m:
                out[m.group(1).strip()] = float(m.group(2))
            elif out and not line.strip():
                break
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mx", type=int, default=256)
    ap.add_argument("--my", type=int, default=128)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--case", default="case1_q2", help="input/paper/<case>.opts")
    a = ap.parse_args()
    phases = ["assembly", "solve", "particles", "output", "diagnostics", "total"]
    print(f"{a.case}, {a.mx} x {a.my} elements, 16 particles per element, {a.steps} steps after the first solve, "
          f"output every 10 steps; medians of {a.repeats} runs, seconds per step\n")
    print("| ranks | " + " | ".join(phases) + " | its per solve | -log_view stages (s, whole run) |")
    print("|---|" + "---|" * (len(phases) + 2))
    for ranks in [int(r) for r in a.ranks.split(",")]:
        rows, stages, its = [], [], []
        for _ in range(a.repeats):
            with tempfile.TemporaryDirectory() as tmp:
                summary = os.path.join(tmp, "s.json")
                cmd = ["mpiexec", "-n", str(ranks), LAMINA, "-options_file", os.path.join(ROOT, "input", "paper", a.case + ".opts"),
                       "-mx", str(a.mx), "-my", str(a.my), "-max_steps", str(a.steps), "-output_every", "10",
                       "-output_dir", os.path.join(tmp, "out"), "-summary", summary, "-log_view"]
                proc = subprocess.run(cmd, env=ENV, capture_output=True, text=True, check=True)
                with open(summary) as f:
                    s = json.load(f)
            n = s["steps"] + 1
            rows.append({p: s["wall_seconds"][p] / n for p in phases})
            stages.append(stage_times(proc.stdout))
            its = s["stokes_iterations"]
        med = {p: statistics.median(r[p] for r in rows) for p in phases}
        st = {k: statistics.median(x.get(k, 0) for x in stages) for k in stages[0]}
        print(f"| {ranks} | " + " | ".join(f"{med[p]:.3f}" for p in phases) +
              f" | {statistics.median(its):.0f} | " + ", ".join(f"{k} {v:.2f}" for k, v in st.items()) + " |", flush=True)


if __name__ == "__main__":
    main()
