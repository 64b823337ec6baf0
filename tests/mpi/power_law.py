"""Power-law materials (issue 24) in the channel scene, against its closed form (doc/theory.md §13):
- isotropic and layered (eta 10, eta_s 1: layer-parallel shear) fluids with n = 1, 3, 5, the
  upper cut-off -mat_0_eta_max active in the channel's core and (layered) the lower one near the
  walls: the velocity L2 error falls at second order over my = 16, 32, 64 (slopes in [1.8, 2.3]);
- the nonlinear solve (SNES; the sweep above with the default Picard): Picard and Newton
  (-snes_mf_operator -snes_linesearch_type cp -snes_ksp_ew, the Picard operator preconditioning)
  at n = 3 reach the same answer (their errors to the closed form within 1e-6 u_max at -snes_rtol 1e-9);
  Picard converges linearly at about 1 - 1/n per iteration (n = 3: >= 20 iterations), Newton
  quadratically at the end (<= 12 iterations from the Newtonian start, order > 1.8 above the
  round-off floor); the assembled consistent tangent (-nonlinear_jacobian newton, Picard until
  |F| falls by 1e-2) the same answer, <= 15 iterations, order > 1.8, and on a layered n = 5 law
  at most half Picard's iterations; 1 and 2 ranks agree;
- the rate floor -mat_0_strain_rate_min: against the profile computed by bisection and quadrature
  (the closed form when the floor is negligible), second order at e_min 0.02 and 0.1;
- a linear material does exactly one linear solve and has no SNES (-snes_* options unused);
- 1 and 2 ranks with the default iterative solver agree (their errors within 1e-6 u_max);
- bad input: -mat_0_n <= 0, eta_min > eta_max, a power law with elasticity or couple stresses:
  one error line naming the option; a nonlinear solve that does not converge stops naming the
  step and the SNES reason, with a "failed" summary."""
import os
import re
import subprocess
import tempfile

from lamina_test import ENV, SOURCE, check, command, finish, run, slope

MUMPS = ["-options_file", os.path.join(SOURCE, "input", "solvers", "mumps.opts")]
NEWTON = ["-snes_mf_operator", "-snes_linesearch_type", "cp", "-snes_ksp_ew"]  # JFNK: the linear tolerance follows |F|
BASE = ["-scene", "channel", "-mx", 4]


def channel(args, my, ranks=1):
    return run(BASE + ["-my", my] + args, ranks=ranks)


for label, fluid in (("isotropic", []), ("layered", ["-mat_0_eta", 10, "-mat_0_eta_s", 1, "-mat_0_eta_min", 2])):
    for n in (1, 3, 5):
        law = fluid + ["-mat_0_n", n, "-mat_0_eta_max", 1e4] + (["-snes_rtol", 1e-10, "-snes_max_it", 200] if n != 1 else [])
        runs = [channel(law + MUMPS, my) for my in (16, 32, 64)]
        errors = [r["diagnostics"]["u_L2"] for r in runs]
        s = slope([1 / 16, 1 / 32, 1 / 64], errors)
        umax = runs[0]["diagnostics"]["u_max_exact"]
        print(f"{label} n = {n}: u_max {umax:.4e}, u_L2 " + ", ".join(f"{e:.3e}" for e in errors) + f", slope {s:.2f}, "
              f"SNES iterations {runs[-1].get('nonlinear_iterations')}")
        check(1.8 <= s <= 2.3 and errors[-1] < 1e-3 * umax, f"{label}, n = {n}: second order to the closed form (slope {s:.2f})")
        if n == 1:
            check("nonlinear_iterations" not in runs[0] and runs[0]["stokes_iterations"] == [1],
                  f"{label}, n = 1: one linear solve, no SNES (iterations {runs[0]['stokes_iterations']})")


