"""Input, output and failure handling a cluster user can trust (issue 13): each row of the
issue's table as a check: misspelt and unused options, MPMD start-up, one run per output
directory, unparsable values, overflowing values, inexact solves, unwritable paths, a fixed
time step that is too long, -help, -max_time alone, and the ranks-for-mesh limit."""
import json
import os
import subprocess
import tempfile
import time

from lamina_test import ENV, LAMINA, SOURCE, check, command, finish

FOLD = ["-scene", "fold", "-mx", 32, "-my", 16, "-max_steps", 2, "-output_every", 0]


def lamina(args, ranks=1, cwd=None, timeout=120):
    p = subprocess.run(command(args, ranks), env=ENV, capture_output=True, text=True, cwd=cwd, timeout=timeout)
    text = p.stdout + p.stderr
    return p.returncode, [l for l in text.splitlines() if "lamina: error:" in l], text


def refused(args, names, what, ranks=1, before_solve=True):
    """One error line naming every option in names, non-zero exit, no traceback; before_solve:
    no step was run."""
    rc, errors, text = lamina(args, ranks)
    ok = rc != 0 and len(errors) == 1 and all(n in errors[0] for n in names) and "PETSC ERROR" not in text
    if before_solve:
        ok = ok and "step    0" not in text
    check(ok, f"[{ranks}] {what}: {errors or text[-400:]}")


