#!/usr/bin/python3
"""The layer-aware velocity preconditioner (issue 27): outer iterations and Stokes time
(KSPSetUp + PCSetUp + KSPSolve of -log_view) of the default solver against the stiff-strip
variants and MUMPS, in A B C ... order within each repeat, the same case options on all sides
(a preset's options come first on the command line). Medians over --repeat runs.

Variants:
  default      the default fieldsplit (one BoomerAMG V-cycle on the velocity)
  strips       -stokes_velocity_strips: multiplicative PCCOMPOSITE (AMG, then LU on each rank's
               stiff strips, PCASM with one ring of overlap)
  strips_sym   the same, symmetric multiplicative (AMG, strips, AMG)
  h_lu         the rotation Schur preconditioner's H by a MUMPS LU (issue 27, step 1)
  strips_h_lu  strips_sym and h_lu
  gmg          input/solvers/multigrid.opts: PCMG on the DMDA hierarchy (Galerkin, Chebyshev/SOR),
               its levels down to 4 elements in the shortest direction
  mumps        input/solvers/cosserat_direct.opts (couple-stress cases) or mumps.opts
  wbfbt        -stokes_schur_pre wbfbt: the weighted BFBt Schur preconditioner (step 4), one
               BoomerAMG V-cycle on the velocity, two on K = B C^-1 B^T
  wbfbt_gmg    wbfbt with the velocity multigrid (multigrid.opts)
  wbfbt_strips wbfbt with the symmetric strips

Sections (default: fig6b sinker):
  fig6b    first solve at 128 x 64, 256 x 128, 512 x 256, 2 ranks; each variant's growth rate
           beside a MUMPS reference at rtol 1e-12 (the error the iterative solve leaves)
  steps    fig6b 128 x 64 and 256 x 128 over 20 steps, 2 ranks: median / max per solve
  sinker   contrast 1e2 ... 1e8, 64^2 ... 512^2 (--max-mesh), rtol 1e-6, 2 ranks
  fig6a    first solve and 20 steps at 128 x 64 and 256 x 128
  folds    fig6a and case 3 (case3_q10) over 20 steps at 128 x 64 ... 512 x 256: median / max
           iterations per solve (Stokes s of the run), default and gmg
  steps512 fig6b 512 x 256 over 20 steps: strips_h_lu against mumps (Stokes s of the run)
  ranks    fig6b 256 x 128 first solve on 1, 2, 4, 8, 16 ranks (oversubscribed: counts only),
           default, gmg and strips_h_lu
Usage: scripts/bench/strips.py [section ...] [--repeat N] [--max-mesh 512] [--variants a,b,...]"""
import json
import os
import statistics
import sys
import tempfile

from common import LAMINA, ROOT, run_logged

args = sys.argv[1:]


def opt(name, default):
    return type(default)(args[args.index(name) + 1]) if name in args else default


repeat, max_mesh = opt("--repeat", 3), opt("--max-mesh", 512)
only = opt("--variants", "").split(",") if "--variants" in args else None  # a subset, e.g. default,gmg,mumps
sections = [a for i, a in enumerate(args) if not a.startswith("--") and not (i and args[i - 1].startswith("--"))] or ["fig6b", "sinker"]
PAPER = os.path.join(ROOT, "input", "paper")
SOLVERS = os.path.join(ROOT, "input", "solvers")
SYM = ["-stokes_velocity_strips", "-stokes_fieldsplit_u_pc_composite_type", "symmetric_multiplicative"]
HLU = ["-stokes_fieldsplit_phi_p_rotation_pc_type", "lu", "-stokes_fieldsplit_phi_p_rotation_pc_factor_mat_solver_type", "mumps"]
VARIANTS = {"default": [], "strips": ["-stokes_velocity_strips"], "strips_sym": SYM, "h_lu": HLU, "strips_h_lu": SYM + HLU,
            "mumps": ["-options_file", os.path.join(SOLVERS, "cosserat_direct.opts")], "mumps_plain": ["-options_file", os.path.join(SOLVERS, "mumps.opts")],
            "gmg": ["-options_file", os.path.join(SOLVERS, "multigrid.opts")]}
