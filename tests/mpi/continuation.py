"""Checkpoint-and-restart helpers shared by the restart tests: launch a run into an output
directory, read its datasets and summary, and check that a run split by a checkpoint continues
the straight one bit for bit."""
import json
import os
import subprocess

import h5py
import numpy as np

from lamina_test import ENV, check, command


def launch(args, ranks, out):
    full = [str(a) for a in args] + ["-output_dir", out, "-summary", os.path.join(out, "s.json")]
    return subprocess.Popen(command(full, ranks), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def lamina(args, ranks, out):
    p = launch(args, ranks, out)
    text, _ = p.communicate()
    return p.returncode, text


def datasets(path):
    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda n, o: out.__setitem__(n, np.asarray(o[()], float)) if isinstance(o, h5py.Dataset) else None)
    return out


def identical(a, b):
    """Every dataset of two output files equal to the bit; the names that differ."""
    da, db = datasets(a), datasets(b)
    return [k for k in da if k not in db or da[k].shape != db[k].shape or not np.array_equal(da[k], db[k])]


def summary(out):
    with open(os.path.join(out, "s.json")) as f:
        return json.load(f)


def continuation(name, args, steps, ranks, tmp):
    """args to `steps` straight, and to steps/2 + checkpoint + restart to steps: same bits."""
    half = steps // 2
    straight, split = os.path.join(tmp, name + "_straight"), os.path.join(tmp, name + "_split")
    rc0, _ = lamina(args + ["-max_steps", steps], ranks, straight)
    rc1, _ = lamina(args + ["-max_steps", half, "-checkpoint_every", half], ranks, split)
    rc2, text = lamina(["-restart", os.path.join(split, "checkpoint"), "-max_steps", steps], ranks, split)
    ok = rc0 == rc1 == rc2 == 0
    last = max(f for f in os.listdir(straight) if f.endswith(".h5"))
    diff = identical(os.path.join(straight, last), os.path.join(split, last)) if ok else ["(a run failed)"]
    s0, s2 = summary(straight), summary(split) if ok else {}
    strip = lambda d: {k: v for k, v in d.items() if k != "csv"}  # the series file's path differs
    same_series = ok and s0["stokes_iterations"] == s2["stokes_iterations"] and strip(s0["diagnostics"]) == strip(s2["diagnostics"])
    check(ok and not diff and same_series,
          f"{name}, {ranks} rank(s): {steps} steps straight = {half} + checkpoint + restart, every field and particle bit-identical"
          f" (differing: {diff or 'none'}), same iterations and diagnostics: {same_series}")
    return straight, split


def other_rank_counts(name, args, steps, ranks, tmp, last):
    """A 2-rank checkpoint of args at steps/2 continued to `steps` on each of `ranks`: velocity and
    pressure of output file `last` within 1e-8 of the straight 2-rank run, no particle lost."""
    straight, _ = continuation(name, args, steps, 2, tmp)
    ref = datasets(os.path.join(straight, last))
    for n in ranks:
        out = os.path.join(tmp, f"{name} on {n}")
        rc1, _ = lamina(args + ["-max_steps", steps // 2, "-checkpoint_every", steps // 2], 2, out)
        rc2, _ = lamina(["-restart", os.path.join(out, "checkpoint"), "-max_steps", steps], n, out)
        if rc1 or rc2:
            check(False, f"{name}: the 2-rank checkpoint restarted on {n} rank(s) runs (rc {rc1}, {rc2})")
            continue
        got, s = datasets(os.path.join(out, last)), summary(out)
        rel = {k: np.linalg.norm(got[k] - ref[k]) / np.linalg.norm(ref[k]) for k in ("fields/velocity", "fields/pressure")}
        check(max(rel.values()) < 1e-8 and s["particles_lost"] == 0 and s["particles_final"] == summary(straight)["particles_final"],
              f"{name}: 2-rank checkpoint continued on {n} rank(s): velocity {rel['fields/velocity']:.1e}, pressure "
              f"{rel['fields/pressure']:.1e} relative to the straight run (< 1e-8), particles {s['particles_final']}, lost {s['particles_lost']}")
