"""Elastic internal buckling monitor (include/lamina/grid_scale.hpp, doc/theory.md §12): the
load ratio Lambda = (s_nn - s_tt) / mu_s of a layered Maxwell layer that nothing regularises, and
what it predicts, that a visco-elastic fold converges in the time step while Lambda < 1 and not
once Lambda > 1. The layer is case3_cs's with the viscous spin constraint of the step (the law
before issue 22, -mat_2_spin_constraint viscous): its tie has no memory of the accumulated bending
moment, the monitor gives the bending no credit, and the runs reproduce the issue-14 numbers (the
Maxwell and exact constraints, which converge, are tests/mpi/spin_constraint.py).
- closed form: while the layer is elastic (t << eta / mu) it shortens with the box, s_nn - s_tt =
  4 mu e at shortening e, so with the paper's mu / mu_s = eta / eta_s, Lambda = 4 (eta / eta_s) e
  whatever De is: after the first step (e = 0.2%) 0.8 in case3_cs and 0.08 in case4_cs, within 5%
  (measured 0.828 and 0.083: the maximum over the particles includes the seeded fold's bending);
- case3_cs (the paper's case 3 with couple stresses; mu_s = mu eta_s / eta = 10) at 64 x 32:
  Lambda passes 1 at step 2 (0.4% shortening) and one warning line ("elastic internal
  buckling") names that step; 1 and 2 ranks give the same Lambda series to 1e-8; the fold CSV's
  load_ratio column holds the same series;
- the same layer with mu_s = 270 (mu = 1000, no -fold_De): Lambda grows ~linearly and passes 1 at
  5.8% shortening (step 29), within 20% below the closed form's mu_s / (4 mu) = 6.75% (the maximum
  over the particles includes the fold's bending); at 4% (Lambda = 0.67) the mid-line amplification converges in dt:
  dt, dt/2, dt/4 differ by d1 and d2 with d2 / d1 < 0.8 (measured 0.65; first order gives 0.5);
- case3_cs at 4% (Lambda ~ 17): d2 / d1 > 1.1 (measured 1.30): smaller steps move the answer more,
  the signature of unbounded growth rates (couple stresses regularise the mesh scale only);
- a viscous layered fold (paper case 1) writes no load ratio: the monitor models only what the
  scene has."""
import csv
import json
import os
import subprocess
import tempfile

import numpy as np

from lamina_test import ENV, SOURCE, check, command, finish

CASE3_CS = os.path.join(SOURCE, "input/paper/case3_cs.opts")
MEMORYLESS = ["-mat_2_spin_constraint", "viscous"]
DT = 0.0004  # the fold scene's default step (0.2% shortening)


