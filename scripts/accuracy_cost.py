#!/usr/bin/python3
"""The speed-accuracy trade, measured: regenerates doc/accuracy-cost.md and doc/img/accuracy_cost_*.png.

  scripts/accuracy_cost.py [--lamina build/lamina] [--repeats 3] [--quick] [--doc FILE] [--json FILE]

For each benchmark, every knob is varied alone from a base configuration, and each run's error is
taken against the reference that knob converges to, computed here, never typed in:
  fletcher   q (lambda/H = 20, R = 100) against Fletcher's thick-plate formula; solver knobs
             against the same mesh solved to rtol 1e-12;
  fold       paper case 2 at q = 2 pi, the mid-line amplification at 10% shortening: resolution
             against its Richardson extrapolation, every other knob against the run that is
             converged in that knob (finest step with -time_order 2, most particles, tightest rtol);
  fig6b      the couple-stress fold's first-solve growth rate (paper Fig. 6b): resolution against
             its Richardson extrapolation, penalty quadrature and solver against their converged run;
  ve_shear   the Maxwell simple shear sigma_xx(t = 1) against the exact corotational solution
             (an RK4 integration of its ODE at 20000 steps): the elastic step dt_e;
  rt         Rayleigh-Taylor (van Keken) vrms at t = 200 against -time_order 2 at the finest step.
Wall time is the median over --repeats runs (runs longer than 30 s once), memory the largest
process memory PETSc reports (-memory_view), all on 1 rank. Each benchmark gets its Pareto front
(error against wall time) and the recommendation per use is read off the fronts.
--quick runs a small subset (the ctest tests/mpi/accuracy_cost.py checks its claims) and writes
only --json."""
import argparse
import json
import math
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, OMPI_MCA_ess_singleton_isolated="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
LAMINA = os.path.join(ROOT, "build", "lamina")
REPEATS = 3


def lamina(args):
    """One configuration: the summary, the median wall time, the largest process memory (MB)."""
    walls, memory, summary = [], 0.0, None
    for rep in range(REPEATS):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "s.json")
            cmd = [LAMINA] + [str(a) for a in args] + ["-output_every", 0, "-summary", path, "-memory_view"]
            start = time.time()
            proc = subprocess.run([str(c) for c in cmd], env=ENV, capture_output=True, text=True)
            walls.append(time.time() - start)
            if proc.returncode != 0:
                raise RuntimeError("lamina failed: " + " ".join(str(c) for c in cmd) + "\n" + proc.stdout[-2000:] + proc.stderr[-2000:])
            with open(path) as f:
                summary = json.load(f)
            m = re.search(r"Maximum \(over computational time\) process memory:\s+total\s+([0-9.eE+]+)", proc.stdout)
            memory = max(memory, float(m.group(1)) / 1e6 if m else 0.0)
        if walls[-1] > 30:
            break
    return {"summary": summary, "wall": statistics.median(walls), "memory": memory, "runs": len(walls),
            "iterations": sum(summary.get("stokes_iterations", []))}


