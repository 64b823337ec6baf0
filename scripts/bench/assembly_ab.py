#!/usr/bin/python3
"""The Assembly stage of two Lamina binaries in A B pairs, for refactors of the constitutive seam
(doc/design.md, "Material points"): the fold (case 1, q = 2 pi) at 512 x 256 on 2 ranks, one
solve, -log_view's stage table; medians of A, of B and of the pair ratios B / A.

  scripts/bench/assembly_ab.py OLD_LAMINA NEW_LAMINA [--pairs 7] [--mx 512 --my 256] [--ranks 2] [-- more options]

Run it on a quiet machine: the pairs interleave A and B so that drifts hit both alike."""
import argparse
import os
import re
import statistics
import subprocess
import sys

from common import ROOT, ENV


def assembly_seconds(lamina, args, ranks):
    cmd = ["mpiexec", "-n", str(ranks), lamina, "-options_file", os.path.join(ROOT, "input", "paper", "case1_q2.opts"),
           "-output_every", "0", "-max_steps", "0", "-log_view"] + args
    out = subprocess.run(cmd, env=ENV, capture_output=True, text=True, check=True).stdout
    on = False
    for line in out.splitlines():
        if line.startswith("Summary of Stages"):
            on = True
        m = re.match(r"^\s*\d+:\s+Assembly:\s+([0-9.eE+-]+)", line) if on else None
        if m:
            return float(m.group(1))
    raise RuntimeError("no Assembly stage in -log_view:\n" + out[-2000:])


def main():
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--pairs", type=int, default=7)
    ap.add_argument("--mx", type=int, default=512)
    ap.add_argument("--my", type=int, default=256)
    ap.add_argument("--ranks", type=int, default=2)
    a = ap.parse_args(argv[:cut])
    args = ["-mx", str(a.mx), "-my", str(a.my)] + argv[cut + 1:]
    old, new = [], []
    for i in range(a.pairs):
        old.append(assembly_seconds(a.old, args, a.ranks))
        new.append(assembly_seconds(a.new, args, a.ranks))
        print(f"pair {i + 1}: A {old[-1]:.4f} s, B {new[-1]:.4f} s, B / A {new[-1] / old[-1]:.3f}", flush=True)
    ratios = [n / o for o, n in zip(old, new)]
    print(f"median A {statistics.median(old):.4f} s, median B {statistics.median(new):.4f} s, median pair ratio {statistics.median(ratios):.3f}")


if __name__ == "__main__":
    main()
