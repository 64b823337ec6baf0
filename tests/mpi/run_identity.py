"""Run identity and restarts that cannot lose data (issue 25, items 1 and 4), on 2 ranks:
- every run has an id, the same in its summary, checkpoint, output directory (.lamina.run) and
  each step file; a restart keeps its checkpoint's id;
- a restart continues only in the checkpoint's own directory or in a new, empty one: into
  another run's directory it is refused with one line before a byte is written (that run's
  checkpoint, step files and XDMF unchanged); -overwrite reuses it, and then its old files go;
- a restart into a new directory writes an XDMF that lists only files in that directory;
- a restart in its own directory replaces the XDMF before it removes the steps after the
  checkpoint, so that a restart failing at its first step leaves an XDMF whose every file exists
  (and a "failed" summary).
"""
import json
import os
import re
import subprocess
import tempfile

import h5py

from lamina_test import ENV, check, command, finish, tree

FOLD = ["-scene", "fold", "-mx", 32, "-my", 16, "-particles_per_cell_dim", 2, "-output_every", 2, "-checkpoint_every", 3]


def lamina(args, out, ranks=2):
    p = subprocess.run(command(list(args) + ["-output_dir", out, "-summary", os.path.join(out, "summary.json")], ranks), env=ENV,
                       capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def listed(out):
    """The step files the directory's XDMF names, and whether each exists there."""
    xdmf = [f for f in os.listdir(out) if f.endswith(".xdmf")]
    if not xdmf:
        return [], True
    names = sorted(set(re.findall(r">([^<>:]+\.h5):", open(os.path.join(out, xdmf[0])).read())))
    return names, all(os.path.exists(os.path.join(out, n)) for n in names)


def run_id(out):
    return json.load(open(os.path.join(out, "summary.json"))).get("run_id")


def errors(text):
    return [l for l in text.splitlines() if "lamina: error:" in l]


with tempfile.TemporaryDirectory() as tmp:
    a, b, c, d = (os.path.join(tmp, x) for x in "abcd")
    rc_a, _ = lamina(FOLD + ["-fold_q", 2, "-max_steps", 7], a)
    rc_b, _ = lamina(FOLD + ["-fold_q", 4, "-max_steps", 7], b)
    ida, idb = run_id(a), run_id(b)
    check(rc_a == 0 and rc_b == 0 and ida and idb and ida != idb, f"two runs, two ids ({ida}, {idb})")
    marker = open(os.path.join(a, ".lamina.run")).read().strip() if os.path.exists(os.path.join(a, ".lamina.run")) else None
    with h5py.File(os.path.join(a, "checkpoint", "checkpoint.h5"), "r") as h:
        stored = h.attrs.get("run.id")  # the archive's scalars: root attributes
        stored = stored.decode() if isinstance(stored, bytes) else stored
    with h5py.File(os.path.join(a, "fold_00002.h5"), "r") as h:
        step_id = h.attrs.get("run_id")
        step_id = step_id.decode() if isinstance(step_id, bytes) else step_id
    check(marker == ida and step_id == ida and stored == ida, f"the id in the directory ({marker}), the step files ({step_id}) and the checkpoint ({stored})")

    # Into another run's directory: refused before a byte is written.
    before = tree(b)
    rc, text = lamina(["-restart", os.path.join(a, "checkpoint"), "-max_steps", 9], b)
    e = errors(text)
    check(rc != 0 and len(e) == 1 and "-output_dir" in e[0] and "PETSC ERROR" not in text,
          f"restart into another run's directory: refused with one line ({e})")
    after = tree(b)
    check(before == after, "that directory is unchanged (checkpoint, step files, XDMF, summary)"
          + ("" if before == after else f": changed {sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))}"))

    # Into a new directory: only its own files are listed.
    rc, text = lamina(["-restart", os.path.join(a, "checkpoint"), "-max_steps", 9], c)
    names, exist = listed(c)
    check(rc == 0 and names and exist and run_id(c) == ida,
          f"restart into a new directory: its XDMF lists {names}, all present; id kept ({run_id(c)})")

    # -overwrite reuses another run's directory; its old files go.
    rc, text = lamina(["-restart", os.path.join(a, "checkpoint"), "-max_steps", 9, "-overwrite"], b)
    names, exist = listed(b)
    gone = not os.path.exists(os.path.join(b, "fold_00000.h5"))
    marker = open(os.path.join(b, ".lamina.run")).read().strip() if os.path.exists(os.path.join(b, ".lamina.run")) else None
    check(rc == 0 and exist and gone and marker == ida, f"-overwrite: B now holds A's continuation ({names}; old step 0 removed: {gone})")

    # In its own directory, failing at its first step: the XDMF names only files that exist.
    rc, text = lamina(["-restart", os.path.join(a, "checkpoint"), "-max_steps", 9, "-stokes_ksp_max_it", 1, "-stokes_ksp_type", "fgmres"], a)
    names, exist = listed(a)
    status = json.load(open(os.path.join(a, "summary.json"))).get("status") if os.path.exists(os.path.join(a, "summary.json")) else None
    check(rc != 0 and exist and "fold_00000.h5" in names and status == "failed",
          f"restart failing at its first step: XDMF lists {names}, all present; summary {status!r}")
    # And a clean restart in its own directory continues there.
    rc, text = lamina(["-restart", os.path.join(a, "checkpoint"), "-max_steps", 9], a)
    names, exist = listed(a)
    check(rc == 0 and exist and "fold_00008.h5" in names and run_id(a) == ida, f"restart in its own directory: {names}")
finish()
