#!/usr/bin/python3
"""Finite-amplitude mesh convergence of the folds on the layer-following mesh.

  scripts/finite_amplitude.py [--cases fig6b,fig6b_long,case3_cs,case4_cs,case1_q2] [--elements q1p0,q2p1]
                              [--meshes 3] [--ranks 2] [--out output/finite_amplitude] [--flat]

For each case and element: meshes refined by 2 (Q1-P0 from 64 x 32, Q2-P1 from 32 x 16, the same
velocity nodes), -fold_layer_share 0.5 (my/2 elements across the layer) with the layer-following mesh (--flat: the flat fitted
lines instead), each case's own options file (input/paper/<case>.opts: its quadrature and time
step) with one direct solver for all (MUMPS, rtol 1e-8: at 1e-10 the distorted Q2-P1 meshes of Fig. 6b
put the LU residual above the tolerance and FGMRES then iterates on rounding noise), Gauss points with the element average
(Q1-P0) or the particles' linear fit (Q2-P1), run to the case's end (case 1 and Fig. 6b: 40%; case3_cs and case4_cs: 20%). At 10, 20,
30 and 40% (where reached) it reads from the fold series: the mid-line amplification A/A0 (half
its peak-to-peak height over the seed), the seeded mode's coefficient a_m / A0, the short-wave
rms (modes 2 m and up over a_m) and the long waves' rms (modes 1 ... m - 1 over A0), and gives each value's observed orders, Richardson limit and
error bar (scripts/convergence.py: a sequence of 3 meshes has one order and is not checked for
being asymptotic; say so). Runs are kept in --out and not repeated; report.md, report.json there,
and one plot per case in doc/img/finite_amplitude_<case>.png (curves on every mesh, the limit
with its band)."""
import argparse
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import convergence  # noqa: E402

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
LAMINA = os.environ.get("LAMINA", os.path.join(ROOT, "build", "lamina"))
END = {"fig6b": 0.4, "fig6b_long": 0.4, "case1_q2": 0.4, "case3_cs": 0.2, "case4_cs": 0.2}
# A case that is an options file and more. fig6b_long: Fig. 6b with every mode below the seeded one
# seeded at 1% of it and the second-order time step (doc/paper-comparison.md, "The long waves of
# Fig. 6b"): the long waves that the couple stresses favour start from a set size, not from the
# step's or the mesh's error; Q2-P1 takes the element average there, since the nearest particle's
# ties break the mirror symmetry and seed the odd modes.
VARIANT = {"fig6b_long": ("fig6b", ["-fold_long_wave_seed", 0.01, "-time_order", 2], {"q2p1": "average"})}
FIRST = {"q1p0": 64, "q2p1": 32}
# Each element's Gauss points as it converges best: Q1-P0 the element average, Q2-P1 the
# particles' linear fit (doc/paper-comparison.md, "The long waves of Fig. 6b": the nearest
# particle breaks the mirror symmetry). (With -quadrature particles, case3_cs and case4_cs, the
# particles are the quadrature points and this is not read.)
GAUSS = {"q1p0": "average", "q2p1": "linear"}
STAGES = (0.1, 0.2, 0.3, 0.4)
# Every run with the same direct solve (MUMPS), whatever its options file says: the comparison is
# of meshes and elements, not solvers.
DIRECT = ["-stokes_ksp_type", "fgmres", "-stokes_ksp_rtol", 1e-8, "-stokes_pc_type", "lu", "-stokes_pc_factor_mat_solver_type", "mumps",
          "-stokes_mat_mumps_icntl_14", 200]


def run(case, element, mx, out, ranks, flat):
    my = mx // 2
    tag = f"{case}_{element}_{mx}x{my}" + ("_flat" if flat else "")
    summary, series = os.path.join(out, tag + ".json"), os.path.join(out, tag + ".csv")
    if not os.path.exists(summary):
        opts, extra, gauss = VARIANT.get(case, (case, [], {}))
        args = ["-options_file", os.path.join(ROOT, "input", "paper", opts + ".opts")] + DIRECT + extra + ["-mx", mx, "-my", my, "-element", element, "-gauss_property", gauss.get(element, GAUSS[element]),
                "-fold_layer_share", 0.5, "-fold_layer_mesh", "flat" if flat else "following", "-max_shortening", END[case],
                "-fold_modes", 200, "-output_every", 0, "-fold_csv", series, "-summary", summary + ".part"]
        cmd = ["mpiexec", "-n", str(ranks), LAMINA] + [str(a) for a in args]
        print(" ".join(cmd), flush=True)
        p = subprocess.run(cmd, env=ENV, capture_output=True, text=True)
        if p.returncode != 0:
            print(p.stdout[-2000:] + p.stderr[-2000:])
            return None
        os.replace(summary + ".part", summary)
    with open(summary) as f:
        s = json.load(f)
    with open(series) as f:
        rows = list(csv.DictReader(f))
    return s, rows


def at(rows, column, shortening):
    """A series' value at a shortening (linear between the observed steps); None past the end."""
    x = [float(r["shortening"]) for r in rows]
    if shortening > x[-1] + 1e-9:
        return None
    for k in range(1, len(x)):
        if x[k] >= shortening - 1e-12:
            t = (shortening - x[k - 1]) / (x[k] - x[k - 1])
            return (1 - t) * float(rows[k - 1][column]) + t * float(rows[k][column])
    return float(rows[-1][column])


