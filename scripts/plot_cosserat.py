#!/usr/bin/python3
"""Draws the paper's Figs 7-9 from Lamina runs of cosserat_shear (8 x 12 elements, 16 particles
each, direct solve): Fig. 7, V_bar against P_bar (closed form, one-point, full integration),
eta/eta_s = 2, t/h = 0.2; Figs 8, 9, eta/eta_s = 100, director free to rotate from n = (1,0):
sin(phi0) at the layer centre, V_bar and phi_bar against shear strain, beside the
uniform-director approximation. Usage: scripts/plot_cosserat.py [output dir, default doc/img]"""
import json
import math
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
LAMINA = os.path.join(ROOT, "build", "lamina")
DIRECT = os.path.join(ROOT, "input", "solvers", "cosserat_direct.opts")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "doc", "img")
os.makedirs(out_dir, exist_ok=True)


def run(args, ranks=2):
    with tempfile.TemporaryDirectory() as tmp:
        s = os.path.join(tmp, "s.json")
        subprocess.run(["mpiexec", "-n", str(ranks), LAMINA, "-scene", "cosserat_shear", "-mx", "8", "-my", "12",
                        "-options_file", DIRECT, "-output_every", "0", "-summary", s] + [str(a) for a in args],
                       env=ENV, check=True, capture_output=True)
        return json.load(open(s))["diagnostics"]


# Fig. 7
P = [10.0 ** e for e in range(-2, 7)]
one = [run(["-director_fixed", "-cosserat_shear_penalty_bar", p])["V_bar"] for p in P]
full = [run(["-director_fixed", "-cosserat_shear_penalty_bar", p, "-cosserat_penalty_quadrature", "full"])["V_bar"] for p in P]
fine = [10.0 ** (e / 10) for e in range(-20, 61)]
closed = []
for p in fine:
    Bbar = (2 - 1) * 0.2 ** 2 / 3
    kh = math.sqrt(2 * p / ((1 + 2 * p) * Bbar))
    closed.append(1 - (2 * p / (1 + 2 * p)) * (2 / kh) * math.tanh(kh / 2))
plt.figure(figsize=(6, 4))
plt.semilogx(fine, closed, "k-", label="closed form")
plt.semilogx(P, one, "bo", label="one-point penalty")
plt.semilogx(P, full, "rs", label="full (2x2) penalty")
plt.xlabel("P / eta_s")
plt.ylabel("V eta_s / (tau h)")
plt.title("Cosserat shear, eta/eta_s = 2, t/h = 0.2 (paper Fig. 7)")
plt.legend()
plt.grid(True, which="both", alpha=0.3)
plt.tight_layout()
plt.savefig(os.path.join(out_dir, "cosserat_fig7.png"), dpi=100)

# Figs 8, 9
d = run(["-cosserat_shear_eta_ratio", 100, "-cosserat_shear_penalty_bar", 1e3, "-max_steps", 100000, "-max_time", 60, "-dt_max", 0.5])
fig, ax = plt.subplots(1, 3, figsize=(13, 4))
ax[0].plot(d["strain"], d["sin_phi0"], "b-")
ax[0].set_xlabel("shear strain of the layer")
ax[0].set_ylabel("sin(phi0), director at the centre")
ax[1].plot(d["strain"], d["V_bar_series"], "b-", label="Lamina")
ax[1].plot(d["strain"], d["V_bar_uniform_director"], "k--", label="uniform director (D.5)")
ax[1].set_xlabel("shear strain")
ax[1].set_ylabel("V_bar")
ax[1].legend()
ax[2].plot(d["strain"], d["phi_bar_series"], "b-")
ax[2].set_xlabel("shear strain")
ax[2].set_ylabel("phi_bar = phi3(h/2) eta_s / tau")
fig.suptitle("Cosserat shear with a rotating director, eta/eta_s = 100, t/h = 0.2, P/eta_s = 1e3 (paper Figs 8, 9)")
fig.tight_layout()
fig.savefig(os.path.join(out_dir, "cosserat_fig8_9.png"), dpi=100)
print("wrote", os.path.join(out_dir, "cosserat_fig7.png"), "and", os.path.join(out_dir, "cosserat_fig8_9.png"))
