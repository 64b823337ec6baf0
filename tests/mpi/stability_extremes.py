"""Stability at the extremes (issue 15): re-runs the quick rows of scripts/stability_extremes.py
(the rows marked "quick" there, about half a minute on 2 cores) and checks that
- each verdict (converged / clean stop / FAILED) and the gist of its reason are the ones below,
- doc/stability-extremes.md reports the same verdict for the row, and lists every row of the script
  with the same options, ranks and solver (the report was regenerated after the rows last changed),
- the largest Stokes iteration count of a row is within a factor 2 of the report's.
A verdict that changes (a bug fixed, a solver made stronger or weaker) fails here until the report
is regenerated (scripts/stability_extremes.py) and EXPECTED updated: the report cannot rot silently."""
import importlib.util
import os
import re

from lamina_test import SOURCE, check, finish

# Row id: (verdict, a phrase of the reason), as doc/stability-extremes.md reports them.
EXPECTED = {
    "A5": ("converged", "complete"),
    "B1": ("converged", "complete"),
    "B3": ("clean stop", "Stokes solve inaccurate: true residual"),
    "C2": ("converged", "complete"),
    "D6": ("converged", "complete"),
    "D7": ("converged", "complete"),
    "D9": ("clean stop", "visco-elastic corrector did not converge"),
    "E2": ("converged", "complete"),
    "F1": ("converged", "complete"),
    "F3": ("converged", "complete"),  # LSC, the old particle-quadrature default, did not converge (and the summary crashed)
    "G1": ("converged", "complete"),
    "G5": ("clean stop", "the mesh cannot be split over 8 ranks"),
}

spec = importlib.util.spec_from_file_location("stability_extremes", os.path.join(SOURCE, "scripts", "stability_extremes.py"))
extremes = importlib.util.module_from_spec(spec)
spec.loader.exec_module(extremes)


def documented():
    """Row id -> cells of the report's table (unescaped)."""
    rows = {}
    with open(os.path.join(SOURCE, "doc", "stability-extremes.md")) as f:
        for line in f:
            cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if len(cells) == 11 and cells[0] in {r.id for r in extremes.ROWS}:
                rows[cells[0]] = cells
    return rows


doc = documented()
quick = [r for r in extremes.ROWS if r.quick]
check({r.id for r in quick} == set(EXPECTED), f"the script's quick rows are the ones expected here ({', '.join(r.id for r in quick)})")
stale = [r.id for r in extremes.ROWS if r.id not in doc or doc[r.id][2] != f"`{' '.join(r.args)}`"
         or doc[r.id][3] != str(r.ranks) or doc[r.id][4] != r.solver_name]
check(not stale, "the report lists every row of the script with its options, ranks and solver"
      + (f" (regenerate it: stale or missing {', '.join(stale)})" if stale else ""))
for row in quick:
    r = extremes.run_row(row)
    verdict, phrase = EXPECTED.get(row.id, ("?", ""))
    print(f"{row.id}: {r['verdict']}, {r['reason']} (its max {r['its_max']}, {r['wall']:.1f} s)")
    check(r["verdict"] == verdict and phrase in r["reason"],
          f"{row.id} ({row.knob}): {r['verdict']} as expected ({verdict}, '{phrase}')")
    if row.id in doc:
        reported = doc[row.id][5].strip("*")
        check(reported == r["verdict"], f"{row.id}: the report says {reported}, the run gives {r['verdict']}")
        m = re.match(r"(\d+) /", doc[row.id][7])
        if m and r["its_max"]:
            its = int(m.group(1))
            check(its / 2 <= r["its_max"] <= 2 * its, f"{row.id}: Stokes its max {r['its_max']} within 2x of the report's {its}")
finish()