def measures(s, rows):
    d = s["diagnostics"]
    a0, m = d["seed_amplitude"], d["seeded_mode"]
    out = {}
    for e in STAGES:
        amp = at(rows, "amplitude_mid", e)
        if amp is None:
            continue
        out[e] = {"A/A0": amp / a0, "a_m/A0": at(rows, f"a{m}", e) / a0, "short_wave": at(rows, "short_wave", e),
                  "long_waves/A0": sum(at(rows, f"a{k}", e) ** 2 for k in range(1, m)) ** 0.5 / a0}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default="fig6b,case3_cs,case4_cs,case1_q2")
    ap.add_argument("--elements", default="q1p0,q2p1")
    ap.add_argument("--meshes", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--flat", action="store_true")
    ap.add_argument("--first", action="append", default=[], help="element=mx: that element's coarsest mesh (e.g. q2p1=64)")
    ap.add_argument("--out", default=os.path.join(ROOT, "output", "finite_amplitude"))
    ap.add_argument("--img", default=os.path.join(ROOT, "doc", "img"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    for f in a.first:
        element, mx = f.split("=")
        FIRST[element] = int(mx)
    report, lines = {}, ["# Finite-amplitude convergence on the " + ("flat fitted" if a.flat else "layer-following") + " mesh", ""]
    for case in a.cases.split(","):
        report[case] = {}
        curves = {}
        for element in a.elements.split(","):
            sizes = [FIRST[element] * 2 ** k for k in range(a.meshes)]
            results = [run(case, element, mx, a.out, a.ranks, a.flat) for mx in sizes]
            if any(r is None for r in results):
                lines.append(f"- {case} {element}: a run failed; see the output above")
                continue
            curves[element] = [(mx, r) for mx, r in zip(sizes, results)]
            per = [measures(*r) for r in results]
            entry = {"meshes": [f"{mx}x{mx // 2}" for mx in sizes], "wall_seconds": [r[0]["wall_seconds"]["total"] for r in results],
                     "warnings": [r[0].get("layer_following_mesh") for r in results]}
            for e in STAGES:
                if not all(e in p for p in per):
                    continue
                for key in ("A/A0", "a_m/A0", "short_wave", "long_waves/A0"):
                    values = [p[e][key] for p in per]
                    entry[f"{key} at {int(e * 100)}%"] = convergence.extrapolate(values, 2.0)
            report[case][element] = entry
        lines += table(case, report[case])
        plot(case, curves, report[case], a.img, a.flat)
    with open(os.path.join(a.out, "report.json"), "w") as f:
        json.dump(report, f, indent=1, default=str)
    with open(os.path.join(a.out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


def table(case, entries):
    out = [f"## {case}", "", "| element | value | meshes | orders | limit ± error bar | finest's error |", "|---|---|---|---|---|---|"]
    for element, entry in entries.items():
        for key, r in entry.items():
            if not isinstance(r, dict) or "values" not in r:
                continue
            values = ", ".join(f"{v:.5g}" for v in r["values"])
            orders = ", ".join("-" if p is None else f"{p:.2f}" for p in r["orders"])
            if r["limit"] is None:
                lim, err = "no limit (" + r.get("reason", "") + ")", "-"
            else:
                lim = f"{r['limit']:.5g} ± {r['error_bar']:.2g} ({100 * r['error_bar'] / abs(r['limit']):.2f}%)"
                err = f"{100 * (r['values'][-1] / r['limit'] - 1):+.2f}%"
            out.append(f"| {element} | {key} | {values} | {orders} | {lim} | {err} |")
        out.append(f"| {element} | wall seconds | {', '.join(f'{t:.0f}' for t in entry['wall_seconds'])} | | | |")
    return out + [""]


def plot(case, curves, entries, img, flat):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    styles = {"q1p0": "-", "q2p1": "--"}
    for element, runs in curves.items():
        for mx, (s, rows) in runs:
            x = [100 * float(r["shortening"]) for r in rows]
            y = [float(r["amplitude_mid"]) / s["diagnostics"]["seed_amplitude"] for r in rows]
            ax.plot(x, y, styles[element], lw=1, label=f"{element} {mx}x{mx // 2}")
        for key, r in entries.get(element, {}).items():
            # Limits only where the observed order is at least 1 (the table lists all).
            if key.startswith("A/A0 at") and isinstance(r, dict) and r.get("limit") is not None and r["orders"][-1] >= 1:
                e = int(key.split()[-1][:-1])
                ax.errorbar([e], [r["limit"]], yerr=[r["error_bar"]], fmt="o" if element == "q1p0" else "s", color="k", ms=3, capsize=3)
    ax.set_xlabel("shortening (%)")
    ax.set_ylabel("A / A0 (mid-line)")
    ax.set_title(f"{case}: {'flat fitted' if flat else 'layer-following'} mesh; limits (order >= 1), error bars", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(img, f"finite_amplitude_{case}{'_flat' if flat else ''}.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
