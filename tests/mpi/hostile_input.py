"""What a careless or hostile user does to Lamina, on 2 ranks (the short form of the hostile-input
driver; grow it with every new way found). Each case is run in a fresh directory whose every file
is hashed before and after; a case passes when the run ends within 30 s, non-zero, with exactly
one `lamina: error:` line naming the expected option or file, no PETSc traceback, and every file
unchanged (nothing created either, unless the case says so):

- a directory holding files Lamina did not write (named like its own or not), with and without
  -overwrite;
- -summary and -fold_csv naming a device or FIFO, a symbolic link, an executable, the run's own
  options file, another program's file, or a file whose '.tmp' exists;
- a restart refused (a damaged checkpoint, an option it may not change, a typo'd solver option
  found only after the first solve): the source run's directory, series and summary unchanged;
- non-regular files: -options_file or the checkpoint naming a FIFO, a FIFO at the XDMF's
  temporary name;
- the environment: a self-including ./.petscrc, ~/.petscrc or PETSC_OPTIONS file, two options on
  one line in ~/.petscrc;
- PETSc's own option values (unknown KSP, PC, SNES and Schur factorisation types, a restart of 0,
  a negative tolerance), a stray word on the command line;
- settings that cannot give a solution (-snes_type ksponly on a power law, -stokes_ksp_atol above
  |b|) and combinations that cannot work (-stokes_velocity_mg with -periodic_x, LSC with couple
  stresses, -stokes_strip_contrast without strips, an unknown -fault_inject phase, -fault_rank
  outside the run), out-of-range gradings, a z process count in 2-D, a lock that is a directory,
  a checkpoint's step file name with markup (the digest recomputed), scripts/run.sh with a
  misspelt options file or a directory.
Then the cases that must work: a fresh run over Lamina's own earlier run (its files replaced,
the manifest lists every file), a restart in a copied directory (continues there, the original
unchanged), a 3-D summary's rank_grid with three entries."""
import h5py
import json
import os
import shutil
import stat
import subprocess
import tempfile
import time

import numpy as np

from lamina_test import ENV, LAMINA, SOURCE, check, command, finish, reseal, tree

SINKER = ["-scene", "sinker", "-mx", 8, "-my", 8, "-max_steps", 1]
FOLD = ["-scene", "fold", "-mx", 16, "-my", 8, "-particles_per_cell_dim", 2]
POWER = ["-scene", "fletcher", "-fletcher_n", 3, "-fletcher_n_matrix", 3, "-mx", 16, "-my", 32, "-output_every", 0]


def lamina(args, cwd, env=None, ranks=2, timeout=60):
    start = time.time()
    try:
        p = subprocess.run(command(args, ranks), env=env or ENV, cwd=cwd, capture_output=True, text=True, timeout=timeout)
        rc, text = p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired:
        rc, text = None, "hung"
    return rc, text, time.time() - start


def refused(name, args, expect, setup=None, env=None, watch=None):
    """Runs args in a fresh directory (setup(d) prepares it); the case passes as the docstring says."""
    with tempfile.TemporaryDirectory() as d:
        if setup:
            setup(d)
        watched = watch(d) if watch else d
        before = tree(watched)
        run_env = dict(ENV, **env(d)) if env else None
        rc, text, elapsed = lamina([a(d) if callable(a) else a for a in args], d, run_env)
        errors = [l for l in text.splitlines() if l.startswith("lamina: error:")]
        after = tree(watched)
        changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
        ok = rc not in (0, None) and elapsed < 30 and len(errors) == 1 and expect in errors[0] and "PETSC ERROR" not in text and not changed
        check(ok, f"{name}: {errors[0][len('lamina: error: '):] if errors else text[-300:]!r}" + (f" (changed: {changed})" if changed else "")
              + ("" if rc not in (0, None) else f" (exit {rc})"))


