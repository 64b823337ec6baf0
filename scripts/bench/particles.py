#!/usr/bin/python3
"""Particle phases per step at 1e6 particles (250^2 elements x 16): advection (RK2 and RK4),
location + migration, weights, population control (min 8 / max 32 per element, checked every
step), on 1 and 2 ranks. Scene rotation with the periodic shear flow (every particle moves,
those near the top and bottom cross rank boundaries and the periodic seam). Medians of 3 runs of
10 steps; seconds per step from the LamAdvect/LamMigrate/LamWeights/LamPopulation events."""
import sys

from common import LAMINA, median, run_logged

steps = 10
base = ["-scene", "rotation", "-rotation_flow", "shear", "-mx", "250", "-my", "250", "-particles_per_cell_dim", "4",
        "-max_steps", str(steps), "-dt", "0.002", "-output_every", "0", "-particles_min", "8", "-particles_max", "32"]
events = ["LamAdvect", "LamMigrate", "LamWeights", "LamPopulation"]
print(f"| ranks | scheme | advect | migrate | weights | population | sum [s/step] |")
print("|---|---|---|---|---|---|---|")
for ranks in (1, 2):
    for scheme in ("rk2", "rk4"):
        samples = []
        for _ in range(3):
            out, wall, ev, top = run_logged([LAMINA] + base + ["-advection", scheme], ranks)
            # Exclusive times: migration and weights also run inside advection and population
            # control and are counted under their own names only.
            samples.append([ev.get(e, 0.0) / steps for e in events])
        med = [median([s[k] for s in samples]) for k in range(4)]
        print(f"| {ranks} | {scheme} | {med[0]:.3f} | {med[1]:.3f} | {med[2]:.3f} | {med[3]:.3f} | {sum(med[:3]) + med[3]:.3f} |")