WBFBT = ["-stokes_schur_pre", "wbfbt"]
VARIANTS.update({"wbfbt": WBFBT, "wbfbt_gmg": VARIANTS["gmg"] + WBFBT, "wbfbt_strips": SYM + WBFBT})


def run(options, ranks):
    """(iterations per solve, Stokes seconds, summary) of one run."""
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        _, _, _, top = run_logged([LAMINA] + options + ["-output_every", "0", "-summary", summary], ranks)
        with open(summary) as f:
            s = json.load(f)
    return s["stokes_iterations"], top.get("KSPSolve", 0) + top.get("PCSetUp", 0) + top.get("KSPSetUp", 0), s


def pick(variants):
    return [v for v in variants if only is None or v in only]


def compare(base, variants, ranks=2):
    """Each variant's (iterations, median Stokes s, last summary), the runs interleaved."""
    times = {v: [] for v in variants}
    last = {}
    for _ in range(repeat):
        for v in variants:
            try:
                its, t, s = run(VARIANTS[v] + base, ranks)
            except RuntimeError as e:  # a solve that does not converge is a result, not a crash
                print(f"<!-- {v} failed: {str(e).splitlines()[1] if len(str(e).splitlines()) > 1 else e} -->", flush=True)
                its, t, s = [None], float("nan"), None
            times[v].append(t)
            last[v] = (its, s)
    return {v: (last[v][0], statistics.median(times[v]), last[v][1]) for v in variants}


def table(title, first, variants):
    print(f"\n## {title}\n")
    print(f"| {first} | " + " | ".join(variants) + " |\n|---|" + "---|" * len(variants))


def paper(name):  # Fig. 6b: the paper's set-up (uniform Q1-P0, default solver), the problem measured here
    return ["-options_file", os.path.join(PAPER, "uniform" if name == "fig6b" else "", name + ".opts")]


