"""The second-order element (issue 26, item 4): -element q2p1, biquadratic (triquadratic) velocity
with a discontinuous linear pressure.
- 2-D manufactured solution (mms, 8^2 ... 64^2): velocity L2 slope >= 2.8, pressure L2 >= 1.8, on 1
  and 2 ranks, which agree to the solver tolerance; 3-D (4^3, 6^3, 8^3, 2 ranks) the same slopes;
- solcx (a viscosity jump of 1e6 on an element edge; 16^2, 32^2, 64^2): the same slopes, errors
  below Q1-P0's at twice the resolution (the same velocity nodes), and fewer iterations;
- the sinker at contrast 1e2, 1e4, 1e6 (32^2, against Q1-P0 at 64^2): its vrms within 1% of
  Q1-P0's, at most 60 iterations where Q1-P0 takes over 100;
- fletcher (an interface-conforming deformed mesh) at least as close to the thick-plate formula
  as Q1-P0 on the same mesh; a particle scene (rayleigh_taylor) runs;
- the output grid holds every node and the pressure sampled at the centres of each element's
  2^dim sub-cells (its cells), which ParaView opens;
- couple stresses (the Cosserat simple shear, closed form of doc/theory.md): the rotation field
  on the Q2 nodes, tied to the director spin through a P1 multiplier (the pressure's space).
  V_bar and the centre rotation converge at order >= 3.5 (measured 4.0) over my = 6, 12, 24,
  with errors below Q1-P0's at twice the elements; no locking: within 1e-5 of the closed form for
  P_bar = 1e-2 ... 1e8 on 4 x 6 (Q1-P0 at 8 x 12: 3e-5); the default AMG solver (the rotation
  Schur preconditioner on the P1 multipliers) at most 40 iterations over P_bar 1 ... 1e8 on 1 and
  2 ranks; the Maxwell bending correspondence (5, 5, 1, 1, 1 times the viscous V_bar) with
  particles as quadrature points to 3e-4; Fig. 6b at 32 x 16 on a layer-fitted mesh, AMG and
  MUMPS agree; case3_cs (elastic couple stresses) on the layer-following mesh runs its correctors
  to convergence and gives one answer on 1 and 2 ranks;
- bad input: an unknown element; q2p1 with a plain penalty or the full penalty rule; an elastic
  couple-stress material with Gauss points: one line naming the option."""
import os
import shutil
import subprocess
import tempfile

import h5py
import json

from lamina_test import ENV, SOURCE, check, command, finish, run, slope

Q2 = ["-element", "q2p1"]


def errors(scene, meshes, ranks=1, extra=(), dim=2):
    out = []
    for m in meshes:
        z = ["-mz", m] if dim == 3 else []
        out.append(run(["-scene", scene, "-mx", m, "-my", m] + z + list(extra), ranks=ranks))
    return out


meshes = (8, 16, 32, 64)
for ranks in (1, 2):
    r = errors("mms", meshes, ranks, Q2 + ["-stokes_ksp_rtol", 1e-12])
    u, p = [x["diagnostics"]["u_L2"] for x in r], [x["diagnostics"]["p_L2"] for x in r]
    su, sp = slope([1 / m for m in meshes], u), slope([1 / m for m in meshes], p)
    print(f"mms 2-D, {ranks} rank(s): u_L2 " + ", ".join(f"{e:.3e}" for e in u) + f" ({su:.2f}), p_L2 " + ", ".join(f"{e:.3e}" for e in p) +
          f" ({sp:.2f}), iterations {[x['stokes_iterations'][0] for x in r]}")
    check(su >= 2.8 and sp >= 1.8, f"mms 2-D, {ranks} rank(s): slopes u {su:.2f} >= 2.8, p {sp:.2f} >= 1.8")
    if ranks == 1:
        one = r
    else:
        worst = max(abs(a["diagnostics"][k] - b["diagnostics"][k]) / a["diagnostics"][k] for a, b in zip(one, r) for k in ("u_L2", "p_L2"))
        check(worst < 1e-6, f"mms 2-D: 1 and 2 ranks agree (largest relative difference {worst:.1e})")