with tempfile.TemporaryDirectory() as tmp:
    # Misspelt, unused and out-of-scene indexed options: one line naming each, close matches.
    for ranks in (1, 2):
        rc, errors, text = lamina(FOLD + ["-mat_0_etaa", 5, "-fold_amplitud", 0.1, "-mat_5_eta", 3], ranks)
        check(rc != 0 and len(errors) == 1 and "did you mean -fold_amplitude?" in errors[0] and "did you mean -mat_0_eta?" in errors[0]
              and "-mat_5_eta (the scene has materials 0..2)" in errors[0] and "step    0" not in text,
              f"[{ranks}] misspelt and out-of-scene options stop before the first solve: {errors}")
        rc, errors, text = lamina(FOLD + ["-stokes_ksp_rtoll", "1e-3"], ranks)
        check(rc != 0 and len(errors) == 1 and "did you mean -stokes_ksp_rtol?" in errors[0] and "step    1" not in text,
              f"[{ranks}] a misspelt solver option stops within the first step: {errors}")
    rc, errors, text = lamina(FOLD + ["-fold_amplitud", 0.1, "-allow_unused_options"])
    check(rc == 0 and "warning: options not used by this run: -fold_amplitud" in text, "-allow_unused_options: a warning, the run goes on")
    refused(FOLD + ["-mx", ""], ["-mx"], "-mx with an empty value")

    # Values Lamina parses itself.
    refused(FOLD + ["-mx", "abc"], ["-mx"], "non-numeric -mx")
    refused(FOLD + ["-advection", "rk3"], ["-advection", "rk2, rk4"], "unknown enum value, accepted values listed")
    refused(FOLD + ["-stokes_ksp_rtol", "abc"], ["-stokes_ksp_rtol"], "a solver number PETSc would parse (no traceback)")
    refused(FOLD + ["-fold_q", "1e308"], ["-fold_q"], "-fold_q 1e308 (overflowing wavenumber)")
    refused(["-scene", "fletcher", "-fletcher_eta_s", 0, "-output_every", 0], ["-fletcher_eta_s"], "-fletcher_eta_s 0 (range (0, R])")
    refused(FOLD + ["-mat_2_density", 3], ["-mat_2_density", "no gravity"], "a density in a scene without gravity (it would have no effect)")
    refused(["-scene", "rotation", "-rotation_revolutions", "1e308", "-output_every", 0], ["-rotation_revolutions"],
            "-rotation_revolutions 1e308 names itself, not -max_time")
    os.makedirs(os.path.join(tmp, "adir"))
    refused(["-options_file", os.path.join(tmp, "adir")], ["-options_file", "is a directory"], "options file that is a directory")
    binary = os.path.join(tmp, "binary.opts")
    with open(binary, "wb") as f:
        f.write(b"-mx 8\0\1\2")
    refused(["-options_file", binary], ["-options_file", "not a text file"], "binary options file")
    for ranks in (2,):
        refused(["-scene", "solcx", "-mx", 2, "-my", 2, "-output_every", 0], ["-mx/-my"], "too many ranks for the mesh", ranks)

    # MPMD start-up: the options file is missing on rank 1 only; every rank exits, quickly.
    good = os.path.join(tmp, "good.opts")
    with open(good, "w") as f:
        f.write("-mx 8\n")
    t0 = time.time()
    p = subprocess.run(["mpiexec", "-n", "1", LAMINA, "-options_file", good, ":", "-n", "1", LAMINA, "-options_file", "/nonexistent/a.opts"],
                       env=ENV, capture_output=True, text=True, timeout=60)
    elapsed = time.time() - t0
    check(p.returncode != 0 and elapsed < 10 and "cannot open '/nonexistent/a.opts'" in p.stdout + p.stderr,
          f"options file missing on rank 1 only: every rank exits in {elapsed:.1f} s (< 10) with the message")

    # One run per output directory: a concurrent second run is refused; an earlier run's files go.
    out = os.path.join(tmp, "shared")
    first = subprocess.Popen(command(["-scene", "fold", "-mx", 64, "-my", 32, "-max_steps", 40, "-output_every", 10,
                                      "-output_dir", out], 1), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    while first.poll() is None and not os.path.exists(os.path.join(out, "fold_00000.h5")):
        time.sleep(0.01)
    rc, errors, text = lamina(["-scene", "fold", "-mx", 16, "-my", 8, "-max_steps", 1, "-output_dir", out])
    first.communicate()
    with open(os.path.join(out, "fold.xdmf")) as f:
        steps = f.read().count("<Time ")
    check(rc != 0 and len(errors) == 1 and "in use by a running process" in errors[0] and first.returncode == 0 and steps == 5,
          f"a second concurrent run into one directory is refused ({errors}); the first's XDMF lists its own 5 steps")
    lamina(["-scene", "fold", "-mx", 16, "-my", 8, "-max_steps", 1, "-output_dir", out])
    left = sorted(f for f in os.listdir(out) if f.endswith(".h5"))
    check(left == ["fold_00000.h5", "fold_00001.h5"], f"a shorter later run leaves no stale step of the earlier one: {left}")

    # Solves judged by Lamina: preonly (or a few Richardson sweeps without a norm) is not a solve.
    refused(FOLD + ["-stokes_ksp_type", "preonly"], ["step 0", "true residual"], "-stokes_ksp_type preonly", before_solve=False)
    refused(FOLD + ["-stokes_ksp_type", "richardson", "-stokes_ksp_norm_type", "none", "-stokes_ksp_max_it", 3],
            ["step 0", "true residual"], "three Richardson sweeps without a norm", before_solve=False)

    # Paths checked before the first solve.
    refused(FOLD + ["-summary", "/nonexistent/s.json"], ["-summary"], "-summary in a missing directory")
    refused(FOLD + ["-fold_csv", "/nonexistent/f.csv"], ["-fold_csv"], "-fold_csv in a missing directory")
    refused(FOLD + ["-output_every", 1, "-output_dir", "/proc"], ["-output_dir"], "an output directory nobody may write")

    # A fixed -dt far beyond the Courant limit stops, naming -dt (the fold would shorten 40% in
    # two steps and clamp thousands of particles onto the walls).
    refused(["-scene", "fold", "-mx", 64, "-my", 32, "-max_steps", 2, "-dt", 0.05, "-dt_max", 1, "-output_every", 0],
            ["-dt", "Courant number"], "fold with -dt 0.05", before_solve=False)

    # -help prints and exits 0 without solving or writing; -max_time alone runs to that time.
    p = subprocess.run([LAMINA, "-help"], env=ENV, capture_output=True, text=True, cwd=tmp)
    check(p.returncode == 0 and "-fold_amplitude" in p.stdout and "step    0" not in p.stdout and not os.path.exists(os.path.join(tmp, "output")),
          "-help lists the options and exits 0 without solving or writing ./output")
    s = os.path.join(tmp, "t.json")
    rc, errors, text = lamina(["-scene", "solcx", "-mx", 8, "-my", 8, "-max_time", 0.05, "-dt_max", 0.01, "-output_every", 0, "-summary", s])
    r = json.load(open(s)) if rc == 0 else {}
    check(rc == 0 and r["steps"] == 5 and abs(r["time"] - 0.05) < 1e-12, f"-max_time alone runs to that time: {r.get('steps')} steps, t = {r.get('time')}")
finish()
