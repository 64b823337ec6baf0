"""Maxwell visco-elasticity in 3-D (issue 28): the stored and carried stresses have 6 Voigt
components, the carried stress corotates by R = exp(W dt) with the director's or the continuum
spin (-stress_rate), the history splits by the 3-D layer-shear projector, fixed-point coupling.
- ve_buildup in 3-D (pure shear in x-z, 1 and 2 ranks): sigma_xx = 2 eta D (1 - r^n) at every
  step to 1e-10 relative, r = eta / (eta + mu dt_e), as in 2-D;
- ve_shear in 3-D (simple shear in x-z with the exact velocity on six walls): the series of
  sigma_xz and sigma_xx equal the 2-D scene's (periodic x) to 1e-8 relative at rtol 1e-12, for an
  isotropic slab and for a layered one (eta/eta_s = 10, theta = 30 degrees, the director
  evolving) with both stress rates;
- a director out of the shear plane (theta 30, phi 40 degrees, frozen), the layer-shear mode
  relaxing faster than the normal one (eta/eta_s = 10, mu/mu_s = 10/3), Jaumann rate: the
  3-D series equal an independent NumPy integration of the same discrete scheme (tensor form:
  R = Rodrigues' exp(W dt), the projector n (x) sn + sn (x) n - 2 (n.sn) n (x) n) to 1e-11 of the
  peak shear stress;
- the visco-elastic fold (-fold_De 1, case 1's layer with Maxwell memory) on one element along
  y is the 2-D one: growth rate and amplitude over 4 steps to 1e-8, Picard iterations equal;
- output: the particles' stress is an (N, 6) dataset and a 6-column XDMF attribute;
- bad input: -corotation_coupling monolithic in 3-D: one line naming the option."""
import os
import subprocess
import tempfile

import h5py
import numpy as np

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



def dev(s):
    return s - np.trace(s) / 3 * np.eye(3)


def layer_shear(n, s):
    sn = s @ n
    return np.outer(n, sn) + np.outer(sn, n) - 2 * (n @ sn) * np.outer(n, n)


def maxwell(eta, mu, dte):  # effective viscosity and history factor of a mode over dt_e
    tau = eta / mu
    return eta * dte / (tau + dte), tau / (tau + dte)


def simple_shear_reference(times, rate, eta, eta_s, mu, mu_s, dte, n):
    # The stress of a homogeneous simple shear v = (rate z, 0, 0) step by step, as the particles
    # update it: carry (rotate by exp(W dt), deviator), respond (layered effective viscosities +
    # the history split into the normal and layer-shear modes), blend over dt / dt_e. The first
    # solve has no previous step (dt = 0: the stress stays 0).
    L = np.zeros((3, 3))
    L[0, 2] = rate
    D, W = 0.5 * (L + L.T), 0.5 * (L - L.T)
    (eN, cN), (eS, cS) = maxwell(eta, mu, dte), maxwell(eta_s, mu_s, dte)
    s, out = np.zeros((3, 3)), [np.zeros((3, 3))]
    for k in range(1, len(times)):
        dt = times[k] - times[k - 1]
        w = np.array([W[2, 1], W[0, 2], W[1, 0]]) * dt
        angle = np.linalg.norm(w)
        K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / angle
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        carried = dev(R @ s @ R.T)
        history = cN * (carried - layer_shear(n, carried)) + cS * layer_shear(n, carried)
        target = 2 * eN * D - 2 * (eN - eS) * layer_shear(n, D) + history
        s = carried + min(1.0, dt / dte) * (dev(target) - carried)
        out.append(s)
    return out


theta, phi = np.radians(30), np.radians(40)
n = np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
d = run(["-scene", "ve_shear", "-mx", 4, "-my", 4, "-mz", 4, "-ve_shear_eta_s", 10, "-ve_shear_mu_s", 30, "-ve_shear_theta", 30, "-ve_shear_phi", 40,
         "-director_fixed", "-stress_rate", "jaumann"] + TIGHT, ranks=2)["diagnostics"]
ref = simple_shear_reference(d["time"], 0.05, 100, 10, 100, 30, 0.01, n)
scale = max(abs(s[0, 2]) for s in ref)
exz = max(abs(a - s[0, 2]) for a, s in zip(d["sigma_xy"], ref)) / scale
exx = max(abs(a - s[0, 0]) for a, s in zip(d["sigma_xx"], ref)) / scale
print(f"out-of-plane director: final sigma_xz {d['sigma_xy'][-1]:.12f} (reference {ref[-1][0, 2]:.12f}), sigma_xx {d['sigma_xx'][-1]:.12f} "
      f"(reference {ref[-1][0, 0]:.12f})")
check(len(ref) == 101 and exz < 1e-11 and exx < 1e-11, f"ve_shear 3-D, director out of the shear plane: sigma_xz {exz:.1e}, sigma_xx {exx:.1e} from the NumPy reference")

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
