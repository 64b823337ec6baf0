"""Damaged checkpoints (issue 25, items 7 and 11), on 2 ranks: a fold checkpoint truncated at
several offsets, one byte flipped in the data of every dataset, attributes edited to values no
run writes (negative time or step, times that decrease, a material id outside the table, an
array length that disagrees), and files that are not checkpoints at all (/dev/null, text, an
empty file, a directory without one). Every restart must end within 30 s, non-zero, with exactly
one error line and no traceback: 0 crashes, 0 hangs, 0 runs that go on as if nothing happened.
The undamaged checkpoint restarts (the control)."""
import os
import shutil
import subprocess
import tempfile

import h5py
import numpy as np

from lamina_test import ENV, check, command, finish, run_timed

BASE = ["-scene", "fold", "-mx", 16, "-my", 8, "-particles_per_cell_dim", 2]


def restart(path, tmp, tag):
    return run_timed(["-restart", path, "-max_steps", 3, "-output_dir", os.path.join(tmp, "out_" + tag), "-output_every", 0], 2, 60)


def judge(tag, rc, text, elapsed, outcomes):
    errors = [l for l in text.splitlines() if l.startswith("lamina: error:")]
    clean = rc not in (0, None) and elapsed < 30 and len(errors) == 1 and "PETSC ERROR" not in text and "HDF5-DIAG" not in text \
        and "Signal" not in text
    outcomes.append(clean)
    if not clean:
        print(f"FAIL {tag}: exit {rc} after {elapsed:.1f} s; {errors[:2] or text[-400:]}")
    print(f"     {tag}: {errors[0] if errors else text[-200:]}")
    return errors[0] if errors else ""


with tempfile.TemporaryDirectory() as tmp:
    good_dir = os.path.join(tmp, "good")
    subprocess.run(command(BASE + ["-max_steps", 2, "-checkpoint_every", 2, "-output_dir", good_dir, "-output_every", 0], 2),
                   env=ENV, capture_output=True, check=True)
    good = os.path.join(good_dir, "checkpoint", "checkpoint.h5")
    rc, text, _ = restart(good, tmp, "control")
    check(rc == 0 and "restart: step 2" in text, f"the undamaged checkpoint restarts (exit {rc})")

    outcomes = {}
    size = os.path.getsize(good)
    blob = open(good, "rb").read()

    # Truncations.
    res = outcomes.setdefault("truncated", [])
    for fraction in (0.01, 0.1, 0.5, 0.9, 0.99):
        path = os.path.join(tmp, f"trunc{fraction}.h5")
        open(path, "wb").write(blob[:int(size * fraction)])
        judge(f"truncated at {fraction:.0%}", *restart(path, tmp, "t"), res)

    # One byte flipped in the middle of every dataset's data.
    res = outcomes.setdefault("flipped", [])
    datasets = []
    with h5py.File(good, "r") as f:
        f.visititems(lambda name, o: datasets.append((name, o.id.get_offset() if o.chunks is None else o.id.get_chunk_info(0).byte_offset,
                                                       o.id.get_storage_size())) if isinstance(o, h5py.Dataset) else None)
    named = 0
    for name, offset, nbytes in datasets:
        damaged = bytearray(blob)
        damaged[offset + nbytes // 2] ^= 0x5A
        path = os.path.join(tmp, "flip.h5")
        open(path, "wb").write(damaged)
        line = judge(f"byte flipped in {name}", *restart(path, tmp, "f"), res)
        named += name in line
    check(named == len(datasets), f"the error line names the damaged dataset: {named} of {len(datasets)}")

    # Attributes and datasets edited to values no run writes (checksums do not see attributes).
    res = outcomes.setdefault("edited", [])
    edits = {
        "negative time": lambda f: f.attrs.modify("run.time", -1.0),
        "negative step": lambda f: f.attrs.modify("run.step", np.array(-4, dtype=f.attrs["run.step"].dtype)),
        "NaN time": lambda f: f.attrs.modify("run.time", float("nan")),
        "shortening 1": lambda f: f.attrs.modify("run.shortening", 1.0),
        "length disagrees": lambda f: f.attrs.modify("fold.time.length", np.array(7, dtype=f.attrs["fold.time.length"].dtype)),
        "particle rows disagree": lambda f: f.attrs.modify("particles.position.length",
                                                          np.array(99, dtype=f.attrs["particles.position.length"].dtype)),
        "material id 7 (checksum updated)": None,
        "times decrease (checksum updated)": None,
        "a dataset removed": lambda f: f.__delitem__("stokes/cells"),
        "scene attribute": lambda f: f.attrs.modify("run.scene", np.bytes_(b"sinker")),
    }
    for tag, edit in edits.items():
        path = os.path.join(tmp, "edit.h5")
        shutil.copy(good, path)
        with h5py.File(path, "r+") as f:
            if edit:
                edit(f)
        if edit is None:
            # A consistent edit: the value and its checksum both changed, as a careless script
            # might (the checksum is recomputed here as Lamina computes it).
            name = "particles/material" if "material" in tag else "run/times"
            with h5py.File(path, "r+") as f:
                d = f[name]
                a = d[...].reshape(-1)
                if "material" in tag:
                    a[5] = 7
                else:
                    a[:] = a[::-1] + 1
                d[...] = a.reshape(d.shape)
                M = (1 << 64) - 1

                def mix(x):
                    x = (x + 0x9e3779b97f4a7c15) & M
                    x = ((x ^ (x >> 30)) * 0xbf58476d1ce4e5b9) & M
                    x = ((x ^ (x >> 27)) * 0x94d049bb133111eb) & M
                    return x ^ (x >> 31)
                total = sum(mix(mix(k) ^ int(b)) for k, b in enumerate(a.astype("<f8").view("<u8"))) & M
                f.attrs.modify(name.replace("/", ".") + ".checksum", np.bytes_(f"{total:016x}".encode()))
        judge(tag, *restart(path, tmp, "e"), res)

    # Not checkpoints at all.
    res = outcomes.setdefault("not a checkpoint", [])
    text_file, empty, bare = os.path.join(tmp, "notes.txt"), os.path.join(tmp, "empty.h5"), os.path.join(tmp, "bare")
    open(text_file, "w").write("this is not HDF5\n")
    open(empty, "w").close()
    os.makedirs(bare)
    for path in ("/dev/null", text_file, empty, bare, os.path.join(tmp, "missing.h5")):
        judge(path, *restart(path, tmp, "n"), res)

    for kind, results in outcomes.items():
        check(all(results), f"{kind}: {sum(results)} of {len(results)} end within 30 s with one error line, non-zero, no traceback")
finish()
