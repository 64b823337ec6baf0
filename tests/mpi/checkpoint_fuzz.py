"""Damaged and crafted checkpoints, on 2 ranks: a fold checkpoint truncated at several offsets,
one byte flipped in the data of every dataset, attributes edited to values no run writes
(negative time or step, times that decrease, a material id outside the table, an array length
that disagrees, the stored options), the digest of the attributes removed, and files that are not
checkpoints at all (/dev/null, text, an empty file, a directory without one). Then the same edits
made consistently, the digest recomputed as Lamina computes it (as a careless script might):
sizes and counts no run writes (a spectrum width of 0, 2^31 output steps, -1 tracer lines, a
length of 2e9), a dataset without its checksum, material ids and times out of range. Every
restart must end within 30 s, non-zero, with exactly one error line and no traceback: 0 crashes,
0 hangs, 0 runs that go on, and the files outside the restart's directory unchanged. Stored
options that name a victim file (-summary) with the digest recomputed: the victim is untouched.
The undamaged checkpoint restarts (the control)."""
import os
import shutil
import subprocess
import tempfile

import h5py
import numpy as np

from lamina_test import ENV, M, check, command, finish, mix, reseal, run_timed, tree

def dataset_checksum(a):
    return sum(mix(mix(k) ^ int(b)) for k, b in enumerate(np.asarray(a, "<f8").reshape(-1).view("<u8"))) & M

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
                total = dataset_checksum(a)
                f.attrs.modify(name.replace("/", ".") + ".checksum", np.bytes_(f"{total:016x}".encode()))
            reseal(path)
        judge(tag, *restart(path, tmp, "e"), res)

    # The attributes' digest: edits it sees, and its absence.
    res = outcomes.setdefault("digest", [])
    for tag, edit in {
        "stored options edited": lambda f: f.attrs.__setitem__("run.options", np.bytes_(f.attrs["run.options"] + b" -summary VICTIM.txt")),
        "digest removed": lambda f: f.attrs.__delitem__("archive.digest"),
        "an attribute added": lambda f: f.attrs.create("run.extra", np.bytes_(b"x")),
    }.items():
        path = os.path.join(tmp, "digest.h5")
        shutil.copy(good, path)
        with h5py.File(path, "r+") as f:
            edit(f)
        line = judge(tag, *restart(path, tmp, "d"), res)
        res[-1] = res[-1] and "digest" in line

    # Crafted sizes and counts, the digest recomputed: checked before anything is allocated.
    res = outcomes.setdefault("crafted sizes", [])
    crafted = {
        "fold.spectrum.width = 0": lambda f: f.attrs.modify("fold.spectrum.width", np.array(0, dtype=f.attrs["fold.spectrum.width"].dtype)),
        "output.steps = 2^31 - 1": lambda f: f.attrs.modify("output.steps", np.array(2147483647, dtype=f.attrs["output.steps"].dtype)),
        "fold.tracers.count = -1": lambda f: f.attrs.modify("fold.tracers.count", np.array(-1, dtype=f.attrs["fold.tracers.count"].dtype)),
        "fold.spectrum.length = 2e9": lambda f: f.attrs.modify("fold.spectrum.length", np.array(2000000000, dtype=f.attrs["fold.spectrum.length"].dtype)),
        "a dataset's checksum removed": lambda f: f.attrs.__delitem__("stokes.nodal.checksum"),
        "a step file name with markup": lambda f: f.attrs.modify("output.file.0", np.bytes_(b"<x>.h5")) if "output.file.0" in f.attrs else
            f.attrs.modify("output.steps", np.array(1, dtype=f.attrs["output.steps"].dtype)),
    }
    outside = tree(good_dir)
    for tag, edit in crafted.items():
        path = os.path.join(tmp, "crafted.h5")
        shutil.copy(good, path)
        with h5py.File(path, "r+") as f:
            edit(f)
        reseal(path)
        judge(tag, *restart(path, tmp, "c"), res)
    check(tree(good_dir) == outside, "the crafted restarts leave the source run's directory unchanged")

    # Stored options naming a victim, the digest recomputed: a file outside the run's directory
    # is not inherited, one inside it is refused (not a file Lamina wrote); both stay intact.
    for tag in ("outside", "inside"):
        victim = os.path.join(tmp if tag == "outside" else good_dir, "VICTIM.txt")
        open(victim, "w").write("precious\n")
        steer = os.path.join(tmp, "steer", "checkpoint", "checkpoint.h5")
        shutil.rmtree(os.path.join(tmp, "steer"), ignore_errors=True)
        if tag == "inside":  # the restart continues in the checkpoint's own directory
            shutil.copytree(good_dir, os.path.join(tmp, "steer"))
            victim = os.path.join(tmp, "steer", "VICTIM.txt")
            stored = os.path.join(good_dir, "VICTIM.txt")
        else:
            os.makedirs(os.path.dirname(steer))
            shutil.copy(good, steer)
            stored = victim
        with h5py.File(steer, "r+") as f:
            f.attrs["run.options"] = np.bytes_(f.attrs["run.options"] + f" -summary {stored}".encode())  # (modify keeps the old length)
        reseal(steer)
        rc, text, elapsed = run_timed(["-restart", steer, "-max_steps", 3, "-output_every", 0], 2, 60)
        intact = open(victim).read() == "precious\n" and open(stored).read() == "precious\n"
        check(intact and rc is not None and elapsed < 30, f"stored -summary naming a file {tag} the run's directory: untouched (exit {rc}; "
              f"{[l for l in text.splitlines() if l.startswith('lamina:')][:1]})")
        os.remove(stored)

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
