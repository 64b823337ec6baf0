"""Checkpoint and restart in 3-D (issue 28): the checkpoint holds the 3-D mesh lines and box, the
solution and the particles with their dim-component fields, as in 2-D (the same code).
- the 3-D sinker with particles as the quadrature (the particles sink with the flow) on 2 ranks,
  and the 3-D rotation scene with directors on 1 and 4 ranks (a 3-D process grid): a run split
  by a checkpoint continues the straight one bit for bit, every field and particle, with the
  same iterations and diagnostics;
- a 2-rank 3-D checkpoint continued on 1 and 4 ranks: velocity and pressure within 1e-8 of the
  straight run (rtol 1e-13), no particle lost."""
import os
import tempfile

import numpy as np

from continuation import continuation, datasets, lamina, summary
from lamina_test import check, finish

SINKER = ["-scene", "sinker", "-mx", 8, "-my", 8, "-mz", 8, "-quadrature", "particles", "-stokes_schur_pre", "mass", "-output_every", 4]
ROTATION = ["-scene", "rotation", "-mx", 8, "-my", 8, "-mz", 8, "-output_every", 10]

with tempfile.TemporaryDirectory() as tmp:
    continuation("3-D sinker 8^3, particles as quadrature", SINKER, 8, 2, tmp)
    for ranks in (1, 4):
        continuation("3-D rotation 8^3, directors", ROTATION, 20, ranks, tmp)

    tight = SINKER + ["-stokes_ksp_rtol", "1e-13"]
    straight, _ = continuation("3-D sinker 8^3 at rtol 1e-13", tight, 8, 2, tmp)
    ref = datasets(os.path.join(straight, "sinker_00008.h5"))
    for ranks in (1, 4):
        out = os.path.join(tmp, f"ranks{ranks}")
        rc1, _ = lamina(tight + ["-max_steps", 4, "-checkpoint_every", 4], 2, out)
        rc2, _ = lamina(["-restart", os.path.join(out, "checkpoint"), "-max_steps", 8], ranks, out)
        if rc1 or rc2:
            check(False, f"2-rank 3-D checkpoint restarted on {ranks} rank(s) runs (rc {rc1}, {rc2})")
            continue
        got, s = datasets(os.path.join(out, "sinker_00008.h5")), summary(out)
        rel = {k: np.linalg.norm(got[k] - ref[k]) / np.linalg.norm(ref[k]) for k in ("fields/velocity", "fields/pressure")}
        check(max(rel.values()) < 1e-8 and s["particles_lost"] == 0 and s["particles_final"] == summary(straight)["particles_final"],
              f"2-rank 3-D checkpoint continued on {ranks} rank(s): velocity {rel['fields/velocity']:.1e}, pressure "
              f"{rel['fields/pressure']:.1e} relative to the straight run (< 1e-8), particles {s['particles_final']}, lost {s['particles_lost']}")
finish()
