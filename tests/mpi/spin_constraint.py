"""The couple-stress spin constraint (doc/theory.md §9, §12; issue 22).
- Smallest problem where the old law fails: Cosserat simple shear of a Maxwell layer whose every
  mode (normal, layer shear, bending, spin constraint) has the relaxation time 1, P_bar = 1 (a
  finite tie), dt = dt_e = 0.25: by the correspondence principle V_bar is 5 times the viscous one
  in the two stress-free solves and equal to it afterwards. The Maxwell constraint gives that to
  1e-9 on 1 and 2 ranks; the viscous law of the step (before issue 22) drifts (1.156 at step 2).
- A viscous couple-stress fold (Fig. 6b, 64 x 32, MUMPS) is unchanged: its growth rates equal those
  of the code before issue 22 to 1e-10, for both laws.
- case3_cs (input file unchanged) converges in dt at 64 x 32: A/A0 at 4% for dt, dt/2, dt/4 with
  ratio of differences <= 0.65 (measured 0.58; first order 0.5); P_bar = 1e3 and 1e8 within 1% of
  each other; the exact constraint agrees with P_bar = 1e8 to 1e-4.
- The bending-aware load monitor: silent on case3_cs to 4% (load / clamped-layer critical load
  ~0.1), while case 3 without couple stresses warns at its Lambda = 1 (step 2) and case3_cs with the
  viscous law, whose tie has no memory, warns at step 2 too.
- A Kelvin-Voigt viscosity beside the Maxwell element bounds the growth rates past the critical
  load: case 3 without couple stresses converges in dt with it (d2/d1 at 3%: 0.79 -> 0.57).
- Bad input: a spin constraint on a material without couple stresses; the Maxwell constraint with
  the full penalty rule or the penalty form; a negative parallel viscosity."""
import os
import subprocess

import numpy as np

from lamina_test import ENV, SOURCE, check, command, finish, run

MUMPS = os.path.join(SOURCE, "input", "solvers", "mumps.opts")
CASE3_CS = os.path.join(SOURCE, "input", "paper", "case3_cs.opts")

# Correspondence principle with a finite tie.
shear = ["-scene", "cosserat_shear", "-mx", 8, "-my", 12, "-director_fixed", "-cosserat_shear_penalty_bar", 1, "-cosserat_shear_tau", 1e-6,
         "-dt_elastic", 0.25, "-dt", 0.25, "-max_steps", 4, "-stokes_ksp_rtol", "1e-12", "-options_file", MUMPS]
viscous = run(shear + ["-cosserat_shear_mu", 0])["diagnostics"]["V_bar"]
expect = [5, 5, 1, 1, 1]
for ranks in (1, 2):
    series = run(shear + ["-cosserat_shear_mu", 2], ranks=ranks)["diagnostics"]["V_bar_series"]
    ratios = [v / viscous for v in series]
    err = max(abs(r - e) / e for r, e in zip(ratios, expect))
    check(err < 1e-9, f"[{ranks}] Maxwell spin constraint, P_bar = 1: V_bar / viscous = {', '.join(f'{r:.10f}' for r in ratios)} (5, 5, 1, 1, 1 to {err:.1e})")
old = [v / viscous for v in run(shear + ["-cosserat_shear_mu", 2, "-cosserat_shear_spin_constraint", "viscous"])["diagnostics"]["V_bar_series"]]
check(old[2] > 1.1 and all(abs(r - 1) > 0.05 for r in old[2:]),
      f"viscous law of the step (before issue 22): V_bar / viscous = {', '.join(f'{r:.4f}' for r in old)} drifts away from 1")

# Fig. 6b (viscous): unchanged.
before = [11.981203264317788, 11.780856547191354, 11.579795684153643]  # the code before issue 22
fig6b = ["-options_file", os.path.join(SOURCE, "input/paper/uniform/fig6b.opts"), "-mx", 64, "-my", 32, "-max_steps", 2, "-options_file", MUMPS]
for law in ("maxwell", "viscous"):
    g = run(fig6b + ["-mat_2_spin_constraint", law])["diagnostics"]["growth_rate"]
    err = max(abs(a - b) / b for a, b in zip(g, before))
    check(err < 1e-10, f"Fig. 6b, {law} law: growth rates {', '.join(f'{x:.12f}' for x in g)} as before to {err:.1e}")


