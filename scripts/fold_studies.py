#!/usr/bin/python3
"""The fold studies of doc/paper-comparison.md, after scripts/paper_runs.py:

  scripts/fold_studies.py mesh        # case 2 (q = 2, 10 pi) and Fig. 6a/b at 64 x 32 and 128 x 64
                                      # (256 x 128 comes from paper_runs.py), plot per run
  scripts/fold_studies.py sensitivity # case 1 q = 2 pi at 128 x 64: bulk viscosity, matrix thickness, box height
  scripts/fold_studies.py director    # small seed (0.005 h), case 2 q = 10 pi, 128 x 64, to 4%:
                                      # director evolving vs -director_fixed
  scripts/fold_studies.py power_law   # case 1 q = 2 pi, to 40%: linear at 256 x 128 (2 ranks), power-law
                                      # layer and matrix (n = 3, assembled Newton, rate floor) at
                                      # 64 x 32, 128 x 64 and 256 x 128; plot, mesh dependence and
                                      # time per step by phase
  scripts/fold_studies.py power_law_floor  # the rate floor e_min of that fold: 0.1, 0.07, 0.05 e_ref,
                                      # 64 x 32, 1 rank, to 20%
  scripts/fold_studies.py fitted      # Fig. 6b's first-solve growth rate, MUMPS, 2 ranks, on uniform
                                      # meshes (64 x 32 .. 512 x 256), on layer-fitted ones
                                      # (-fold_layer_elements my / 2), and along x alone (fitted
                                      # my = 128, mx = 128 .. 1024), with orders, limits and error
                                      # bars (scripts/convergence.py)
  scripts/fold_studies.py penalty_limit  # Fig. 6b on the fitted meshes at P_bar = 1e3, 1e4 and the
                                      # exact constraint (P infinite): the paper's answer and the
                                      # constrained limit, each with its error bar
  scripts/fold_studies.py laminate    # case 2 (q = 10 pi: eta 100, eta_s 10 in a matrix of 1), the
                                      # first solve, uniform and fitted meshes, -gauss_property
                                      # average and laminate, 64 x 32 .. 512 x 256
  scripts/fold_studies.py element     # case 1 (q = 10 pi) first solve, MUMPS, 2 ranks: q1p0 at
                                      # 64 x 32 .. 512 x 256 against q2p1 at half that (the same
                                      # velocity nodes), uniform and layer-fitted meshes, Gauss
                                      # points with the element average or the nearest particle;
                                      # limits, error bars, and the cheaper element at 1% error by
                                      # time and memory (issue 26)
  scripts/fold_studies.py fig6b_element  # Fig. 6b the same way (couple stresses: q2p1's rotation
                                      # tied through its P1 multiplier), fitted meshes, P_bar = 1e3
                                      # and the exact constraint, both Gauss-point properties
  scripts/fold_studies.py fig6b_element_cost  # the candidates near 1% error, A B pairs, medians
  scripts/fold_studies.py amplification_element  # case 1 (q = 2 pi) to 40% shortening, the
                                      # mid-line amplification, both elements and properties,
                                      # fitted meshes, the default iterative solver

Runs go to output/paper (paper_runs.py naming: <case>_<mx>x<my>[_tag].json); plots to doc/img."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "output", "paper")
RUNS = ["/usr/bin/python3", os.path.join(ROOT, "scripts", "paper_runs.py"), "--out", OUT,
        "--lamina", os.environ.get("LAMINA", os.path.join(ROOT, "build", "lamina"))]  # LAMINA: another binary
PLOT = ["/usr/bin/python3", os.path.join(ROOT, "scripts", "plot_fold.py")]
IMG = os.path.join(ROOT, "doc", "img")


def runs(cases, mx, my, extra=(), tag="", ranks=2):
    # Options before the case names: paper_runs.py hands everything after them to lamina.
    cmd = RUNS + ["--ranks", str(ranks), "--mx", str(mx), "--my", str(my), "--output-every", "0"] + (["--tag", tag] if tag else []) + list(cases)
    if extra:
        cmd += ["--"] + list(extra)
    subprocess.run(cmd, check=True)


def mesh():
    for mx, my in [(64, 32), (128, 64)]:
        runs(["case2_q2", "case2_q10", "fig6a", "fig6b"], mx, my)
    for case in ["case2_q2", "case2_q10", "fig6a", "fig6b"]:
        files = [os.path.join(OUT, f"{case}_{r}.json") for r in ["64x32", "128x64", "256x128"]]
        subprocess.run(PLOT + files + ["-o", os.path.join(IMG, f"mesh_{case}.png"), "--title", f"{case}: mesh dependence"], check=True)


def sensitivity():
    variants = {"base": [], "kappa0.3": ["-mat_0_bulk_viscosity", "0.3"], "kappa3": ["-mat_0_bulk_viscosity", "3"],
                "matrix0.12": ["-fold_matrix_thickness", "0.12"], "height1.6": ["-fold_height", "1.6", "-my", "86"]}
    for tag, extra in variants.items():
        runs(["case1_q2"], 128, 64, extra, tag)
    files = [os.path.join(OUT, f"case1_q2_128x64_{t}.json") for t in variants]
    subprocess.run(PLOT + files + ["-o", os.path.join(IMG, "fold_sensitivity.png"), "--title", "case 1, q = 2 pi: box choices"], check=True)


def director():
    small = ["-fold_amplitude", "0.005", "-max_shortening", "0.04"]
    runs(["case2_q10"], 128, 64, small, "evolving")
    runs(["case2_q10"], 128, 64, small + ["-director_fixed"], "frozen")


def power_law():
    runs(["case1_q2"], 256, 128)
    # Layer and matrix power law (n = 3), both with the rate floor e_min = 0.1 e_ref (the fold's
    # e_ref is V/L = 5): without it the matrix particles that enter the mixed elements at the
    # matrix / outer-matrix interface see e_II down to 0.02 e_ref and the solve stalls (design.md,
    # "Nonlinear laws"). Three meshes for its mesh dependence (64 x 32 and 128 x 64 on 1 rank).
    law = ["-mat_1_n", "3", "-mat_2_n", "3", "-nonlinear_jacobian", "newton", "-mat_1_strain_rate_min", "0.5", "-mat_2_strain_rate_min", "0.5"]
    for mx, my, ranks in ((64, 32, 1), (128, 64, 1), (256, 128, 2)):
        runs(["case1_q2"], mx, my, law, "n3", ranks=ranks)
    files = [os.path.join(OUT, f) for f in ("case1_q2_256x128.json", "case1_q2_64x32_n3.json", "case1_q2_128x64_n3.json", "case1_q2_256x128_n3.json")]
    subprocess.run(PLOT + files + ["-o", os.path.join(IMG, "power_law_fold.png"), "--title", "case 1: linear and power law n = 3 (layer, matrix)"],
                   check=True)
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    from convergence import extrapolate
    amp = []
    for f in files[1:]:
        mid = json.load(open(f))["diagnostics"]["amplitude"]["mid"]
        amp.append(mid[-1] / mid[0])
    study = extrapolate(amp)
    print("power law, mid-line amplification at 40%: " + ", ".join(f"{a:.4f}" for a in amp) + f"; orders {study['orders']}, "
          f"limit {study['limit']} +- {study['error_bar']} ({study['reason']})")
    for f in files:
        s = json.load(open(f))
        steps = max(1, s["steps"])
        w = s["wall_seconds"]
        nl = s.get("nonlinear_iterations")
        print(f"{os.path.basename(f)}: {s['status']}, {s['steps']} steps to {s['shortening']:.3f}, per step: "
              + ", ".join(f"{k} {w[k] / steps:.3f} s" for k in ("assembly", "solve", "particles", "output", "total"))
              + f"; linear iterations median {sorted(s['stokes_iterations'])[len(s['stokes_iterations']) // 2]}"
              + (f"; SNES iterations median {sorted(nl)[len(nl) // 2]}, max {max(nl)}" if nl else ""))


def power_law_floor():
    # The rate floor's effect on the power-law fold (layer and matrix n = 3, assembled Newton),
    # 64 x 32 on 1 rank to 20%: e_min = 0.1, 0.07, 0.05 e_ref (e_ref = V/L = 5). Smaller floors
    # stall at 8.6% (0.02 e_ref) or past 9% (design.md, "Nonlinear laws").
    rows = []
    for floor in ("0.5", "0.35", "0.25"):
        tag = "floor" + floor
        runs(["case1_q2"], 64, 32, ["-mat_1_n", "3", "-mat_2_n", "3", "-nonlinear_jacobian", "newton", "-mat_1_strain_rate_min", floor,
                                    "-mat_2_strain_rate_min", floor, "-max_shortening", "0.2"], tag, ranks=1)
        s = json.load(open(os.path.join(OUT, f"case1_q2_64x32_{tag}.json")))
        mid = s["diagnostics"]["amplitude"]["mid"]
        rows.append((floor, s["status"], s["shortening"], mid[-1] / mid[0], s["diagnostics"]["growth_rate"][-1]))
    for r in rows:
        print("e_min %s: %s to %.3f, mid-line amplification %.5f, growth rate %.4f" % r)


def first_solves(label, base, meshes, extra):
    """The first-solve growth rate on each mesh (the couple-stress direct solver, 2 ranks), with
    scripts/convergence.py's orders, limit and error bar."""
    return element_runs(label, base, meshes, extra, solver="cosserat_direct.opts")


