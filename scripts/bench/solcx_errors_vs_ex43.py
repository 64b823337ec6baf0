#!/usr/bin/python3
"""Accuracy beside the peer: solcx (eta1/eta0 = 1e6, nz = 2) errors of lamina (Q1-P0) and of
PETSc's ex43 (Q1-Q1 + Bochev stabilisation) at the same resolutions, both solved to rtol 1e-10.
ex43 prints 'h p_L2 u_L2 u_H1' (errors at the nodes, weighted by shape functions); lamina's
u_L2, p_L2 are Gauss-quadrature L2 norms against the exact reference (doc/theory.md §3)."""
import json
import os
import subprocess
import sys
import tempfile

from common import ENV, LAMINA
from solcx_vs_ex43 import PEER_OPTS, build_ex43

sizes = [int(a) for a in sys.argv[1:]] or [32, 64, 128]
ex43 = build_ex43()
print("| size | lamina u_L2 | lamina p_L2 | ex43 u_L2 | ex43 p_L2 |")
print("|---|---|---|---|---|")
for n in sizes:
    with tempfile.TemporaryDirectory() as tmp:
        s = os.path.join(tmp, "s.json")
        subprocess.run([LAMINA, "-scene", "solcx", "-mx", str(n), "-my", str(n), "-output_every", "0",
                        "-stokes_ksp_rtol", "1e-10", "-summary", s], env=ENV, check=True, capture_output=True)
        d = json.load(open(s))["diagnostics"]
    opts = [o if o != "1e-6" else "1e-10" for o in PEER_OPTS]
    out = subprocess.run([ex43, "-mx", str(n), "-my", str(n)] + opts, env=ENV, check=True, capture_output=True,
                         text=True).stdout.split("\n")
    nums = [l.split() for l in out if len(l.split()) == 4 and l.split()[0][0].isdigit()][-1]
    print(f"| {n}^2 | {d['u_L2']:.4e} | {d['p_L2']:.4e} | {float(nums[2]):.4e} | {float(nums[1]):.4e} |")