def amplification(options, shortening, k=1, extra=()):
    dt = 0.0004 / k
    s = run(["-options_file", options, "-mx", 64, "-my", 32, "-max_shortening", shortening, "-dt_max", dt, "-dt_elastic", dt] + list(extra))
    d = s["diagnostics"]
    A = np.array(d["amplitude"]["mid"])
    return float(np.interp(shortening, d["shortening"], A) / A[0]), s


a = [amplification(CASE3_CS, 0.04, k)[0] for k in (1, 2, 4)]
ratio = (a[2] - a[1]) / (a[1] - a[0])
check(ratio <= 0.65, f"case3_cs at 4%: A/A0 {', '.join(f'{x:.5f}' for x in a)} for dt, dt/2, dt/4: d2/d1 = {ratio:.3f} <= 0.65 (first order)")
stiff, _ = amplification(CASE3_CS, 0.04, extra=["-fold_penalty", 1e8])
exact, first = amplification(CASE3_CS, 0.04, extra=["-mat_2_spin_constraint", "exact"])
check(abs(a[0] / stiff - 1) < 0.01, f"case3_cs at 4%: P_bar 1e3 {a[0]:.5f} and 1e8 {stiff:.5f} within 1% ({abs(a[0] / stiff - 1):.2%})")
check(abs(exact / stiff - 1) < 1e-4, f"case3_cs at 4%: exact constraint {exact:.6f} against P_bar 1e8 {stiff:.6f}")

# The bending-aware monitor.
_, cs = amplification(CASE3_CS, 0.04)
ratios = cs["elastic_load_ratio"]
check(cs["internal_buckling"]["step"] == -1 and 0 < max(ratios) < 0.5,
      f"case3_cs to 4%: no internal-buckling warning, load / clamped-layer critical load up to {max(ratios):.3f}")
bare = os.path.join(SOURCE, "input", "paper", "case3_q10.opts")
_, unreg = amplification(bare, 0.01)
check(unreg["internal_buckling"]["step"] == 2, f"case 3 without couple stresses: warns at step {unreg['internal_buckling']['step']} (Lambda passes 1 at step 2)")
_, visc = amplification(CASE3_CS, 0.01, extra=["-mat_2_spin_constraint", "viscous"])
check(visc["internal_buckling"]["step"] == 2, f"case3_cs with the viscous law: warns at step {visc['internal_buckling']['step']} (no credit for a tie without memory)")


# A Kelvin-Voigt viscosity beside the Maxwell element bounds the growth rates past the critical
# load (doc/theory.md §12): case 3 without couple stresses (Lambda > 1 from step 2) at 3%,
# dt, dt/2, dt/4: without it the differences barely shrink (measured 0.79), with eta_p = 1 (the
# matrix's viscosity, 1e-3 of the layer's eta) at first order (0.57).
bare_ratio = {}
for kv in (0, 1):
    v = [amplification(bare, 0.03, k, extra=["-mat_2_eta_parallel", kv])[0] for k in (1, 2, 4)]
    bare_ratio[kv] = (v[2] - v[1]) / (v[1] - v[0])
check(bare_ratio[0] > 0.75 and bare_ratio[1] < 0.65,
      f"case 3 without couple stresses at 3%: d2/d1 {bare_ratio[0]:.3f} without, {bare_ratio[1]:.3f} with -mat_2_eta_parallel 1")


def fails_with(args, text):
    proc = subprocess.run(command(args), env=ENV, capture_output=True, text=True)
    lines = [l for l in (proc.stdout + proc.stderr).splitlines() if text in l]
    return proc.returncode != 0 and len(lines) >= 1, lines[:1]


for args, text in [(["-scene", "fold", "-mx", 16, "-my", 8, "-mat_1_spin_constraint", "exact"], "option -mat_1_spin_constraint"),
                   (["-options_file", CASE3_CS, "-mx", 16, "-my", 8, "-max_steps", 1, "-cosserat_penalty_quadrature", "full"], "option -cosserat_penalty_quadrature"),
                   (["-options_file", CASE3_CS, "-mx", 16, "-my", 8, "-max_steps", 1, "-cosserat_penalty_form", "penalty"], "option -cosserat_penalty_form"),
                   (["-scene", "fold", "-mx", 16, "-my", 8, "-mat_2_eta_parallel", -1], "option -mat_2_eta_parallel")]:
    ok, lines = fails_with(args, text)
    check(ok, f"bad input {' '.join(str(a) for a in args[-2:])}: {lines[0] if lines else 'no error line'}")
finish()
