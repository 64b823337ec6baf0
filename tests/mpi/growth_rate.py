"""Linear-stability tool scripts/growth_rate.py (doc/growth-rate.md), against closed forms, an
independent physical limit, an independent discretisation and the fletcher scene:
- Fletcher's thick-plate formula (benchmarks.md section 5) to 1e-10, R = 10, 100, 1000 at six
  wavelengths, and its maximum for R = 100 (lambda/H = 16.55, q = 24.47);
- Biot's thin plate, q = 4 (R - 1) k^2 / ((R/3 + B) k^4 + 4 k), approached at Biot's dominant
  wavenumber k = (6/R)^(1/3) as R grows, at second order in k (isotropic; layered eta/eta_s = 10
  frozen and advected; with couple stresses B), and Biot's dominant wavelength;
- a stack of N alternating isotropic sublayers (each interface a material line, so its normal
  is advected) converges at second order to the advected model of the equivalent layered layer
  (arithmetic-mean eta, harmonic-mean eta_s), and not to the frozen one;
- large k h (lambda/H down to 0.01): the advected rate rises monotonically to the internal-
  buckling bound 4 (eta/eta_s - 1), the seeded one settles, the shooting's sub-step is immaterial;
- Chebyshev collocation of the fourth-order equation for W (a different formulation and
  discretisation, QZ for all eigenvalues) agrees to 1e-5 for the frozen, advected and seeded
  problems, and has no eigenvalue above the shooting's root (nothing missed by the scan);
- the fletcher scene (its director is the normal of the perturbed interfaces across the whole
  layer: the tool's "seeded" state) within 1% (and within 0.3%) of the tool at lambda/H = 20,
  10, 5, isotropic R = 100 and layered R = 10, eta/eta_s = 10, 64 x 128 on 2 ranks; 1 and 2
  ranks agree; at lambda/H = 1 (amplitude 1e-5 H: the finite-amplitude error is ~1e4 A^2
  relative there) the error falls at second order to below 5e-4, and the FE is far closer to
  the seeded state than to the advected normal mode;
- bad input gives one error line and exit status 2."""
import math
import os
import subprocess
import sys

from lamina_test import run, check, finish, slope, SOURCE

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import growth_rate as g  # noqa: E402

TOOL = os.path.join(SOURCE, "scripts", "growth_rate.py")


def fletcher(R, lam):
    k = 2 * math.pi / lam
    return 4 * k * R * (1 - R) / (2 * k * (R * R - 1) - (R + 1) ** 2 * math.exp(k) + (R - 1) ** 2 * math.exp(-k))


def rel(a, b):
    return abs(a - b) / abs(b)


# 1. Fletcher's thick plate (the frozen and advected models coincide for an isotropic layer).
worst = 0.0
for R in [10, 100, 1000]:
    for lam in [2, 5, 10, 16.55, 20, 50]:
        q = g.rate(g.single_stack(R), lam, "frozen")
        worst = max(worst, rel(q, fletcher(R, lam)))
check(worst < 1e-10, f"Fletcher thick plate, R = 10/100/1000, lambda/H = 2..50: largest relative difference {worst:.1e}")
lams = [10, 14, 16, 18, 20, 25]
d = g.dominant(lambda lam: g.single_stack(100), lams, [g.rate(g.single_stack(100), lam, "frozen") for lam in lams], "frozen")
print(f"R = 100: dominant lambda/H {d['lambda']:.4f}, q {d['q']:.4f}")
check(d["bracketed"] and abs(d["lambda"] - 16.55) < 5e-3 and abs(d["q"] - 24.47) < 5e-3, "R = 100: maximum at lambda/H = 16.55, q = 24.47")

# 2. Biot's thin plate, the limit R -> infinity at k = (6/R)^(1/3).
Rs = [1e3, 1e4, 1e5, 1e6]
for label, make, model in [
        ("isotropic", lambda R: g.single_stack(R), "frozen"),
        ("layered r = 10, frozen", lambda R: g.single_stack(R, 10), "frozen"),
        ("layered r = 10, advected", lambda R: g.single_stack(R, 10), "advected"),
        ("couple stresses t = H, frozen", lambda R: g.Stack([g.Layer(1, R, R / 10, t=1.0)]), "frozen"),
        ("couple stresses t = H, advected", lambda R: g.Stack([g.Layer(1, R, R / 10, t=1.0)]), "advected")]:
    errs, ks = [], []
    for R in Rs:
        st = make(R)
        k = (6 / R) ** (1 / 3)
        B = st.layers[0].B
        biot = 4 * (R - 1) * k * k / ((R / 3 + B) * k ** 4 + 4 * k)
        errs.append(rel(g.rate(st, 2 * math.pi / k, model), biot))
        ks.append(k)
    s = slope(ks, errs)
    print(f"Biot, {label}: relative deviation " + ", ".join(f"{e:.2e}" for e in errs) + f" (R = 1e3..1e6), slope {s:.2f} in k")
    check(1.8 < s < 2.2 and errs[-1] < 1e-3, f"Biot thin plate, {label}: second order in k, {errs[-1]:.1e} at R = 1e6")
