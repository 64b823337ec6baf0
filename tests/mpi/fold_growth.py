"""The fold scene's first solve against scripts/growth_rate.py, an independent computation of the
same linear problem (a semi-analytic shooting across the box's five layers; doc/growth-rate.md).

The scene reports seed_response: the mid-line's vertical velocity in the seeded cosine mode over
(seed amplitude x V/L). With -fold_perturb director the interfaces stay flat on element edges
(-my a multiple of 20 puts the layer's at y = 0.54, 0.66) and only the layering is tilted, as the
normal of y = A cos(q x) across the layer: the tool's solve_forced with the layer's material lines
displaced and the interfaces not. The FE then converges at second order to the tool (measured
slopes 1.9-2.4). The seed is 1e-3 h so the finite-amplitude term (4 r (A q)^2, doc/growth-rate.md
§8) is below 1e-5. Checked over 64 x 40, 128 x 80, 256 x 160 (MUMPS, 1 rank): slopes of the error
in [1.7, 2.7] and the Richardson value (4 q_h/2 - q_h) / 3 within 1% of the tool for
- case 1 (eta 10, eta_s 1) and case 2 (eta 100, eta_s 10) at q = 2 pi and 10 pi;
- a Fig. 6b-type couple-stress layer (eta 1000, eta_s 1, t = 0.024, P_bar = 1000) at q = 10 pi;
- a visco-elastic layer with two relaxation times (eta 100, mu 1e5; eta_s 10, mu_s 5e3): its
  stress-free first solve answers with the Maxwell effective viscosities eta mu dt_e /
  (eta + mu dt_e) per mode, computed here (dt_e = 0.002 L / V), not by Lamina.
The interface seed alone (-fold_perturb interfaces, the runs' 0.05 h: particles carry it, and a
sub-element displacement is resolved only through the particles' volume fractions, so the error
falls slowly and not monotonically; issue 26's cut cells) is checked within 5% at 256 x 160
(measured 1.1%). 1 and 2 ranks agree to 1e-8 (iterative default solver at rtol 1e-12).
A bug that drops or mis-signs the director seed, mis-scales the layered law or its Maxwell split,
or the compressible matrix, moves these by O(1) (doc/verification.md, "Mutation check")."""
import math
import os
import sys

from lamina_test import run, check, finish, slope, SOURCE

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import growth_rate as g  # noqa: E402

MUMPS = ["-options_file", os.path.join(SOURCE, "input", "solvers", "mumps.opts")]
MESHES = [(64, 40), (128, 80), (256, 160)]
DT_E = 0.002 * 2.0 / 10.0  # the fold's default elastic step 0.002 L / V


def tool(eta, eta_s, lam, perturb, t=0.0, pen=math.inf):
    """Mid-line W / (A V/L) of the seeded state: interfaces and/or the layer's lines displaced."""
    st = g.fold_stack(eta, eta_s, t=t, pen=pen)
    A = [1.0 if perturb != "director" else 0.0] * len(st.interfaces())
    phi = [1.0 if perturb != "interfaces" else 0.0] * len(st.seq)
    X = g.solve_forced(st, 2 * math.pi / lam, A, phi, [0.6])
    j = next(i for i in range(len(st.seq)) if 0.6 <= st.seq_top(i) + 1e-12 and st.seq[i].h > 0)
    # The displaced mid-line also moves with the background's vertical strain rate d.
    return X[("probe", 0.6)][1] + (st.d[j] if perturb != "director" else 0.0)


def response(args, mx, my, ranks=1, solver=MUMPS):
    s = run(["-scene", "fold", "-mx", mx, "-my", my, "-max_steps", 0] + args + solver, ranks=ranks)
    return s["diagnostics"]["seed_response"][0]


def effective(eta, mu):
    return eta * mu * DT_E / (eta + mu * DT_E)


SEED = ["-fold_perturb", "director", "-fold_amplitude", 1e-3]
cases = [
    ("case 1, q = 2 pi", ["-fold_q", 2], (10, 1, 1.0)),
    ("case 1, q = 10 pi", ["-fold_q", 10], (10, 1, 0.2)),
    ("case 2, q = 2 pi", ["-fold_q", 2, "-mat_2_eta", 100, "-mat_2_eta_s", 10], (100, 10, 1.0)),
    ("case 2, q = 10 pi", ["-fold_q", 10, "-mat_2_eta", 100, "-mat_2_eta_s", 10], (100, 10, 0.2)),
    ("couple stresses (Fig. 6b layer), q = 10 pi", ["-fold_q", 10, "-mat_2_eta", 1000, "-mat_2_eta_s", 1, "-mat_2_thickness", 0.024],
     (1000, 1, 0.2, 0.024, 1000.0)),
    ("Maxwell, two relaxation times, q = 10 pi",
     ["-fold_q", 10, "-mat_2_eta", 100, "-mat_2_eta_s", 10, "-mat_2_mu", 1e5, "-mat_2_mu_s", 5e3],
     (effective(100, 1e5), effective(10, 5e3), 0.2)),
]
for label, args, layer in cases:
    expect = tool(*layer[:3], "director", *layer[3:])
    qs = [response(args + SEED, mx, my) for mx, my in MESHES]
    errors = [abs(q - expect) for q in qs]
    rates = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    limit = (4 * qs[2] - qs[1]) / 3
    print(f"{label}: tool {expect:.5f}; FE " + ", ".join(f"{q:.5f}" for q in qs) + "; errors " +
          ", ".join(f"{e:.2e}" for e in errors) + f"; slopes {rates[0]:.2f}, {rates[1]:.2f}; Richardson {limit:.5f}")
    check(all(1.7 < r < 2.7 for r in rates), f"{label}: second order to the tool (slopes {rates[0]:.2f}, {rates[1]:.2f})")
    check(abs(limit - expect) < 0.01 * abs(expect), f"{label}: Richardson value {limit:.4f} within 1% of the tool's {expect:.4f}")

# The interface seed alone: the particles' volume fractions of a sub-element displacement.
expect = tool(10, 1, 1.0, "interfaces")
d = run(["-scene", "fold", "-mx", 256, "-my", 160, "-max_steps", 0, "-fold_q", 2, "-fold_perturb", "interfaces"] + MUMPS)["diagnostics"]
q, growth = d["seed_response"][0], d["growth_rate"][0]
check(abs(q - expect) < 0.05 * expect, f"case 1, q = 2 pi, interfaces seeded (0.05 h) at 256 x 160: {q:.4f} against the tool's {expect:.4f}")
# The reported growth rate divides by the tracers' measured mode amplitude, which starts at A.
check(abs(growth - q) < 1e-3 * q, f"growth_rate of the first solve {growth:.5f} is the seed response {q:.5f}")

# 1 and 2 ranks, the default iterative solver.
tight = ["-stokes_ksp_rtol", 1e-12]
one, two = (response(["-fold_q", 10] + SEED, 128, 80, ranks=r, solver=tight) for r in (1, 2))
check(abs(one - two) < 1e-8 * abs(one), f"case 1, q = 10 pi, 128 x 80: 1 and 2 ranks agree ({one:.10f}, {two:.10f})")
finish()
