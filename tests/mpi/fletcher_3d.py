"""Fletcher's growth rate in 3-D (issue 28; doc/theory.md section 10, "A mode (kx, ky) in 3-D"):
the fletcher scene with -mz > 0, the layer in x-y, perturbed by A cos(kx x) cos(ky y), in the
pure shear (-1, e_y, 1 - e_y), free slip on all six walls. The dynamic rate of a mode is the 2-D
one at |k| times the load it sees, (e_z - e_k) / 2, e_k the background rate along k:
- cylindrical (ky = 0, one element along y): the 3-D discrete solution is the 2-D one, so q
  equals the 2-D scene's to the solver tolerance (1e-8 relative) at two meshes, on 1 and 2 ranks;
  at 32 x 1 x 64 it is within 1% of Fletcher's formula, and a layered layer's (R = 10,
  eta/eta_s = 10) within 1% of scripts/growth_rate.py (seeded);
- dome modes under axisymmetric constriction (e_y = -1: the rate depends on |k| only) at three
  (kx, ky) pairs on 32^3: q within 1% of Fletcher's at |k| times the load 3/2, and within 2e-3 of
  the 2-D scene's at the same |k| and element counts (the same discretisation error);
- the direction dependence: a diagonal mode (kx = ky) in plane strain (e_y = 0) gets 3/4 of its
  cylindrical rate, in flattening (e_y = 1/2) 3/8, to 2e-3 of the 2-D scene times that load;
- a layered dome under constriction: two pairs with the same |k| agree to 1e-4;
- Q2-P1: the cylindrical 3-D q is the 2-D one (8 x 1 x 16), a dome at 8 x 8 x 16 is within 0.1%;
- power-law layers (n = 3; and a power-law matrix) in 3-D: the cylindrical q is the 2-D one to
  2e-8, with Picard and with Newton's 3-D consistent tangent, in the same SNES iterations. Not
  to the solver tolerance: the 2-D rate invariant removes trace/2, the 3-D one trace/3, so they
  differ by the square of Q1-P0's pointwise divergence (measured 1e-9 to 7.6e-9, the same
  with -snes_rtol 1e-10);
- bad input: -fletcher_lambda_y in 2-D, a negative -fletcher_lambda_y, -fletcher_strain_rate_y
  >= 1, a power-law Maxwell layer in the 3-D fold (-mat_2_n 3 -fold_De 1, refused in both
  dimensions): one line naming the option."""
import math
import os
import subprocess
import sys

from lamina_test import ENV, SOURCE, check, command, finish, lamina_lines, run

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import growth_rate as g  # noqa: E402

BASE = ["-scene", "fletcher"]


def q(args, ranks=2):
    return run(BASE + [str(a) for a in args], ranks=ranks)["diagnostics"]


def fletcher(R, lam):
    k = 2 * math.pi / lam
    return 4 * k * R * (1 - R) / (2 * k * (R * R - 1) - (R + 1) ** 2 * math.exp(k) + (R - 1) ** 2 * math.exp(-k))


def rel(a, b):
    return abs(a - b) / abs(b)


# Cylindrical: the 3-D solution is the 2-D one extruded along y.
for mx, mv in ((16, 32), (32, 64)):
    two_d = q(["-mx", mx, "-my", mv, "-stokes_ksp_rtol", 1e-12])["q"]
    for ranks in (1, 2):
        d = q(["-mx", mx, "-my", 1, "-mz", mv, "-stokes_ksp_rtol", 1e-12], ranks)
        check(rel(d["q"], two_d) < 1e-8, f"cylindrical {mx} x 1 x {mv}, {ranks} rank(s): q {d['q']:.10f} against the 2-D scene's {two_d:.10f}")
print(f"cylindrical 32 x 1 x 64: q {d['q']:.5f}, Fletcher {d['q_thick_plate']:.5f} ({d['q_relative_error']:+.2e})")
check(abs(d["q_relative_error"]) < 1e-2, f"cylindrical: within 1% of Fletcher's formula ({d['q_relative_error']:+.2e})")
layered = ["-fletcher_R", 10, "-fletcher_eta_s", 1, "-fletcher_lambda", 10]
ql = q(layered + ["-mx", 32, "-my", 1, "-mz", 64])["q"]
tool = g.rate(g.single_stack(10, 10, "free", 1.0, 10), 10, "seeded")
print(f"layered cylindrical (eta/eta_s = 10, lambda/H = 10): q {ql:.5f}, growth_rate.py (seeded) {tool:.5f}")
check(rel(ql, tool) < 1e-2, f"layered cylindrical: within 1% of growth_rate.py ({rel(ql, tool):.1e})")

# Power-law layers in 3-D: the extrusion again, with Picard and with Newton's 3-D consistent
# tangent (the same SNES iterates as in 2-D: the same count).
for label, extra in (("power-law layer, Picard", ["-fletcher_n", 3]), ("power-law layer and matrix, Picard", ["-fletcher_n", 3, "-fletcher_n_matrix", 3]),
                     ("power-law layer, Newton", ["-fletcher_n", 3, "-nonlinear_jacobian", "newton"])):
    tight = ["-mx", 16, "-stokes_ksp_rtol", 1e-12] + extra
    flat, solid = run(BASE + [str(a) for a in tight + ["-my", 32]], ranks=2), run(BASE + [str(a) for a in tight + ["-my", 1, "-mz", 32]], ranks=2)
    qf, qs = flat["diagnostics"]["q"], solid["diagnostics"]["q"]
    check(rel(qs, qf) < 2e-8 and solid["nonlinear_iterations"] == flat["nonlinear_iterations"],
          f"{label}, cylindrical 16 x 1 x 32: q {qs:.9f} against the 2-D {qf:.9f} ({rel(qs, qf):.1e}), SNES iterations {solid['nonlinear_iterations']} "
          f"and {flat['nonlinear_iterations']}")

