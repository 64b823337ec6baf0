"""The mesh-convergence tool (scripts/convergence.py): on synthetic sequences with a known limit
it recovers the order and the limit within its error bar, and it flags sequences that are not
asymptotic (orders that disagree) or do not converge monotonically; on real runs, the manufactured
solution's velocity error goes to 0 at order 2 and the Fletcher growth rate's limit contains the
thick-plate formula within its error bar (MUMPS, 1 rank); bad --meshes gets one error line."""
import os
import subprocess
import sys

from lamina_test import ENV, LAMINA, SOURCE, check, finish

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
from convergence import extrapolate  # noqa: E402

# f = 3 + 0.5 h^2 + 0.2 h^3 on h = 1/8 .. 1/64: order 2, limit 3.
values = [3 + 0.5 * h * h + 0.2 * h ** 3 for h in (1 / 8, 1 / 16, 1 / 32, 1 / 64)]
s = extrapolate(values)
check(s["asymptotic"] and abs(s["orders"][-1] - 2) < 0.05 and abs(s["limit"] - 3) <= s["error_bar"] and s["error_bar"] < 2e-4,
      f"synthetic h^2 sequence: orders {s['orders']}, limit {s['limit']:.10f} +- {s['error_bar']:.1e}")
# A pre-asymptotic sequence (orders 1.3 then 2) and an oscillating one.
s = extrapolate([1.0, 1.5, 1.7, 1.75])
check(not s["asymptotic"] and "differ" in s["reason"], f"pre-asymptotic sequence flagged: {s['reason']}")
s = extrapolate([1.0, 1.5, 1.3, 1.35])
check(s["limit"] is None and not s["asymptotic"], f"oscillating sequence: no limit ({s['reason']})")

TOOL = ["/usr/bin/python3", os.path.join(SOURCE, "scripts", "convergence.py"), "--lamina", LAMINA]


def study(args):
    p = subprocess.run(TOOL + args, env=ENV, capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


rc, text = study(["--meshes", "8x8,16x16,32x32,64x64", "--value", "diagnostics.u_L2", "--", "-scene", "mms"])
lines = text.splitlines()
orders = [float(v) for v in lines[4].split(":")[1].split(",")]
lim, bar = float(lines[5].split()[1]), float(lines[5].split()[3])
check(rc == 0 and all(1.9 < p < 2.1 for p in orders) and abs(lim) <= bar and "(asymptotic)" in lines[5],
      f"mms velocity error: orders {orders}, limit {lim:.2e} +- {bar:.1e}")

rc, text = study(["--meshes", "16x32,32x64,64x128,128x256", "--value", "diagnostics.q", "--", "-scene", "fletcher", "-options_file",
                  os.path.join(SOURCE, "input", "solvers", "mumps.opts")])
lines = text.splitlines()
lim, bar = float(lines[5].split()[1]), float(lines[5].split()[3])
exact = 23.69502276790574  # Fletcher's thick-plate formula at the scene's defaults (R = 100, lambda/H = 10)
check(rc == 0 and abs(lim - exact) <= bar and bar < 1e-3 * exact and "(asymptotic)" in lines[5],
      f"fletcher growth rate: limit {lim:.6f} +- {bar:.1e}, thick-plate formula {exact:.6f}")

rc, text = study(["--meshes", "8x8,16x8,32x32", "--value", "diagnostics.u_L2", "--", "-scene", "mms"])
errors = [l for l in text.splitlines() if "error" in l]
check(rc != 0 and len(errors) == 1 and "--meshes" in errors[0], f"unequal refinement refused: {errors}")
finish()
