"""Grid-scale growth monitor (issue 14; include/lamina/grid_scale.hpp):
- paper case 3 (De = 5, unregularised) at 128 x 64 and 256 x 128 to 2.2% shortening: one warning
  line containing "grid-scale growth", at the step where the rule applied to the reported
  roughness series says (R grown 10x at > 10% per step and above 0.25: steps 10 and 9 today), and
  no later on the finer mesh (grid-scale growth has no continuum bound); the summary's roughness series has
  one value per solve and the fold CSV carries the same column;
- the same on 2 ranks at 128 x 64: the roughness series agrees to 1e-6 and the warning step is the same;
- paper case 1 (viscous) and Fig. 6a at 128 x 64 to 10% shortening: no warning, R stays within
  a factor 2 of its first value (a resolved fold keeps R = (k dx)^2 whatever its amplitude)."""
import csv
import os
import subprocess
import tempfile

from lamina_test import ENV, SOURCE, check, command, finish


def fold(case, mx, my, shortening, ranks=1):
    with tempfile.TemporaryDirectory() as out:
        args = ["-options_file", os.path.join(SOURCE, "input/paper", case + ".opts"), "-mx", mx, "-my", my, "-max_shortening", shortening,
                "-output_every", 1000, "-output_dir", out, "-summary", os.path.join(out, "s.json"), "-stokes_ksp_rtol", "1e-10"]
        proc = subprocess.run(command(args, ranks), env=ENV, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(proc.stdout + proc.stderr)
        import json
        summary = json.load(open(os.path.join(out, "s.json")))
        rows = list(csv.DictReader(open(os.path.join(out, "fold_series.csv"))))
    warnings = [line for line in proc.stdout.splitlines() if "grid-scale growth" in line]
    return summary, rows, warnings


def rule(R):
    """The monitor's rule (include/lamina/grid_scale.hpp) on the reported series: the first step
    of a run of steps each growing R by > 10% where R exceeds 10x the run's start and 0.25."""
    start = None
    for k, r in enumerate(R):
        if not (k > 0 and R[k - 1] > 0 and r > 1.1 * R[k - 1]):
            start = r
        elif r > 10 * start and r > 0.25:
            return k
    return -1


steps = {}
for mx, my in ((128, 64), (256, 128)):  # to 2.2% shortening: 11-12 steps
    s, rows, warnings = fold("case3_q10", mx, my, 0.022)
    R = s["roughness"]
    step = steps[mx] = rule(R)
    print(f"case 3 {mx} x {my}: roughness {', '.join(f'{r:.3g}' for r in R)}")
    print("\n".join(warnings))
    check(len(warnings) == 1 and s["grid_scale_warnings"]["step"] == [step] and f"step {step}:" in warnings[0],
          f"case 3 {mx} x {my}: one grid-scale warning, at step {s['grid_scale_warnings']['step']} (the rule on the roughness series: {step})")
    check(len(R) == s["steps"] + 1 and all(abs(float(r["roughness"]) - v) <= 1e-8 * v for r, v in zip(rows, R)),
          f"case 3 {mx} x {my}: {len(R)} roughness values, one per solve, the same in the CSV")
    if mx == 128:
        s2, _, warnings2 = fold("case3_q10", mx, my, 0.022, ranks=2)
        diff = max(abs(a - b) / b for a, b in zip(s2["roughness"], R))
        check(diff < 1e-6 and s2["grid_scale_warnings"]["step"] == [step] and len(warnings2) == 1,
              f"case 3 {mx} x {my}, 2 ranks: roughness within {diff:.1e} of 1 rank, warning at the same step")

# Mesh-scale growth is faster on the finer mesh (its rate has no continuum bound): it warns no later.
check(0 < steps[256] <= steps[128], f"case 3: the finer mesh warns no later (step {steps[256]} at 256 x 128, {steps[128]} at 128 x 64)")

for case in ("case1_q10", "fig6a"):
    s, _, warnings = fold(case, 128, 64, 0.1)
    R = s["roughness"]
    check(not warnings and max(R) < 2 * R[0] and min(R) > 0.5 * R[0],
          f"{case} (viscous) 128 x 64 to 10%: no warning, roughness {min(R):.3g} ... {max(R):.3g} (first {R[0]:.3g})")
finish()
