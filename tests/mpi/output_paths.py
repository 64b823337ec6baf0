"""Output paths and full disks (issue 25, items 9 and 11), on 2 ranks.
Paths: -summary or -fold_csv naming the XDMF, a step file, the checkpoint, the lock, the series
file, the checkpoint being restarted from, another option's file (in any spelling) or a
directory is refused with one line naming the option, before anything is written: the
directory's files are unchanged. A summary inside the output directory is fine.
Full disks (a small tmpfs; needs root): too little room is refused at start; a disk that fills
while steps, the series or the checkpoint are written ends the run within 30 s with one error
line and no traceback, the summary (elsewhere) says "failed" with the reason, the XDMF lists
only step files that exist, and the last complete checkpoint still restarts; with the summary on
the full disk too, every rank ends (no rank alone), the summary says "failed", the lock is
released and no temporary file is left."""
import json
import os
import re
import subprocess
import tempfile
import time

from lamina_test import ENV, check, command, finish, tree as snapshot

BASE = ["-scene", "fold", "-mx", 16, "-my", 8, "-particles_per_cell_dim", 2]


def lamina(args, timeout=120):
    start = time.time()
    try:
        p = subprocess.run(command(BASE + args, 2), env=ENV, capture_output=True, text=True, timeout=timeout)
        rc, text = p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired:
        rc, text = None, "hung"
    errors = [l for l in text.splitlines() if l.startswith("lamina: error:")]
    return rc, errors, text, time.time() - start


def one_line(rc, errors, text, elapsed):
    return rc not in (0, None) and len(errors) == 1 and elapsed < 30 and "PETSC ERROR" not in text and "HDF5-DIAG" not in text


with tempfile.TemporaryDirectory() as tmp:
    d = os.path.join(tmp, "run")
    rc, _, _, _ = lamina(["-max_steps", 4, "-output_dir", d, "-checkpoint_every", 2, "-summary", os.path.join(tmp, "first.json")])
    check(rc == 0, "the first run writes its directory")
    os.makedirs(os.path.join(tmp, "adir"))
    before = snapshot(d)
    clashes = {
        "the XDMF": ["-summary", os.path.join(d, "fold.xdmf")],
        "a step file": ["-summary", os.path.join(d, "fold_00002.h5")],
        "a future step file": ["-summary", os.path.join(d, "fold_00007.h5")],
        "the checkpoint": ["-summary", os.path.join(d, "checkpoint", "checkpoint.h5")],
        "the lock": ["-summary", os.path.join(d, ".lamina.lock")],
        "the series file": ["-summary", os.path.join(d, "fold_series.csv")],
        "the XDMF spelt with ..": ["-summary", os.path.join(d, "..", "run", "fold.xdmf")],
        "-fold_csv and -summary": ["-summary", os.path.join(tmp, "same"), "-fold_csv", os.path.join(tmp, "same")],
        "a directory as -summary": ["-summary", os.path.join(tmp, "adir")],
        "a directory as -fold_csv": ["-fold_csv", os.path.join(tmp, "adir")],
    }
    for name, args in clashes.items():
        rc, errors, text, elapsed = lamina(["-max_steps", 6, "-output_dir", d, "-checkpoint_every", 2, "-overwrite"] + args)
        option = args[-2] if name != "-fold_csv and -summary" else "-fold_csv"
        check(one_line(rc, errors, text, elapsed) and option in errors[0] and snapshot(d) == before,
              f"{name}: refused, directory unchanged ({errors[:1]})")
    ck = os.path.join(d, "checkpoint", "checkpoint.h5")
    rc, errors, text, elapsed = lamina(["-restart", ck, "-max_steps", 6, "-output_dir", os.path.join(tmp, "new"), "-summary", ck])
    check(one_line(rc, errors, text, elapsed) and "restarts from" in errors[0] and snapshot(d) == before,
          f"-summary naming the checkpoint it restarts from: refused ({errors[:1]})")
    rc, errors, _, _ = lamina(["-max_steps", 2, "-output_dir", os.path.join(tmp, "inside"), "-summary", os.path.join(tmp, "inside", "summary.json")])
    check(rc == 0, "a summary inside the output directory is accepted")

    # Full disks.
    small = os.path.join(tmp, "small")
    os.makedirs(small)
    if os.geteuid() != 0:
        print("SKIP full-disk cases: mounting a tmpfs needs root")
    else:
        def on_tmpfs(size, args):
            subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", small], check=True)
            try:
                summary = os.path.join(tmp, f"full{size}.json")
                rc, errors, text, elapsed = lamina(args + ["-output_dir", os.path.join(small, "out"), "-summary", summary])
                s = json.load(open(summary)) if os.path.exists(summary) else {}
                out = os.path.join(small, "out")
                xdmf = os.path.join(out, "fold.xdmf")
                listed = re.findall(r"(fold_\d{5}\.h5):", open(xdmf).read()) if os.path.exists(xdmf) else []
                missing = [f for f in set(listed) if not os.path.exists(os.path.join(out, f))]
                restart = None
                ck = os.path.join(out, "checkpoint", "checkpoint.h5")
                if os.path.exists(ck):
                    restart = lamina(["-restart", ck, "-max_steps", 4, "-output_dir", os.path.join(tmp, f"again{size}")])[0]
                return rc, errors, text, elapsed, s, missing, restart
            finally:
                subprocess.run(["umount", small], check=True)

        rc, errors, text, elapsed, s, _, _ = on_tmpfs("80k", ["-max_steps", 10, "-output_every", 1])
        check(one_line(rc, errors, text, elapsed) and "free" in errors[0], f"too little room: refused at start ({errors[:1]})")
        rc, errors, text, elapsed, s, missing, _ = on_tmpfs("400k", ["-max_steps", 10, "-output_every", 1])
        check(one_line(rc, errors, text, elapsed) and s.get("status") == "failed" and "disk" in s.get("reason", "") and not missing,
              f"the disk fills with steps: one line, 'failed', XDMF lists only existing steps ({errors[:1]}, missing {missing}, {elapsed:.1f} s)")
        # The summary on the full disk too: every rank ends, the summary says "failed", the lock
        # is released and no temporary file is left.
        for size, args in (("400k", ["-output_every", 1]), ("300k", ["-output_every", 0, "-checkpoint_every", 1])):
            subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", small], check=True)
            try:
                out = os.path.join(small, "out")
                rc, errors, text, elapsed = lamina(["-max_steps", 10, "-output_dir", out, "-summary", os.path.join(out, "s.json")] + args)
                s = json.load(open(os.path.join(out, "s.json"))) if os.path.exists(os.path.join(out, "s.json")) else {}
                left = [os.path.join(r, f) for r, _, fs in os.walk(small) for f in fs if ".tmp" in f or f == ".lamina.lock"]
                check(one_line(rc, errors, text, elapsed) and s.get("status") == "failed" and not left and "(the other ranks are stopped)" not in text,
                      f"the summary on the full disk ({size}, {args[1:2]}): every rank ends with one line, 'failed', lock released, nothing left: {errors[:1]}, left {left}")
            finally:
                subprocess.run(["umount", small], check=True)
        rc, errors, text, elapsed, s, missing, restart = on_tmpfs("300k", ["-max_steps", 10, "-output_every", 0, "-checkpoint_every", 1])
        check(one_line(rc, errors, text, elapsed) and s.get("status") == "failed" and not missing and restart == 0,
              f"the disk fills during a checkpoint: one line, 'failed', the last complete checkpoint restarts ({errors[:1]}, {elapsed:.1f} s)")
finish()
