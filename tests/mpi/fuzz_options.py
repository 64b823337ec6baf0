"""Option fuzzing (issue 13): every option Lamina registers (`lamina -list_options`, so a new
option is fuzzed without editing this file) with the values 0, -1, nan, inf, 1e308, text and
empty, on a small run of the scene it belongs to. Each run must either run cleanly (rc 0, no
PETSc traceback, nothing non-finite printed, a summary with status "complete" and every number in
it finite) or stop with exactly one error line naming the option, a
non-zero exit on every rank and no output files; never hang. 1 rank for every value; 2 ranks
for the options every scene reads (mesh, time loop, particles, output) with text, an empty
value and 1e308."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

from lamina_test import ENV, LAMINA, check, finish

VALUES = ["0", "-1", "nan", "inf", "1e308", "text", ""]
SINGLETON = dict(ENV, OMPI_MCA_ess_singleton_isolated="1")
TIMEOUT = 60
listing = subprocess.run([LAMINA, "-list_options"], env=ENV, capture_output=True, text=True, check=True).stdout.split("\n")
scenes = [l.split()[1] for l in listing if l.startswith("scene ")]
options = [l.split()[0] for l in listing if l.startswith("-")]
# Options that select what runs rather than configure it: fuzzing them is the other tests' job.
skip = {"-scene", "-help", "-list_options", "-restart", "-options_file"}
# A small, fast run of each scene (the fuzzed option comes last and wins).
SMALL = ["-mx", "8", "-my", "8", "-max_steps", "0", "-output_every", "0", "-particles_per_cell_dim", "2"]
SCENE_SMALL = {"fold": ["-mx", "16", "-my", "8"], "fletcher": ["-my", "16"], "cosserat_shear": ["-mx", "4", "-my", "8"],
               "ve_shear": ["-mx", "4", "-my", "8"], "aniso_shear": ["-mx", "4", "-my", "8"]}


def owner(option):
    """The scene whose prefix the option carries; None for the modules every scene reads."""
    best = None
    for s in scenes:
        if option.startswith("-" + s + "_") and (best is None or len(s) > len(best)):
            best = s
    if best is None and option.startswith("-mat_"):
        best = "fold"
    return best


def non_finite(x, path=""):
    """Paths of the summary's null or non-finite numbers."""
    if isinstance(x, dict):
        return [p for k, v in x.items() for p in non_finite(v, f"{path}/{k}")]
    if isinstance(x, list):
        return [p for i, v in enumerate(x) for p in non_finite(v, f"{path}[{i}]")]
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return [path]
    return []


def one(option, value, ranks):
    scene = owner(option) or "fold"
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out")
        args = ["-scene", scene] + SMALL + SCENE_SMALL.get(scene, []) + ["-summary", os.path.join(tmp, "s.json"),
                                                                         "-output_dir", out, option, value]
        # One rank: the binary alone (an MPI singleton, without mpiexec's start-up).
        cmd = ([LAMINA] if ranks == 1 else ["mpiexec", "-n", str(ranks), LAMINA]) + args
        for attempt in range(3):
            try:
                # In the run's own directory: a fuzzed relative path (-summary 0) lands there.
                p = subprocess.run(cmd, env=SINGLETON if ranks == 1 else ENV, capture_output=True, text=True, timeout=TIMEOUT, cwd=tmp)
            except subprocess.TimeoutExpired:
                return f"hang (> {TIMEOUT} s): {' '.join(args)}"
            text = p.stdout + p.stderr
            # Open MPI's start-up itself failed (seen once in a few thousand concurrent singleton
            # launches): before Lamina ran, so launch again; counted and printed.
            if "orte_init failed" not in text and "MPI_INIT failed" not in text:
                break
            relaunches.append(f"{option} {value!r} [{ranks}]")
        errors = [l for l in text.splitlines() if "lamina: error:" in l]
        files = ([f for f in os.listdir(out)] if os.path.isdir(out) else []) + (["s.json"] if os.path.exists(os.path.join(tmp, "s.json")) else [])
        if "PETSC ERROR" in text or "Traceback" in text:
            return f"traceback: {option} {value!r} [{ranks}]: {text[-300:]}"
        if p.returncode == 0:
            if errors:
                return f"error line but exit 0: {option} {value!r}"
            if "nan" in text.lower().replace("-nan", "nan").split("step")[-1] and "nan" not in value:
                return f"non-finite output: {option} {value!r}"
            # An accepted value must give a finished run: a complete summary, every number finite.
            # (-summary itself fuzzed: the summary is at the fuzzed path, in the run's directory.)
            path = os.path.join(tmp, value if option == "-summary" and value else "s.json")
            try:
                with open(path) as f:
                    summary = json.load(f, parse_constant=lambda c: float("nan"))
            except (OSError, ValueError) as e:
                return f"exit 0 without a readable summary: {option} {value!r}: {e}"
            bad = non_finite(summary)
            if summary.get("status") != "complete" or bad:
                return f"accepted {option} {value!r} but the summary is {summary.get('status')!r}, non-finite at {bad[:3]}"
            return None
        if len(errors) != 1 or option not in errors[0]:
            return f"not one line naming {option} for {value!r} [{ranks}], rc {p.returncode}: {errors or text[-1500:]}"
        if [f for f in files if f.endswith(".h5") or f == "s.json"]:
            return f"files left by a refused run: {option} {value!r}: {files}"
        return None


relaunches = []
jobs = [(o, v, 1) for o in options if o not in skip for v in VALUES]
# Two ranks: the options every scene reads, with the values that stop the run at different
# places (parsing, an empty value, a range check): all ranks must agree and exit.
jobs += [(o, v, 2) for o in options if o not in skip and owner(o) is None for v in ("text", "", "1e308")]
t0 = time.time()
# A run is mostly process start-up, not computing: run several at once.
with ThreadPoolExecutor(max_workers=4) as pool:
    problems = [r for r in pool.map(lambda j: one(*j), [j for j in jobs if j[2] == 1]) if r]
t1 = time.time()
with ThreadPoolExecutor(max_workers=4) as pool:
    problems += [r for r in pool.map(lambda j: one(*j), [j for j in jobs if j[2] == 2]) if r]
elapsed = time.time() - t0
print(f"1 rank {t1 - t0:.0f} s, 2 ranks {time.time() - t1:.0f} s; MPI start-up failures relaunched: {len(relaunches)} {relaunches[:5]}")
for p in problems[:20]:
    print("   ", p)
n1 = sum(1 for j in jobs if j[2] == 1)
check(not problems, f"{len(jobs)} runs ({n1} on 1 rank: {n1 // len(VALUES)} options x {len(VALUES)} values; {len(jobs) - n1} on 2 ranks: "
      f"{(len(jobs) - n1) // 3} options x 3 values): "
      f"{len(problems)} failures, {elapsed:.0f} s")
finish()