def fold(options, shortening, ranks=1, k=1, extra=(), csv_column=None):
    with tempfile.TemporaryDirectory() as out:
        dt = DT / k
        args = ["-options_file", options, "-mx", 64, "-my", 32, "-max_shortening", shortening, "-dt_max", dt, "-dt_elastic", dt,
                "-output_every", 0, "-summary", os.path.join(out, "s.json"), "-fold_csv", os.path.join(out, "f.csv")] + (MEMORYLESS if options.endswith("_cs.opts") else []) + list(extra)
        proc = subprocess.run(command(args, ranks), env=ENV, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(proc.stdout + proc.stderr)
        summary = json.load(open(os.path.join(out, "s.json")))
        summary["csv_load_ratio"] = [float(r["load_ratio"]) for r in csv.DictReader(open(os.path.join(out, "f.csv")))]
    return summary, [line for line in proc.stdout.splitlines() if "elastic internal buckling" in line]


def amplification(summary, shortening):
    d = summary["diagnostics"]
    A = np.array(d["amplitude"]["mid"])
    return float(np.interp(shortening, d["shortening"], A) / A[0])


def dt_convergence(extra, label, at=0.04):
    runs = [fold(CASE3_CS, at, k=k, extra=extra)[0] for k in (1, 2, 4)]
    a = [amplification(s, at) for s in runs]
    d1, d2 = a[1] - a[0], a[2] - a[1]
    lam = float(np.interp(at, runs[0]["diagnostics"]["shortening"], runs[0]["elastic_load_ratio"]))
    print(f"{label}: Lambda {lam:.3g} at {at:.0%}; A/A0 at dt, dt/2, dt/4: {', '.join(f'{x:.5f}' for x in a)}; d2/d1 {d2 / d1:.3f}")
    return lam, d2 / d1, runs[0]


one, warnings = fold(CASE3_CS, 0.01)
two, _ = fold(CASE3_CS, 0.01, ranks=2)
lam1, lam2 = one["elastic_load_ratio"], two["elastic_load_ratio"]
print(f"case3_cs: Lambda {', '.join(f'{x:.3g}' for x in lam1)}")
print("\n".join(warnings))
check(one["internal_buckling"]["step"] == 2 and len(warnings) == 1 and "step 2:" in warnings[0] and lam1[1] < 1 < lam1[2],
      f"case3_cs: one warning, at step {one['internal_buckling']['step']} where Lambda passes 1")
check(abs(lam1[1] / (4 * 100 * 0.002) - 1) < 0.05, f"case3_cs: Lambda after one step {lam1[1]:.4f}, closed form 4 (eta/eta_s) e = 0.8")
case4, _ = fold(os.path.join(SOURCE, "input/paper/case4_cs.opts"), 0.004)
lam4 = case4["elastic_load_ratio"][1]
check(abs(lam4 / (4 * 10 * 0.002) - 1) < 0.05, f"case4_cs: Lambda after one step {lam4:.4f}, closed form 4 (eta/eta_s) e = 0.08")
check(len(lam1) == one["steps"] + 1 and len(lam2) == len(lam1) and max(abs(a - b) / b for a, b in zip(lam1[1:], lam2[1:])) < 1e-8,
      "case3_cs: one Lambda per solve, 1 and 2 ranks agree to 1e-8")
check(one["csv_load_ratio"] == lam1 or max(abs(a - b) for a, b in zip(one["csv_load_ratio"], lam1)) < 1e-8 * max(lam1), "case3_cs: the fold CSV's load_ratio column is the summary's")

stiff = ["-fold_De", 0, "-mat_2_mu", 1000, "-mat_2_mu_s", 270]
lam, ratio, first = dt_convergence(stiff, "mu_s = 270")
check(lam < 1 and first["internal_buckling"]["step"] == -1 and ratio < 0.8, f"mu_s = 270, Lambda {lam:.2f} < 1: converges in dt (d2/d1 {ratio:.3f} < 0.8)")
crossing, _ = fold(CASE3_CS, 0.07, extra=stiff)
# Where: the elastic closed form Lambda = 4 mu e / mu_s passes 1 at e = mu_s / (4 mu) = 6.75%
# (t / (eta / mu) ~ 0.01: no relaxation); the maximum over the particles adds the seeded fold's
# bending (+3.5% after one step above), so the crossing comes somewhat earlier (measured 5.8%).
step, lamc = crossing["internal_buckling"]["step"], crossing["elastic_load_ratio"]
ec = crossing["diagnostics"]["shortening"][step] if step > 0 else float("nan")
check(step > 0 and lamc[step - 1] < 1 < lamc[step] and 0.8 < ec / (270 / 4000) <= 1.0,
      f"mu_s = 270: Lambda passes 1 at step {step}, {ec:.2%} shortening, within 20% below the closed form's 6.75%")
lam, ratio, _ = dt_convergence([], "case3_cs")
check(lam > 1 and ratio > 1.1, f"case3_cs, Lambda {lam:.3g} > 1: does not converge in dt (d2/d1 {ratio:.3f} > 1.1)")

viscous, warnings = fold(os.path.join(SOURCE, "input/paper/case1_q10.opts"), 0.004)
check("elastic_load_ratio" not in viscous and not warnings, "case 1 (viscous): no load ratio, no warning")
finish()