def richardson(hs, values):
    """The Richardson limit and the finest observed order (scripts/convergence.py, h halving).
    The limit is None unless the sequence is in its asymptotic range: the finest two orders must
    agree, which needs 4 meshes. Three meshes give an order but no reference, because a limit
    from a pre-asymptotic triplet is no result (Fig. 6b's 0.5 was one)."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    from convergence import extrapolate
    ex = extrapolate(values, hs[-2] / hs[-1])
    order = ex["orders"][-1] if ex["orders"][-1] is not None else float("nan")
    return (ex["limit"] if ex["asymptotic"] else None), order


def fletcher_formula(R, lam):
    k = 2 * math.pi / lam
    return 4 * k * R * (1 - R) / (2 * k * (R * R - 1) - (R + 1) ** 2 * math.exp(k) + (R - 1) ** 2 * math.exp(-k))


def maxwell_shear_xx(alpha=1.0, g=1.0, T=1.0, n=20000):
    w = g / 2  # s_dot = W s - s W - (s - 2 eta D) / alpha, eta = 1, 2 D12 = g (Jaumann)
    f = lambda s: [2 * w * s[2] - s[0] / alpha, -2 * w * s[2] - s[1] / alpha, w * (s[1] - s[0]) - (s[2] - g) / alpha]
    s, h = [0.0, 0.0, 0.0], T / n
    for _ in range(n):
        k1 = f(s)
        k2 = f([s[i] + h / 2 * k1[i] for i in range(3)])
        k3 = f([s[i] + h / 2 * k2[i] for i in range(3)])
        k4 = f([s[i] + h * k3[i] for i in range(3)])
        s = [s[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(3)]
    return s[0]


# Metrics of each benchmark from a summary.
def fletcher_q(s):
    return s["diagnostics"]["q"]


def fold_amplification(s):
    d = s["diagnostics"]
    return d["amplitude"]["mid"][-1] / d["amplitude"]["mid"][0]


def first_growth(s):
    return s["diagnostics"]["growth_rate"][0]


def sigma_xx(s):
    return s["diagnostics"]["sigma_xx"][-1]


def vrms(s):
    return s["diagnostics"]["vrms"][-1]


def study(benchmark, knob, metric, configs, reference, rows):
    """Runs configs [(label, args)], errors against reference (a number, or the label of the
    config that is converged in this knob), appends rows."""
    results = [(label, lamina(args)) for label, args in configs]
    values = {label: metric(r["summary"]) for label, r in results}
    ref = values[reference] if isinstance(reference, str) else reference
    for label, r in results:
        if isinstance(reference, str) and label == reference:
            continue
        rows.append({"benchmark": benchmark, "knob": knob, "setting": label, "value": values[label], "reference": ref,
                     "error": abs(values[label] - ref) / abs(ref), "wall": r["wall"], "memory": r["memory"],
                     "iterations": r["iterations"], "runs": r["runs"]})
        print(f"{benchmark:9s} {knob:16s} {label:28s} {values[label]:.8g}  error {rows[-1]['error']:.2e}  wall {r['wall']:.2f} s", flush=True)
    return values


def resolution_study(benchmark, metric, make, sizes, rows, exact=None):
    """Mesh sizes (h halving); error against `exact` or the Richardson limit of the three finest."""
    configs = [(f"{mx} x {my}", make(mx, my)) for mx, my in sizes]
    results = [(label, lamina(args)) for label, args in configs]
    values = [metric(r["summary"]) for _, r in results]
    hs = [1.0 / my for _, my in sizes]
    limit, order = richardson(hs, values) if exact is None else (exact, float("nan"))
    for (label, r), v in zip(results, values):
        # No mesh limit (e.g. a layered layer without couple stresses): no error to report.
        error = abs(v - limit) / abs(limit) if limit is not None else None
        rows.append({"benchmark": benchmark, "knob": "resolution", "setting": label, "value": v, "reference": limit,
                     "error": error, "wall": r["wall"], "memory": r["memory"], "iterations": r["iterations"], "runs": r["runs"], "order": order})
        print(f"{benchmark:9s} resolution       {label:28s} {v:.8g}  error {error}  wall {r['wall']:.2f} s", flush=True)
    return limit, order


def quadrature_studies(rows, notes):
    """Particle quadrature against the element average (and the nearest particle), each
    converged in the mesh: Fletcher's q (Gauss points see the exact geometry; particles sample
    it) against the formula, and paper case 1 (q = 2 pi) amplification at 40% shortening against
    each sequence's Richardson limit."""
    # (Fletcher has no particles: its Gauss points see the exact geometry of its deformed, conforming
    # mesh, and particles need a tensor-product mesh.) The same Schur preconditioner for all three
    # (the mass matrix, the default for folds; LSC does not converge on them).
    case1 = ["-options_file", os.path.join(ROOT, "input", "paper", "case1_q2.opts"), "-particles_per_cell_dim", 4, "-stokes_schur_pre", "mass"]
    sizes = [(32, 16), (64, 32), (128, 64)]
    for label, q in [("gauss average", ["-quadrature", "gauss", "-gauss_property", "average"]),
                     ("gauss nearest", ["-quadrature", "gauss", "-gauss_property", "nearest"]),
                     ("particles", ["-quadrature", "particles"])]:
        results = [lamina(case1 + ["-mx", mx, "-my", my] + q) for mx, my in sizes]
        values = [fold_amplification(r["summary"]) for r in results]
        limit, order = richardson([1.0 / my for _, my in sizes], values)
        notes[f"case1_40_{label}"] = {"limit": limit, "order": order, "values": values}
        for (mx, my), r, v in zip(sizes, results, values):
            rows.append({"benchmark": "case1 40%", "knob": f"quadrature: {label}", "setting": f"{mx} x {my}", "value": v, "reference": limit,
                         "error": abs(v - limit) / abs(limit) if limit is not None else None, "wall": r["wall"], "memory": r["memory"],
                         "iterations": r["iterations"], "runs": r["runs"], "order": order})
            print(f"case1 40% {label:16s} {mx} x {my}  {v:.8g}  limit {limit} (order {order:.2f})", flush=True)


