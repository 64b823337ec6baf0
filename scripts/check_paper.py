#!/usr/bin/python3
"""Sets the fold runs of scripts/paper_runs.py against the paper's statements (section 5, Fig. 6)
and prints a Markdown report (doc/paper-comparison.md quotes it).

  scripts/check_paper.py [--out output/paper] [--res 256x128] [--study 64x32,128x64,256x128]
  scripts/check_paper.py --linear-only [--out DIR] [--res RES]

Each statement is evaluated on the summaries and reported as AGREES or DISAGREES with the
numbers; nothing is tuned. The last section sets the linear-stability predictions of
scripts/growth_rate.py (dominant wavelength, rates at q = 2 pi and 10 pi) beside the runs' first
solves and judges the paper's statements on which wavelength grows faster against both;
--linear-only prints that section alone, with the measured column from whatever summaries
DIR holds (e.g. first solves, -max_steps 0). Exit status 0 unless a needed summary is missing."""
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


# ---------------------------------------------------------------------------------------------
# Linear stability (scripts/growth_rate.py, doc/growth-rate.md): the fold box across its height
# as a stack, rates total like the runs' growth_rate: (d a/dt)/(a V/L) = 1 + q.
# ---------------------------------------------------------------------------------------------
CASES = [("case 1", "case1_q2", "case1_q10"), ("case 2", "case2_q2", "case2_q10"), ("case 3", "case3_q2", "case3_q10"),
         ("case 4", "case4_q2", "case4_q10"), ("Fig. 6a", None, "fig6a"), ("Fig. 6b", None, "fig6b")]
LAMS = [0.04 * (100 ** (i / 24)) for i in range(25)]  # 0.04 .. 4 (q/pi = 50 .. 0.5)


def read_opts(run):
    """The -key value pairs of input/paper/<run>.opts."""
    opts = {}
    with open(os.path.join(ROOT, "input", "paper", run + ".opts")) as f:
        for line in f:
            parts = line.split("#")[0].split()
            if len(parts) == 2 and parts[0].startswith("-"):
                opts[parts[0]] = parts[1]
    return opts


def paper_layer(run):
    """Layer parameters of a paper run: eta, eta_s, couple-stress thickness, penalty ratio, De,
    and the Maxwell factor dt_e/(eta/mu + dt_e) of its stress-free first solve (dt_e = dt_max =
    0.002 L/V, mu = eta V'/(De L), V' = V or V/2 per -fold_De_velocity)."""
    o = read_opts(run)
    eta, eta_s = float(o.get("-mat_2_eta", 10)), float(o.get("-mat_2_eta_s", 1))
    De = float(o.get("-fold_De", 0))
    wall = o.get("-fold_De_velocity", "total") == "wall"
    factor = 1.0
    if De > 0:
        alpha = De * 2.0 / (10.0 * (0.5 if wall else 1.0))  # eta/mu = De L / V'
        factor = 0.002 * 2.0 / 10.0 / (alpha + 0.002 * 2.0 / 10.0)
    return {"eta": eta, "eta_s": eta_s, "t": float(o.get("-mat_2_thickness", 0)), "pen": float(o.get("-fold_penalty", 1000)),
            "De": De, "factor": factor}