m = one[-1]["memory_bytes"]  # the estimate per element counts Q2-P1's denser rows (doc/performance.md)
check(m["peak_per_rank"] < m["estimate_per_rank"] < 2.5 * m["peak_per_rank"],
      f"mms 64^2: memory estimate {m['estimate_per_rank'] / 1e6:.0f} MB per rank, peak {m['peak_per_rank'] / 1e6:.0f} MB")

m3 = (4, 6, 8)
r = errors("mms", m3, 2, Q2 + ["-stokes_ksp_rtol", 1e-10], dim=3)
u, p = [x["diagnostics"]["u_L2"] for x in r], [x["diagnostics"]["p_L2"] for x in r]
su, sp = slope([1 / m for m in m3], u), slope([1 / m for m in m3], p)
print(f"mms 3-D: u_L2 " + ", ".join(f"{e:.3e}" for e in u) + f" ({su:.2f}), p_L2 " + ", ".join(f"{e:.3e}" for e in p) + f" ({sp:.2f})")
check(su >= 2.8 and sp >= 1.8, f"mms 3-D: slopes u {su:.2f} >= 2.8, p {sp:.2f} >= 1.8")

sc = (16, 32, 64)
q2 = errors("solcx", sc, 2, Q2)
q1 = errors("solcx", [2 * m for m in sc], 2)
u, p = [x["diagnostics"]["u_L2"] for x in q2], [x["diagnostics"]["p_L2"] for x in q2]
su, sp = slope([1 / m for m in sc], u), slope([1 / m for m in sc], p)
for a, b, m in zip(q2, q1, sc):
    print(f"solcx q2p1 {m}^2: u_L2 {a['diagnostics']['u_L2']:.3e}, p_L2 {a['diagnostics']['p_L2']:.3e}, {a['stokes_iterations'][0]} its; "
          f"q1p0 {2 * m}^2: u_L2 {b['diagnostics']['u_L2']:.3e}, p_L2 {b['diagnostics']['p_L2']:.3e}, {b['stokes_iterations'][0]} its")
    check(a["diagnostics"]["u_L2"] < b["diagnostics"]["u_L2"] and a["diagnostics"]["p_L2"] < b["diagnostics"]["p_L2"] and
          a["stokes_iterations"][0] < b["stokes_iterations"][0], f"solcx {m}^2: q2p1 more accurate and fewer iterations than q1p0 at {2 * m}^2")
check(su >= 2.8 and sp >= 1.8, f"solcx: slopes u {su:.2f} >= 2.8, p {sp:.2f} >= 1.8")

for contrast in (1e2, 1e4, 1e6):
    a = run(["-scene", "sinker", "-mx", 32, "-my", 32, "-sinker_eta1", contrast] + Q2, ranks=2)
    b = run(["-scene", "sinker", "-mx", 64, "-my", 64, "-sinker_eta1", contrast], ranks=2)
    va, vb = a["diagnostics"]["vrms"], b["diagnostics"]["vrms"]
    print(f"sinker {contrast:g}: q2p1 32^2 vrms {va:.6e}, {a['stokes_iterations'][0]} its; q1p0 64^2 vrms {vb:.6e}, {b['stokes_iterations'][0]} its")
    check(abs(va - vb) < 0.01 * vb and a["stokes_iterations"][0] <= 60 and b["stokes_iterations"][0] > 100,
          f"sinker {contrast:g}: vrms as q1p0's, {a['stokes_iterations'][0]} iterations (q1p0 {b['stokes_iterations'][0]})")

f2, f1 = run(["-scene", "fletcher"] + Q2, ranks=2), run(["-scene", "fletcher"], ranks=2)
e2, e1 = abs(f2["diagnostics"]["q_relative_error"]), abs(f1["diagnostics"]["q_relative_error"])
check(e2 <= e1 and e2 < 1e-3, f"fletcher: q2p1 {e2:.1e} of the thick-plate rate, q1p0 {e1:.1e}")
rt = run(["-scene", "rayleigh_taylor", "-mx", 16, "-my", 16, "-max_steps", 3] + Q2, ranks=2)
check(rt["particles_lost"] == 0 and rt["status"] == "complete", "rayleigh_taylor with q2p1 runs, no particle lost")