def case1_linear_rate():
    """Paper case 1's first-solve growth rate from linear stability (scripts/growth_rate.py): the
    seeded state's total rate (d a/dt)/(a V/L) at the mid-line, q = 2 pi (doc/growth-rate.md §10)."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import growth_rate as g
    return 1 + g.seeded_rates(g.fold_stack(10, 1), 2 * math.pi / 1.0, [0.6])[1][0.6]


def quadrature_first_solve(rows, notes):
    """Particle quadrature against the element average and the nearest particle on paper case 1
    (q = 2 pi): the first solve's growth rate against linear stability's (the meshes alone do
    not converge monotonically here, and the 40% amplification needs 256 x 128 and more)."""
    case1 = ["-options_file", os.path.join(ROOT, "input", "paper", "case1_q2.opts"), "-particles_per_cell_dim", 4, "-stokes_schur_pre", "mass",
             "-max_steps", 0]
    exact = case1_linear_rate()
    notes["case1_first_linear"] = exact
    for label, q in [("gauss average", ["-quadrature", "gauss", "-gauss_property", "average"]),
                     ("gauss nearest", ["-quadrature", "gauss", "-gauss_property", "nearest"]),
                     ("particles", ["-quadrature", "particles"])]:
        for mx, my in [(64, 32), (128, 64), (256, 128)]:
            r = lamina(case1 + ["-mx", mx, "-my", my] + q)
            v = first_growth(r["summary"])
            rows.append({"benchmark": "case1 first solve", "knob": f"quadrature: {label}", "setting": f"{mx} x {my}", "value": v,
                         "reference": exact, "error": abs(v - exact) / exact, "wall": r["wall"], "memory": r["memory"],
                         "iterations": r["iterations"], "runs": r["runs"]})
            print(f"case1 first {label:16s} {mx} x {my}  {v:.8g}  linear {exact:.6g}  error {rows[-1]['error']:.2e}", flush=True)


def courant_study(rows):
    """The Courant number of the default step control, Rayleigh-Taylor vrms at t = 200, against
    -time_order 2 at dt = 0.25."""
    rt = ["-scene", "rayleigh_taylor", "-mx", 32, "-my", 32, "-rayleigh_taylor_end_time", 200, "-rayleigh_taylor_dt_max", 100,
          "-particles_min", 0, "-particles_per_cell_dim", 5, "-stokes_ksp_rtol", 1e-10]
    study("rt", "Courant number", vrms, [(f"courant {c:g}", rt + ["-courant", c]) for c in (1, 0.5, 0.25, 0.125)] +
          [("order 2, dt 0.25", rt + ["-courant", 1, "-time_order", 2, "-dt", 0.25])], "order 2, dt 0.25", rows)


def run_all(quick, only=None):
    rows, notes = [], {}
    if only == "quadrature":
        quadrature_studies(rows, notes)
        return rows, notes
    if only == "courant":
        courant_study(rows)
        return rows, notes
    if only == "quadrature_first":
        quadrature_first_solve(rows, notes)
        return rows, notes
    # --- Fletcher ---------------------------------------------------------------------------
    fl = ["-scene", "fletcher", "-fletcher_lambda", 20]
    exact = fletcher_formula(100, 20)
    sizes = [(8, 16), (16, 32), (32, 64)] if quick else [(16, 32), (32, 64), (64, 128), (128, 256)]
    resolution_study("fletcher", fletcher_q, lambda mx, my: fl + ["-mx", mx, "-my", my], sizes, rows, exact=exact)
    base = fl + ["-mx", 32, "-my", 64]
    rtols = [1e-4, 1e-8] if quick else [1e-4, 1e-6, 1e-8, 1e-10]
    study("fletcher", "solver rtol", fletcher_q, [(f"rtol {r:g}", base + ["-stokes_ksp_rtol", r]) for r in rtols] +
          [("rtol 1e-12", base + ["-stokes_ksp_rtol", 1e-12])], "rtol 1e-12", rows)
    if not quick:
        study("fletcher", "solver preset", fletcher_q,
              [(p, base + ["-options_file", os.path.join(ROOT, "input", "solvers", p + ".opts")]) for p in ("default", "mumps", "strong_amg")] +
              [("default, rtol 1e-12", base + ["-stokes_ksp_rtol", 1e-12])], "default, rtol 1e-12", rows)
    # --- Fold: paper case 2 at q = 2 pi, to 10% shortening -----------------------------------
    fold = ["-options_file", os.path.join(ROOT, "input", "paper", "case2_q2.opts"), "-max_shortening", 0.1, "-particles_per_cell_dim", 4]
    small = (32, 16) if quick else (64, 32)
    fb = fold + ["-mx", small[0], "-my", small[1]]
    if not quick:
        limit, order = resolution_study("fold", fold_amplification, lambda mx, my: fold + ["-mx", mx, "-my", my],
                                        [(32, 16), (64, 32), (128, 64), (256, 128)], rows)
        notes["fold_resolution"] = {"limit": limit, "order": order}
        study("fold", "particles/cell", fold_amplification,
              [(f"{p} x {p}", fb + ["-particles_per_cell_dim", p]) for p in (2, 3, 4, 6, 8)], "8 x 8", rows)
        # The scheme within a step only (the time error is the time-order study's).
        study("fold", "advection", fold_amplification, [("rk2", fb + ["-advection", "rk2"]), ("rk4", fb + ["-advection", "rk4"])], "rk4", rows)
    dts = [0.0004, 0.0002] if quick else [0.0004, 0.0002, 0.0001]
    study("fold", "time order, dt", fold_amplification,
          [(f"order {o}, dt {dt:g}", fb + ["-time_order", o, "-dt_max", dt]) for o in (1, 2) for dt in dts] +
          [("order 2, dt 2.5e-05", fb + ["-time_order", 2, "-dt_max", 0.000025])], "order 2, dt 2.5e-05", rows)
    if not quick:
        study("fold", "solver rtol", fold_amplification,
              [(f"rtol {r:g}", fb + ["-stokes_ksp_rtol", r]) for r in (1e-5, 1e-6, 1e-8)] + [("rtol 1e-11", fb + ["-stokes_ksp_rtol", 1e-11])],
              "rtol 1e-11", rows)
    # --- Fig. 6b: the couple-stress fold's first solve ---------------------------------------
    f6 = ["-options_file", os.path.join(ROOT, "input", "paper", "uniform", "fig6b.opts"), "-max_steps", 0]
    if not quick:
        resolution_study("fig6b", first_growth, lambda mx, my: f6 + ["-mx", mx, "-my", my], [(64, 32), (128, 64), (256, 128)], rows)
        b6 = f6 + ["-mx", 128, "-my", 64]
        study("fig6b", "penalty quadrature", first_growth,
              [("one_point", b6 + ["-cosserat_penalty_quadrature", "one_point"]), ("full", b6 + ["-cosserat_penalty_quadrature", "full"])],
              "full", rows)
        direct = ["-options_file", os.path.join(ROOT, "input", "solvers", "cosserat_direct.opts")]
        study("fig6b", "solver", first_growth,
              [("default (iterative)", b6), ("default, rtol 1e-6", b6 + ["-stokes_ksp_rtol", 1e-6]), ("cosserat_direct", b6 + direct),
               ("cosserat_direct, rtol 1e-12", b6 + direct + ["-stokes_ksp_rtol", 1e-12])], "cosserat_direct, rtol 1e-12", rows)
    # --- ve_shear: the elastic step ------------------------------------------------------------
    ve = ["-scene", "ve_shear", "-mx", 4, "-my", 8, "-ve_shear_V", 1, "-ve_shear_eta", 1, "-ve_shear_mu", 1, "-stress_rate", "jaumann",
          "-max_time", 1, "-stokes_ksp_rtol", 1e-12]
    dtes = [0.2, 0.1, 0.05] if quick else [0.2, 0.1, 0.05, 0.025]
    study("ve_shear", "dt_e", sigma_xx, [(f"dt_e {d:g}, dt = dt_e", ve + ["-dt_elastic", d, "-dt", d]) for d in dtes] +
          [(f"dt_e {d:g}, dt = dt_e/10", ve + ["-dt_elastic", d, "-dt", d / 10]) for d in dtes], maxwell_shear_xx(), rows)
    # --- Rayleigh-Taylor: time order -----------------------------------------------------------
    if not quick:
        rt = ["-scene", "rayleigh_taylor", "-mx", 32, "-my", 32, "-rayleigh_taylor_end_time", 200, "-rayleigh_taylor_dt_max", 100,
              "-courant", 1, "-particles_min", 0, "-particles_per_cell_dim", 5, "-stokes_ksp_rtol", 1e-10]
        study("rt", "time order, dt", vrms, [(f"order {o}, dt {d:g}", rt + ["-time_order", o, "-dt", d]) for o in (1, 2) for d in (4, 2, 1, 0.5)] +
              [("order 2, dt 0.25", rt + ["-time_order", 2, "-dt", 0.25])], "order 2, dt 0.25", rows)
    if not quick:
        courant_study(rows)
        quadrature_studies(rows, notes)
        quadrature_first_solve(rows, notes)
    return rows, notes


def pareto(points):
    """Indices of the points no other point beats in both wall time and error (a zero error, a
    run identical to its reference, is the reference's own accuracy: not a point)."""
    front = []
    for i, p in enumerate(points):
        if p["error"] is None or p["error"] <= 0:
            continue
        if not any(q["error"] is not None and q["error"] > 0 and ((q["wall"] <= p["wall"] and q["error"] < p["error"]) or (q["wall"] < p["wall"] and q["error"] <= p["error"])) for q in points):
            front.append(i)
    return sorted(front, key=lambda i: points[i]["wall"])


def plots(rows, img):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    benchmarks = sorted({r["benchmark"] for r in rows})
    cols = 4
    rows_ = (len(benchmarks) + cols - 1) // cols
    fig, axes = plt.subplots(rows_, cols, figsize=(4.2 * cols, 3.6 * rows_), squeeze=False)
    for ax in axes.flat[len(benchmarks):]:
        ax.axis("off")
    for ax, b in zip(axes.flat, benchmarks):
        pts = [r for r in rows if r["benchmark"] == b and r["error"] is not None and r["error"] > 0]
        for knob in sorted({r["knob"] for r in pts}):
            sel = [r for r in pts if r["knob"] == knob]
            ax.loglog([r["wall"] for r in sel], [r["error"] for r in sel], "o", ms=4, label=knob)
        front = [pts[i] for i in pareto(pts)]
        ax.loglog([r["wall"] for r in front], [r["error"] for r in front], "k-", lw=1, label="Pareto front")
        ax.set_title(b)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("relative error")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    path = os.path.join(img, "accuracy_cost_pareto.png")
    fig.savefig(path, dpi=110)
    return path


def machine():
    def out(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True).stdout.strip()
        except OSError:
            return "?"
    return {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "host": platform.node(), "cpus": os.cpu_count(),
            "petsc": out(["pkg-config", "--modversion", "PETSc"]), "commit": out(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"]),
            "kernel": platform.release()}


def recommendations(rows):
    """Per benchmark and use, a configuration: the error budget split evenly over the knobs that
    have measured errors (they add, to first order), and for each knob the cheapest setting whose
    own error fits its share (or, marked, the most accurate one measured). The estimate is the
    sum of the chosen settings' errors."""
    uses = [("quick look", 1e-1), ("paper figure", 1e-2), ("publication-grade convergence", 1e-3)]
    out = []
    for b in sorted({r["benchmark"] for r in rows}):
        knobs = sorted({r["knob"] for r in rows if r["benchmark"] == b and r["error"] is not None})
        for use, budget in uses:
            share, choice, total, met = budget / len(knobs), [], 0.0, True
            for knob in knobs:
                pts = [r for r in rows if r["benchmark"] == b and r["knob"] == knob and r["error"] is not None]
                ok = [r for r in pts if r["error"] <= share]
                pick = min(ok, key=lambda r: r["wall"]) if ok else min(pts, key=lambda r: r["error"])
                met = met and bool(ok)
                choice.append(f"{knob}: {pick['setting']}" + ("" if ok else " (best measured)"))
                total += pick["error"]
            out.append((b, use, budget, choice, total, met))
    return out


def write_doc(rows, notes, path, img, m=None):
    m = m or machine()
    lines = ["# Accuracy against cost", "",
             "Generated by `scripts/accuracy_cost.py` (do not edit by hand); " +
             f"{m['date']}, commit {m['commit']}, PETSc {m['petsc']}, {m['cpus']} cores ({m['host']}, Linux {m['kernel']}), 1 rank. "
             "The machine was shared with other work: wall times are medians of repeated runs (one run when it takes over 30 s) "
             "and compare within this report only.", "",
             "Each knob is varied alone from the benchmark's base configuration, and each error is relative, against the reference "
             "that knob converges to (the script's docstring says which: closed forms where they exist, otherwise the run converged "
             "in that knob, or the Richardson limit of the meshes). Memory is the largest process memory PETSc reports.", ""]
    for b in sorted({r["benchmark"] for r in rows}):
        lines += [f"## {b}", "", "| knob | setting | value | reference | error | wall [s] | memory [MB] | Stokes its |", "|---|---|---|---|---|---|---|---|"]
        for r in [r for r in rows if r["benchmark"] == b]:
            ref = f"{r['reference']:.8g}" if r["reference"] is not None else "no limit"
            err = f"{r['error']:.2e}" if r["error"] is not None else "-"
            lines.append(f"| {r['knob']} | {r['setting']} | {r['value']:.8g} | {ref} | {err} | {r['wall']:.2f} | {r['memory']:.0f} | {r['iterations']} |")
        orders = sorted({(r["knob"], r["order"]) for r in rows if r["benchmark"] == b and "order" in r and r["order"] == r["order"]})
        if orders:
            lines += ["", "Observed orders (Richardson, three finest meshes): " + ", ".join(f"{k} {o:.2f}" for k, o in orders) + "."]
        if any(r["reference"] is None for r in rows if r["benchmark"] == b):
            lines += ["", "\"no limit\": the three finest meshes do not converge (their differences do not shrink), so no error is "
                      "reported for them; the paper's layered layers without couple stresses have no short-wavelength cutoff "
                      "(doc/paper-comparison.md, mesh dependence)."]
        lines.append("")
    lines += ["## Pareto fronts", "", f"![pareto](img/{os.path.basename(plots(rows, img))})", "",
              "Each point varies one knob alone and its error is against that knob's own converged reference, so a front shows "
              "which knob buys accuracy cheapest, not the total error of a run (the knobs' errors add).", "",
              "## Recommendation per use", "",
              "The budget is split evenly over a benchmark's knobs; for each, the cheapest measured setting whose own error fits its "
              "share (\"best measured\" where none does); the estimate is the sum of their errors.", "",
              "| benchmark | use | error budget | settings | estimated error | budget met |", "|---|---|---|---|---|---|"]
    for b, use, budget, choice, total, met in recommendations(rows):
        lines.append(f"| {b} | {use} | {budget:g} | {'; '.join(choice)} | {total:.1e} | {'yes' if met else 'no'} |")
    lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    global LAMINA, REPEATS
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lamina", default=LAMINA)
    ap.add_argument("--repeats", type=int, default=REPEATS)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--doc", default=None, help="default doc/accuracy-cost.md (not with --quick)")
    ap.add_argument("--json", default=None, help="the rows as JSON")
    ap.add_argument("--from-json", nargs="+", default=None, help="write the doc from the rows of earlier --json files (no runs)")
    ap.add_argument("--only", choices=["quadrature", "courant", "quadrature_first"], default=None, help="run only these studies (the full report runs them too)")
    a = ap.parse_args()
    if a.repeats < 1:
        ap.error("--repeats must be at least 1")
    if not a.from_json and not os.access(a.lamina, os.X_OK):
        ap.error(f"--lamina: {a.lamina} is not an executable (build first)")
    LAMINA, REPEATS = a.lamina, a.repeats
    if a.from_json:
        rows, notes = [], {}
        for path in a.from_json:
            with open(path) as f:
                saved = json.load(f)
            rows += saved["rows"]
            notes.update(saved["notes"])
            measured_on = saved["machine"]
    else:
        rows, notes = run_all(a.quick, a.only)
        measured_on = machine()
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"rows": rows, "notes": notes, "machine": measured_on}, f, indent=1)
    doc = a.doc or (None if a.quick or a.only else os.path.join(ROOT, "doc", "accuracy-cost.md"))
    if doc:
        write_doc(rows, notes, doc, os.path.join(os.path.dirname(os.path.abspath(doc)), "img"), measured_on)
        print("wrote", doc)


if __name__ == "__main__":
    sys.exit(main())
