"""Cross-check of Lamina's exact SolCx reference against the independent analytic solution shipped
with PETSc's KSP tutorial ex43 (ex43-solcx.h, Zhong's solution as coded for Underworld), built
here from Debian's libpetsc3.18-dev-examples. Skipped when that package is absent."""
import os
import subprocess
import sys

from lamina_test import SOURCE, check, finish

header = "/usr/share/petsc/3.18/share/petsc/examples/src/ksp/ksp/tutorials/ex43-solcx.h"
if not os.path.exists(header):
    print("ex43-solcx.h not installed: skipped")
    sys.exit(77)
probe = os.path.join(SOURCE, "tests", "mpi", "solcx_probe.cpp")
exe = os.path.abspath("solcx_probe")
cflags = subprocess.run(["pkg-config", "--cflags", "--libs", "PETSc"], capture_output=True, text=True).stdout.split()
subprocess.run(["mpicxx", "-O2", "-std=c++17", "-I" + os.path.join(SOURCE, "include"), f'-DEX43_SOLCX_HEADER="{header}"', probe,
                os.path.join(SOURCE, "src", "scenes", "solcx_reference.cpp"), "-o", exe] + cflags, check=True)
for args in (["1", "1e6", "0.5", "2"], ["1", "1", "0.5", "1"], ["1e3", "1", "0.3", "3"]):
    out = subprocess.run([exe] + args, capture_output=True, text=True, check=True).stdout.split()
    du, dp, sign = float(out[0]), float(out[1]), float(out[2])
    check(du < 1e-8 and dp < 1e-8, f"eta0, eta1, xc, nz = {args}: max relative difference u {du:.1e}, p {dp:.1e} (sign {sign:+.0f})")
finish()