R = 1e6
lb = 2 * math.pi * (R / 6) ** (1 / 3)
lams = [lb * f for f in (0.8, 0.9, 1.0, 1.1, 1.2)]
d = g.dominant(lambda lam: g.single_stack(R), lams, [g.rate(g.single_stack(R), lam, "frozen") for lam in lams], "frozen")
check(rel(d["lambda"], lb) < 5e-3, f"Biot's dominant wavelength 2 pi (R/6)^(1/3) = {lb:.2f} H at R = 1e6: tool {d['lambda']:.2f}")

# 3a. Many thin isotropic sublayers: the layering is a set of material lines.
e1, e2 = 10 + math.sqrt(90), 10 - math.sqrt(90)  # mean 10, harmonic mean 1
for lam in [1.0, 5.0]:
    k = 2 * math.pi / lam
    qa = g.rate(g.single_stack(10, 10), lam, "advected")
    qf = g.rate(g.single_stack(10, 10), lam, "frozen")
    errs = []
    for N in [16, 32, 64]:
        st = g.Stack([g.Layer(1.0 / N, e1 if i % 2 == 0 else e2) for i in range(N)])
        errs.append(rel(g.frozen_modes(st, k)[0][0].real, qa))
    print(f"sublayers, lambda/H {lam}: advected {qa:.6f} (frozen {qf:.6f}); N = 16, 32, 64: relative difference " +
          ", ".join(f"{e:.2e}" for e in errs))
    if lam == 1.0:
        check(errs[-1] < 2e-2 and errs[0] / errs[1] > 3 and errs[1] / errs[2] > 3,
              f"sublayers -> advected at second order in 1/N (lambda/H = 1: {errs[-1]:.1e} at N = 64)")
    else:
        check(errs[-1] < 5e-5, f"sublayers -> advected (lambda/H = 5: {errs[-1]:.1e} at N = 64; frozen differs by {rel(qf, qa):.0%})")

# 2b. Large k h: R = 10, eta/eta_s = 10 down to lambda/H = 0.01 (k h = 628; the layer's fast
# solutions grow by e^3900 across it): the advected rate rises monotonically to the internal-
# buckling bound 4 (eta/eta_s - 1) = 36, the seeded one settles, and halving the shooting's
# sub-step changes nothing.
st = g.single_stack(10, 10)
lams = [1, 0.1, 0.03, 0.01]
qa = [g.rate(st, lam, "advected") for lam in lams]
qs = [g.rate(st, lam, "seeded") for lam in lams]
g._Shooter.STEP = 3.0
qs_half = g.rate(st, 0.01, "seeded")
g._Shooter.STEP = 6.0
print("large k h, advected: " + ", ".join(f"{q:.5f}" for q in qa) + "; seeded: " + ", ".join(f"{q:.6f}" for q in qs))
check(all(b > a for a, b in zip(qa, qa[1:])) and 36 - 0.1 < qa[-1] < 36, f"large k h: advected rises to the bound 36 ({qa[-1]:.4f} at lambda/H = 0.01)")
check(rel(qs[-1], qs[-2]) < 1e-4 and rel(qs_half, qs[-1]) < 1e-10, f"large k h: seeded settles ({qs[-2]:.6f}, {qs[-1]:.6f}), sub-step halved: {rel(qs_half, qs[-1]):.0e}")

# 3b. Chebyshev collocation, N = 32 per layer.
worst, above = 0.0, 0.0
for R, r in [(100, 1), (10, 10), (100, 10)]:
    for lam in [10, 5, 2, 1]:
        k = 2 * math.pi / lam
        st = g.single_stack(R, r)
        for model in ["frozen", "advected"]:
            q = g.rate(st, lam, model)
            c = g.collocation_rates(st, k, model, 32)
            worst = max(worst, rel(c[0].real, q))
            above = max(above, abs(c[0].imag) / q)
        stw = g.single_stack(R, r, "free", 1.0, lam)
        at, _ = g.seeded_rates(stw, k)
        cs = g.collocation_seeded(stw, k, 32)
        worst = max(worst, max(rel(cs[i], at[i]) for i in at))
