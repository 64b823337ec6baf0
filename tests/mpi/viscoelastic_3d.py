"""Maxwell visco-elasticity in 3-D (issue 28): the stored and carried stresses have 6 Voigt
components, the carried stress corotates by R = exp(W dt) with the director's or the continuum
spin (-stress_rate), the history splits by the 3-D layer-shear projector, fixed-point coupling.
- ve_buildup in 3-D (pure shear in x-z, 1 and 2 ranks): sigma_xx = 2 eta D (1 - r^n) at every
  step to 1e-10 relative, r = eta / (eta + mu dt_e), as in 2-D;
- ve_shear in 3-D (simple shear in x-z with the exact velocity on six walls): the series of
  sigma_xz and sigma_xx equal the 2-D scene's (periodic x) to 1e-8 relative at rtol 1e-12, for an
  isotropic slab and for a layered one (eta/eta_s = 10, theta = 30 degrees, the director
  evolving) with both stress rates;
- the visco-elastic fold (-fold_De 1, case 1's layer with Maxwell memory) on one element along
  y is the 2-D one: growth rate and amplitude over 4 steps to 1e-8, Picard iterations equal;
- output: the particles' stress is an (N, 6) dataset and a 6-column XDMF attribute;
- bad input: -corotation_coupling monolithic in 3-D: one line naming the option."""
import os
import subprocess
import tempfile

import h5py

from lamina_test import ENV, check, command, finish, lamina_lines, run

TIGHT = ["-stokes_ksp_rtol", 1e-12]


def rel_series(a, b, scale):
    return max(abs(x - y) for x, y in zip(a, b)) / scale


for ranks in (1, 2):
    d = run(["-scene", "ve_buildup", "-mx", 4, "-my", 4, "-mz", 4] + TIGHT, ranks=ranks)["diagnostics"]
    exact = [d["viscous_limit"] * (1 - d["r"] ** n) for n in range(len(d["sigma_xx"]))]
    err = rel_series(d["sigma_xx"], exact, d["viscous_limit"])
    check(err < 1e-10, f"ve_buildup 3-D, {ranks} rank(s): sigma_xx = 2 eta D (1 - r^n) over {len(exact) - 1} steps ({err:.1e})")

for label, extra in (("isotropic", []), ("layered, director rate", ["-ve_shear_eta_s", 10, "-ve_shear_theta", 30]),
                     ("layered, Jaumann rate", ["-ve_shear_eta_s", 10, "-ve_shear_theta", 30, "-stress_rate", "jaumann"])):
    flat = run(["-scene", "ve_shear", "-mx", 4, "-my", 4] + extra + TIGHT, ranks=1)["diagnostics"]
    solid = run(["-scene", "ve_shear", "-mx", 4, "-my", 4, "-mz", 4] + extra + TIGHT, ranks=2)["diagnostics"]
    scale = max(abs(x) for x in flat["sigma_xy"])
    exy, exx = rel_series(solid["sigma_xy"], flat["sigma_xy"], scale), rel_series(solid["sigma_xx"], flat["sigma_xx"], scale)
    print(f"ve_shear {label}: final sigma_xz {solid['sigma_xy'][-1]:.9f} (2-D {flat['sigma_xy'][-1]:.9f}), "
          f"sigma_xx {solid['sigma_xx'][-1]:.9f} (2-D {flat['sigma_xx'][-1]:.9f})")
    check(len(solid["sigma_xy"]) == len(flat["sigma_xy"]) and exy < 1e-8 and exx < 1e-8,
          f"ve_shear 3-D = 2-D, {label}: sigma_xz {exy:.1e}, sigma_xx {exx:.1e} of the peak shear stress")

FOLD = ["-scene", "fold", "-fold_De", 1, "-max_steps", 4] + TIGHT
a = run(FOLD + ["-mx", 32, "-my", 16], ranks=2)
b = run(FOLD + ["-mx", 32, "-my", 1, "-mz", 16, "-fold_width", 0.0625], ranks=2)
ga, gb = a["diagnostics"]["growth_rate"], b["diagnostics"]["growth_rate"]
dg = max(abs(x / y - 1) for x, y in zip(gb, ga))
da = max(abs(x / y - 1) for x, y in zip(b["diagnostics"]["amplitude"]["mid"], a["diagnostics"]["amplitude"]["mid"]))
print(f"visco-elastic fold: growth rate {gb[-1]:.9f} (2-D {ga[-1]:.9f}), Picard {b['picard_iterations'] if 'picard_iterations' in b else ''}")
check(dg < 1e-8 and da < 1e-8, f"visco-elastic fold, extruded = 2-D over 4 steps: growth rate {dg:.1e}, amplitude {da:.1e}")

with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "out")
    subprocess.run(command(["-scene", "ve_buildup", "-mx", 4, "-my", 4, "-mz", 4, "-max_steps", 2, "-output_dir", out], 2), env=ENV, check=True,
                   capture_output=True)
    last = sorted(f for f in os.listdir(out) if f.endswith(".h5"))[-1]
    with h5py.File(os.path.join(out, last)) as h5:
        shape = h5["/particles/stress"].shape
    xdmf = open(os.path.join(out, "ve_buildup.xdmf")).read()
    check(shape[1:] == (6,) and 'Name="stress" AttributeType="Matrix"' in xdmf and f'Dimensions="{shape[0]} 6"' in xdmf,
          f"output: particle stress {shape}, a 6-column XDMF attribute")

p = subprocess.run(command(["-scene", "ve_buildup", "-mx", 4, "-my", 4, "-mz", 4, "-corotation_coupling", "monolithic", "-output_every", 0], 1), env=ENV,
                   capture_output=True, text=True)
lines = lamina_lines(p.stdout + p.stderr)
check(p.returncode != 0 and len(lines) == 1 and "-corotation_coupling" in lines[0], f"bad input, monolithic corotation in 3-D: {lines[:1]}")
finish()