with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "out")
    subprocess.run(command(["-scene", "mms", "-mx", 8, "-my", 4, "-output_dir", out] + Q2, 2), env=ENV, check=True, capture_output=True)
    with h5py.File(os.path.join(out, "mms_00000.h5")) as h5:
        X, P = h5["/mesh/coordinates"][...], h5["/fields/pressure"][...]
    check(X.shape == (9, 17, 2) and P.shape == (8, 16), f"output: nodes {X.shape[:2]}, pressure {P.shape} (the 2 x 2 sub-cells)")
    if shutil.which("pvbatch"):
        proc = subprocess.run(["pvbatch", os.path.join(SOURCE, "scripts", "paraview_check.py"), os.path.join(out, "mms.xdmf")], capture_output=True, text=True,
                              timeout=300)
        lines = [l for l in proc.stdout.splitlines() if l.startswith("PARAVIEW_REPORT ")]
        block = json.loads(lines[0][len("PARAVIEW_REPORT "):])["blocks"][0] if lines else {}
        rng = block.get("cell_arrays", {}).get("pressure", {}).get("range", [0, 0])
        check(block.get("cells") == 128 and abs(rng[0] - P.min()) < 1e-12 and abs(rng[1] - P.max()) < 1e-12, f"ParaView: {block.get('cells')} cells, pressure {rng}")

# Couple stresses: the Cosserat simple shear against its closed form.
mumps = os.path.join(SOURCE, "input", "solvers", "mumps.opts")
shear = ["-scene", "cosserat_shear", "-director_fixed", "-options_file", mumps, "-stokes_ksp_rtol", "1e-10", "-cosserat_shear_eta_ratio", 100,
         "-cosserat_shear_penalty_bar", 100]
mys = (6, 12, 24)
q2 = [run(shear + ["-mx", 4, "-my", my] + Q2)["diagnostics"] for my in mys]
q1 = [run(shear + ["-mx", 4, "-my", 2 * my])["diagnostics"] for my in mys]
for key in ("V_bar", "phi_bar"):
    e2 = [abs(d[key] - d[key + "_closed_form"]) for d in q2]
    e1 = [abs(d[key] - d[key + "_closed_form"]) for d in q1]
    s = slope([1 / m for m in mys], e2)
    print(f"cosserat_shear {key}: q2p1 " + ", ".join(f"{e:.2e}" for e in e2) + f" (slope {s:.2f}); q1p0 at 2 my " + ", ".join(f"{e:.2e}" for e in e1))
    check(s >= 3.5 and all(a < b for a, b in zip(e2, e1)), f"cosserat_shear {key}: q2p1 order {s:.2f}, below q1p0 at twice the elements")
locked = []
for e in range(-2, 9, 2):
    d = run(["-scene", "cosserat_shear", "-mx", 4, "-my", 6, "-director_fixed", "-options_file", mumps, "-stokes_ksp_rtol", "1e-8",
             "-cosserat_shear_penalty_bar", 10.0 ** e] + Q2)["diagnostics"]
    locked.append(abs(d["V_bar"] - d["V_bar_closed_form"]))
check(max(locked) < 1e-5, f"cosserat_shear P_bar 1e-2 ... 1e8: q2p1 within {max(locked):.1e} of the closed form (no locking)")
for ranks in (1, 2):
    its = {}
    for e in (0, 4, 8):
        r = run(["-scene", "cosserat_shear", "-mx", 4, "-my", 6, "-director_fixed", "-cosserat_shear_penalty_bar", 10.0 ** e, "-stokes_ksp_rtol", "1e-8"] + Q2,
                ranks=ranks)
        its[e] = r["stokes_iterations"][0]
        check(abs(r["diagnostics"]["V_bar"] - r["diagnostics"]["V_bar_closed_form"]) < 1e-5, f"[{ranks}] q2p1 AMG, P_bar 1e{e}: V_bar in {its[e]} iterations")
    check(max(its.values()) <= 40, f"[{ranks}] q2p1 AMG iterations over P_bar 1 ... 1e8: {its}")
