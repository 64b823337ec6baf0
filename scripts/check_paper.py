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


def read_csv(path):
    with open(path) as f:
        head = f.readline().strip().split(",")
        return [dict(zip(head, map(float, line.split(",")))) for line in f if line.strip()]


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
    g2, g10 = r["case1_q2"]["diagnostics"]["growth_rate"][0], r["case1_q10"]["diagnostics"]["growth_rate"][0]
    print(f"1. Case 1, growth rate higher for the smaller wavenumber in the infinitesimal limit: first-solve growth rate "
          f"(d a_m/dt)/(a_m V/L) {g2:.2f} at q = 2 pi vs {g10:.2f} at q = 10 pi -> **{verdict(g2 > g10)}**")
    cross = next((x for x, p, q in zip(r["case1_q2"]["diagnostics"]["shortening"], r["case1_q2"]["diagnostics"]["amplitude"]["mid"],
                                       r["case1_q10"]["diagnostics"]["amplitude"]["mid"]) if p > q and x > 0), None)
    print(f"   Case 1, growth at q = 2 pi more developed after 40% shortening than at q = 10 pi: amplification {a2:.2f} vs {a10:.2f}"
          f"{' (q = 2 pi ahead from %.0f%% shortening on)' % (100 * cross) if cross else ''} -> **{verdict(a2 > a10)}**")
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
    # 3. Case 3 (Fig. 4): a dominant q = 10 pi mode emerges between 25% and 35% shortening. The CSV holds
    # every mode: the largest of m = 15..25 (q = 10 pi is m = 20) against the seeded mode, per shortening.
    for c in ["case3_q2", "case3_q10"]:
        s = r[c]
        rows = read_csv(os.path.join(a.out, f"{c}_{a.res}", "fold_series.csv"))
        seeded = s["diagnostics"]["seeded_mode"]
        marks = []
        for target in [0.1, 0.2, 0.25, 0.3, 0.35, 0.4]:
            row = next(x for x in rows if x["shortening"] >= target - 1e-9) if target < 0.4 else rows[-1]
            band = {m: abs(row[f"a{m}"]) for m in range(15, 26) if m != seeded}
            m = max(band, key=band.get)
            marks.append((target, m, band[m] / abs(row[f"a{seeded}"]), int(row["dominant_mode"])))
        if seeded == 20:  # seeded at q = 10 pi: does its growth burst between 25% and 35%?
            d = s["diagnostics"]
            gr = lambda lo, hi: max(g for x, g in zip(d["shortening"], d["growth_rate"]) if lo <= x <= hi)  # noqa: E731
            g1, g2 = gr(0.15, 0.25), gr(0.25, 0.35)
            print(f"3. {c}: seeded at q = 10 pi; largest growth rate of mode 20 over 15-25% shortening {g1:.2f}, over 25-35% {g2:.2f} "
                  f"(a burst would raise the second) -> **{verdict(g2 > 2 * g1)}**")
            continue
        emerged = any(0.25 <= t <= 0.35 and ratio > 1 for t, m, ratio, dom in marks)
        text = "; ".join(f"{100 * t:.0f}%: m = {m} at {ratio:.2f} of mode {seeded}, dominant {dom}" for t, m, ratio, dom in marks)
        print(f"3. {c}: largest mode near q = 10 pi (m 15-25, other than the seed) — {text}. Paper: a second, dominant mode at "
              f"q = 10 pi emerges between 25% and 35% -> **{verdict(emerged)}**")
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
            have = [x for x in res if os.path.exists(os.path.join(a.out, f"{c}_{x}.json"))]
            if not have:
                continue
            vals = {x: amplification(load(a.out, c, x)) for x in have}
            seq = [vals[x] for x in have]
            diffs = [abs(y - x) for x, y in zip(seq, seq[1:])]
            conv = len(diffs) >= 2 and diffs[-1] < 0.5 * diffs[-2]
            print(f"| {c} | " + " | ".join(f"{vals[x]:.3f}" if x in vals else "-" for x in res) + " | " +
                  ", ".join(f"{x:.3f}" for x in diffs) + f" | {'yes' if conv else 'no'} |")


if __name__ == "__main__":
    main()