def meshes():
    return [(mx, mx // 2) for mx in (128, 256, 512) if mx <= max_mesh]


if "fig6b" in sections:
    variants = pick(["default", "strips", "strips_sym", "h_lu", "strips_h_lu", "gmg", "mumps"])
    table("fig6b first solve, 2 ranks: iterations (Stokes s), growth-rate error against MUMPS at rtol 1e-12", "mesh", variants)
    for mx, my in meshes():
        base = paper("fig6b") + ["-mx", str(mx), "-my", str(my), "-max_steps", "0"]
        _, _, ref = run(VARIANTS["mumps"] + base + ["-stokes_ksp_rtol", "1e-12"], 2)
        g = ref["diagnostics"]["growth_rate"][0]
        r = compare(base, variants)
        cells = [f"{r[v][0][0]} ({r[v][1]:.2f}; {abs(r[v][2]['diagnostics']['growth_rate'][0] - g) / g:.0e})" for v in variants]
        print(f"| {mx} x {my} | " + " | ".join(cells) + " |", flush=True)

if "steps" in sections:
    variants = pick(["default", "strips_h_lu", "mumps"])
    table("fig6b 20 steps, 2 ranks: median / max iterations per solve (Stokes s of the run)", "mesh", variants)
    for mx, my in meshes()[:2]:
        r = compare(paper("fig6b") + ["-mx", str(mx), "-my", str(my), "-max_steps", "20"], variants)
        cells = [f"{statistics.median(r[v][0]):.0f} / {max(r[v][0])} ({r[v][1]:.1f})" for v in variants]
        print(f"| {mx} x {my} | " + " | ".join(cells) + " |", flush=True)

if "sinker" in sections:
    variants = pick(["default", "strips", "strips_sym", "gmg", "wbfbt", "wbfbt_gmg", "wbfbt_strips"])
    sizes = [n for n in (64, 128, 256, 512) if n <= max_mesh]
    print("\n## sinker first solve, rtol 1e-6, 2 ranks: iterations (Stokes s) for " + ", ".join(variants) + "\n")
    print("| eta1/eta0 | " + " | ".join(f"{n}^2" for n in sizes) + " |\n|---|" + "---|" * len(sizes))
    for contrast in ("1e2", "1e4", "1e6", "1e8"):
        cells = []
        for n in sizes:
            r = compare(["-scene", "sinker", "-sinker_eta1", contrast, "-mx", str(n), "-my", str(n), "-stokes_ksp_rtol", "1e-6"], variants)
            cells.append(" \\| ".join("fail" if r[v][0][0] is None else f"{r[v][0][0]} ({r[v][1]:.2f})" for v in variants))
        print(f"| {contrast} | " + " | ".join(cells) + " |", flush=True)

if "fig6a" in sections:
    variants = pick(["default", "strips", "strips_sym"])
    print("\n## fig6a, 2 ranks: first solve iterations (Stokes s); 20 steps median / max (Stokes s)\n")
    print("| mesh | run | " + " | ".join(variants) + " |\n|---|---|" + "---|" * len(variants))
    for mx, my in meshes()[:2]:
        for steps in ("0", "20"):
            r = compare(paper("fig6a") + ["-mx", str(mx), "-my", str(my), "-max_steps", steps], variants)
            cells = [f"{statistics.median(r[v][0]):.0f} / {max(r[v][0])} ({r[v][1]:.2f})" for v in variants]
            print(f"| {mx} x {my} | {steps} steps | " + " | ".join(cells) + " |", flush=True)

if "folds" in sections:
    variants = pick(["default", "gmg"])
    print("\n## fig6a and case 3, 20 steps, 2 ranks: median / max iterations per solve (Stokes s of the run)\n")
    print("| case | mesh | " + " | ".join(variants) + " |\n|---|---|" + "---|" * len(variants))
    for case in ("fig6a", "case3_q10"):
        for mx, my in meshes():
            r = compare(paper(case) + ["-mx", str(mx), "-my", str(my), "-max_steps", "20"], variants)
            cells = ["fail" if r[v][0][0] is None else f"{statistics.median(r[v][0]):.0f} / {max(r[v][0])} ({r[v][1]:.1f})" for v in variants]
            print(f"| {case} | {mx} x {my} | " + " | ".join(cells) + " |", flush=True)

if "steps512" in sections:
    variants = pick(["strips_h_lu", "mumps"])
    table("fig6b 512 x 256, 20 steps, 2 ranks: median / max iterations per solve (Stokes s of the run)", "mesh", variants)
    r = compare(paper("fig6b") + ["-mx", "512", "-my", "256", "-max_steps", "20"], variants)
    cells = ["fail" if r[v][0][0] is None else f"{statistics.median(r[v][0]):.0f} / {max(r[v][0])} ({r[v][1]:.1f})" for v in variants]
    print("| 512 x 256 | " + " | ".join(cells) + " |", flush=True)

if "ranks" in sections:
    counts = (1, 2, 4, 8, 16)
    print("\n## fig6b 256 x 128 first solve: iterations on " + ", ".join(map(str, counts)) + " ranks (oversubscribed)\n")
    print("| variant | " + " | ".join(map(str, counts)) + " |\n|---|" + "---|" * len(counts))
    for v in pick(["default", "gmg", "strips_h_lu"]):
        cells = []
        for ranks in counts:
            its, _, _ = run(VARIANTS[v] + paper("fig6b") + ["-mx", "256", "-my", "128", "-max_steps", "0"], ranks)
            cells.append(str(its[0]))
        print(f"| {v} | " + " | ".join(cells) + " |", flush=True)
