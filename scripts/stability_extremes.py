#!/usr/bin/python3
"""Stability at the extremes (issue 15, build 4): every knob of the issue pushed to its end on a
small mesh for a few steps, with the default solver (and, where that cannot converge, the
documented direct preset beside it). Each row gets a verdict:

  converged   exit 0, summary "complete", every number finite, no particle lost, every step's
              HDF5 file written, readable and named by the XDMF;
  clean stop  exit != 0 with exactly one "lamina: error:" line naming the reason, no crash, no
              PETSc error trace, a summary that does not claim "complete", and output of the
              good steps only;
  FAILED      anything else (crash, signal, hang past the time limit, several error lines, NaN
              in a "complete" summary, a lost particle, broken output): a bug, listed with its command.

  scripts/stability_extremes.py            # every row -> doc/stability-extremes.md (1-2 minutes)
  scripts/stability_extremes.py --quick    # the ctest subset, table on stdout only
  scripts/stability_extremes.py --only C   # rows whose id starts with C, table on stdout only

The binary is $LAMINA (default build/lamina); tests/mpi/stability_extremes.py imports this file."""
import datetime
import json
import math
import os
import platform
import re
import signal
import subprocess
import sys
import tempfile
import time

import h5py

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAMINA = os.environ.get("LAMINA", os.path.join(ROOT, "build", "lamina"))
SOURCE = os.environ.get("LAMINA_SOURCE", ROOT)
DOC = os.path.join(ROOT, "doc", "stability-extremes.md")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")
TIMEOUT = 240  # seconds per run: past it the run counts as a hang


def preset(name):
    return ["-options_file", os.path.join(SOURCE, "input", "solvers", name)]


MUMPS = ("mumps.opts", preset("mumps.opts"))
COSSERAT_DIRECT = ("cosserat_direct.opts", preset("cosserat_direct.opts"))
DEFAULT = ("default", [])

FOLD = ["-scene", "fold", "-mx", 64, "-my", 32, "-max_steps", 3]
FOLD_SMALL = ["-scene", "fold", "-mx", 32, "-my", 16, "-max_steps", 3]
FIG6B = ["-fold_q", 10, "-mat_2_eta", 1000, "-mat_2_eta_s", 1, "-mat_2_thickness", 0.024]
COSSERAT = ["-scene", "cosserat_shear", "-mx", 8, "-my", 12, "-max_steps", 3]
SINKER = ["-scene", "sinker", "-mx", 32, "-my", 32, "-max_steps", 3]
CASE3 = ["-mat_2_eta", 1000, "-mat_2_eta_s", 10]
VE_BUILDUP = ["-scene", "ve_buildup", "-mx", 8, "-my", 8, "-max_steps", 5]
ONE_PARTICLE = ["-particles_per_cell_dim", 1, "-particles_min", 0]
VE_SHEAR = ["-scene", "ve_shear", "-mx", 8, "-my", 8, "-max_steps", 5, "-ve_shear_eta_s", 10, "-ve_shear_theta", 30]


def number(a):
    """An option value as one would type it: 1e6, not 1000000.0."""
    if isinstance(a, float):
        text = f"{a:g}"
        return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m.group(1) == "-" else "") + m.group(2), text)
    return str(a)


class Row:
    def __init__(self, id, knob, args, ranks=2, solver=DEFAULT, quick=False, note=""):
        self.id, self.knob, self.ranks, self.quick, self.note = id, knob, ranks, quick, note
        self.args = [number(a) for a in args]
        self.solver_name, self.solver_args = solver

    def options(self):
        """The options as a reader would type them (presets by their repository path)."""
        text = " ".join(self.args)
        if self.solver_args:
            text += " -options_file input/solvers/" + self.solver_name
        return text

    def command(self, summary, output_dir):
        return (["mpiexec", "-n", str(self.ranks), LAMINA] + self.args + self.solver_args
                + ["-output_dir", output_dir, "-summary", summary])

    def shown_command(self):
        return f"mpiexec -n {self.ranks} build/lamina {self.options()} -output_dir out -summary out.json"