check(worst < 1e-5 and above < 1e-8, f"collocation (N = 32) vs shooting, frozen/advected/seeded, 12 cases: largest relative difference {worst:.1e}; "
      "the largest collocation eigenvalue is real and is the shooting's root")

# 4. The fletcher scene: q of the state it seeds (director = interface normal across the layer).
mumps = ["-options_file", SOURCE + "/input/solvers/mumps.opts"]
for R, es in [(100, 100), (10, 1)]:
    for lam in [20, 10, 5]:
        tool = g.rate(g.single_stack(R, R / es, "free", 1.0, lam), lam, "seeded")
        adv = g.rate(g.single_stack(R, R / es), lam, "advected")
        fe = run(["-scene", "fletcher", "-fletcher_R", R, "-fletcher_eta_s", es, "-fletcher_lambda", lam, "-mx", 64, "-my", 128,
                  "-fletcher_layer_elements", 16, "-stokes_ksp_rtol", 1e-11], ranks=2)["diagnostics"]["q"]
        e = (fe - tool) / tool
        print(f"fletcher R = {R}, eta_s = {es}, lambda/H {lam}: FE {fe:.5f}  tool (seeded) {tool:.5f}  advected {adv:.5f}  error {e:+.2e}")
        check(abs(e) < 1e-2 and abs(e) < 3e-3, f"fletcher R = {R}, eta_s = {es}, lambda/H = {lam}: within 1% (and 0.3%) of the tool")
tight = ["-scene", "fletcher", "-fletcher_R", 10, "-fletcher_eta_s", 1, "-fletcher_lambda", 5, "-mx", 32, "-my", 64,
         "-fletcher_layer_elements", 8, "-stokes_ksp_rtol", 1e-12]
one, two = run(tight, ranks=1)["diagnostics"]["q"], run(tight, ranks=2)["diagnostics"]["q"]
check(rel(one, two) < 1e-7, f"fletcher layered, 1 vs 2 ranks: {one:.9f} / {two:.9f}")
lam = 1.0
tool = g.rate(g.single_stack(10, 10, "free", 2.0, lam), lam, "seeded")
adv = g.rate(g.single_stack(10, 10, "free", 2.0, lam), lam, "advected")
errs, hs = [], []
for nL in [16, 32, 64]:
    fe = run(["-scene", "fletcher", "-fletcher_R", 10, "-fletcher_eta_s", 1, "-fletcher_lambda", lam, "-fletcher_depth", 2,
              "-fletcher_amplitude", 1e-5, "-mx", nL // 2, "-my", 2 * nL, "-fletcher_layer_elements", nL] + mumps, ranks=2)["diagnostics"]["q"]
    errs.append(rel(fe, tool))
    hs.append(1.0 / nL)
    print(f"fletcher layered, lambda/H = 1, {nL // 2} x {2 * nL} ({nL} across the layer): FE {fe:.6f}  tool (seeded) {tool:.6f}  "
          f"error {(fe - tool) / tool:+.2e}  (advected normal mode {adv:.4f})")
s = slope(hs, errs)
check(s > 1.8 and errs[-1] < 5e-4, f"fletcher layered, lambda/H = 1: error slope {s:.2f}, {errs[-1]:.1e} at 64 across the layer")
check(abs(fe - tool) < 0.02 * abs(adv - tool), "fletcher layered, lambda/H = 1: the FE measures the seeded state, not the advected mode")

# 5. Command line: results as JSON, one error line for bad input.
p = subprocess.run([sys.executable, TOOL, "single", "--R", "100", "--lam", "10", "16", "20", "--director", "frozen", "--json", "-"],
                   capture_output=True, text=True)
import json  # noqa: E402
out = json.loads(p.stdout) if p.returncode == 0 else {}
check(p.returncode == 0 and rel(out["models"]["frozen"]["q"][0], fletcher(100, 10)) < 1e-10, "CLI --json: q(lambda) as JSON")
for args in [["single", "--R", "-1", "--lam", "1"], ["single", "--R", "10", "--lam"], ["single", "--R", "nan", "--lam", "1"],
             ["single", "--R", "10", "--lam", "0"], ["stack", "--layers", "1,-2,1", "--lam", "1"], ["stack", "--layers", "", "--lam", "1"],
             ["stack", "--layers", "1,2,1,kappa=1", "--lam", "1"]]:
    p = subprocess.run([sys.executable, TOOL] + args, capture_output=True, text=True)
    lines = p.stderr.strip().splitlines()
    check(p.returncode == 2 and len(lines) == 1 and "error" in lines[0], f"bad input {' '.join(args)!r}: {lines[-1] if lines else '(nothing)'}")
finish()