def element_runs(label, base, meshes, extra, solver="mumps.opts", steps=0):
    """The first-solve growth rate on each mesh (a direct solve, 2 ranks) with each run's wall
    time and peak memory per rank, and scripts/convergence.py's orders, limit and error bar; with
    steps < 0 (solver None: the default iterative one) the run goes to the options' end and the
    value is the mid-line amplification there."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    from convergence import extrapolate
    lamina = os.environ.get("LAMINA", os.path.join(ROOT, "build", "lamina"))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    direct = (["-options_file", os.path.join(ROOT, "input", "solvers", solver), "-stokes_ksp_rtol", "1e-10"] if solver else []) + ["-output_every", "0"]
    direct += ["-max_steps", str(steps)] if steps >= 0 else []
    os.makedirs(OUT, exist_ok=True)
    rows = []
    for mx, my in meshes:
        summary = os.path.join(OUT, f"first_{label}_{mx}x{my}.json")
        cmd = ["mpiexec", "-n", "2", lamina] + base + direct + ["-mx", str(mx), "-my", str(my), "-summary", summary] + extra(my)
        subprocess.run(cmd, env=env, check=True, capture_output=True)
        s = json.load(open(summary))
        mid = s["diagnostics"]["amplitude"]["mid"]
        value = s["diagnostics"]["growth_rate"][0] if steps == 0 else mid[-1] / mid[0]
        rows.append({"mesh": f"{mx}x{my}", "value": value, "wall": s["wall_seconds"]["total"], "memory_mb": s["memory_bytes"]["peak_per_rank"] / 1e6,
                     "dofs": s["dofs"], "steps": len(mid) - 1, "iterations": sum(s["stokes_iterations"]), "shortening": s["shortening"]})
        what = "growth rate" if steps == 0 else f"amplification at {s['shortening']:.3f}"
        print(f"{label} {mx} x {my}: {what} {value:.5f}, {rows[-1]['wall']:.1f} s, {rows[-1]['memory_mb']:.0f} MB per rank", flush=True)
    r = extrapolate([x["value"] for x in rows], 2.0)
    r["runs"] = rows
    orders = ", ".join("-" if o is None else f"{o:.2f}" for o in r["orders"])
    lim = "none" if r["limit"] is None else f"{r['limit']:.4f} +- {r['error_bar']:.4f}"
    print(f"{label}: orders {orders}; limit {lim} ({r['reason']})", flush=True)
    return r


def element():
    # Issue 26: error against cost for both elements on paper case 1 (layer eta 10, eta_s 1 in a
    # matrix of 1, q = 10 pi), the first solve's growth rate. Q2-P1 at half Q1-P0's elements has
    # the same velocity nodes.
    base = ["-options_file", os.path.join(ROOT, "input", "paper", "case1_q10.opts")]
    q1 = [(64, 32), (128, 64), (256, 128), (512, 256)]
    q2 = [(mx // 2, my // 2) for mx, my in q1]
    # Both Gauss-point properties for both elements (the same options on both sides): the
    # element average, and the nearest particle's (the material resolved below the element).
    results = {}
    for mesh, fit in [("uniform", lambda my: []), ("fitted", lambda my: ["-fold_layer_elements", str(my // 2), "-fold_layer_mesh", "flat"])]:
        for prop in ("average", "nearest"):
            g = ["-gauss_property", prop]
            results[f"q1p0_{mesh}_{prop}"] = element_runs(f"case1_q10_{mesh}_q1p0_{prop}", base, q1, lambda my, fit=fit, g=g: fit(my) + g)
            results[f"q2p1_{mesh}_{prop}"] = element_runs(f"case1_q10_{mesh}_q2p1_{prop}", base, q2, lambda my, fit=fit, g=g: fit(my) + g + ["-element", "q2p1"])
    # The reference: the mean of the credible limits weighted by 1 / bar^2. Credible: asymptotic,
    # and no observed order above 3 (neither element converges the growth rate faster than its
    # velocity; higher orders are a pre-asymptotic coincidence whose error bar is too small).
    # Then each sequence's cheapest run within 1% of it.
    credible = {k: r for k, r in results.items() if r["limit"] is not None and r["asymptotic"] and all(o is not None and o <= 3 for o in r["orders"])}
    ref = None
    if credible:
        w = {k: 1 / r["error_bar"] ** 2 for k, r in credible.items()}
        mean = sum(w[k] * r["limit"] for k, r in credible.items()) / sum(w.values())
        ref = {"limit": mean, "error_bar": sum(w.values()) ** -0.5, "from": sorted(credible),
               "worst_spread": max(abs(r["limit"] - mean) / r["error_bar"] for r in credible.values())}
        results["reference"] = ref
    if ref:
        print(f"reference limit {ref['limit']:.4f} +- {ref['error_bar']:.4f} from {', '.join(ref['from'])} (largest spread {ref['worst_spread']:.2f} error bars)")
        for label, r in results.items():
            if label == "reference":
                continue
            within = [x for x in r["runs"] if abs(x["value"] - ref["limit"]) <= 0.01 * abs(ref["limit"])]
            best = min(within, key=lambda x: x["wall"]) if within else None
            print(f"{label}: " + (f"1% at {best['mesh']}, {best['wall']:.1f} s, {best['memory_mb']:.0f} MB per rank" if best else "no run within 1%"))
    json.dump(results, open(os.path.join(OUT, "case1_element_study.json"), "w"), indent=1)


def penalty_limit():
    # Issue 26, item 3: the paper's P_bar = 1000 answer and the constrained (couple-stress) limit,
    # both converged on layer-fitted meshes (the one-point mixed form, the default).
    base = ["-options_file", os.path.join(ROOT, "input", "paper", "uniform", "fig6b.opts")]
    square = [(64, 32), (128, 64), (256, 128), (512, 256)]
    fit = lambda my: ["-fold_layer_elements", str(my // 2), "-fold_layer_mesh", "flat"]
    results = {}
    for label, extra in [("pbar1e3", []), ("pbar1e4", ["-fold_penalty", "1e4"]), ("exact", ["-mat_2_spin_constraint", "exact"])]:
        results[label] = first_solves(f"fig6b_fitted_{label}", base, square, lambda my, extra=extra: fit(my) + extra)
    json.dump(results, open(os.path.join(OUT, "fig6b_penalty_limit.json"), "w"), indent=1)


def fig6b_element():
    # Issue 26: Fig. 6b with both elements on layer-fitted meshes (Q2-P1 at half Q1-P0's elements:
    # the same velocity nodes), the paper's P_bar = 1000 and the exact constraint, both Gauss-point
    # properties; the couple-stress direct solver.
    base = ["-options_file", os.path.join(ROOT, "input", "paper", "uniform", "fig6b.opts")]
    q1 = [(64, 32), (128, 64), (256, 128), (512, 256)]
    q2 = [(mx // 2, my // 2) for mx, my in q1]
    fit = lambda my: ["-fold_layer_elements", str(my // 2), "-fold_layer_mesh", "flat"]
    results = {}
    for constraint, c in [("pbar1e3", []), ("exact", ["-mat_2_spin_constraint", "exact"])]:
        for prop in ("average", "nearest"):
            g = ["-gauss_property", prop] + c
            results[f"q2p1_{constraint}_{prop}"] = first_solves(f"fig6b_q2p1_{constraint}_{prop}", base, q2,
                                                                lambda my, g=g: fit(my) + g + ["-element", "q2p1"])
            results[f"q1p0_{constraint}_{prop}"] = first_solves(f"fig6b_q1p0_{constraint}_{prop}", base, q1, lambda my, g=g: fit(my) + g)
    json.dump(results, open(os.path.join(OUT, "fig6b_element_study.json"), "w"), indent=1)


def amplification_element():
    # Issue 26: error against cost at 40% shortening, paper case 1 at q = 2 pi (the mid-line
    # amplification), both elements on layer-fitted meshes (Q2-P1 at half Q1-P0's elements), both
    # Gauss-point properties, the default iterative solver, 2 ranks.
    # Three levels each: Q2-P1 at 128 x 64 takes 400 s to 40% on this machine, 256 x 128 about
    # ten times that; Q1-P0 at 256 x 128 950 s. Results: doc/accuracy-cost.md, "The same at 40%".
    base = ["-options_file", os.path.join(ROOT, "input", "paper", "case1_q2.opts")]
    q1 = [(64, 32), (128, 64), (256, 128)]
    q2 = [(mx // 2, my // 2) for mx, my in q1]
    fit = lambda my: ["-fold_layer_elements", str(my // 2), "-fold_layer_mesh", "flat"]
    results = {}
    path = os.path.join(OUT, "case1_q2_amplification_element.json")
    for prop in ("nearest",):
        g = ["-gauss_property", prop]
        for el, meshes in (("q1p0", q1), ("q2p1", q2)):
            results[f"{el}_{prop}"] = element_runs(f"case1_q2_40_{el}_{prop}", base, meshes, lambda my, g=g, el=el: fit(my) + g + ["-element", el],
                                                   solver=None, steps=-1)
            json.dump(results, open(path, "w"), indent=1)


def fig6b_element_cost(pairs=5):
    # The cost of Fig. 6b's first solve near 1% error, the two elements' candidates measured as
    # alternating A B runs (the same options: fitted mesh, nearest-particle Gauss points, the
    # couple-stress direct solver, 2 ranks): medians of `pairs` walls and the peak memory per rank.
    lamina = os.environ.get("LAMINA", os.path.join(ROOT, "build", "lamina"))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    base = ["-options_file", os.path.join(ROOT, "input", "paper", "uniform", "fig6b.opts"), "-options_file", os.path.join(ROOT, "input", "solvers", "cosserat_direct.opts"),
            "-stokes_ksp_rtol", "1e-10", "-max_steps", "0", "-output_every", "0", "-gauss_property", "nearest"]
    candidates = {"q2p1 64x32": ["-mx", "64", "-my", "32", "-fold_layer_elements", "16", "-fold_layer_mesh", "flat", "-element", "q2p1"],
                  "q1p0 256x128": ["-mx", "256", "-my", "128", "-fold_layer_elements", "64", "-fold_layer_mesh", "flat"],
                  "q1p0 512x256": ["-mx", "512", "-my", "256", "-fold_layer_elements", "128", "-fold_layer_mesh", "flat"]}
    os.makedirs(OUT, exist_ok=True)
    walls = {k: [] for k in candidates}
    last = {}
    for _ in range(pairs):
        for label, args in candidates.items():
            summary = os.path.join(OUT, "fig6b_cost.json")
            subprocess.run(["mpiexec", "-n", "2", lamina] + base + args + ["-summary", summary], env=env, check=True, capture_output=True)
            s = json.load(open(summary))
            walls[label].append(s["wall_seconds"]["total"])
            last[label] = s
    result = {}
    for label, w in walls.items():
        s = last[label]
        result[label] = {"median_wall": sorted(w)[len(w) // 2], "walls": w, "memory_mb": s["memory_bytes"]["peak_per_rank"] / 1e6,
                         "growth_rate": s["diagnostics"]["growth_rate"][0]}
        print(f"{label}: growth rate {result[label]['growth_rate']:.5f}, median wall {result[label]['median_wall']:.3f} s "
              f"({', '.join(f'{x:.2f}' for x in w)}), {result[label]['memory_mb']:.0f} MB per rank", flush=True)
    json.dump(result, open(os.path.join(OUT, "fig6b_element_cost.json"), "w"), indent=1)


def laminate():
    # Issue 26, item 1: the laminate average where the layer's eta_s differs from the matrix's
    # viscosity (case 2: 10 against 1), on meshes that cut the interfaces and on fitted ones.
    base = ["-options_file", os.path.join(ROOT, "input", "paper", "case2_q10.opts")]
    square = [(64, 32), (128, 64), (256, 128), (512, 256)]
    results = {}
    for mesh, fit in [("uniform", lambda my: []), ("fitted", lambda my: ["-fold_layer_elements", str(my // 2), "-fold_layer_mesh", "flat"])]:
        for prop in ("average", "laminate"):
            label = f"case2_q10_{mesh}_{prop}"
            results[label] = first_solves(label, base, square, lambda my, fit=fit, prop=prop: fit(my) + ["-gauss_property", prop])
    json.dump(results, open(os.path.join(OUT, "case2_laminate_study.json"), "w"), indent=1)


def fitted():
    # Fig. 6b (P_bar = 1000), the first solve's growth rate with the direct solver to a tight
    # tolerance: uniform meshes cut the layer's interfaces; -fold_layer_elements puts them on
    # element lines with the layer's spacing graded away from them (issue 26, item 2).
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    from convergence import extrapolate
    lamina = os.environ.get("LAMINA", os.path.join(ROOT, "build", "lamina"))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    base = ["-options_file", os.path.join(ROOT, "input", "paper", "uniform", "fig6b.opts"), "-options_file",
            os.path.join(ROOT, "input", "solvers", "cosserat_direct.opts"), "-stokes_ksp_rtol", "1e-10", "-max_steps", "0", "-output_every", "0"]
    square = [(64, 32), (128, 64), (256, 128), (512, 256)]
    along = [(128, 128), (256, 128), (512, 128), (1024, 128)]
    os.makedirs(OUT, exist_ok=True)
    results = {}
    for label, meshes, extra in [("uniform", square, lambda my: []), ("fitted", square, lambda my: ["-fold_layer_elements", str(my // 2), "-fold_layer_mesh", "flat"]),
                                 ("fitted_x", along, lambda my: ["-fold_layer_elements", str(my // 2), "-fold_layer_mesh", "flat"])]:
        values = []
        for mx, my in meshes:
            summary = os.path.join(OUT, f"fig6b_{mx}x{my}_{label}_first.json")
            cmd = ["mpiexec", "-n", "2", lamina] + base + ["-mx", str(mx), "-my", str(my), "-summary", summary] + extra(my)
            subprocess.run(cmd, env=env, check=True, capture_output=True)
            s = json.load(open(summary))
            values.append(s["diagnostics"]["growth_rate"][0])
            print(f"{label} {mx} x {my}: growth rate {values[-1]:.5f}, {s['wall_seconds']['total']:.1f} s", flush=True)
        results[label] = extrapolate(values, 2.0)
        r = results[label]
        orders = ", ".join("-" if o is None else f"{o:.2f}" for o in r["orders"])
        lim = "none" if r["limit"] is None else f"{r['limit']:.4f} +- {r['error_bar']:.4f}"
        print(f"{label}: orders {orders}; limit {lim} ({r['reason']})", flush=True)
    json.dump(results, open(os.path.join(OUT, "fig6b_fitted_study.json"), "w"), indent=1)


if __name__ == "__main__":
    {"element": element, "amplification_element": amplification_element, "fig6b_element": fig6b_element, "fig6b_element_cost": fig6b_element_cost, "penalty_limit": penalty_limit, "laminate": laminate, "fitted": fitted, "mesh": mesh, "sensitivity": sensitivity, "director": director, "power_law": power_law, "power_law_floor": power_law_floor}[sys.argv[1]]()
