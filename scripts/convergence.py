#!/usr/bin/python3
"""Mesh convergence of any Lamina diagnostic, with an error bar: runs a scene on a sequence of 4 or
more meshes, each refined by the same ratio, and reports the observed orders, the Richardson
limit, its error bar and whether the sequence is in its asymptotic range.

  scripts/convergence.py --meshes 64x32,128x64,256x128,512x256 --value diagnostics.growth_rate.0 \\
      [--ranks 1] [--out DIR] [--json FILE] [--lamina build/lamina] -- lamina options (scene, solver, ...)

--value is a path into the run summary (dots; list indices are numbers; "-1" is the last entry).

How the numbers are made (for values f_1 .. f_m on meshes refined by r):
- each consecutive triplet gives an observed order p = log((f_i - f_{i-1}) / (f_{i+1} - f_i)) / log r,
  defined when the differences keep their sign and shrink;
- the limit is the Richardson extrapolation of the finest triplet, L = f_m + (f_m - f_{m-1}) / (r^p - 1);
- the error bar is the larger of Roache's grid-convergence index of the finest mesh,
  1.25 |f_m - f_{m-1}| / (r^p - 1), and the change of the limit from the previous triplet's;
- the sequence is asymptotic when the finest two orders agree within 25% (this needs 4 meshes); a
  sequence that is not is flagged, and its limit is no result.
Importable: extrapolate(values, ratio) is what the tests check against synthetic sequences."""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")


def order(a, b, c, ratio):
    """Observed order of the triplet a, b, c (coarse to fine), None unless the differences keep
    their sign and shrink."""
    d1, d2 = b - a, c - b
    if d1 == 0 or d2 == 0 or d2 / d1 <= 0 or abs(d2) >= abs(d1):
        return None
    return math.log(abs(d1 / d2)) / math.log(ratio)


def limit(b, c, p, ratio):
    return c + (c - b) / (ratio ** p - 1)


def extrapolate(values, ratio=2.0):
    """Orders of every triplet, the finest triplet's limit, its error bar, and whether the
    sequence is asymptotic (see the module's text). values: coarse to fine, at least 3."""
    if len(values) < 3:
        raise ValueError("a convergence study needs at least 3 meshes")
    orders = [order(values[i], values[i + 1], values[i + 2], ratio) for i in range(len(values) - 2)]
    out = {"values": list(values), "ratio": ratio, "orders": orders, "limit": None, "error_bar": None, "asymptotic": False}
    p = orders[-1]
    if p is None:
        out["reason"] = "the finest differences do not shrink monotonically"
        return out
    out["limit"] = limit(values[-2], values[-1], p, ratio)
    bar = 1.25 * abs(values[-1] - values[-2]) / (ratio ** p - 1)
    if len(orders) >= 2 and orders[-2] is not None:
        bar = max(bar, abs(out["limit"] - limit(values[-3], values[-2], orders[-2], ratio)))
    out["error_bar"] = bar
    if len(orders) < 2:
        out["reason"] = "3 meshes give one order: no check of the asymptotic range"
    elif orders[-2] is None:
        out["reason"] = "the coarser differences do not shrink monotonically"
    elif abs(orders[-1] - orders[-2]) > 0.25 * max(abs(orders[-1]), abs(orders[-2])):
        out["reason"] = f"orders {orders[-2]:.2f} and {orders[-1]:.2f} differ by more than 25%"
    else:
        out["asymptotic"] = True
        out["reason"] = "asymptotic"
    return out


def pick(summary, path):
    v = summary
    for part in path.split("."):
        v = v[int(part)] if isinstance(v, list) else v[part]
    return float(v)


def run(lamina, mesh, args, ranks, out):
    mx, my = mesh
    summary = os.path.join(out, f"run_{mx}x{my}.json")
    cmd = ["mpiexec", "-n", str(ranks), lamina] + args + ["-mx", str(mx), "-my", str(my), "-output_every", "0",
                                                           "-output_dir", os.path.join(out, f"run_{mx}x{my}"), "-summary", summary]
    p = subprocess.run(cmd, env=ENV, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(" ".join(cmd) + "\n" + (p.stdout + p.stderr)[-2000:])
    with open(summary) as f:
        return json.load(f)


def main():
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--meshes", required=True, help="mx x my list, coarse to fine, e.g. 64x32,128x64,256x128,512x256")
    ap.add_argument("--value", required=True, help="path into the summary, e.g. diagnostics.growth_rate.0")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--lamina", default=os.path.join(ROOT, "build", "lamina"))
    ap.add_argument("--out", help="directory for the runs (default: a temporary one)")
    ap.add_argument("--json", help="write the study here")
    a = ap.parse_args(argv[:cut])
    meshes = [tuple(int(v) for v in m.split("x")) for m in a.meshes.split(",")]
    ratios = {meshes[i + 1][0] / meshes[i][0] for i in range(len(meshes) - 1)} | {meshes[i + 1][1] / meshes[i][1] for i in range(len(meshes) - 1)}
    if len(ratios) != 1 or min(ratios) <= 1:
        sys.exit("convergence.py: error: option --meshes: every mesh must refine the previous one by the same ratio in x and y")
    ratio = ratios.pop()
    with tempfile.TemporaryDirectory() as tmp:
        out = a.out or tmp
        os.makedirs(out, exist_ok=True)
        values = [pick(run(a.lamina, m, argv[cut + 1:], a.ranks, out), a.value) for m in meshes]
    study = extrapolate(values, ratio)
    study["meshes"] = [f"{mx}x{my}" for mx, my in meshes]
    study["value_path"] = a.value
    for m, v in zip(study["meshes"], values):
        print(f"{m:>12}  {v:.8g}")
    print("orders: " + ", ".join("-" if p is None else f"{p:.2f}" for p in study["orders"]))
    if study["limit"] is None:
        print(f"no limit: {study['reason']}")
    else:
        print(f"limit {study['limit']:.8g} +- {study['error_bar']:.2g} ({study['reason']})")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(study, f, indent=1)


if __name__ == "__main__":
    main()
