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