# The rate floor -mat_0_strain_rate_min (e = sqrt(e_II^2 + e_min^2)): against the profile the scene
# computes independently (bisection for the rate, quadrature along the channel). With a negligible
# floor it equals the closed form; with e_min 0.02 and 0.1 (of the order of the channel's rates)
# the profile changes (u_max 2.8 and 7 times larger) and Q1-P0 converges to it at second order.
law = ["-mat_0_n", 3, "-mat_0_eta_max", 1e4, "-snes_rtol", 1e-10, "-snes_max_it", 200] + MUMPS
plain, tiny = channel(law, 16), channel(law + ["-mat_0_strain_rate_min", 1e-9], 16)
a, b = plain["diagnostics"], tiny["diagnostics"]
check(abs(a["u_max_exact"] - b["u_max_exact"]) < 1e-9 * a["u_max_exact"] and abs(a["u_L2"] - b["u_L2"]) < 1e-6 * a["u_L2"],
      f"rate floor 1e-9: the computed profile is the closed form (u_max {a['u_max_exact']:.10e}, {b['u_max_exact']:.10e})")
for floor in (0.02, 0.1):
    runs = [channel(law + ["-mat_0_strain_rate_min", floor], my) for my in (16, 32, 64)]
    errors = [r["diagnostics"]["u_L2"] for r in runs]
    s = slope([1 / 16, 1 / 32, 1 / 64], errors)
    umax = runs[0]["diagnostics"]["u_max_exact"]
    print(f"rate floor {floor}: u_max {umax:.4e}, u_L2 " + ", ".join(f"{e:.3e}" for e in errors) + f", slope {s:.2f}, "
          f"SNES iterations {runs[-1].get('nonlinear_iterations')}")
    check(1.8 <= s <= 2.3 and errors[-1] < 1e-3 * umax and umax > 2 * a["u_max_exact"],
          f"rate floor {floor}: second order to the regularised profile (slope {s:.2f}, u_max {umax:.4e})")


def monitored(args):
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        p = subprocess.run(command(BASE + ["-my", 64, "-summary", summary, "-output_every", 0, "-snes_monitor"] + args), env=ENV,
                           capture_output=True, text=True)
        norms = [float(m.group(1)) for m in re.finditer(r"SNES Function norm ([0-9.eE+-]+)", p.stdout)]
        # A phase boundary (Picard, then Newton: two SNES solves) repeats the norm it starts from.
        norms = [x for k, x in enumerate(norms) if k == 0 or x != norms[k - 1]]
        import json
        return json.load(open(summary)), norms


