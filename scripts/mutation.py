#!/usr/bin/python3
"""Mutation check of the test suite: plants plausible bugs one at a time in a copy of the source,
rebuilds it incrementally and runs the ctest entries that should catch each one; reports which
mutants survive. Not part of CI (about 15 min on 2 cores: one full build, then one file
recompiled and the named tests per mutant).

  scripts/mutation.py [--work /tmp/lamina-mutants] [--only NAME ...] [--out output/mutation.md]

Each mutant names the file, an exact text that must occur once, its replacement, and a ctest
regular expression. A mutant is killed when a test of that set fails; the table lists the
failing tests. The list and the verdicts are in doc/verification.md ("Mutation check")."""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# name, file, original text, mutated text, ctest -R expression, what the bug is
MUTANTS = [
    ("fold-no-director-seed", "src/scenes/fold.cpp",
     "const double A = perturb_ == kInterfaces ? 0.0 : seedAmplitude(), wavenumber = q(), wavenumberY = qY();",
     "const double A = 0.0, wavenumber = q(), wavenumberY = qY();",
     "mpi\\.(fold|fold_growth)$", "the fold's layering is never tilted (a missing director seed)"),
    ("fold-seed-half-tilt", "src/scenes/fold.cpp",
     "layerNormal(A * seedSlope(x[0]), n);",
     "layerNormal(0.5 * A * seedSlope(x[0]), n);",
     "mpi\\.(fold|fold_growth)$", "the director seed tilted by half the interface slope"),
    ("fold-growth-normalisation", "src/scenes/fold.cpp",
     "growth_.push_back(std::fabs(am) > 0 ? va[seeded - 1] / (am * V_ / L) : 0.0);",
     "growth_.push_back(std::fabs(am) > 0 ? va[seeded - 1] / (am * V_ / (2 * L)) : 0.0);",
     "mpi\\.(fold|fold_growth)$", "the reported growth rate scaled by the wrong shortening rate"),
    ("layer-normal-sign", "src/rheology/viscous.cpp",
     "const double nx = amplitude * q * std::sin(q * x)",
     "const double nx = -amplitude * q * std::sin(q * x)",
     "mpi\\.(fold|fold_growth|fletcher|growth_rate)$|unit\\.", "the perturbed layer normal with the wrong sign of its tilt"),
    ("layered-law-reflected", "src/rheology/viscous.cpp",
     "  layerProjector(n, L);",
     "  const double reflected[2] = {n[0], -n[1]};\n  layerProjector(reflected, L);",
     "unit\\.|mpi\\.layered$", "the layered viscosity tensor built from a reflected director"),
    ("maxwell-split-reflected", "src/rheology/viscoelastic.cpp",
     "  layerProjector(n, L);",
     "  const double reflected[2] = {-n[0], n[1]};\n  layerProjector(reflected, L);",
     "unit\\.|mpi\\.(viscoelastic|fold_growth)$", "the relaxation-time split with a reflected director"),
    ("maxwell-split-swapped", "src/rheology/viscoelastic.cpp",
     "out[i] = chiN * (sHat[i] - shear[i]) + chiS * shear[i];",
     "out[i] = chiS * (sHat[i] - shear[i]) + chiN * shear[i];",
     "unit\\.|mpi\\.(viscoelastic|fold_growth)$", "the two modes' history factors swapped"),
    ("maxwell-layer-modulus", "src/material/material_model.cpp",
     "rheology::maxwellFactors(m.etaS, muS, dtElastic, &mm.etaS, &mm.chiS);",
     "rheology::maxwellFactors(m.etaS, m.mu * m.etaS / m.eta, dtElastic, &mm.etaS, &mm.chiS);",
     "unit\\.|mpi\\.(viscoelastic|fold_growth)$", "-mat_<k>_mu_s ignored (the equal-times shortcut always)"),
    ("no-corotation", "src/material/material_model.cpp",
     "carryStress(&f.stress[3 * k], w, dt, &f.history[3 * k]);",
     "carryStress(&f.stress[3 * k], 0.0, dt, &f.history[3 * k]);",
     "mpi\\.viscoelastic$", "the carried stress not rotated (corotation dropped)"),
    ("director-rk-first-order", "src/particles/particles.cpp",
     "const double ym[2] = {m[0] + rk.a[s] * dt * km[0], m[1] + rk.a[s] * dt * km[1]};",
     "const double ym[2] = {m[0], m[1]};",
     "mpi\\.(rotation_advection|layered)$", "the director's Runge-Kutta stages all from the step start"),
    ("rk4-as-rk2-weights", "src/particles/particles.cpp",
     "b4[4] = {1. / 6, 1. / 3, 1. / 3, 1. / 6};",
     "b4[4] = {0, 1, 0, 0};",
     "mpi\\.(rotation_advection|layered)$", "RK2 (midpoint) weights in the RK4 scheme"),
    ("compressible-bulk-half", "src/material/material_model.cpp",
     "c.invKappa = m.bulkViscosity > 0 ? 1.0 / m.bulkViscosity : 0.0;",
     "c.invKappa = m.bulkViscosity > 0 ? 2.0 / m.bulkViscosity : 0.0;",
     "mpi\\.(compressible|fold_growth)$", "half the bulk viscosity in the compressible matrix"),
    ("penalty-half", "src/stokes/kernels.cpp",
     "const double compliance = penalty.exact ? 0.0 : 1 / (2 * P);",
     "const double compliance = penalty.exact ? 0.0 : 1 / P;",
     "unit\\.|mpi\\.(cosserat|spin_constraint|fold_growth)$", "the couple-stress penalty at half strength"),
]


