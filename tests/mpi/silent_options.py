"""Nothing silent (issue 25, item 12), on 2 ranks:
- -nodal_da_processors_x/_y set the mesh's process grid (read back from the summary's
  rank_grid), the answer does not change with it beyond solver tolerance, and a grid that is not
  the rank count is refused with one line naming the option;
- a -dt above the -dt_max cap (or -dt_elastic) is said once, naming the cap, and the step taken
  is the cap;
- -checkpoint_wall that underflows to 0 (1e-400) or is below a millisecond is refused; 0 is off."""
import subprocess
import tempfile
import os
import json

from lamina_test import ENV, check, command, finish

FOLD = ["-scene", "fold", "-mx", 32, "-my", 16, "-max_steps", 2]


def lamina(args):
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        p = subprocess.run(command(args + ["-output_every", 0, "-summary", summary], 2), env=ENV, capture_output=True, text=True, timeout=300)
        s = json.load(open(summary)) if os.path.exists(summary) else {}
        return p.returncode, p.stdout + p.stderr, s


rc, _, default = lamina(FOLD)
grids = {}
for option, expected in (("-nodal_da_processors_x", [1, 2]), ("-nodal_da_processors_y", [2, 1])):
    rc, text, s = lamina(FOLD + [option, 1])
    grids[option] = s.get("rank_grid")
    check(rc == 0 and s.get("rank_grid") == expected, f"{option} 1: process grid {s.get('rank_grid')} (expected {expected})")
    a, b = default["diagnostics"]["growth_rate"][-1], s["diagnostics"]["growth_rate"][-1]
    check(abs(a - b) <= 1e-6 * abs(a), f"{option} 1: growth rate {b:.10f} against {a:.10f} with PETSc's grid")
check(grids["-nodal_da_processors_x"] != grids["-nodal_da_processors_y"], "the two grids differ")
for args, phrase in ((["-nodal_da_processors_x", 3], "-nodal_da_processors_x"), (["-nodal_da_processors_x", 2, "-nodal_da_processors_y", 2], "-nodal_da_processors_x/_y")):
    rc, text, _ = lamina(FOLD + args)
    errors = [l for l in text.splitlines() if l.startswith("lamina: error:")]
    check(rc != 0 and len(errors) == 1 and phrase in errors[0], f"{' '.join(map(str, args))}: refused ({errors})")

rc, text, s = lamina(FOLD + ["-max_steps", 4, "-dt", 0.01])
warnings = [l for l in text.splitlines() if "warning" in l and "-dt" in l]
dt_max = 0.0004  # the fold's default cap: 0.2% shortening per step at closing velocity 5
times = s.get("times", [])
steps = [b - a for a, b in zip(times, times[1:])]
check(rc == 0 and len(warnings) == 1 and "-dt_max" in warnings[0], f"-dt above -dt_max: warned once ({warnings})")
check(steps and all(abs(d - dt_max) < 1e-12 for d in steps), f"the step taken is the cap ({steps})")
rc, text, s = lamina(FOLD + ["-dt", 1e-5])
check(rc == 0 and "warning: -dt" not in text, "-dt below the cap: no warning")

for value in ("1e-400", "1e-9"):
    rc, text, _ = lamina(FOLD + ["-checkpoint_wall", value])
    errors = [l for l in text.splitlines() if l.startswith("lamina: error:")]
    check(rc != 0 and len(errors) == 1 and "-checkpoint_wall" in errors[0], f"-checkpoint_wall {value}: refused ({errors})")
rc, _, _ = lamina(FOLD + ["-checkpoint_wall", 0])
check(rc == 0, "-checkpoint_wall 0: off, accepted")
finish()
