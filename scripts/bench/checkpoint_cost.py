#!/usr/bin/python3
"""Checkpoint cost (issue 12): write time, restart (read) time and size of a fold checkpoint,
beside the time of one step of the same run, on 1 and 2 ranks; medians of --repeat runs.
Usage: scripts/bench/checkpoint_cost.py [--mx 256] [--my 128] [--ppc 4] [--repeat 3]
(ppc: particles per element per direction, 4 = 16 per element)."""
import os
import re
import statistics
import subprocess
import sys
import tempfile

from common import ENV, LAMINA

args = sys.argv[1:]


def opt(name, default):
    return type(default)(args[args.index(name) + 1]) if name in args else default


mx, my, ppc, repeat = opt("--mx", 256), opt("--my", 128), opt("--ppc", 4), opt("--repeat", 3)
base = ["-scene", "fold", "-mx", str(mx), "-my", str(my), "-particles_per_cell_dim", str(ppc), "-output_every", "0"]


def lamina(extra, ranks):
    proc = subprocess.run(["mpiexec", "-n", str(ranks), LAMINA] + base + extra, env=ENV, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(proc.stdout[-2000:] + proc.stderr[-2000:])
    return proc.stdout


print(f"fold {mx} x {my}, {ppc * ppc} particles per element, medians of {repeat} runs")
print("| ranks | particles | checkpoint size (MB) | write (s) | restart read + relocate (s) | one step (s) |")
print("|---|---|---|---|---|---|")
for ranks in (1, 2):
    writes, reads, steps, size, n = [], [], [], 0, 0
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            out = lamina(["-max_steps", "2", "-checkpoint_every", "2", "-output_dir", tmp], ranks)
            writes += [float(t) for t in re.findall(r"checkpoint: step \d+ written to .* \(([\d.]+) s\)", out)]
            walls = [float(w) for w in re.findall(r"wall ([\d.]+) s", out)]
            steps.append(walls[1] - walls[0])  # step 1: solve + advection + output-free bookkeeping
            n = int(re.findall(r"particles (\d+)", out)[-1])
            size = os.path.getsize(os.path.join(tmp, "checkpoint", "checkpoint.h5")) / 1e6
            out = lamina(["-restart", os.path.join(tmp, "checkpoint"), "-max_steps", "2", "-checkpoint_every", "0", "-output_dir", tmp], ranks)
            reads.append(float(re.search(r"restart: step .* \(([\d.]+) s\)", out).group(1)))
    print(f"| {ranks} | {n} | {size:.1f} | {statistics.median(writes):.3f} | {statistics.median(reads):.3f} | {statistics.median(steps):.3f} |")
