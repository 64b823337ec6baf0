"""The layer-following mesh (-fold_layer_mesh following, doc/design.md "A mesh that follows the
layer"):
- case 1's first solve (q = 2 pi, the 0.05 h interface seed carried by the fitted lines) converges
  with the mesh: the seed response on four meshes per element has observed orders of at least
  1.5 and both elements' Richardson limits agree to 1e-3 (the flat fitted mesh, whose seed is
  sub-element, wanders by 7%: 6.78, 7.31, 7.19, 6.78);
- the lines follow the interfaces: after 20 steps the mesh's interface lines, read from the
  output's node coordinates, lie on the advected tracer lines at every corner column;
- the column mesh keeps particle weights exact (area and first moments to round-off), loses no
  particle, reports its worst element shape, and gives the same answer on 1 and 2 ranks;
- a checkpoint carries the moving mesh: 10 steps + restart + 10 equal 20 straight to the bit;
- -fold_layer_share 0.5 gives my/2 elements across the layer; -fold_layer_mesh following with -mz,
  a share outside [0, 1) and a share beside -fold_layer_elements are refused with one line."""
import json
import os
import subprocess
import tempfile

import h5py
import numpy as np

from continuation import continuation, lamina
from lamina_test import ENV, SOURCE, check, command, finish, lamina_lines, run

CASE1 = ["-options_file", os.path.join(SOURCE, "input", "paper", "case1_q2.opts"), "-gauss_property", "nearest", "-fold_layer_mesh", "following"]


def mesh(mx, element):
    my = mx // 2
    return ["-mx", mx, "-my", my, "-element", element, "-fold_layer_elements", my // 2]


def seed_response(mx, element):
    s = run(CASE1 + mesh(mx, element) + ["-max_steps", 0, "-stokes_ksp_rtol", 1e-10], ranks=2)
    return s["diagnostics"]["seed_response"][0]


limits = {}
for element, sizes in (("q1p0", (64, 128, 256, 512)), ("q2p1", (32, 64, 128, 256))):
    r = [seed_response(mx, element) for mx in sizes]
    d = np.diff(r)
    orders = [np.log2(abs(d[k] / d[k + 1])) for k in range(len(d) - 1)]
    limits[element] = r[-1] + d[-1] / (2 ** orders[-1] - 1)
    print(f"{element}: seed response {', '.join(f'{v:.5f}' for v in r)}; orders {', '.join(f'{p:.2f}' for p in orders)}; limit {limits[element]:.5f}")
    check(min(orders) >= 1.5, f"{element}: case 1's first-solve seed response converges on the layer-following mesh (orders {min(orders):.2f} ... {max(orders):.2f} >= 1.5)")
check(abs(limits["q1p0"] / limits["q2p1"] - 1) < 1e-3, f"Q1-P0 and Q2-P1 limits agree: {limits['q1p0']:.5f}, {limits['q2p1']:.5f}")

SHORT = CASE1 + mesh(64, "q1p0") + ["-stokes_ksp_rtol", 1e-10]
one, two = run(SHORT + ["-max_steps", 10], ranks=1), run(SHORT + ["-max_steps", 10], ranks=2)
a1, a2 = one["diagnostics"]["amplitude"]["mid"][-1], two["diagnostics"]["amplitude"]["mid"][-1]
check(abs(a1 / a2 - 1) < 1e-7, f"10 steps on 1 and 2 ranks: mid-line amplitude {a1:.10f}, {a2:.10f}")
w, q = two["particle_weights"], two["layer_following_mesh"]
check(w["area_error"] < 1e-12 and w["moment_error"] < 1e-12 and w["fallback_elements"] == 0,
      f"column mesh: particle weights integrate area and first moments exactly ({w['area_error']:.1e}, {w['moment_error']:.1e})")
check(two["particles_lost"] == 0 and one["particles_lost"] == 0, "no particle lost on the moving mesh")
check(1 < q["worst_aspect_ratio"] < 10 and 45 < q["smallest_angle_degrees"] < 90,
      f"worst element reported: aspect ratio {q['worst_aspect_ratio']:.2f}, smallest angle {q['smallest_angle_degrees']:.1f} degrees")

with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "follow")
    # -fold_layer_share 0.5 on 64 x 32: the same 16 elements across the layer as SHORT's.
    shared = [a for a in SHORT if a not in ("-fold_layer_elements", 16)] + ["-fold_layer_share", 0.5]
    rc, _ = lamina(shared + ["-max_steps", 20, "-output_every", 20], 2, out)
    check(rc == 0, "20 steps with output")
    with h5py.File(os.path.join(out, "fold_00020.h5")) as f:
        heights = np.asarray(f["mesh/coordinates"][()]).reshape(33, 65, 2)[:, :, 1]  # rows of nodes, x fastest
    with open(os.path.join(out, "s.json")) as f:
        s = json.load(f)
    amplitude = s["diagnostics"]["amplitude"]
    rows = {"bottom": 8, "top": 24}  # (my - layer elements) / 2 and + layer elements
    for name, row in rows.items():
        a = 0.5 * np.ptp(heights[row])
        check(abs(a / amplitude[name][-1] - 1) < 1e-4 and amplitude[name][-1] > 1.2 * amplitude[name][0],
              f"after 20 steps mesh line {row} follows the {name} interface: half its height range {a:.7f}, the tracer's amplitude"
              f" {amplitude[name][-1]:.7f} (grown from {amplitude[name][0]:.4f})")
    thickness, expected = np.mean(heights[24] - heights[8]), 0.12 / (1 - s["shortening"])
    check(abs(thickness / expected - 1) < 1e-3, f"the lines thicken with the layer: mean {thickness:.5f}, area-conserving {expected:.5f}")
    continuation("layer-following fold 64 x 32", SHORT + ["-output_every", 10], 20, 2, tmp)

for bad, option in ((["-mz", 4, "-fold_layer_elements", 2, "-fold_layer_mesh", "following"], "-fold_layer_mesh"), (["-fold_layer_share", 1.5], "-fold_layer_share"),
                    (["-fold_layer_share", 0.5, "-fold_layer_elements", 2], "-fold_layer_share")):
    p = subprocess.run(command(["-scene", "fold", "-mx", 8, "-my", 4, "-output_every", 0] + bad, 1), env=ENV, capture_output=True, text=True)
    lines = lamina_lines(p.stderr)
    check(p.returncode != 0 and len(lines) == 1 and option in lines[0], f"{' '.join(map(str, bad))}: refused with one line: {lines}")
finish()