def sh(cmd, cwd, log):
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        return subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT).returncode


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--work", default="/tmp/lamina-mutants")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--out", default=os.path.join(ROOT, "output", "mutation.md"))
    a = ap.parse_args()
    src, build = os.path.join(a.work, "src"), os.path.join(a.work, "build")
    os.makedirs(a.work, exist_ok=True)
    log = os.path.join(a.work, "log.txt")
    if os.path.exists(src):
        shutil.rmtree(src)
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns("build", "output", ".git"))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    os.environ.update(env)
    if sh(["cmake", "-S", src, "-B", build, "-DCMAKE_BUILD_TYPE=Release"], a.work, log) or \
       sh(["cmake", "--build", build, "-j", str(os.cpu_count())], a.work, log):
        sys.exit(f"mutation.py: error: the unmutated copy does not build (see {log})")
    rows = []
    for m in MUTANTS:
        if a.only and m[0] not in a.only:
            continue
        name, path, old, new, tests, why = m
        file = os.path.join(src, path)
        text = open(file).read()
        if text.count(old) != 1:
            sys.exit(f"mutation.py: error: mutant {name}: the original text occurs {text.count(old)} times in {path}")
        open(file, "w").write(text.replace(old, new))
        start = time.time()
        try:
            if sh(["cmake", "--build", build, "-j", str(os.cpu_count())], a.work, log):
                verdict, failing = "killed (does not compile)", []
            else:
                out = os.path.join(a.work, f"{name}.ctest.txt")
                with open(out, "w") as f:
                    subprocess.run(["ctest", "-R", tests, "-j", "2", "--output-on-failure"], cwd=build, stdout=f, stderr=subprocess.STDOUT)
                failing = re.findall(r"\d+ - (\S+) \(Failed\)", open(out).read())
                verdict = "killed" if failing else "SURVIVED"
        finally:
            open(file, "w").write(text)
        rows.append((name, why, tests, verdict, failing, time.time() - start))
        print(f"{name}: {verdict} {' '.join(failing)} ({rows[-1][5]:.0f} s)", flush=True)
    sh(["cmake", "--build", build, "-j", str(os.cpu_count())], a.work, log)  # leave the copy unmutated
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        f.write("| mutant | planted bug | tests run | verdict | failing tests |\n|---|---|---|---|---|\n")
        for name, why, tests, verdict, failing, _ in rows:
            shown = ", ".join(failing[:4]) + (f" and {len(failing) - 4} more" if len(failing) > 4 else "")
            f.write(f"| {name} | {why} | `{tests}` | {verdict} | {shown} |\n")
    print(f"table: {a.out}")
    sys.exit(1 if any(r[3] == "SURVIVED" for r in rows) else 0)


if __name__ == "__main__":
    main()
