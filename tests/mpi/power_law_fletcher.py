"""Power-law folding against linear stability (doc/theory.md §13; issue 24):
- scripts/growth_rate.py's power-law layer (`power_law`: the perturbation sees the tangent
  viscosity eta/n in its normal mode and eta in shear, the background stress is the secant
  2 eta D) reproduces the published thin-plate dominant wavelength of a power-law layer in a
  Newtonian matrix, lambda_d / H = 2 pi (R / (6 n))^(1/3) (Fletcher 1974, Smith 1977), at
  R = 1e6 for n = 1, 3, 5 (1e-3 relative), and its rate grows as n^(1/3) there;
- the fletcher scene's first solve (one SNES solve from the background pure shear, 64 x 128,
  MUMPS, 2 ranks) for a power-law layer and matrix, n = n_matrix = 1, 3, 5, R = 10 and 100,
  lambda/H = 5, 10, 20: within 1% of the tool (measured up to 0.53%; a power-law layer in a
  Newtonian matrix, (3, 1), agrees as well: 0.04-0.17% at lambda/H = 5, 20, not repeated here);
  1 and 2 ranks agree;
- the pressure's constant mode stays out of every SNES update: the power-law fletcher at
  32 x 64 with MUMPS (mumps.opts, cosserat_direct.opts) five times on 1 and on 2 ranks gives
  the iterative solver's q = 45.1964 every time (it failed or wandered before the KSP
  post-solve projection and the 1e-13 |b| linear floor)."""
import math
import os
import sys

from lamina_test import run, check, finish, SOURCE

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import growth_rate as g  # noqa: E402

MUMPS = ["-options_file", os.path.join(SOURCE, "input", "solvers", "mumps.opts")]

R = 1e6
rates = {}
for n in (1, 3, 5):
    lb = 2 * math.pi * (R / (6 * n)) ** (1 / 3)
    lams = [lb * f for f in (0.8, 0.9, 1.0, 1.1, 1.2)]
    make = lambda lam, n=n: g.Stack([g.power_law(1, R, n)], "half", "half", 1.0)
    d = g.dominant(make, lams, [g.rate(make(lam), lam, "frozen") for lam in lams], "frozen")
    rates[n] = d["q"]
    check(d["bracketed"] and abs(d["lambda"] / lb - 1) < 1e-3, f"thin plate, n = {n}: dominant lambda/H {d['lambda']:.2f}, 2 pi (R/6n)^(1/3) = {lb:.2f}")
for n in (3, 5):
    check(abs(rates[n] / rates[1] / n ** (1 / 3) - 1) < 2e-3, f"thin plate: q_d(n = {n}) / q_d(1) = {rates[n] / rates[1]:.4f}, n^(1/3) = {n ** (1 / 3):.4f}")


def tool(Rl, lam, n, nm):
    D = lam  # -fletcher_depth 1: free-slip walls one wavelength from the layer centre
    st = g.Stack([g.power_law(D - 0.5, 1.0, nm), g.power_law(1, Rl, n), g.power_law(D - 0.5, 1.0, nm)], "free", "free")
    return g.rate(st, lam, "frozen")


def fe(Rl, lam, n, nm, ranks=2):
    snes = ["-snes_rtol", 1e-10] if (n, nm) != (1, 1) else []
    s = run(["-scene", "fletcher", "-fletcher_R", Rl, "-fletcher_lambda", lam, "-fletcher_n", n, "-fletcher_n_matrix", nm,
             "-mx", 64, "-my", 128] + MUMPS + snes, ranks=ranks)
    return s["diagnostics"]["q"]


worst = 0
for Rl in (10, 100):
    for lam in (5, 10, 20):
        for n, nm in ((1, 1), (3, 3), (5, 5)):
            q, t = fe(Rl, lam, n, nm), tool(Rl, lam, n, nm)
            worst = max(worst, abs(q / t - 1))
            print(f"R {Rl}, lambda/H {lam}, n {n}, n_matrix {nm}: FE {q:.5f}, tool {t:.5f} ({q / t - 1:+.2e})")
            check(abs(q / t - 1) < 0.01, f"R {Rl}, lambda/H {lam}, (n, n_matrix) = ({n}, {nm}): within 1% of the tool")
print(f"largest relative difference {worst:.2e}")
SMALL = ["-scene", "fletcher", "-fletcher_R", 100, "-fletcher_lambda", 10, "-fletcher_n", 3, "-fletcher_n_matrix", 3, "-mx", 32, "-my", 64,
         "-snes_rtol", 1e-10]
iterative = run(SMALL, ranks=2)["diagnostics"]["q"]
for opts in ("mumps.opts", "cosserat_direct.opts"):
    for ranks in (1, 2):
        qs = [run(SMALL + ["-options_file", os.path.join(SOURCE, "input", "solvers", opts)], ranks=ranks)["diagnostics"]["q"] for _ in range(5)]
        check(max(abs(q / iterative - 1) for q in qs) < 1e-8,
              f"{opts}, {ranks} rank(s), five runs: q {min(qs):.10f} ... {max(qs):.10f}, iterative {iterative:.10f}")
one, two = fe(100, 10, 3, 3, ranks=1), fe(100, 10, 3, 3, ranks=2)
check(abs(one - two) < 1e-6 * abs(one), f"R 100, lambda/H 10, n = 3: 1 and 2 ranks agree ({one:.8f}, {two:.8f})")
finish()