maxwell = ["-scene", "cosserat_shear", "-mx", 4, "-my", 6, "-director_fixed", "-cosserat_shear_penalty_bar", 1e8, "-cosserat_shear_tau", 1e-6,
           "-dt_elastic", 0.25, "-dt", 0.25, "-max_steps", 4, "-stokes_ksp_rtol", "1e-12", "-quadrature", "particles"] + Q2
viscous = run(maxwell + ["-cosserat_shear_mu", 0])["diagnostics"]["V_bar"]
for ranks in (1, 2):
    ratios = [v / viscous for v in run(maxwell + ["-cosserat_shear_mu", 2], ranks=ranks)["diagnostics"]["V_bar_series"]]
    err = max(abs(r - x) / x for r, x in zip(ratios, [5, 5, 1, 1, 1]))
    check(err < 3e-4, f"[{ranks}] q2p1 Maxwell bending: V_bar / viscous = {', '.join(f'{r:.6f}' for r in ratios)} (5, 5, 1, 1, 1 to {err:.1e})")
fig6b = ["-options_file", os.path.join(SOURCE, "input", "paper", "uniform", "fig6b.opts"), "-mx", 32, "-my", 16, "-fold_layer_elements", 8, "-max_steps", 0] + Q2
amg = run(fig6b + ["-stokes_ksp_rtol", "1e-8"], ranks=2)
lu = run(fig6b + ["-options_file", os.path.join(SOURCE, "input", "solvers", "cosserat_direct.opts"), "-stokes_ksp_rtol", "1e-10"], ranks=2)
ga, gl = amg["diagnostics"]["growth_rate"][0], lu["diagnostics"]["growth_rate"][0]
check(abs(ga - gl) < 1e-5 * gl, f"Fig. 6b 32 x 16 fitted, q2p1: AMG {ga:.7f} ({amg['stokes_iterations'][0]} iterations), MUMPS {gl:.7f}")

# Elastic couple stresses on the layer-following mesh (case3_cs, 32 x 16): after one step a few
# layer particles sit in the elements beside the fitted interfaces, whose rotation rows they
# alone reach. Unheld, those rows left null modes: the step-2 corrector jumped by |du|/|u| = 14
# and never converged, and 1 and 2 ranks disagreed by O(1). Held (StokesSystem::
# holdUnsupportedRotation), the correctors converge and the ranks agree.
case3 = ["-options_file", os.path.join(SOURCE, "input", "paper", "case3_cs.opts"), "-mx", 32, "-my", 16, "-fold_layer_share", 0.5, "-max_steps", 6,
         "-stokes_ksp_rtol", 1e-10] + Q2
c1, c2 = run(case3, ranks=1), run(case3, ranks=2)
a1, a2 = c1["diagnostics"]["amplitude"]["mid"][-1], c2["diagnostics"]["amplitude"]["mid"][-1]
check(abs(a1 / a2 - 1) < 1e-7, f"case3_cs q2p1 32 x 16 following, 6 steps: amplitude {a1:.10f} (1 rank), {a2:.10f} (2 ranks)")

for args, option in ((["-scene", "mms", "-element", "q3p2"], "-element"), (["-scene", "cosserat_shear"] + Q2 + ["-cosserat_penalty_form", "penalty"], "-cosserat_penalty_form"),
                     (["-scene", "cosserat_shear"] + Q2 + ["-cosserat_penalty_quadrature", "full"], "-cosserat_penalty_quadrature"),
                     (["-scene", "cosserat_shear", "-cosserat_shear_mu", 2, "-dt_elastic", 0.25] + Q2, "-quadrature")):
    proc = subprocess.run(command(args + ["-output_every", 0], 1), env=ENV, capture_output=True, text=True)
    lines = [l for l in (proc.stdout + proc.stderr).splitlines() if l.startswith("lamina: error")]
    check(proc.returncode != 0 and len(lines) == 1 and option in lines[0], f"{' '.join(map(str, args))}: refused ({lines[:1]})")
finish()