ROWS = [
    # Layered anisotropy eta / eta_s (the layer's normal over its layer-parallel shear viscosity).
    Row("A1", "eta/eta_s = 1e2", FOLD + ["-mat_2_eta", 1e2, "-mat_2_eta_s", 1]),
    Row("A2", "eta/eta_s = 1e4", FOLD + ["-mat_2_eta", 1e4, "-mat_2_eta_s", 1]),
    Row("A3", "eta/eta_s = 1e6", FOLD + ["-mat_2_eta", 1e6, "-mat_2_eta_s", 1],
        note="the layer is also 1e6 stiffer than the matrix along the layering; the default solver's count "
             "climbs from step to step until a solve needs more than its 500 iterations; MUMPS (A3m) solves every step"),
    Row("A3m", "eta/eta_s = 1e6", FOLD + ["-mat_2_eta", 1e6, "-mat_2_eta_s", 1], solver=MUMPS),
    Row("A4", "eta/eta_s = 1e6 (layer eta = matrix eta)", FOLD + ["-mat_2_eta", 1, "-mat_2_eta_s", 1e-6]),
    Row("A5", "eta/eta_s = 1e6", ["-scene", "aniso_shear", "-mx", 32, "-my", 32, "-max_steps", 3,
                                  "-aniso_shear_eta", 1e6, "-aniso_shear_eta_s", 1], quick=True),
    Row("A6", "eta/eta_s = 1e6", ["-scene", "aniso_mms", "-mx", 32, "-my", 32, "-aniso_mms_ratio", 1e6]),
    Row("A7", "eta/eta_s = 1e6 (R = 100)", ["-scene", "fletcher", "-mx", 32, "-my", 32, "-fletcher_eta_s", 1e-4]),
    # Isotropic viscosity contrast.
    Row("B1", "contrast 1e8", ["-scene", "solcx", "-mx", 32, "-my", 32, "-solcx_eta0", 1, "-solcx_eta1", 1e8], quick=True),
    Row("B2", "contrast 1e6", SINKER + ["-sinker_eta1", 1e6]),
    Row("B3", "contrast 1e8", SINKER + ["-sinker_eta1", 1e8], quick=True,
        note="at a contrast of 1e8 the true relative residual of a double-precision solve bottoms out near 1e-7: "
             "the default's rtol 1e-8 (B3) and the MUMPS preset's 1e-12 (B4, LU reaches 1.6e-7) cannot be met "
             "and Lamina's true-residual check stops the run at step 0; asking for what the contrast allows, "
             "-stokes_ksp_rtol 1e-6 (B3r), converges"),
    Row("B4", "contrast 1e8", SINKER + ["-sinker_eta1", 1e8], solver=MUMPS),
    Row("B3r", "contrast 1e8, rtol 1e-6", SINKER + ["-sinker_eta1", 1e8, "-stokes_ksp_rtol", 1e-6]),
    Row("B5", "contrast 1e8 (layer / matrix)", FOLD + ["-mat_2_eta", 1e8, "-mat_2_eta_s", 1e8]),
    Row("B6", "contrast 1e8", ["-scene", "compressible_layer", "-mx", 32, "-my", 32, "-mat_1_eta", 1e8]),
    # Cosserat penalty P_bar = P / eta_s.
    Row("C1", "P_bar = 1e8", COSSERAT + ["-cosserat_shear_penalty_bar", 1e8]),
    Row("C2", "P_bar = 1e10", COSSERAT + ["-cosserat_shear_penalty_bar", 1e10], quick=True),
    Row("C3", "P_bar = 1e10, penalty form", COSSERAT + ["-cosserat_shear_penalty_bar", 1e10, "-cosserat_penalty_form", "penalty"],
        note="the plain penalty form is documented not to converge iteratively beyond P_bar ~ 1e2 (doc/performance.md, "
             "issue 6) and its LU misses rtol 1e-6 at 1e10 (C4); the default mixed form converges at 1e10 with both "
             "solvers (C2, C5)"),
    Row("C4", "P_bar = 1e10, penalty form", COSSERAT + ["-cosserat_shear_penalty_bar", 1e10, "-cosserat_penalty_form", "penalty"],
        solver=COSSERAT_DIRECT),
    Row("C5", "P_bar = 1e10", COSSERAT + ["-cosserat_shear_penalty_bar", 1e10], solver=COSSERAT_DIRECT),
    Row("C6", "P_bar = 1e6 (Fig. 6b layer)", FOLD + FIG6B + ["-fold_penalty", 1e6]),
    Row("C7", "P_bar = 1e10 (Fig. 6b layer)", FOLD + FIG6B + ["-fold_penalty", 1e10]),
    Row("C8", "P_bar = 1e10 (Fig. 6b layer)", FOLD + FIG6B + ["-fold_penalty", 1e10], solver=COSSERAT_DIRECT),
    # Deborah number (visco-elastic layer).
    Row("D1", "De = 1e-3", FOLD + ["-fold_De", 1e-3]),
    Row("D2", "De = 1", FOLD + ["-fold_De", 1]),
    Row("D3", "De = 1e3", FOLD + ["-fold_De", 1e3]),
    Row("D4", "De = 1e-3 (case 3 layer)", FOLD + CASE3 + ["-fold_De", 1e-3]),
    Row("D5", "De = 1e3 (case 3 layer)", FOLD + CASE3 + ["-fold_De", 1e3],
        note="converges, with the elastic internal buckling warning of doc/user-guide.md: a flagged result, "
             "not a converged model"),
    Row("D6", "De = 1e-3 (mu = 5e3)", VE_SHEAR + ["-ve_shear_mu", 5e3], quick=True),
    Row("D7", "De = 1e3 (mu = 5e-3)", VE_SHEAR + ["-ve_shear_mu", 5e-3], quick=True),
    Row("D8", "De = 1e-3 (mu = 10)", VE_BUILDUP + ["-ve_buildup_mu", 10]),
    Row("D9", "De = 1e3 (mu = 1e-5)", VE_BUILDUP + ["-ve_buildup_mu", 1e-5], quick=True,
        note="De = eta D / mu; the effective viscosity eta mu dt / (eta + mu dt) is about 1e-6 of eta, and the "
             "corrector's |du|/|u| stalls near 1e-6, the noise of the iterative Stokes solve at rtol 1e-8, above "
             "-picard_rtol 1e-8; the MUMPS preset (D9m) converges with one corrector per step"),
    Row("D9m", "De = 1e3 (mu = 1e-5)", VE_BUILDUP + ["-ve_buildup_mu", 1e-5], solver=MUMPS),
    # Courant number 1 (dt_max lifted so that the Courant limit is the one that acts).
    Row("E1", "Courant 1", ["-scene", "fold", "-mx", 64, "-my", 32, "-max_steps", 5, "-courant", 1, "-dt_max", 1]),
    Row("E2", "Courant 1", ["-scene", "rotation", "-mx", 32, "-my", 32, "-max_steps", 5, "-courant", 1], quick=True,
        note="the rotation scene prescribes the velocity: no Stokes solve (E2, F4)"),
    Row("E3", "Courant 1", ["-scene", "rayleigh_taylor", "-mx", 32, "-my", 32, "-max_steps", 5, "-courant", 1,
                            "-rayleigh_taylor_dt_max", 1e6]),
    # One particle per element.
    Row("F1", "1 particle / element (refilled to 4)", FOLD_SMALL + ["-particles_per_cell_dim", 1], quick=True,
        note="the fold's population control (-particles_min 4) refills every element to 4 after the first "
             "step; F2 switches it off and keeps one particle per element throughout"),
    Row("F2", "1 particle / element, no refill", FOLD_SMALL + ONE_PARTICLE),
    Row("F3", "1 particle / element, particle quadrature", FOLD_SMALL + ONE_PARTICLE + ["-quadrature", "particles"], quick=True,
        note="-quadrature particles used to select LSC, which does not converge here (DIVERGED_ITS after 500 "
             "iterations; the run then crashed writing its summary): the mass-matrix Schur is now the default "
             "without a body force. One point per element under-integrates Q1, so these answers show stability, "
             "not accuracy"),
    Row("F3m", "1 particle / element, particle quadrature", FOLD_SMALL + ONE_PARTICLE + ["-quadrature", "particles"], solver=MUMPS),
    Row("F3s", "1 particle / element, particle quadrature, mass Schur", FOLD_SMALL + ONE_PARTICLE +
        ["-quadrature", "particles", "-stokes_schur_pre", "mass"]),
    Row("F4", "1 particle / element", ["-scene", "rotation", "-mx", 32, "-my", 32, "-max_steps", 5, "-particles_per_cell_dim", 1]),
    # 8 ranks on a small mesh (2 cores: oversubscribed).
    Row("G1", "8 ranks, 32 x 16", FOLD_SMALL, ranks=8, quick=True),
    Row("G2", "8 ranks, 32 x 16, couple stresses", FOLD_SMALL + FIG6B, ranks=8),
    Row("G3", "8 ranks, 32 x 32", ["-scene", "solcx", "-mx", 32, "-my", 32], ranks=8),
    Row("G4", "8 ranks, 8 x 12, couple stresses", COSSERAT, ranks=8),
    Row("G5", "8 ranks, 4 x 4", ["-scene", "solcx", "-mx", 4, "-my", 4], ranks=8, quick=True,
        note="a mesh too small for the rank count is refused before the first solve with the process grid it "
             "would need"),
    Row("G6", "all at once: 8 ranks, Courant 1, 1 particle / element, eta/eta_s = 1e6",
        FOLD_SMALL + ["-courant", 1, "-dt_max", 1, "-particles_per_cell_dim", 1, "-mat_2_eta", 1e6, "-mat_2_eta_s", 1], ranks=8),
]

