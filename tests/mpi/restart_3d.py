"""Checkpoint and restart in 3-D (issue 28): the checkpoint holds the 3-D mesh lines and box, the
solution and the particles with their dim-component fields, as in 2-D (the same code).
- the 3-D sinker with particles as the quadrature (the particles sink with the flow) on 2 ranks,
  and the 3-D rotation scene with directors on 1 and 4 ranks (a 3-D process grid): a run split
  by a checkpoint continues the straight one bit for bit, every field and particle, with the
  same iterations and diagnostics;
- a 2-rank 3-D checkpoint continued on 1 and 4 ranks: velocity and pressure within 1e-8 of the
  straight run (rtol 1e-13), no particle lost."""
import tempfile

from continuation import continuation, other_rank_counts
from lamina_test import finish

SINKER = ["-scene", "sinker", "-mx", 8, "-my", 8, "-mz", 8, "-quadrature", "particles", "-stokes_schur_pre", "mass", "-output_every", 4]
ROTATION = ["-scene", "rotation", "-mx", 8, "-my", 8, "-mz", 8, "-output_every", 10]

with tempfile.TemporaryDirectory() as tmp:
    continuation("3-D sinker 8^3, particles as quadrature", SINKER, 8, 2, tmp)
    for ranks in (1, 4):
        continuation(f"3-D rotation 8^3, directors, the {ranks}-rank run", ROTATION, 20, ranks, tmp)

    other_rank_counts("3-D sinker 8^3 at rtol 1e-13", SINKER + ["-stokes_ksp_rtol", "1e-13"], 8, (1, 4), tmp, "sinker_00008.h5")
finish()