law = ["-mat_0_n", 3, "-mat_0_eta_max", 1e4, "-snes_rtol", 1e-9] + MUMPS
picard, pn = monitored(law)
newton, nn = monitored(law + NEWTON)
dp, dn = picard["diagnostics"]["u_L2"], newton["diagnostics"]["u_L2"]
rates = [pn[k + 1] / pn[k] for k in range(len(pn) // 2, len(pn) - 1)]
print(f"n = 3: Picard {len(pn) - 1} iterations (late reduction per iteration {min(rates):.3f}-{max(rates):.3f}), "
      f"Newton {len(nn) - 1}: " + ", ".join(f"{x:.1e}" for x in nn))
umax = newton["diagnostics"]["u_max_exact"]
check(abs(dp - dn) < 1e-6 * umax, f"Picard and Newton: the same solution (errors to the closed form {dp:.8e}, {dn:.8e}; u_max {umax:.3e})")
check(len(pn) - 1 >= 20 and all(0.5 < r < 0.8 for r in rates), f"Picard: linear, about 1 - 1/n = 0.67 per iteration ({len(pn) - 1} iterations)")
# Quadratic: the order log(r2/r1) / log(r1/r0) of consecutive reductions, above the round-off
# floor of the matrix-free products (|F| ~ 1e-13 here).
import math
above = [r for r in nn if r > 1e-11]
order = [math.log(above[k + 2] / above[k + 1]) / math.log(above[k + 1] / above[k]) for k in range(len(above) - 2)]
check(len(nn) - 1 <= 12 and max(order) > 1.8, f"Newton: {len(nn) - 1} iterations, largest convergence order {max(order):.2f} (> 1.8)")

# The assembled consistent tangent (-nonlinear_jacobian newton: Picard steps until |F| falls by
# 1e-2, then Newton): the same answer, quadratic at the end, and on the layered n = 5 law (where
# Picard contracts slowly) far fewer iterations than Picard.
assembled, an = monitored(law + ["-nonlinear_jacobian", "newton"])
da = assembled["diagnostics"]["u_L2"]
above = [r for r in an if r > 1e-11]
order = [math.log(above[k + 2] / above[k + 1]) / math.log(above[k + 1] / above[k]) for k in range(len(above) - 2)]
print("n = 3, assembled Newton: " + ", ".join(f"{x:.1e}" for x in an))
check(abs(dp - da) < 1e-6 * umax, f"Picard and assembled Newton: the same solution ({dp:.8e}, {da:.8e})")
# The last two orders above the floor are the Newton phase's (the first after the switch mixes
# a Picard reduction in and reads high).
check(len(an) - 1 <= 15 and min(order[-2:]) > 1.7, f"assembled Newton: {len(an) - 1} iterations, its last convergence orders "
      + ", ".join(f"{o:.2f}" for o in order[-2:]) + " (> 1.7)")
layered = ["-mat_0_n", 5, "-mat_0_eta", 10, "-mat_0_eta_s", 1, "-mat_0_eta_min", 2, "-mat_0_eta_max", 1e4, "-snes_rtol", 1e-10, "-snes_max_it", 200] + MUMPS
lp, lpn = monitored(layered)
ln, lnn = monitored(layered + ["-nonlinear_jacobian", "newton"])
print(f"layered n = 5: Picard {len(lpn) - 1} iterations, assembled Newton {len(lnn) - 1}")
check(abs(lp["diagnostics"]["u_L2"] - ln["diagnostics"]["u_L2"]) < 1e-6 * lp["diagnostics"]["u_max_exact"] and 2 * (len(lnn) - 1) < len(lpn) - 1,
      f"layered n = 5: Newton ({len(lnn) - 1}) at most half Picard's iterations ({len(lpn) - 1}), the same solution")

tight = ["-mat_0_n", 3, "-mat_0_eta_max", 1e4, "-snes_rtol", 1e-8]
one, two = (channel(tight, 32, ranks=r)["diagnostics"]["u_L2"] for r in (1, 2))
check(abs(one - two) < 1e-6 * umax, f"1 and 2 ranks, iterative default solver: u_L2 {one:.8e}, {two:.8e} (within 1e-6 u_max)")
one, two = (channel(tight + ["-nonlinear_jacobian", "newton"], 32, ranks=r)["diagnostics"]["u_L2"] for r in (1, 2))
check(abs(one - two) < 1e-6 * umax, f"assembled Newton, 1 and 2 ranks, iterative default solver: u_L2 {one:.8e}, {two:.8e}")


def refused(args, names, what):
    p = subprocess.run(command(BASE + ["-my", 16, "-output_every", 0] + args), env=ENV, capture_output=True, text=True)
    errors = [l for l in (p.stdout + p.stderr).splitlines() if "lamina: error:" in l]
    check(p.returncode != 0 and len(errors) == 1 and all(n in errors[0] for n in names) and "PETSC ERROR" not in p.stdout + p.stderr,
          f"{what}: {errors}")


refused(["-mat_0_n", 0], ["-mat_0_n"], "n = 0")
refused(["-mat_0_n", 3, "-nonlinear_newton_switch", 2], ["-nonlinear_newton_switch"], "Newton switch above 1")
refused(["-mat_0_n", -1], ["-mat_0_n"], "n = -1")
refused(["-mat_0_n", 3, "-mat_0_eta_min", 10, "-mat_0_eta_max", 5], ["-mat_0_eta_min", "-mat_0_eta_max"], "eta_min > eta_max")
refused(["-scene", "fold", "-mat_2_n", 3, "-mat_2_mu", 100], ["-mat_2_n"], "power law with elasticity")
refused(["-scene", "fold", "-mat_2_n", 3, "-mat_2_thickness", 0.02], ["-mat_2_n"], "power law with couple stresses")
with tempfile.TemporaryDirectory() as tmp:
    summary = os.path.join(tmp, "s.json")
    p = subprocess.run(command(BASE + ["-my", 16, "-output_every", 0, "-summary", summary, "-mat_0_n", 3, "-mat_0_eta_max", 1e4, "-snes_max_it", 2] + MUMPS),
                       env=ENV, capture_output=True, text=True)
    errors = [l for l in (p.stdout + p.stderr).splitlines() if "lamina: error:" in l]
    import json
    status = json.load(open(summary))["status"] if os.path.exists(summary) else None
    check(p.returncode != 0 and len(errors) == 1 and "step 0" in errors[0] and "DIVERGED" in errors[0] and status == "failed",
          f"SNES not converged: one line naming the step and the reason, summary {status!r}: {errors}")
finish()