def files(spec):
    """A setup writing {relative path: text or callable(path)}."""
    def make(d):
        for rel, content in spec.items():
            path = os.path.join(d, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            if callable(content):
                content(path)
            else:
                open(path, "w").write(content)
    return make


at = lambda rel: (lambda d: os.path.join(d, rel))
fifo = os.mkfifo

# 1. Directories holding files Lamina did not write.
foreign = files({"UD/experiment_00001.h5": "data\n", "UD/notes.xdmf": "x\n", "UD/budget_series.csv": "a\n", "UD/raw.h5.tmp": "k\n"})
refused("foreign files named like Lamina's", SINKER + ["-output_dir", at("UD")], "-output_dir", foreign)
refused("foreign files, -overwrite", SINKER + ["-output_dir", at("UD"), "-overwrite"], "-output_dir", foreign)
refused("a foreign file with a step file's name", SINKER + ["-output_dir", at("UD")], "sinker_00000.h5", files({"UD/sinker_00000.h5": "mine\n"}))

# 2. Named outputs that are not Lamina's to replace.
solcx = ["-scene", "solcx", "-mx", 16, "-my", 16, "-output_every", 0]
refused("-summary naming a FIFO", solcx + ["-summary", at("pipe")], "-summary", files({"pipe": fifo}))
if os.geteuid() == 0:
    refused("-summary naming a device node", solcx + ["-summary", at("devnull")], "-summary", files({"devnull": lambda p: os.mknod(p, 0o644 | stat.S_IFCHR, os.makedev(1, 3))}))
refused("-summary naming a symbolic link", solcx + ["-summary", at("link")], "-summary", files({"target.txt": "keep\n", "link": lambda p: os.symlink("target.txt", p)}))
refused("-summary naming an executable", solcx + ["-summary", at("lamina")], "-summary", files({"lamina": lambda p: (shutil.copy(LAMINA, p))}))
refused("-summary naming the run's options file", ["-options_file", at("my.opts"), "-summary", at("my.opts")], "-summary", files({"my.opts": "-scene solcx\n-mx 8\n-my 8\n-output_every 0\n"}))
refused("-summary naming another program's file", solcx + ["-summary", at("notes.json")], "-summary", files({"notes.json": "{\"mine\": 1}\n"}))
refused("-summary whose .tmp exists", solcx + ["-summary", at("s.json")], "s.json.tmp", files({"s.json.tmp": "someone's\n"}))
refused("-fold_csv naming another program's file", FOLD + ["-max_steps", 1, "-output_every", 0, "-fold_csv", at("data.csv")], "-fold_csv", files({"data.csv": "x,y\n1,2\n"}))


# 3. Refused restarts write nothing.
def source_run(d):
    subprocess.run(command(FOLD + ["-max_steps", 4, "-checkpoint_every", 2, "-output_every", 2, "-output_dir", os.path.join(d, "A"), "-summary",
                                   os.path.join(d, "A", "s.json")], 2), env=ENV, cwd=d, capture_output=True, check=True)


def damaged(d):
    source_run(d)
    ck = os.path.join(d, "A", "checkpoint", "checkpoint.h5")
    blob = bytearray(open(ck, "rb").read())
    i = blob.find(b"archive.digest")
    blob[i + 40:i + 48] = b"00000000"  # near the digest's value
    open(ck, "wb").write(bytes(blob))


refused("restart from a damaged checkpoint", ["-restart", at("A")], "-restart", damaged)


def markup(d):  # a step file name that would go into the XDMF unescaped, the digest recomputed
    source_run(d)
    ck = os.path.join(d, "A", "checkpoint", "checkpoint.h5")
    with h5py.File(ck, "r+") as f:
        f.attrs["output.file.0"] = np.bytes_(b"<x/>.h5")
    reseal(ck)


refused("a checkpoint's step file name with markup", ["-restart", at("A"), "-output_dir", at("B")], "output/file/0", markup)
refused("restart changing a physics option", ["-restart", at("A"), "-fold_R", 50], "-fold_R", source_run)
refused("restart with a typo'd solver option", ["-restart", at("A"), "-max_steps", 6, "-stokes_ksp_typo", 1], "-stokes_ksp_typo", source_run)
refused("restart into another run's directory", ["-restart", at("A"), "-output_dir", at("B")], "-output_dir",
        lambda d: (source_run(d), shutil.copytree(os.path.join(d, "A"), os.path.join(d, "B")), open(os.path.join(d, "B", ".lamina.run"), "w").write("0123456789abcdef\n")))

# A run into, or a restart into, a live run's directory: refused, the live run's files unchanged.
with tempfile.TemporaryDirectory() as d:
    live_dir = os.path.join(d, "live")
    source_run(d)
    live = subprocess.Popen(command(["-scene", "sinker", "-mx", 16, "-my", 16, "-max_steps", 100000000, "-max_time", 1e30, "-output_every", 100000000, "-output_dir", live_dir, "-summary",
                                            os.path.join(live_dir, "s.json")], 2), env=ENV, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        for _ in range(600):
            if os.path.exists(os.path.join(live_dir, "s.json")):
                break
            time.sleep(0.1)
        before = tree(live_dir)
        for name, args in (("a fresh run into a live run's directory", SINKER + ["-output_dir", live_dir]),
                           ("a restart into a live run's directory", ["-restart", os.path.join(d, "A"), "-output_dir", live_dir, "-overwrite"])):
            rc, text, elapsed = lamina(args, d)
            errors = [l for l in text.splitlines() if l.startswith("lamina: error:")]
            after = tree(live_dir)
            check(rc not in (0, None) and len(errors) == 1 and "in use by a running process" in errors[0] and after == before and live.poll() is None,
                  f"{name}: {errors[:1]}; the live run's files unchanged: {after == before}")
    finally:
        os.killpg(live.pid, 9)
        live.wait()

# 6. Non-regular files.
refused("-options_file naming a FIFO", ["-options_file", at("pipe")], "-options_file", files({"pipe": fifo}))
refused("the checkpoint a FIFO", ["-restart", at("pipe")], "-restart", files({"pipe": fifo}))
refused("a FIFO at the XDMF's temporary name", SINKER + ["-output_dir", at("out")], "sinker.xdmf.tmp", files({"out/sinker.xdmf.tmp": fifo}))

# 8. The environment.
refused("a self-including ./.petscrc", SINKER + ["-output_every", 0], "./.petscrc", files({".petscrc": "-options_file .petscrc\n"}))
refused("a self-including ~/.petscrc", SINKER + ["-output_every", 0], "~/.petscrc", files({"home/.petscrc": lambda p: open(p, "w").write(f"-options_file {p}\n")}),
        env=lambda d: {"HOME": os.path.join(d, "home")})
refused("two options on one line in ~/.petscrc", SINKER + ["-output_every", 0], "two options on one line", files({"home/.petscrc": "-mx 8 -my 8\n"}),
        env=lambda d: {"HOME": os.path.join(d, "home")})
refused("a self-including PETSC_OPTIONS file", SINKER + ["-output_every", 0], "PETSC_OPTIONS", files({"loop.opts": "-options_file loop.opts\n"}),
        env=lambda d: {"PETSC_OPTIONS": "-options_file loop.opts"})

# 9, 10. PETSc's option values, stray words.
for option, value, expect in (("-stokes_ksp_type", "bogus", "-stokes_ksp_type"), ("-stokes_pc_type", "bogus", "-stokes_pc_type"),
                              ("-stokes_ksp_gmres_restart", 0, "Restart"), ("-stokes_pc_fieldsplit_schur_fact_type", "bogus", "schur_fact_type")):
    refused(f"{option} {value}", SINKER + ["-output_every", 0, option, value, "-summary", at("s.json")], expect)
for option, value in (("-snes_type", "bogus"), ("-snes_rtol", -1), ("-snes_type", "ksponly"), ("-stokes_ksp_atol", 1e10), ("-snes_atol", 1e10)):
    refused(f"power law, {option} {value}", POWER + [option, value, "-summary", at("s.json")], option)
refused("-stokes_ksp_rtol 2", SINKER + ["-output_every", 0, "-stokes_ksp_rtol", 2], "-stokes_ksp_rtol")
refused("a stray word", SINKER + ["-output_every", 0, "my.opst"], "my.opst")

# 12, 13. Combinations that cannot work, smaller items.
refused("-stokes_velocity_mg with -periodic_x", ["-scene", "channel", "-mx", 8, "-my", 8, "-output_every", 0, "-stokes_velocity_mg"], "-stokes_velocity_mg")
refused("LSC with couple stresses", ["-scene", "cosserat_shear", "-output_every", 0, "-stokes_schur_pre", "lsc"], "-stokes_schur_pre lsc")
refused("-stokes_strip_contrast without strips", SINKER + ["-output_every", 0, "-stokes_strip_contrast", 10], "-stokes_strip_contrast")
refused("-fault_inject banana", SINKER + ["-output_every", 0, "-fault_inject", "banana"], "-fault_inject")
refused("-fault_rank 5 on 2 ranks", SINKER + ["-output_every", 0, "-fault_rank", 5], "-fault_rank")
refused("-fold_width 0 (3-D)", ["-scene", "fold", "-mx", 8, "-my", 4, "-mz", 4, "-output_every", 0, "-fold_width", 0], "-fold_width")
refused("-grid_ratio_z 1e10", ["-scene", "sinker", "-mx", 4, "-my", 4, "-mz", 4, "-output_every", 0, "-grid_ratio_z", 1e10], "-grid_ratio_z")
refused("-nodal_da_processors_z in 2-D", SINKER + ["-output_every", 0, "-nodal_da_processors_z", 2], "-nodal_da_processors_z")
refused("a lock that is a directory", SINKER + ["-output_dir", at("out")], "lock", files({"out/.lamina.lock/x": "x\n"}))

# scripts/run.sh with a misspelt options file or a directory: one line, exit 1, before anything
# is built or written.
for word in ("typo.opst", "adir"):
    with tempfile.TemporaryDirectory() as d:
        os.makedirs(os.path.join(d, "adir"))
        p = subprocess.run(["bash", os.path.join(os.path.abspath(SOURCE), "scripts", "run.sh"), word], cwd=d, capture_output=True, text=True, timeout=60,
                           env=dict(ENV, OUTPUT_DIR=os.path.join(d, "out")))
        lines = [l for l in (p.stdout + p.stderr).splitlines() if l.strip()]
        check(p.returncode == 1 and len(lines) == 1 and word in lines[0] and os.listdir(d) == ["adir"], f"scripts/run.sh {word}: {lines[:1]} (exit {p.returncode})")

# What must work.
with tempfile.TemporaryDirectory() as d:
    out = os.path.join(d, "out")
    rc1, _, _ = lamina(SINKER + ["-max_steps", 3, "-output_dir", out, "-summary", os.path.join(out, "s.json")], d)
    rc2, _, _ = lamina(SINKER + ["-output_dir", out, "-summary", os.path.join(out, "s.json")], d)
    manifest = open(os.path.join(out, ".lamina.manifest")).read().split("\n")[1:]
    present = sorted(f for f in os.listdir(out) if not f.startswith(".lamina"))
    check(rc1 == 0 and rc2 == 0 and present == sorted(f for f in manifest if f) and "sinker_00003.h5" not in present,
          f"a fresh run over Lamina's own earlier run replaces it; the manifest lists every file ({present})")
    source_run(d)
    copy = os.path.join(d, "copy")
    shutil.copytree(os.path.join(d, "A"), copy)
    original = tree(os.path.join(d, "A"))
    rc, text, _ = lamina(["-restart", copy, "-max_steps", 6], d)
    check(rc == 0 and tree(os.path.join(d, "A")) == original and os.path.exists(os.path.join(copy, "fold_00006.h5")),
          f"a restart in a copied directory continues there, the original unchanged (exit {rc})")
    rc, text, _ = lamina(["-scene", "sinker", "-mx", 4, "-my", 4, "-mz", 4, "-output_every", 0, "-nodal_da_processors_z", 2, "-summary", os.path.join(d, "z.json")], d)
    grid = json.load(open(os.path.join(d, "z.json"))).get("rank_grid") if rc == 0 else None
    check(grid == [1, 1, 2], f"3-D rank_grid with -nodal_da_processors_z 2: {grid}")
finish()