CRASH = re.compile(r"Caught signal|Segmentation|segfault|Traceback|terminate called|Aborted|core dumped|"
                   r"MPI_ABORT|signal \d+|Floating point exception|Bus error", re.I)
NONFINITE = re.compile(r"(?<![A-Za-z_])([-+]?(nan|inf|infinity))(?![A-Za-z_])", re.I)


def lamina_stderr(text):
    """stderr without Open MPI's own banners (blocks between dashed lines on a non-zero exit)."""
    kept, banner = [], False
    for line in text.splitlines():
        if line.startswith("-----"):
            banner = not banner
            continue
        if not banner and line.strip():
            kept.append(line)
    return kept


def nulls(value, path=""):
    """Paths of the non-finite numbers of a summary (written as null)."""
    if value is None:
        return [path]
    if isinstance(value, float) and not math.isfinite(value):
        return [path]
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in nulls(v, f"{path}.{k}" if path else k)]
    if isinstance(value, list):
        return [p for i, v in enumerate(value) for p in nulls(v, f"{path}[{i}]")]
    return []


def output_problems(out_dir, complete, steps, failed_step):
    """What is wrong with a run's HDF5 + XDMF output: files the XDMF names that are missing or
    unreadable, step files the XDMF does not name, gaps, a file of the failed step, or (complete
    run) a missing step. Output is written every step."""
    if not os.path.isdir(out_dir):
        return ["no output directory"] if complete else []
    files = sorted(f for f in os.listdir(out_dir) if f.endswith(".h5"))
    xdmf = [f for f in os.listdir(out_dir) if f.endswith(".xdmf")]
    named = set()
    for x in xdmf:
        with open(os.path.join(out_dir, x)) as f:
            named |= set(re.findall(r"([\w.-]+\.h5):", f.read()))
    problems = []
    if files and not xdmf:
        problems.append("step files without an XDMF")
    if named - set(files):
        problems.append("XDMF names missing files " + ", ".join(sorted(named - set(files))[:2]))
    if set(files) - named and xdmf:
        problems.append("step files the XDMF does not name: " + ", ".join(sorted(set(files) - named)[:2]))
    written = []
    for name in files:
        try:
            with h5py.File(os.path.join(out_dir, name), "r") as f:
                written.append(int(f.attrs["step"]))
        except (OSError, KeyError) as e:
            problems.append(f"{name} unreadable ({e})")
    if written != list(range(len(written))):
        problems.append(f"step files {written[:6]} not 0, 1, 2, ...")
    if complete and written and written[-1] != steps:
        problems.append(f"complete run with step files up to {written[-1]} of {steps}")
    if not complete and failed_step is not None and written and written[-1] >= failed_step:
        problems.append(f"a step file of the failed step {failed_step}")
    if any(f.endswith(".tmp") for f in os.listdir(out_dir)):
        problems.append("a .tmp file left behind")
    return problems


