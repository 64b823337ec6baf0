"""The stiff-strip velocity preconditioner (issue 27; src/stokes/strips.cpp): -stokes_velocity_strips
makes the velocity split a multiplicative PCCOMPOSITE of the BoomerAMG cycle and an exact (LU)
solve on each rank's stiff-element strips (PCASM, one ring of overlap).
- Fig. 6b at 64 x 32, first solve: the velocity block alone (GMRES to 1e-6, one outer iteration)
  needs at most 0.6 times the iterations of one V-cycle; the whole solve with the strips
  (symmetric) and H by LU needs at most 0.5 times the default's outer iterations; both growth
  rates are within 1e-5 of MUMPS at rtol 1e-12 (at rtol 1e-10 the iterative solves leave 2e-6:
  the system's conditioning), on 1 and 2 ranks (counts within 1.15x);
- a 3-step Fig. 6b run completes with the default's answer;
- case 1 to 40% shortening with a strip contrast of 3: the strips are rebuilt as the layer moves
  (10 or more times), the iteration count stays within 1.6x of the first solve's, and the
  amplification is the default solver's to 1e-4;
- the sinker at contrast 1e6 (64^2): fewer outer iterations than the default;
- the velocity multigrid (-stokes_velocity_mg_levels, and input/solvers/multigrid.opts with its
  automatic levels): Fig. 6b's growth rate within 1e-6 of MUMPS on 1 and 2 ranks, the sinker's
  vrms;
- bad input: strips where no element is stiff, or a contrast <= 1; multigrid levels the mesh
  cannot coarsen (given or automatic), with Q2-P1, or with the strips: one line naming the option."""
import json
import os
import subprocess
import tempfile

from lamina_test import ENV, SOURCE, check, command, finish, run

fig6b = ["-options_file", os.path.join(SOURCE, "input", "paper", "uniform", "fig6b.opts"), "-mx", 64, "-my", 32, "-max_steps", 0]
SYM = ["-stokes_velocity_strips", "-stokes_fieldsplit_u_pc_composite_type", "symmetric_multiplicative"]
HLU = ["-stokes_fieldsplit_phi_p_rotation_pc_type", "lu", "-stokes_fieldsplit_phi_p_rotation_pc_factor_mat_solver_type", "mumps"]


def velocity_iterations(extra, ranks):
    opts = fig6b + ["-stokes_fieldsplit_u_ksp_type", "gmres", "-stokes_fieldsplit_u_ksp_rtol", "1e-6", "-stokes_fieldsplit_u_ksp_max_it", 200,
                    "-stokes_fieldsplit_u_ksp_converged_reason", "-stokes_ksp_max_it", 1, "-output_every", 0] + extra
    proc = subprocess.run(command(opts, ranks), env=ENV, capture_output=True, text=True)
    lines = [l for l in proc.stdout.splitlines() if "stokes_fieldsplit_u_ solve converged" in l]
    return int(lines[0].split()[-1]) if lines else 10 ** 6


counts = {}
lu = run(fig6b + ["-options_file", os.path.join(SOURCE, "input", "solvers", "cosserat_direct.opts"), "-stokes_ksp_rtol", 1e-12], ranks=2)
gref = lu["diagnostics"]["growth_rate"][0]
for ranks in (1, 2):
    plain, strips = velocity_iterations([], ranks), velocity_iterations(["-stokes_velocity_strips"], ranks)
    check(strips <= 0.6 * plain, f"[{ranks}] Fig. 6b velocity block: {strips} GMRES iterations with the strips, {plain} with one V-cycle")
    d = run(fig6b + ["-stokes_ksp_rtol", 1e-10], ranks=ranks)
    s = run(fig6b + ["-stokes_ksp_rtol", 1e-10] + SYM + HLU, ranks=ranks)
    gd, gs = d["diagnostics"]["growth_rate"][0], s["diagnostics"]["growth_rate"][0]
    counts[ranks] = s["stokes_iterations"][0]
    check(s["stokes_iterations"][0] <= 0.5 * d["stokes_iterations"][0] and abs(gs - gref) < 1e-5 * gref and abs(gd - gref) < 1e-5 * gref,
          f"[{ranks}] Fig. 6b first solve: {s['stokes_iterations'][0]} outer iterations with strips and H by LU, {d['stokes_iterations'][0]} default; "
          f"growth rates {gs:.8f}, {gd:.8f}, MUMPS {gref:.8f}")
