#!/usr/bin/python3
"""Bit-identity of two Lamina binaries: every scene (small meshes, a few steps, 2 ranks) run by
both, and every dataset of the last output file compared to the bit (the cases with a MUMPS
solve on 1 rank: MUMPS on 2 ranks differs from run to run in the last bits). For refactors that must
not change a 2-D result (doc/design.md).

  scripts/bit_identity.py OLD_LAMINA NEW_LAMINA [--work /tmp/bit_identity] [--only CASE ...] [--rtol R]

Prints one line per case, with each differing dataset's largest difference relative to the
dataset's largest magnitude; exit status 1 when any dataset differs (by more than --rtol, default
0: to the bit) or a run fails."""
import argparse
import glob
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("old")
ap.add_argument("new")
ap.add_argument("--work", default="/tmp/bit_identity")
ap.add_argument("--only", nargs="*", help="run only these cases")
ap.add_argument("--rtol", type=float, default=0.0, help="accept differences up to this relative size (round-off changes)")
opts = ap.parse_args()
OLD, NEW = opts.old, opts.new
os.makedirs(opts.work, exist_ok=True)
P = os.path.join(ROOT, "input", "paper") + "/"
cases = {
 "fold": ["-scene", "fold", "-mx", 64, "-my", 32, "-max_steps", 3],
 "fig6b": ["-options_file", P + "uniform/fig6b.opts", "-mx", 64, "-my", 32, "-max_steps", 2],
 "fig6b_penalty": ["-options_file", P + "uniform/fig6b.opts", "-mx", 64, "-my", 32, "-max_steps", 2, "-cosserat_penalty_form", "penalty"],
 "fig6b_direct": ["-options_file", P + "uniform/fig6b.opts", "-mx", 32, "-my", 16, "-max_steps", 2, "-options_file", os.path.join(ROOT, "input", "solvers", "cosserat_direct.opts")],
 "case3_cs": ["-options_file", P + "case3_cs.opts", "-mx", 64, "-my", 32, "-max_steps", 2],
 "case3": ["-options_file", P + "case3_q2.opts", "-mx", 64, "-my", 32, "-max_steps", 2],
 "rt": ["-scene", "rayleigh_taylor", "-mx", 32, "-my", 32, "-max_steps", 3],
 "cosserat_shear": ["-scene", "cosserat_shear", "-mx", 8, "-my", 12, "-max_steps", 2],
 "ve_shear": ["-scene", "ve_shear", "-mx", 4, "-my", 8, "-max_steps", 3],
 "aniso_shear": ["-scene", "aniso_shear", "-mx", 8, "-my", 8, "-max_steps", 2],
 "aniso_mms": ["-scene", "aniso_mms", "-mx", 16, "-my", 16],
 "mms": ["-scene", "mms", "-mx", 16, "-my", 16],
 "solcx": ["-scene", "solcx", "-mx", 32, "-my", 32],
 "sinker": ["-scene", "sinker", "-mx", 32, "-my", 32],
 "fletcher": ["-scene", "fletcher", "-mx", 32, "-my", 64],
 "compressible_layer": ["-scene", "compressible_layer", "-mx", 16, "-my", 16, "-max_steps", 2],
 "rotation": ["-scene", "rotation", "-mx", 16, "-my", 16, "-max_steps", 5],
 "fold_n3": ["-scene", "fold", "-mx", 64, "-my", 32, "-max_steps", 3, "-mat_1_n", 3, "-mat_2_n", 3, "-mat_1_strain_rate_min", 0.5,
             "-mat_2_strain_rate_min", 0.5, "-nonlinear_jacobian", "newton"],
 "channel_n3": ["-scene", "channel", "-mx", 4, "-my", 32, "-mat_0_n", 3, "-mat_0_eta_max", 1e4],
 "fletcher_n3": ["-scene", "fletcher", "-mx", 32, "-my", 64, "-fletcher_n", 3, "-fletcher_n_matrix", 3],
 "case4_cs_exact": ["-options_file", P + "case4_cs.opts", "-mx", 32, "-my", 16, "-max_steps", 2, "-mat_2_spin_constraint", "exact"],
 "ve_shear_jaumann": ["-scene", "ve_shear", "-mx", 4, "-my", 8, "-max_steps", 3, "-stress_rate", "jaumann", "-corotation_coupling", "monolithic"],
}
SERIAL = {"case3_cs", "fig6b_direct", "case4_cs_exact"}


def dsets(path):
    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda n, o: out.__setitem__(n, np.asarray(o[()])) if isinstance(o, h5py.Dataset) else None)
    return out
bad = 0
for name, args in cases.items():
    if opts.only and name not in opts.only:
        continue
    res = []
    for exe in (OLD, NEW):
        d = os.path.join(opts.work, f"{name}_{'old' if exe == OLD else 'new'}")
        shutil.rmtree(d, ignore_errors=True)
        # MUMPS on 2 ranks is not bit-reproducible from run to run (case3_cs): direct solves on 1.
        ranks = "1" if name in SERIAL else "2"
        p = subprocess.run(["mpiexec", "-n", ranks, exe] + [str(a) for a in args] + ["-output_dir", d, "-output_every", "1", "-summary", d + ".json"], env=ENV, capture_output=True, text=True)
        if p.returncode: print(name, "FAILED", p.stderr[-300:]); res.append(None); continue
        files = sorted(f for f in glob.glob(d + "/*.h5") if "checkpoint" not in f)
        res.append(dsets(files[-1]) if files else {})
    if None in res: bad += 1; continue
    a, b = res
    missing = [k for k in a if k not in b or a[k].shape != b[k].shape] + [k for k in b if k not in a]
    sizes = {}
    for k in a:
        if k in missing or np.array_equal(a[k], b[k]):
            continue
        x, y = a[k].astype(float), b[k].astype(float)
        sizes[k] = float(np.max(np.abs(x - y)) / max(np.max(np.abs(x)), 1e-300))
    diff = missing + [f"{k} ({r:.1e})" for k, r in sizes.items()]
    print(f"{name}: {len(a)} datasets, differing: {', '.join(diff) if diff else 'none'}", flush=True)
    bad += bool(missing) or any(r > opts.rtol for r in sizes.values())
sys.exit(1 if bad else 0)
