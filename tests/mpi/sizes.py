"""Sizes (issue 25, item 10), on 1 and 2 ranks: counts that overflow this PETSc's 32-bit indices
(-particles_per_cell_dim 46341 and 10000, -mx 100000 -my 100000, -mx 20000 -my 20000) and runs
the node cannot hold (-mx 3000 -my 3000, -particles_min 1000000) are refused at start with one
line naming the options, before anything is allocated (within 10 s). The estimate is honest: for a fold and Fig. 6b (rotation dof)
it lies above the measured peak resident size of each rank and within 2.5 times it."""
import os
import subprocess
import tempfile
import time
import json

from lamina_test import ENV, check, command, finish

FOLD = ["-scene", "fold", "-mx", 16, "-my", 8, "-max_steps", 0, "-output_every", 0]
CASES = {
    "-particles_per_cell_dim 46341": ["-particles_per_cell_dim", 46341],
    "-particles_per_cell_dim 10000": ["-particles_per_cell_dim", 10000],
    "-particles_min 1000000": ["-particles_min", 1000000],
    "-mx 100000 -my 100000": ["-mx", 100000, "-my", 100000],
    "-mx 20000 -my 20000": ["-mx", 20000, "-my", 20000],
    "-mx 3000 -my 3000": ["-mx", 3000, "-my", 3000],
}


def lamina(args, ranks):
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        start = time.time()
        p = subprocess.run(command(args + ["-summary", summary], ranks), env=ENV, capture_output=True, text=True, timeout=600)
        errors = [l for l in (p.stdout + p.stderr).splitlines() if l.startswith("lamina: error:")]
        s = json.load(open(summary)) if os.path.exists(summary) else {}
        return p.returncode, errors, time.time() - start, s


for ranks in (1, 2):
    for name, extra in CASES.items():
        rc, errors, elapsed, _ = lamina(FOLD + extra, ranks)
        check(rc != 0 and len(errors) == 1 and elapsed < 10 and "-mx/-my" in errors[0] and "PETSC ERROR" not in errors[0],
              f"{ranks} rank(s), {name}: refused in {elapsed:.1f} s ({errors[:1]})")
for name, args in (("fold 256 x 128", ["-scene", "fold", "-mx", 256, "-my", 128, "-max_steps", 1, "-output_every", 0]),
                   ("Fig. 6b 128 x 64", ["-options_file", os.path.join(os.environ.get("LAMINA_SOURCE", "."), "input/paper/uniform/fig6b.opts"),
                                         "-mx", 128, "-my", 64, "-max_steps", 0, "-output_every", 0])):
    for ranks in (1, 2):
        rc, errors, _, s = lamina(args, ranks)
        m = s.get("memory_bytes", {})
        est, peak = m.get("estimate_per_rank", 0), m.get("peak_per_rank", 1)
        check(rc == 0 and peak < est < 2.5 * peak, f"{name}, {ranks} rank(s): estimate {est / 1e6:.0f} MB per rank, peak {peak / 1e6:.0f} MB")
finish()