# Q2-P1 (27-node hexahedra): the same extrusion, and a dome at 8 x 8 x 16.
q2 = ["-element", "q2p1", "-stokes_ksp_rtol", 1e-12]
two_d, d = q(q2 + ["-mx", 8, "-my", 16])["q"], q(q2 + ["-mx", 8, "-my", 1, "-mz", 16])["q"]
check(rel(d, two_d) < 1e-8, f"Q2-P1 cylindrical 8 x 1 x 16: q {d:.10f} against the 2-D scene's {two_d:.10f}")
d = q(["-element", "q2p1", "-mx", 8, "-my", 8, "-mz", 16, "-fletcher_lambda", 28.284271247461902, "-fletcher_lambda_y", 28.284271247461902,
       "-fletcher_strain_rate_y", -1])
print(f"Q2-P1 dome 8 x 8 x 16: q {d['q']:.5f}, Fletcher x 3/2 {d['q_thick_plate']:.5f} ({d['q_relative_error']:+.2e})")
check(abs(d["q_relative_error"]) < 1e-3, f"Q2-P1 dome: within 0.1% of Fletcher's at |k| x 3/2 ({d['q_relative_error']:+.2e})")

# Dome and oblique modes on 32^3, against the 2-D scene at |k| on 32 x 32.
M = ["-mx", 32, "-my", 32, "-mz", 32]
two_d = {}
for lam_x, lam_y, rate_y, load, formula in ((28.284271247461902, 28.284271247461902, -1, 1.5, True), (100 / 3, 25, -1, 1.5, True),
                                            (50, 37.5, -1, 1.5, True), (28.284271247461902, 28.284271247461902, 0, 0.75, False),
                                            (28.284271247461902, 28.284271247461902, 0.5, 0.375, False)):
    lam = 1 / math.hypot(1 / lam_x, 1 / lam_y)
    if round(lam, 9) not in two_d:
        two_d[round(lam, 9)] = q(["-fletcher_lambda", lam, "-mx", 32, "-my", 32])["q"]
    d = q(M + ["-fletcher_lambda", lam_x, "-fletcher_lambda_y", lam_y, "-fletcher_strain_rate_y", rate_y])
    ref = load * two_d[round(lam, 9)]
    print(f"lambda ({lam_x:.3f}, {lam_y:.3f}) = {lam:.3f} at |k|, e_y {rate_y:+}: q {d['q']:.5f}; 2-D scene x {load} {ref:.5f}; "
          f"Fletcher x {load} {d['q_thick_plate']:.5f} ({d['q_relative_error']:+.2e})")
    check(rel(d["q"], ref) < 2e-3, f"({lam_x:.2f}, {lam_y:.2f}), e_y {rate_y:+}: q is the 2-D rate at |k| times {load} ({rel(d['q'], ref):.1e})")
    check(rel(d["q_thick_plate"], load * fletcher(100, lam)) < 1e-12, f"the scene's prediction is Fletcher's at |k| times {load}")
    if formula:
        check(abs(d["q_relative_error"]) < 1e-2, f"({lam_x:.2f}, {lam_y:.2f}) constriction: within 1% of Fletcher's at |k| x 3/2 ({d['q_relative_error']:+.2e})")

# A layered dome under constriction: |k| alone sets the rate.
a, b = (q(M + layered[:4] + ["-fletcher_lambda", lx, "-fletcher_lambda_y", ly, "-fletcher_strain_rate_y", -1])["q"]
        for lx, ly in ((14.142135623730951, 14.142135623730951), (50 / 3, 12.5)))
check(rel(a, b) < 1e-4, f"layered dome, |k| = 2 pi / 10 at (1, 1) and (0.6, 0.8): q {a:.5f} and {b:.5f}")

for args, needle in ((["-mx", 4, "-my", 8, "-fletcher_lambda_y", 10], "-fletcher_lambda_y"), (["-mz", 8, "-fletcher_lambda_y", -1], "-fletcher_lambda_y"),
                     (["-mz", 8, "-fletcher_strain_rate_y", 1], "-fletcher_strain_rate_y"),
                     (["-scene", "fold", "-mx", 8, "-my", 8, "-mz", 4, "-mat_2_n", 3, "-fold_De", 1], "-mat_2_n")):
    p = subprocess.run(command(BASE + [str(a) for a in args] + ["-output_every", 0], 1), env=ENV, capture_output=True, text=True)
    lines = lamina_lines(p.stdout + p.stderr)
    check(p.returncode != 0 and len(lines) == 1 and needle in lines[0] and lines[0].startswith("lamina: error:"), f"bad input {' '.join(map(str, args))}: {lines[:1]}")
finish()
