"""The accuracy-cost report's claims, on its quick subset (scripts/accuracy_cost.py --quick, about
half a minute), so that doc/accuracy-cost.md cannot rot silently:
- fletcher: the error against Fletcher's formula falls at second order with -mx -my alone
  (8 x 16, 16 x 32, 32 x 64; slope >= 1.8), and at the default rtol q carries less than 1e-4
  of solver error (against rtol 1e-12: the solve is for the perturbation);
- fold (case 2, q = 2 pi, 32 x 16, to 10%): -time_order 1 errs at first order in dt (slope
  0.8-1.2 between dt and dt/2) and -time_order 2 at dt is at least 20x more accurate than
  -time_order 1 at dt/2;
- ve_shear: sigma_xx(1) errs at first order in dt_e (slope 0.9-1.1) against the exact
  corotational Maxwell solution, with dt = dt_e and with dt = dt_e/10 (the blend)."""
import math
import os
import sys

from lamina_test import LAMINA, SOURCE, check, finish, slope

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import accuracy_cost as ac  # noqa: E402

ac.LAMINA, ac.REPEATS = LAMINA, 1
rows, _ = ac.run_all(quick=True)


def errors(benchmark, knob, prefix=""):
    return [(r["setting"], r["error"]) for r in rows if r["benchmark"] == benchmark and r["knob"] == knob and r["setting"].startswith(prefix)]


res = [e for _, e in errors("fletcher", "resolution")]
s = slope([1 / 16, 1 / 32, 1 / 64], res)
check(s >= 1.8, f"fletcher: error {', '.join(f'{e:.2e}' for e in res)} against the formula, slope {s:.2f} >= 1.8")
default = dict(errors("fletcher", "solver rtol"))["rtol 1e-08"]
check(default < 1e-4, f"fletcher: solver error at the default rtol {default:.1e} < 1e-4 of q")
t = dict(errors("fold", "time order, dt"))
s1 = math.log(t["order 1, dt 0.0004"] / t["order 1, dt 0.0002"]) / math.log(2)
check(0.8 <= s1 <= 1.2, f"fold: -time_order 1 error {t['order 1, dt 0.0004']:.2e}, {t['order 1, dt 0.0002']:.2e}: slope {s1:.2f}")
check(t["order 2, dt 0.0004"] * 20 < t["order 1, dt 0.0002"],
      f"fold: -time_order 2 at dt ({t['order 2, dt 0.0004']:.1e}) beats -time_order 1 at dt/2 ({t['order 1, dt 0.0002']:.1e}) 20x")
for label in ("dt = dt_e", "dt = dt_e/10"):
    e = [err for setting, err in errors("ve_shear", "dt_e") if setting.endswith(label)]
    s = slope([0.2, 0.1, 0.05], e)
    check(0.9 <= s <= 1.1, f"ve_shear, {label}: error {', '.join(f'{x:.3f}' for x in e)}, slope {s:.2f} in dt_e")
finish()
