#!/usr/bin/python3
"""Solver behaviour at the extremes of issue 4: layered anisotropy eta/eta_s = 10 ... 1e4
(aniso_mms, enclosed box, 64^2 and 128^2; aniso_shear, periodic, 64^2) and an isotropic contrast of
1e6 between two materials (compressible_layer, 64^2 and 128^2). Default solver, rtol 1e-8, 2 ranks;
outer iterations and set-up + solve seconds (top-level KSPSetUp + PCSetUp + KSPSolve)."""
from common import LAMINA, run_logged

import re

cases = []
for n in (64, 128):
    for ratio in ("10", "1e2", "1e3", "1e4"):
        cases.append((f"aniso_mms {n}^2, eta/eta_s = {ratio}", ["-scene", "aniso_mms", "-aniso_mms_ratio", ratio, "-mx", str(n), "-my", str(n)]))
for ratio in ("1", "1e2", "1e4"):
    cases.append((f"aniso_shear 64^2, eta/eta_s = {ratio}, theta 30", ["-scene", "aniso_shear", "-aniso_shear_eta", ratio,
                  "-aniso_shear_eta_s", "1", "-mx", "64", "-my", "64", "-director_fixed"]))
for n in (64, 128):
    for contrast in ("1", "1e3", "1e6"):
        cases.append((f"compressible_layer {n}^2, eta1/eta0 = {contrast}", ["-scene", "compressible_layer", "-mat_1_eta", contrast,
                      "-mx", str(n), "-my", str(n)]))
print("| case | its | set-up + solve [s] |")
print("|---|---|---|")
for name, args in cases:
    out, wall, ex, top = run_logged([LAMINA] + args + ["-output_every", "0", "-stokes_ksp_rtol", "1e-8", "-stokes_ksp_max_it", "5000"], 2)
    its = int(re.search(r"its\s+(\d+)", out).group(1))
    print(f"| {name} | {its} | {top.get('KSPSetUp', 0) + top.get('PCSetUp', 0) + top.get('KSPSolve', 0):.2f} |")
