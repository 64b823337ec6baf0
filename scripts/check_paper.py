#!/usr/bin/python3
"""Sets the fold runs of scripts/paper_runs.py against the paper's statements (section 5, Fig. 6)
and prints a Markdown report (doc/paper-comparison.md quotes it).

  scripts/check_paper.py [--out output/paper] [--res 256x128] [--study 64x32,128x64,256x128]

Each statement is evaluated on the summaries and reported as AGREES or DISAGREES with the
numbers; nothing is tuned. Exit status 0 unless a needed summary is missing."""
import argparse
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load(out, case, res):
    path = os.path.join(out, f"{case}_{res}.json")
    if not os.path.exists(path):
        sys.exit(f"check_paper.py: error: missing {path} (run scripts/paper_runs.py first)")
    with open(path) as f:
        return json.load(f)


def amplification(s, line="mid"):
    d = s["diagnostics"]
    return d["amplitude"][line][-1] / d["seed_amplitude"]


def at(s, shortening, series):
    """Value of a per-step series at the first step reaching the given shortening."""
    for x, v in zip(s["diagnostics"]["shortening"], series):
        if x >= shortening - 1e-9:
            return v
    return series[-1]


def spectrum_final(s):
    """{mode: |a_m|} of the final mid-line for the modes the summary keeps (the 5 largest)."""
    return {int(k[5:]): abs(v[-1]) for k, v in s["diagnostics"]["spectrum"].items()}


def centroid(s):
    sp = spectrum_final(s)
    return sum(m * a * a for m, a in sp.items()) / sum(a * a for a in sp.values())


def verdict(ok):
    return "AGREES" if ok else "DISAGREES"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "output", "paper"))
    ap.add_argument("--res", default="256x128")
    ap.add_argument("--study", default="")
    a = ap.parse_args()
    L = lambda c, r=a.res: load(a.out, c, r)  # noqa: E731
    print(f"## Paper statements ({a.res} elements, 16 particles per element, 2 ranks)\n")
    print("| run | final shortening | amplification A(40%)/A0 (mid-line) | dominant mode at 40% (q/pi on L0) | steps | wall [s] |")
    print("|---|---|---|---|---|---|")
    cases = ["case1_q2", "case1_q10", "case2_q2", "case2_q10", "case3_q2", "case3_q10", "case4_q2", "case4_q10", "fig6a", "fig6b"]
    runs = {}
    for c in cases:
        runs[c] = s = L(c)
        d = s["diagnostics"]
        print(f"| {c} | {s['shortening']:.3f} | {amplification(s):.2f} | {int(d['dominant_mode'][-1])} | {s['steps']} | {s['wall_seconds']['total']:.0f} |")
    print()
    kinematic = 1 / (1 - 0.4)
    r = runs
    # 1. Case 1: q = 2 pi more developed than q = 10 pi after 40% shortening.
    a2, a10 = amplification(r["case1_q2"]), amplification(r["case1_q10"])
    print(f"1. Case 1, growth at q = 2 pi exceeds growth at q = 10 pi: amplification {a2:.2f} vs {a10:.2f} -> **{verdict(a2 > a10)}**")
    # 2. Case 2: low-wavenumber modes excited when seeded at q = 10 pi.
    s = r["case2_q10"]
    sp = spectrum_final(s)
    low = {m: v for m, v in sp.items() if m <= 10}
    seeded = sp.get(20, abs(s["diagnostics"]["spectrum"].get("mode_20", [0])[-1]))
    lowmax = max(low.values()) if low else 0.0
    ok = lowmax > 0.1 * seeded
    lm = max(low, key=low.get) if low else None
    print(f"2. Case 2, low-wavenumber modes grow when seeded at q = 10 pi: largest mode <= 10 among the final five is "
          f"{'m = %d, |a| = %.2e' % (lm, lowmax) if lm else 'none'}, seeded m = 20 |a| = {seeded:.2e} "
          f"(criterion: > 10% of the seeded mode) -> **{verdict(ok)}**")
    # 3. Case 3 (Fig. 4): a dominant q = 10 pi mode emerges between 25% and 35% shortening.
    for c in ["case3_q2", "case3_q10"]:
        s = r[c]
        d = s["diagnostics"]
        dom = d["dominant_mode"]
        first = next((x for x, m in zip(d["shortening"], dom) if 15 <= m <= 25), None)
        kept = all(15 <= m <= 25 for x, m in zip(d["shortening"], dom) if first is not None and x >= first)
        ok = first is not None and 0.25 <= first <= 0.35 and kept
        print(f"3. {c}: a dominant mode near q = 10 pi (m 15-25) first dominates at "
              f"{'%.1f%%' % (100 * first) if first is not None else 'never'} shortening"
              f"{' and stays' if first is not None and kept else ''} (paper: emerges between 25% and 35%) -> **{verdict(ok)}**")
    # 4. Amplification at 40% vs the homogeneous (kinematic) value.
    print(f"4. Homogeneous pure-shear thickening amplifies a passive perturbation by 1/(1 - 0.4) = {kinematic:.2f}; the paper quotes about 4.5. "
          "Amplification at 40%: " + ", ".join(f"{c} {amplification(r[c]):.2f}" for c in cases) + ".")
    above = [c for c in ["case1_q2", "case2_q2", "case3_q2", "case3_q10", "case4_q2", "case4_q10"] if amplification(r[c]) > 4.5]
    print(f"   Runs the paper says grow well beyond 4.5 (viscous long wavelength, both visco-elastic): above 4.5 are {', '.join(above) or 'none'}"
          f" -> **{verdict(len(above) == 6)}**")
    # 5. Fig. 6: couple stresses favour the longer wavelength.
    ca, cb = centroid(r["fig6a"]), centroid(r["fig6b"])
    print(f"5. Fig. 6, couple stresses favour the longer wavelength: spectral centroid of the final mid-line (mode number, "
          f"five largest modes) {ca:.1f} without, {cb:.1f} with couple stresses; dominant modes "
          f"{int(r['fig6a']['diagnostics']['dominant_mode'][-1])} / {int(r['fig6b']['diagnostics']['dominant_mode'][-1])} -> **{verdict(cb < ca)}**")
    if a.study:
        print("\n## Mesh dependence (amplification A(40%)/A0 per resolution)\n")
        res = a.study.split(",")
        print("| run | " + " | ".join(res) + " | successive differences | converging |")
        print("|---|" + "---|" * len(res) + "---|---|")
        for c in ["case2_q2", "case2_q10", "fig6a", "fig6b"]:
            try:
                vals = [amplification(load(a.out, c, x)) for x in res]
            except SystemExit:
                continue
            diffs = [abs(y - x) for x, y in zip(vals, vals[1:])]
            conv = len(diffs) >= 2 and diffs[-1] < 0.5 * diffs[-2]
            print(f"| {c} | " + " | ".join(f"{v:.3f}" for v in vals) + " | " + ", ".join(f"{x:.3f}" for x in diffs) +
                  f" | {'yes' if conv else 'no'} |")


if __name__ == "__main__":
    main()
