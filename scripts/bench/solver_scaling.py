#!/usr/bin/python3
"""Iterative-solver scaling (issue 11): outer FGMRES iterations and Stokes time of the default
solver beside the earlier default (input/solvers/legacy.opts) and MUMPS LU, case by case, in A B
pairs in the same run, with the same options on both sides apart from the preset.

Sections (default: all):
  fig6b     couple-stress fold, first solve at 128 x 64, 256 x 128, 512 x 256: default and legacy
            on 1 rank, default and MUMPS (input/solvers/cosserat_direct.opts) on 2 ranks
  steps     fig6a, case 3 and fig6b over --steps steps (default 20): median / max iterations per solve
  sinker    sinker, contrast 1e2 ... 1e8 at 64^2 ... 512^2, rtol 1e-6, first solve
  rt        Rayleigh-Taylor 64^2: Gauss vs particle quadrature, median iterations over the run
  ranks     case 1 and fig6b at 256 x 128, first solve on 1, 2, 4, 8 ranks (oversubscribed)
Usage: scripts/bench/solver_scaling.py [section ...] [--repeat N] [--steps N] [--max-mesh 256]
Times are the inclusive KSPSetUp + PCSetUp + KSPSolve of -log_view (medians of --repeat runs).
A preset's options file comes first on the command line, so the case's own options (tolerance,
mesh) apply to both sides of a pair."""
import json
import os
import statistics
import sys
import tempfile

from common import LAMINA, ROOT, run_logged

args = sys.argv[1:]


def opt(name, default):
    return type(default)(args[args.index(name) + 1]) if name in args else default


repeat, steps, max_mesh = opt("--repeat", 1), opt("--steps", 20), opt("--max-mesh", 512)
sections = [a for a in args if not a.startswith("--") and not a.isdigit()] or ["fig6b", "steps", "sinker", "rt", "ranks"]
PAPER = os.path.join(ROOT, "input", "paper")
SOLVERS = os.path.join(ROOT, "input", "solvers")
PRESETS = {"default": [], "legacy": ["-options_file", os.path.join(SOLVERS, "legacy.opts")],
           "mumps": ["-options_file", os.path.join(SOLVERS, "cosserat_direct.opts")]}


class Stalled(list):
    """Iterations of a run that hit -stokes_ksp_max_it 2000: printed as 'stall'."""

    def __format__(self, spec):
        return "stall"


def solve(options, ranks=1):
    """(iterations per solve, Stokes seconds) of one run; medians over `repeat` runs of the time.
    A solve that does not converge in 2000 iterations gives ([stall], nan)."""
    times, its = [], None
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            summary = os.path.join(tmp, "s.json")
            try:
                _, _, _, top = run_logged([LAMINA] + options + ["-output_every", "0", "-summary", summary,
                                                                "-stokes_ksp_max_it", "2000"], ranks)
            except RuntimeError as e:
                if "did not converge" not in str(e):
                    raise
                return [Stalled([2000])], float("nan")
            with open(summary) as f:
                its = json.load(f)["stokes_iterations"]
        times.append(top.get("KSPSolve", 0) + top.get("PCSetUp", 0) + top.get("KSPSetUp", 0))
    return its, statistics.median(times)


def run_series(base, ranks):
    """'median / max (Stokes s)' of default and legacy over a whole run, A then B."""
    cells = []
    for preset in ("default", "legacy"):
        its, t = solve(PRESETS[preset] + base, ranks)
        cells.append(f"{statistics.median(its):.0f} / {max(its)} ({t:.1f})")
    return cells


def meshes(base=128):
    out, mx = [], base
    while mx <= max_mesh:
        out.append((mx, mx // 2))
        mx *= 2
    return out


def paper(name):  # Fig. 6b: the paper's set-up (uniform Q1-P0, default solver), the problem measured here
    return ["-options_file", os.path.join(PAPER, "uniform" if name == "fig6b" else "", name + ".opts")]


if "fig6b" in sections:
    print("\n## fig6b first solve (its, Stokes s)\n")
    print("| mesh | default 1 rank | legacy 1 rank | default 2 ranks | MUMPS 2 ranks |\n|---|---|---|---|---|")
    for mx, my in meshes():
        base = paper("fig6b") + ["-mx", str(mx), "-my", str(my), "-max_steps", "0"]
        cells = []
        for preset, ranks in (("default", 1), ("legacy", 1), ("default", 2), ("mumps", 2)):
            if preset == "legacy" and mx > 256:
                cells.append("-")
                continue
            its, t = solve(PRESETS[preset] + base, ranks)
            cells.append(f"{its[0]} ({t:.2f})")
        print(f"| {mx} x {my} | " + " | ".join(cells) + " |", flush=True)

if "steps" in sections:
    print(f"\n## {steps}-step runs, 2 ranks: median / max iterations per solve (Stokes s in all)\n")
    print("| case | mesh | default | legacy |\n|---|---|---|---|")
    for case in ("fig6a", "case3_q2", "fig6b"):
        for mx, my in meshes():
            cells = run_series(paper(case) + ["-mx", str(mx), "-my", str(my), "-max_steps", str(steps)], 2)
            print(f"| {case} | {mx} x {my} | " + " | ".join(cells) + " |", flush=True)

if "sinker" in sections:
    print("\n## sinker first solve, rtol 1e-6, 1 rank: its (Stokes s), default | legacy\n")
    sizes = [n for n in (64, 128, 256, 512) if n <= max_mesh]
    print("| eta1/eta0 | " + " | ".join(f"{n}^2" for n in sizes) + " |\n|---|" + "---|" * len(sizes))
    for contrast in ("1e2", "1e4", "1e6", "1e8"):
        cells = []
        for n in sizes:
            base = ["-scene", "sinker", "-sinker_eta1", contrast, "-mx", str(n), "-my", str(n), "-stokes_ksp_rtol", "1e-6"]
            a, ta = solve(base, 1)
            b, tb = solve(PRESETS["legacy"] + base, 1)
            cells.append(f"{a[0]} ({ta:.2f}) \\| {b[0]} ({tb:.2f})")
        print(f"| {contrast} | " + " | ".join(cells) + " |", flush=True)

if "rt" in sections:
    print("\n## Rayleigh-Taylor 64^2, 16 particles per element, 2 ranks, t = 0 ... 240, rtol 1e-6\n")
    print("| quadrature | default median / max (Stokes s) | legacy median / max (Stokes s) |\n|---|---|---|")
    for quad in ("gauss", "particles"):
        cells = run_series(["-scene", "rayleigh_taylor", "-mx", "64", "-my", "64", "-particles_per_cell_dim", "4", "-max_time", "240",
                            "-max_steps", "100000", "-stokes_ksp_rtol", "1e-6", "-quadrature", quad], 2)
        print(f"| {quad} | " + " | ".join(cells) + " |", flush=True)

if "ranks" in sections:
    print("\n## first solve at 256 x 128 on 1, 2, 4, 8 ranks: its (Stokes s)\n")
    print("| case | 1 | 2 | 4 | 8 |\n|---|---|---|---|---|")
    for case in ("case1_q2", "fig6b"):
        cells = []
        for ranks in (1, 2, 4, 8):
            its, t = solve(paper(case) + ["-mx", "256", "-my", "128", "-max_steps", "0"], ranks)
            cells.append(f"{its[0]} ({t:.2f})")
        print(f"| {case} | " + " | ".join(cells) + " |", flush=True)
