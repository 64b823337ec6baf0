#!/usr/bin/python3
"""Runs the paper's folding cases (input/paper/*.opts) to 40% shortening.

  scripts/paper_runs.py [--ranks 2] [--out output/paper] [--mx 256 --my 128] [--tag T] [case ...] [-- lamina options]

Each case writes OUT/<case>_<mx>x<my>/ (HDF5 + XDMF + fold_series.csv) and
OUT/<case>_<mx>x<my>.json (the run summary); a case whose summary exists is skipped
(--force reruns). scripts/check_paper.py reads the summaries."""
import argparse
import glob
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cases", nargs="*", help="case names (default: every input/paper/*.opts)")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "output", "paper"))
    ap.add_argument("--mx", type=int, default=256)
    ap.add_argument("--my", type=int, default=128)
    ap.add_argument("--output-every", type=int, default=25)
    ap.add_argument("--force", action="store_true")
    ap.add_argument("--tag", default="", help="suffix of the run names (variants of a case)")
    ap.add_argument("--lamina", default=os.path.join(ROOT, "build", "lamina"))
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)  # after "--": more lamina options
    a = ap.parse_args(argv[:cut])
    extra = argv[cut + 1:]
    cases = a.cases or sorted(os.path.basename(f)[:-5] for f in glob.glob(os.path.join(ROOT, "input", "paper", "*.opts")))
    os.makedirs(a.out, exist_ok=True)
    for case in cases:
        tag = f"{case}_{a.mx}x{a.my}" + (f"_{a.tag}" if a.tag else "")
        summary = os.path.join(a.out, tag + ".json")
        if os.path.exists(summary) and not a.force:
            print(f"{tag}: done already ({summary})")
            continue
        cmd = ["mpiexec", "-n", str(a.ranks), a.lamina, "-options_file", os.path.join(ROOT, "input", "paper", case + ".opts"),
               "-mx", str(a.mx), "-my", str(a.my), "-output_dir", os.path.join(a.out, tag),
               "-output_every", str(a.output_every), "-summary", summary] + extra
        start = time.time()
        with open(os.path.join(a.out, tag + ".log"), "w") as log:
            rc = subprocess.run(cmd, env=ENV, stdout=log, stderr=subprocess.STDOUT).returncode
        print(f"{tag}: {'ok' if rc == 0 else 'FAILED (rc %d)' % rc} in {time.time() - start:.0f} s", flush=True)
        if rc != 0:
            sys.exit(rc)


if __name__ == "__main__":
    main()
