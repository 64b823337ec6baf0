"""Gauss points from the particles' least-squares linear fit (-gauss_property linear; the fit in
src/stokes/quadrature.cpp, doc/paper-comparison.md "The long waves of Fig. 6b"):
- case 1's first-solve seed response with Q2-P1 on the layer-following mesh (32 x 16 ... 256 x 128)
  converges at observed orders of at least 1.5 to within 1e-3 of the Q1-P0 limit 6.8125
  (tests/mpi/layer_mesh.py), closer than the element average on every mesh;
- it keeps the mirror symmetry of Fig. 6b (free-slip walls, a cosine seed): after 20 steps on
  64 x 32 the odd mode a1 is at rounding level (below 1e-9 A0), where the nearest particle, whose
  ties at the Gauss points break the symmetry, leaves more than 1e-7 A0; and it seeds the long
  wave a4 no more than the element average does (within a factor 3; a fit of the layered C
  itself, not of the director, seeded it 400 times more);
- the fold gives the same amplitude on 1 and 2 ranks."""
import csv
import os
import tempfile

import numpy as np

from lamina_test import SOURCE, check, finish, run

Q1_LIMIT = 6.8125
CASE1 = ["-options_file", os.path.join(SOURCE, "input", "paper", "case1_q2.opts"), "-element", "q2p1", "-fold_layer_share", 0.5,
         "-fold_layer_mesh", "following", "-stokes_ksp_rtol", 1e-10, "-max_steps", 0]


def seed_response(mx, prop):
    return run(CASE1 + ["-mx", mx, "-my", mx // 2, "-gauss_property", prop], ranks=2)["diagnostics"]["seed_response"][0]


sizes = (32, 64, 128, 256)
linear = [seed_response(mx, "linear") for mx in sizes]
average = [seed_response(mx, "average") for mx in sizes[:3]]
d = np.diff(linear)
orders = [np.log2(abs(d[k] / d[k + 1])) for k in range(len(d) - 1)]
limit = linear[-1] + d[-1] / (2 ** orders[-1] - 1)
print(f"linear: {', '.join(f'{v:.5f}' for v in linear)}; orders {', '.join(f'{p:.2f}' for p in orders)}; limit {limit:.5f}")
print(f"average: {', '.join(f'{v:.5f}' for v in average)}")
check(min(orders) >= 1.5, f"case 1 Q2-P1 linear: the seed response converges (orders {min(orders):.2f} ... {max(orders):.2f} >= 1.5)")
check(abs(limit / Q1_LIMIT - 1) < 1e-3, f"its limit {limit:.5f} is Q1-P0's {Q1_LIMIT} to 1e-3")
check(all(abs(l - Q1_LIMIT) < abs(a - Q1_LIMIT) for l, a in zip(linear, average)), "closer to the limit than the element average on every mesh")

FIG6B = ["-options_file", os.path.join(SOURCE, "input", "paper", "fig6b.opts"), "-mx", 64, "-my", 32, "-element", "q2p1", "-max_steps", 20,
         "-stokes_ksp_rtol", 1e-10]
A0 = 0.05 * 0.12
with tempfile.TemporaryDirectory() as tmp:
    odd, long = {}, {}
    for prop in ("linear", "nearest", "average"):
        path = os.path.join(tmp, prop + ".csv")
        s = run(FIG6B + ["-gauss_property", prop, "-fold_csv", path], ranks=2)
        with open(path) as f:
            last = list(csv.DictReader(f))[-1]
        odd[prop], long[prop] = abs(float(last["a1"])) / A0, abs(float(last["a4"])) / A0
        if prop == "linear":
            two = s["diagnostics"]["amplitude"]["mid"][-1]
    check(odd["linear"] < 1e-9 < 1e-7 < odd["nearest"], f"Fig. 6b 64 x 32, 20 steps: odd mode a1 {odd['linear']:.1e} A0 (linear), {odd['nearest']:.1e} A0 (nearest)")
    # Fitting the layered C itself (not the director) seeded mode 4 at 400 times the average's.
    check(long["linear"] < 3 * long["average"], f"the long wave a4: {long['linear']:.1e} A0 (linear), {long['average']:.1e} A0 (average)")
one = run(FIG6B + ["-gauss_property", "linear"], ranks=1)["diagnostics"]["amplitude"]["mid"][-1]
check(abs(one / two - 1) < 1e-7, f"1 and 2 ranks: mid-line amplitude {one:.10f}, {two:.10f}")
finish()