def short(text, n=160):
    text = text.strip()
    return text if len(text) <= n else text[:n - 3] + "..."


def run_row(row, timeout=TIMEOUT):
    """Runs one row and returns its result dict (verdict, reason, iterations, NaN, lost, wall)."""
    with tempfile.TemporaryDirectory() as tmp:
        summary_path = os.path.join(tmp, "summary.json")
        out_dir = os.path.join(tmp, "out")
        t0 = time.perf_counter()
        proc = subprocess.Popen(row.command(summary_path, out_dir), env=ENV, cwd=tmp, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        hung = False
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            hung = True
            os.killpg(proc.pid, signal.SIGKILL)  # the process group this call started
            out, err = proc.communicate()
        wall = time.perf_counter() - t0
        summary = None
        summary_problem = ""
        if os.path.exists(summary_path):
            try:
                with open(summary_path) as f:
                    summary = json.load(f)
            except ValueError as e:
                summary_problem = f"summary not valid JSON ({e})"
        rc = proc.returncode
        errors = [l for l in lamina_stderr(err) if "lamina: error:" in l]
        m = re.search(r"step (\d+):", errors[0]) if errors else None
        status = summary.get("status") if summary else None
        output = output_problems(out_dir, rc == 0 and status == "complete", summary.get("steps") if summary else None,
                                 int(m.group(1)) if m else None)
    lines = lamina_stderr(err)
    errors = [l for l in lines if "lamina: error:" in l]
    warnings = [l for l in lines + out.splitlines() if "lamina: warning:" in l]  # warnings go to stdout
    petsc = [l for l in lines if "PETSC ERROR" in l]
    crash = [l for l in lines + out.splitlines() if CRASH.search(l)]
    progress = [l for l in out.splitlines() if l.startswith("step ")]
    nan_out = [l for l in progress if NONFINITE.search(l)]
    its = [int(m.group(1)) for l in progress for m in [re.search(r"\bits\s+(\d+)", l)] if m]
    status = summary.get("status") if summary else None
    if summary and summary.get("stokes_iterations"):
        its = [i for i in summary["stokes_iterations"] if isinstance(i, int)]
    null_paths = nulls(summary) if summary else []
    lost = summary.get("particles_lost") if summary else None
    nan_names = [l for l in errors if re.search(r"\bnan\b|\binf\b|non-finite|not finite", l, re.I)]
    nan = bool(null_paths or nan_out or nan_names)

    failed_its = [int(m.group(1)) for l in errors for m in [re.search(r"after (\d+) iterations", l)] if m]

    problems = []
    if hung:
        problems.append(f"hang: killed after {timeout} s")
    elif crash:
        what = re.sub(r"^\[\d+\]PETSC ERROR: ", "", crash[0]).split(",")[0]
        problems.append(f"crash (exit {rc}): " + short(what, 100))
    elif petsc:
        problems.append(f"PETSc error trace (exit {rc}): " + short(petsc[0], 100))
    if summary_problem:
        problems.append(summary_problem)
    if output and not (hung or crash):
        problems.append("output: " + "; ".join(output))
    if rc == 0:
        if errors:
            problems.append("exit 0 with an error line: " + short(errors[0]))
        if status != "complete":
            problems.append(f"exit 0 but summary status {status!r}")
        if null_paths:
            problems.append(f"NaN in a complete summary: {', '.join(null_paths[:3])}")
        if nan_out:
            problems.append("NaN in the progress line: " + short(nan_out[0]))
        if lost:
            problems.append(f"{lost} particles lost")
    elif not (hung or crash or petsc):
        if len(errors) != 1:
            problems.append(f"exit {rc} with {len(errors)} error lines" + (": " + short(errors[0]) if errors else
                            (": " + short(lines[0]) if lines else "")))
        if status == "complete":
            problems.append("failed run with a summary claiming 'complete'")
        if null_paths and status not in (None, "failed"):
            problems.append(f"NaN in the summary: {', '.join(null_paths[:3])}")
    if problems:
        verdict, reason = "FAILED", "; ".join(problems)
    elif rc == 0:
        verdict = "converged"
        steps = summary.get("steps")
        reason = "complete (one solve)" if steps == 0 else f"complete ({steps} steps)"
        if warnings:
            kinds = sorted({re.sub(r"^.*lamina: warning: (step \d+: )?", "", w).split(":")[0] for w in warnings})
            reason += "; warning: " + "; ".join(kinds)
    else:
        verdict, reason = "clean stop", errors[0].split("lamina: error:", 1)[1].strip()
    return {"id": row.id, "verdict": verdict, "reason": reason, "rc": rc, "status": status,
            "its_max": max(its) if its else None, "its_total": sum(its) if its else None, "solves": len(its),
            "nan": nan, "nan_where": (null_paths + [short(l) for l in nan_out + nan_names])[:3],
            "lost": lost, "particles": summary.get("particles_initial") if summary else None,
            "failed_its": failed_its[0] if failed_its else None, "wall": wall}


def cell(text):
    return str(text).replace("|", "\\|")


def table(rows, results):
    head = ["| row | knob | scene + options | ranks | solver | verdict | reason | Stokes its max / total (solves) | NaN | particles lost | wall [s] |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    body = []
    for row in rows:
        r = results[row.id]
        its = f"{r['its_max']} / {r['its_total']} ({r['solves']})" if r["its_max"] is not None else "-"
        if r["failed_its"] is not None:
            its = (f"{its}, then " if r["its_max"] is not None else "") + f"{r['failed_its']} in the failed solve"
        nan = ("yes: " + ", ".join(r["nan_where"])) if r["nan"] else "no"
        lost = "-" if r["lost"] is None else (f"{r['lost']} of {r['particles']}" if r["particles"] else f"{r['lost']} (no particles)")
        verdict = f"**{r['verdict']}**" if r["verdict"] == "FAILED" else r["verdict"]
        body.append(f"| {row.id} | {cell(row.knob)} | `{cell(' '.join(row.args))}` | {row.ranks} | {row.solver_name} | {verdict} | "
                    f"{cell(r['reason'])} | {its} | {cell(nan)} | {lost} | {r['wall']:.1f} |")
    return "\n".join(head + body)


def capture(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=60).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def machine():
    petsc = capture(["pkg-config", "--modversion", "PETSc"]) or capture(["pkg-config", "--modversion", "petsc"])
    lamina_petsc = ""
    for line in capture(["mpiexec", "-n", "1", LAMINA, "-version"]).splitlines():
        if "Petsc Release Version" in line:
            lamina_petsc = line.strip()
    mpi = capture(["mpiexec", "--version"]).splitlines()
    debian = ""
    if os.path.exists("/etc/debian_version"):
        with open("/etc/debian_version") as f:
            debian = f.read().strip()
    packages = []
    for pkg in ["libhypre-dev", "libmumps-dev", "libsuperlu-dist-dev"]:
        v = capture(["dpkg-query", "-W", "-f", "${Version}", pkg])
        if v:
            packages.append(f"{pkg} {v}")
    commit = capture(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"])
    dirty = capture(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no", "--", ".",
                     ":!doc/stability-extremes.md"])
    compiler = capture(["c++", "--version"]).splitlines()
    return [
        f"- date: {datetime.datetime.now().strftime('%Y-%m-%d %H:%M')}",
        f"- machine: {platform.node()}, {platform.machine()}, {os.cpu_count()} cores (`nproc` {capture(['nproc'])}),"
        f" Debian {debian}, kernel {platform.release()}",
        f"- Lamina: commit {commit}{' (with uncommitted changes)' if dirty else ''} of this repository"
        f" (Lamina prints no version of its own; `lamina -version` prints PETSc's: {lamina_petsc or 'n/a'})",
        f"- PETSc (pkg-config): {petsc or 'n/a'}; {mpi[0] if mpi else 'mpiexec: n/a'}; {compiler[0] if compiler else ''}",
        f"- solver libraries: {', '.join(packages) or 'n/a'}",
    ]


def report(rows, results, total):
    failed = [row for row in rows if results[row.id]["verdict"] == "FAILED"]
    counts = {v: sum(results[r.id]["verdict"] == v for r in rows) for v in ("converged", "clean stop", "FAILED")}
    lines = [
        "# Stability at the extremes",
        "",
        "Generated by `scripts/stability_extremes.py` (issue 15); do not edit by hand. Each row is one run",
        "on a small mesh for a few steps,",
        "",
        "    mpiexec -n RANKS build/lamina OPTIONS [-options_file input/solvers/PRESET] -output_dir out -summary out.json",
        "",
        "with the default solver unless the solver column names a preset (a preset row follows a default",
        "row that cannot converge, so that the table shows what does). Output is written every step and",
        "checked. Verdicts:",
        "",
        "- **converged**: exit 0, summary `complete`, every number finite, no particle lost, a readable step",
        "  file for every step named by the XDMF (warnings are quoted in the reason: the run goes on, but",
        "  its numbers are flagged);",
        "- **clean stop**: non-zero exit with exactly one `lamina: error:` line (quoted as the reason), no",
        "  crash or PETSc error trace, a summary that does not claim `complete`, and output that holds the",
        "  good steps only (readable, named by the XDMF, none of the failed step);",
        "- **FAILED**: anything else (a crash, a signal, a hang past "
        f"{TIMEOUT} s, several error lines, NaN in a `complete` summary, a lost",
        "  particle, broken output): a bug, listed below with its command.",
        "",
        "Stokes iterations: the summary's `stokes_iterations` (one entry per solve; a visco-elastic step sums",
        "its predictor and correctors), max / total (number of solves), then the count of the solve that",
        "failed, from its error line. NaN: a `null` in the summary (Lamina writes non-finite numbers so), a",
        "non-finite number in a progress line, or an error line naming one. Particles lost: the summary's",
        "`particles_lost` of its `particles_initial` (\"-\": no summary, the run stopped before it). Wall: the",
        "whole `mpiexec` call on 2 cores shared with other work (8-rank rows oversubscribed), so a rough",
        "guide only. The table shows stability, not accuracy (see the verification and performance docs).",
        "",
        f"{len(rows)} rows: {counts['converged']} converged, {counts['clean stop']} clean stops, {counts['FAILED']} FAILED;"
        f" {total:.0f} s in all. The quick rows (listed below the table) are re-run by ctest",
        "`mpi.stability_extremes`, which checks that their verdicts are still the ones reported here.",
        "",
        table(rows, results),
        "",
    ]
    quick = ", ".join(r.id for r in rows if r.quick)
    lines += [f"Quick rows (ctest): {quick}.", ""]
    notes = [r for r in rows if r.note]
    if notes:
        lines += ["## Notes", ""] + [f"- {r.id}: {r.note}" for r in notes] + [""]
    lines += ["## FAILED rows", ""]
    if failed:
        lines += ["Bugs, each with the command that reproduces it:", ""]
        for row in failed:
            lines += [f"- {row.id} ({row.knob}): {results[row.id]['reason']}", "", f"      {row.shown_command()}", ""]
    else:
        lines += ["None.", ""]
    lines += ["## Machine", ""] + machine() + [""]
    return "\n".join(lines)


def main(argv):
    quick = "--quick" in argv
    only = argv[argv.index("--only") + 1] if "--only" in argv else None
    rows = [r for r in ROWS if (not quick or r.quick) and (only is None or r.id.startswith(only))]
    results = {}
    t0 = time.perf_counter()
    for row in rows:
        results[row.id] = run_row(row)
        r = results[row.id]
        print(f"{row.id:3s} {r['verdict']:10s} {r['wall']:6.1f} s  its {r['its_max']}/{r['its_total']}  {short(r['reason'], 120)}",
              flush=True)
    total = time.perf_counter() - t0
    if quick or only:
        print(table(rows, results))
        return results
    with open(DOC, "w") as f:
        f.write(report(rows, results, total))
    print(f"wrote {DOC} ({total:.0f} s)")
    return results


if __name__ == "__main__":
    main(sys.argv[1:])