check(max(counts.values()) <= 1.15 * min(counts.values()), f"1 and 2 ranks: {counts}")
steps = fig6b[:-1] + [3, "-stokes_ksp_rtol", 1e-10]
a, b = run(steps, ranks=2), run(steps + SYM + HLU, ranks=2)
ga, gb = a["diagnostics"]["growth_rate"][-1], b["diagnostics"]["growth_rate"][-1]
check(b["status"] == "complete" and abs(ga - gb) < 1e-5 * ga, f"3 Fig. 6b steps with strips: growth rate {gb:.8f} against {ga:.8f}, iterations {b['stokes_iterations']}")
# The strips follow a moving layer: case 1 to 40% shortening at a contrast of 3 moves elements
# at the layer's edges in and out of the strips, and PCASM is rebuilt (PCReset) each time.
case1 = ["-options_file", os.path.join(SOURCE, "input", "paper", "case1_q2.opts"), "-mx", 64, "-my", 32]
with tempfile.TemporaryDirectory() as tmp:
    summary = os.path.join(tmp, "s.json")
    proc = subprocess.run(command(case1 + ["-stokes_velocity_strips", "-stokes_strip_contrast", 3, "-info", ":pc", "-output_every", 0, "-summary", summary], 2),
                          env=ENV, capture_output=True, text=True)
    rebuilt = sum("stiff strips rebuilt" in l for l in proc.stdout.splitlines())
    moving = json.load(open(summary))
fixed = run(case1, ranks=2)
am, af = [r["diagnostics"]["amplitude"]["mid"] for r in (moving, fixed)]
its = moving["stokes_iterations"]
check(proc.returncode == 0 and moving["status"] == "complete" and rebuilt >= 10 and max(its) <= 1.6 * its[0],
      f"case 1 to 40% with the strips: rebuilt {rebuilt} times, iterations {its[0]} ... {max(its)}")
check(abs(am[-1] / am[0] - af[-1] / af[0]) < 1e-4 * af[-1] / af[0], f"case 1 at 40%: amplification {am[-1] / am[0]:.6f} with the strips, {af[-1] / af[0]:.6f} default")
sinker = ["-scene", "sinker", "-mx", 64, "-my", 64, "-sinker_eta1", 1e6, "-stokes_ksp_rtol", 1e-6]
d, s = run(sinker, ranks=2), run(sinker + ["-stokes_velocity_strips"], ranks=2)
check(s["stokes_iterations"][0] < d["stokes_iterations"][0] and abs(s["diagnostics"]["vrms"] - d["diagnostics"]["vrms"]) < 1e-5 * d["diagnostics"]["vrms"],
      f"sinker 1e6, 64^2: {s['stokes_iterations'][0]} iterations with the strips, {d['stokes_iterations'][0]} default")
# The geometric multigrid on the velocity split (-stokes_velocity_mg_levels, PCMG with the DMDA
# interpolation and Galerkin coarse operators): the same Fig. 6b answer as MUMPS on 1 and 2
# ranks, and the sinker's.
for ranks, mg in ((1, ["-stokes_velocity_mg_levels", 4]), (2, ["-options_file", os.path.join(SOURCE, "input", "solvers", "multigrid.opts")])):
    g = run(fig6b + ["-stokes_ksp_rtol", 1e-10] + mg, ranks=ranks)
    gg = g["diagnostics"]["growth_rate"][0]
    check(abs(gg - gref) < 1e-6 * gref and g["stokes_iterations"][0] < 400,
          f"[{ranks}] Fig. 6b with the velocity multigrid: growth rate {gg:.8f} against MUMPS {gref:.8f}, {g['stokes_iterations'][0]} iterations")
m = run(sinker + ["-stokes_velocity_mg_levels", 5], ranks=2)
check(abs(m["diagnostics"]["vrms"] - d["diagnostics"]["vrms"]) < 1e-5 * d["diagnostics"]["vrms"] and m["stokes_iterations"][0] < 200,
      f"sinker 1e6, 64^2, velocity multigrid: {m['stokes_iterations'][0]} iterations, vrms {m['diagnostics']['vrms']:.8e} against {d['diagnostics']['vrms']:.8e}")
for args, option in ((["-scene", "sinker", "-mx", 16, "-my", 16, "-sinker_eta1", 1, "-stokes_velocity_strips"], "-stokes_velocity_strips"),
                     (["-scene", "sinker", "-mx", 64, "-my", 32, "-stokes_velocity_mg_levels", 6], "-stokes_velocity_mg_levels"),
                     (["-scene", "sinker", "-element", "q2p1", "-stokes_velocity_mg_levels", 2], "-stokes_velocity_mg_levels"),
                     (["-scene", "sinker", "-mx", 6, "-my", 6, "-stokes_velocity_mg"], "-stokes_velocity_mg"),
                     (["-scene", "sinker", "-stokes_velocity_mg_levels", 2, "-stokes_velocity_strips"], "-stokes_velocity_mg_levels"),
                     (["-scene", "sinker", "-mx", 16, "-my", 16, "-stokes_velocity_strips", "-stokes_strip_contrast", 1], "-stokes_strip_contrast")):
    proc = subprocess.run(command(args + ["-output_every", 0], 2), env=ENV, capture_output=True, text=True)
    lines = [l for l in (proc.stdout + proc.stderr).splitlines() if l.startswith("lamina: error")]
    check(proc.returncode != 0 and len(lines) == 1 and option in lines[0], f"{' '.join(map(str, args))}: refused ({lines[:1]})")
finish()
