"""The weighted BFBt Schur preconditioner (issue 27, step 4; src/stokes/bfbt.cpp):
-stokes_schur_pre wbfbt puts S^-1 ~ -(B C^-1 B^T)^-1 B C^-1 A C^-1 B^T (B C^-1 B^T)^-1 with
C = M~_u(sqrt(eta)) on the "p" split.
- The approximation itself: with exact inner solves (LU on the velocity and on K) the sinker at
  64^2 converges in at most 12 outer iterations at every contrast from 1 to 1e6, flat in the
  mesh up to 128^2. The same exact solves need 40 or more with the mass matrix, and PCLSC's
  diag(A) weights need 80 or more at the moderate contrasts 1e1 and 1e2: a wrong weight, sign
  or product would show here. The formula is element- and dimension-generic: Q2-P1 and a 3-D
  sinker also converge in at most 16.
- With the default inner solves (one BoomerAMG V-cycle on the velocity, two on K): at most 0.6 times the mass
  matrix's iterations on the sinker at 1e4 (128^2), the same vrms to 1e-6, on 1 and 2 ranks
  (counts within 1.15x).
- K follows the operator: a Rayleigh-Taylor run assembles it once per solve, and its answer is
  the default solver's.
- A power-law Fletcher layer (Picard, SNES path) gives the default solver's growth rate.
- Bad input: couple stresses or a compressible material with wbfbt: one line naming the option."""
import os
import subprocess

from lamina_test import ENV, SOURCE, check, command, finish, run

EXACT_U = ["-stokes_fieldsplit_u_pc_type", "lu", "-stokes_fieldsplit_u_pc_factor_mat_solver_type", "mumps"]
EXACT_K = ["-stokes_fieldsplit_p_bfbt_pc_type", "lu", "-stokes_fieldsplit_p_bfbt_pc_factor_mat_solver_type", "mumps"]
EXACT_LSC = ["-stokes_fieldsplit_p_lsc_pc_type", "lu", "-stokes_fieldsplit_p_lsc_pc_factor_mat_solver_type", "mumps"]
WBFBT = ["-stokes_schur_pre", "wbfbt"]


def sinker(n, contrast, extra=(), ranks=2, **kw):
    return run(["-scene", "sinker", "-mx", n, "-my", n, "-sinker_eta1", contrast, "-stokes_ksp_rtol", 1e-6, "-output_every", 0] + list(extra), ranks=ranks, **kw)


def iterations(s):
    return s["stokes_iterations"][0] if s and s.get("stokes_iterations") else 10 ** 6


exact = {c: iterations(sinker(64, c, WBFBT + EXACT_U + EXACT_K)) for c in (1, 1e2, 1e4, 1e6)}
check(max(exact.values()) <= 12, f"sinker 64^2, exact inner solves, w-BFBt: {exact}")
fine = iterations(sinker(128, 1e4, WBFBT + EXACT_U + EXACT_K))
check(fine <= 1.25 * exact[1e4], f"sinker 1e4, exact inner solves, w-BFBt: {exact[1e4]} at 64^2, {fine} at 128^2")
mass = {c: iterations(sinker(64, c, ["-stokes_schur_pre", "mass"] + EXACT_U)) for c in (1e2, 1e6)}
check(min(mass.values()) >= 40, f"sinker 64^2, exact velocity solve, mass matrix: {mass}")
lsc = {c: iterations(sinker(64, c, ["-stokes_schur_pre", "lsc", "-stokes_ksp_max_it", 150] + EXACT_U + EXACT_LSC, check=False)) for c in (1e1, 1e2)}
check(min(lsc.values()) >= 80, f"sinker 64^2, exact inner solves, PCLSC's diag(A) weights: {lsc}")
q2 = iterations(sinker(32, 1e4, WBFBT + EXACT_U + EXACT_K + ["-element", "q2p1"]))
d3 = iterations(run(["-scene", "sinker", "-mx", 16, "-my", 16, "-mz", 16, "-sinker_eta1", 1e6, "-stokes_ksp_rtol", 1e-6, "-output_every", 0] + WBFBT + EXACT_U + EXACT_K, ranks=2))
check(q2 <= 16 and d3 <= 16, f"exact inner solves, w-BFBt: Q2-P1 sinker 32^2 at 1e4 {q2}, 3-D sinker 16^3 at 1e6 {d3}")

counts = {}
for ranks in (1, 2):
    m = sinker(128, 1e4, ["-stokes_ksp_rtol", 1e-8], ranks=ranks)
    w = sinker(128, 1e4, WBFBT + ["-stokes_ksp_rtol", 1e-8], ranks=ranks)
    counts[ranks] = iterations(w)
    vm, vw = m["diagnostics"]["vrms"], w["diagnostics"]["vrms"]
    check(iterations(w) <= 0.6 * iterations(m) and abs(vw - vm) < 1e-6 * vm,
          f"[{ranks}] sinker 128^2 at 1e4, default inner solves: {iterations(w)} iterations with w-BFBt, {iterations(m)} with the mass matrix; vrms {vw:.10e}, {vm:.10e}")
check(max(counts.values()) <= 1.15 * min(counts.values()), f"1 and 2 ranks: {counts}")

rt = ["-scene", "rayleigh_taylor", "-mx", 32, "-my", 32, "-rayleigh_taylor_end_time", 20, "-stokes_ksp_rtol", 1e-10, "-output_every", 0]
proc = subprocess.run(command(rt + WBFBT + ["-info", ":pc"], 2), env=ENV, capture_output=True, text=True)
setups = sum("w-BFBt: K assembled" in l for l in proc.stdout.splitlines())
a, b = run(rt, ranks=2), run(rt + WBFBT, ranks=2)
solves = len(b["stokes_iterations"])
va, vb = a["diagnostics"]["vrms"][-1], b["diagnostics"]["vrms"][-1]
check(proc.returncode == 0 and setups == solves and abs(va - vb) < 1e-6 * abs(va),
      f"Rayleigh-Taylor, {solves} solves: K assembled {setups} times; vrms {vb:.10e} against {va:.10e}")

fletcher = ["-scene", "fletcher", "-fletcher_R", 100, "-fletcher_lambda", 10, "-fletcher_n", 3, "-fletcher_n_matrix", 3, "-mx", 32, "-my", 64, "-snes_rtol", 1e-10,
            "-output_every", 0]
qd, qw = (run(fletcher + extra, ranks=2)["diagnostics"]["q"] for extra in ([], WBFBT))
check(abs(qw - qd) < 1e-5 * abs(qd), f"power-law Fletcher (n = 3, Picard): q {qw:.8f} with w-BFBt, {qd:.8f} default")

for args in (["-options_file", os.path.join(SOURCE, "input", "paper", "uniform", "fig6b.opts"), "-mx", 16, "-my", 8],
             ["-options_file", os.path.join(SOURCE, "input", "paper", "case1_q10.opts"), "-mx", 16, "-my", 8]):
    proc = subprocess.run(command(args + WBFBT + ["-output_every", 0, "-max_steps", 0], 2), env=ENV, capture_output=True, text=True)
    lines = [l for l in (proc.stdout + proc.stderr).splitlines() if l.startswith("lamina: error")]
    check(proc.returncode != 0 and len(lines) == 1 and "-stokes_schur_pre" in lines[0], f"{args[1]} with w-BFBt: refused ({lines[:1]})")
finish()
