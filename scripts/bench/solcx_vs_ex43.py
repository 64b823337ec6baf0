#!/usr/bin/python3
"""Speed benchmark: lamina's solcx (eta1/eta0 = 1e6, rtol 1e-6) against PETSc's ex43 (Q1Q1 +
Bochev stabilisation, same fieldsplit/BoomerAMG/Jacobi options) and against one BoomerAMG solve
of a vector Laplacian on the same grid. ex43 is built here from Debian's
libpetsc3.18-dev-examples into build/bench/ (nothing of it is committed).
Usage: scripts/bench/solcx_vs_ex43.py [sizes...] [--repeat N] [-- extra lamina options]"""
import os
import re
import subprocess
import sys

from common import BUILD, LAMINA, ROOT, median, run_logged

EX43_SRC = "/usr/share/petsc/3.18/share/petsc/examples/src/ksp/ksp/tutorials/ex43.c"
PEER_OPTS = ("-c_str 0 -solcx_eta1 1e6 -solcx_nz 2 -stokes_ksp_type fgmres -stokes_pc_type fieldsplit "
             "-stokes_pc_fieldsplit_type schur -stokes_pc_fieldsplit_schur_fact_type upper "
             "-stokes_fieldsplit_u_pc_type hypre -stokes_fieldsplit_u_ksp_type preonly "
             "-stokes_fieldsplit_p_ksp_type preonly -stokes_fieldsplit_p_pc_type jacobi "
             "-stokes_ksp_rtol 1e-6 -stokes_ksp_converged_reason").split()


def build_ex43():
    out = os.path.join(BUILD, "bench", "ex43")
    if not os.path.exists(out):
        os.makedirs(os.path.dirname(out), exist_ok=True)
        flags = subprocess.run(["pkg-config", "--cflags", "--libs", "PETSc"], capture_output=True, text=True,
                               check=True).stdout.split()
        subprocess.run(["mpicc", "-O2", "-I" + os.path.dirname(EX43_SRC), EX43_SRC, "-o", out] + flags + ["-lm"],
                       check=True)
    return out


def main():
    args = sys.argv[1:]
    extra = []
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    repeat = 3
    if "--repeat" in args:
        i = args.index("--repeat")
        repeat = int(args[i + 1])
        del args[i:i + 2]
    sizes = [int(a) for a in args] or [256, 512]
    ex43 = build_ex43()
    vlap = os.path.join(BUILD, "lamina_bench_vector_laplacian")
    # Set-up + solve = inclusive top-level KSPSetUp + PCSetUp + KSPSolve (flame graph), so set-up
    # work done lazily inside KSPSolve counts once whichever code does it.
    print("| size | code | its | set-up + solve [s] | KSPSetUp | PCSetUp | KSPSolve | wall [s] |")
    print("|---|---|---|---|---|---|---|---|")
    for n in sizes:
        rows = {}
        for name, cmd in (
                ("lamina", [LAMINA, "-scene", "solcx", "-mx", str(n), "-my", str(n), "-output_every", "0",
                            "-stokes_ksp_rtol", "1e-6"] + extra),
                ("ex43", [ex43, "-mx", str(n), "-my", str(n)] + PEER_OPTS),
                ("vector Laplacian AMG", [vlap, "-mx", str(n), "-my", str(n)])):
            samples = []
            for _ in range(repeat):
                out, wall, ev, top = run_logged(cmd)
                m = re.search(r"its\s+(\d+)|iterations (\d+)", out)
                its = int(next(g for g in m.groups() if g)) if m else -1
                parts = [top.get(k, 0.0) for k in ("KSPSetUp", "PCSetUp", "KSPSolve")]
                samples.append((sum(parts), *parts, wall, its))
            med = [median([s[k] for s in samples]) for k in range(5)]
            rows[name] = med
            print(f"| {n}^2 | {name} | {samples[0][5]} | {med[0]:.2f} | {med[1]:.2f} | {med[2]:.2f} | {med[3]:.2f} | {med[4]:.2f} |")
        print(f"| {n}^2 | ratio lamina/ex43 | | {rows['lamina'][0] / rows['ex43'][0]:.2f} | | | | {rows['lamina'][4] / rows['ex43'][4]:.2f} |")
        print(f"| {n}^2 | ratio lamina/vector-Laplacian AMG | | {rows['lamina'][0] / rows['vector Laplacian AMG'][0]:.2f} | | | | |")


if __name__ == "__main__":
    main()