def linear_predictions(run):
    """Tool predictions for the run's layer: per model the total rates at q = 2 pi and 10 pi and
    the dominant wavelength over LAMS; the seeded mid-line (the first solve's state, infinitesimal)
    and, for a visco-elastic layer, the same with the first solve's effective viscosities."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import growth_rate as g
    p = paper_layer(run)
    t = p["t"]
    st = g.fold_stack(p["eta"], p["eta_s"], t=t, pen=p["pen"] if t > 0 else math.inf)
    out = {"layer": p}
    for m in ("frozen", "advected"):
        qs = [g.rate(st, lam, m) for lam in LAMS]
        dom = g.dominant(lambda lam: st, LAMS, qs, m)
        out[m] = {"lams": LAMS, "q": qs, "dominant": dom,
                  "q2": 1 + g.rate(st, 1.0, m), "q10": 1 + g.rate(st, 0.2, m)}
    mid = [0.6]
    out["seeded"] = {w: 1 + g.seeded_rates(st, 2 * math.pi / lam, mid)[1][0.6] for w, lam in (("q2", 1.0), ("q10", 0.2))}
    if p["De"] > 0:
        f = p["factor"]
        se = g.fold_stack(p["eta"] * f, p["eta_s"] * f)
        out["seeded_effective"] = {w: 1 + g.seeded_rates(se, 2 * math.pi / lam, mid)[1][0.6] for w, lam in (("q2", 1.0), ("q10", 0.2))}
    return out


def first_solve(out, run, res):
    """Measured first-solve growth rate of a run summary, or None."""
    path = os.path.join(out, f"{run}_{res}.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)["diagnostics"]["growth_rate"][0]


def linear_section(out, res):
    def fmt(v):
        return "-" if v is None else f"{v:.2f}"

    def dom(d):
        if d["q"] is None:
            return "no growing mode"
        lam = d["lambda"]
        txt = f"λ = {lam:.3f} (λ/h {lam / 0.12:.1f}, q/π {2 / lam:.2f}), {1 + d['q']:.2f}"
        return txt if d["bracketed"] else f"none in λ = {LAMS[0]:.2f}..{LAMS[-1]:.0f}: largest at λ = {lam:.2f}, {1 + d['q']:.2f}"

    print("\n## Linear stability of the fold stack (scripts/growth_rate.py, doc/growth-rate.md)\n")
    print("Total rates (d a/dt)/(a V/L) = 1 + q, as the runs' `growth_rate`; the box across its height as a stack "
          "(compressible 0.36 | matrix 0.18 | layer 0.12 | matrix 0.18 | compressible 0.36, fixed free-slip walls). "
          "frozen / advected: normal modes with the director held / rotating with the material lines; seeded: the runs' "
          "first-solve state (interfaces and layering displaced by the same cosine) in the infinitesimal limit, at the "
          f"mid-line; measured: the runs' first solve ({res}, seed 0.05 h). Cases 3 and 4 are visco-elastic: their frozen / "
          "advected columns are the viscous spectra (the relaxed limit); their first solve is the stress-free Maxwell "
          "response, predicted by the seeded state with the effective viscosities (the value after /).\n")
    print("| case | layer | dominant λ, frozen | dominant λ, advected | q = 2π: frozen / advected / seeded / measured | "
          "q = 10π: frozen / advected / seeded / measured |")
    print("|---|---|---|---|---|---|")
    preds = {}
    for name, r2, r10 in CASES:
        P = preds[name] = linear_predictions(r10)
        p = P["layer"]
        lay = f"{p['eta']:g}, {p['eta_s']:g}" + (f", t = {p['t']:g}" if p["t"] else "") + (f", De = {p['De']:g}" if p["De"] else "")
        cells = []
        for w, run in (("q2", r2), ("q10", r10)):
            seeded = fmt(P["seeded"][w]) + (f" / {P['seeded_effective'][w]:.2f}" if "seeded_effective" in P else "")
            meas = fmt(first_solve(out, run, res)) if run else "-"
            cells.append(f"{P['frozen'][w]:.2f} / {P['advected'][w]:.2f} / {seeded} / {meas}")
        print(f"| {name} | {lay} | {dom(P['frozen']['dominant'])} | {dom(P['advected']['dominant'])} | {cells[0]} | {cells[1]} |")
    print()

    def judge(name, r2, r10, text):
        P = preds[name]
        parts = [f"{m} {P[m]['q2']:.2f} vs {P[m]['q10']:.2f} -> {verdict(P[m]['q2'] > P[m]['q10'])}" for m in ("frozen", "advected")]
        parts.append(f"seeded {P['seeded']['q2']:.2f} vs {P['seeded']['q10']:.2f} -> {verdict(P['seeded']['q2'] > P['seeded']['q10'])}")
        m2, m10 = first_solve(out, r2, res), first_solve(out, r10, res)
        if m2 is not None and m10 is not None:
            parts.append(f"runs' first solve {m2:.2f} vs {m10:.2f} -> {verdict(m2 > m10)}")
        print(f"- {text} (q = 2π vs 10π): " + "; ".join(parts))

    print("Statements on which wavelength grows faster, judged against the tool and the runs:\n")
    judge("case 1", "case1_q2", "case1_q10", "Case 1, \"the growth rate is higher for smaller wavenumber in the infinitesimal deformation limit\"")
    judge("case 2", "case2_q2", "case2_q10", "Case 2, \"high wavenumber perturbations do not grow as fast as low wavenumber\"")
    a, b = preds["Fig. 6a"]["advected"], preds["Fig. 6b"]["advected"]
    la, lb = a["dominant"]["lambda"], b["dominant"]["lambda"]
    ok = b["dominant"]["bracketed"] and (not a["dominant"]["bracketed"] or lb > la)
    print(f"- Fig. 6, couple stresses \"act on the larger wavelength\": advected dominant λ {dom(a['dominant'])} without, "
          f"{dom(b['dominant'])} with couple stresses (t = 0.024, P = 1000 eta_s); q = 2π vs 10π with them "
          f"{b['q2']:.2f} vs {b['q10']:.2f} -> **{verdict(ok and b['q2'] > b['q10'])}**")
    print("- Cases 3 and 4 (a dominant q = 10π mode emerging at 25-35% shortening in the visco-elastic case): not judged, "
          "the tool is viscous and infinitesimal; their viscous spectra are in the table.")
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import growth_rate as g
    iso = g.fold_stack(10, 10)
    qi = [g.rate(iso, lam, "frozen") for lam in LAMS]
    di = g.dominant(lambda lam: iso, LAMS, qi, "frozen")
    print(f"- (Not a wavelength statement, for scale) \"for isotropic beams buckling is insignificant at η/η_M = 10\": an isotropic "
          f"layer of viscosity 10 in the same stack has its largest total rate {1 + di['q']:.2f} at λ = {di['lambda']:.2f} "
          f"(λ/h {di['lambda'] / 0.12:.1f}), against {preds['case 1']['advected']['q2']:.2f} (q = 2π) and "
          f"{preds['case 1']['advected']['q10']:.2f} (q = 10π) for case 1's layered layer with the advected director.")
    print("- The runs' seed 0.05 h is not infinitesimal at q = 10π (A q = 0.19): the first solve there falls with the seed "
          "amplitude (doc/growth-rate.md), so the measured q = 10π column is below the infinitesimal one.")
    return preds


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "output", "paper"))
    ap.add_argument("--res", default="256x128")
    ap.add_argument("--study", default="")
    ap.add_argument("--linear-only", action="store_true", help="only the linear-stability section (no run summaries needed)")
    a = ap.parse_args()
    if a.linear_only:
        linear_section(a.out, a.res)
        return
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
    linear_section(a.out, a.res)


if __name__ == "__main__":
    main()
