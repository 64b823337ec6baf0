"""Helpers for Lamina's MPI verification tests: run the binary, read its JSON summary."""
import hashlib
import json
import math
import os
import stat
import subprocess
import sys
import tempfile
import time

LAMINA = os.environ.get("LAMINA", "build/lamina")
SOURCE = os.environ.get("LAMINA_SOURCE", ".")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")


def command(args, ranks=1):
    return ["mpiexec", "-n", str(ranks), LAMINA] + [str(a) for a in args]


def run(args, ranks=1, check=True):
    """Runs lamina with a fresh summary file and returns the parsed summary."""
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "summary.json")
        full = list(args) + ["-summary", summary]
        if "-output_dir" not in full:
            full += ["-output_every", "0"]
        proc = subprocess.run(command(full, ranks), env=ENV, capture_output=True, text=True)
        if check and proc.returncode != 0:
            sys.stderr.write(proc.stdout + proc.stderr)
            raise RuntimeError("lamina failed: " + " ".join(command(full, ranks)))
        with open(summary) as f:
            return json.load(f)


def run_timed(args, ranks=2, timeout=90):
    """Runs lamina; returns (exit status or None if it hung, stdout + stderr, seconds)."""
    start = time.time()
    try:
        p = subprocess.run(command(args, ranks), env=ENV, capture_output=True, text=True, timeout=timeout)
        rc, text = p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired:
        rc, text = None, "hung"
    return rc, text, time.time() - start


def lamina_lines(stderr):
    """stderr without Open MPI's own banner (a block between dashed lines on a non-zero exit)."""
    kept, in_banner = [], False
    for line in stderr.splitlines():
        if line.startswith("-----"):
            in_banner = not in_banner
            continue
        if not in_banner and line.strip():
            kept.append(line)
    return kept


def tree(directory):
    """Every file under directory with its hash (what a refused run must leave alone)."""
    files = {}
    for root, dirs, names in os.walk(directory):
        for n in names + [d for d in dirs if os.path.islink(os.path.join(root, d))]:
            path = os.path.join(root, n)
            st = os.lstat(path)
            if stat.S_ISREG(st.st_mode):
                files[os.path.relpath(path, directory)] = hashlib.sha1(open(path, "rb").read()).hexdigest()
            else:  # a FIFO, device or link: its kind and what it names (opening it could block)
                files[os.path.relpath(path, directory)] = (stat.S_IFMT(st.st_mode), st.st_rdev, os.readlink(path) if os.path.islink(path) else "")
    return files


def slope(hs, errors):
    """Least-squares slope of log(error) against log(h) over all points."""
    xs = [math.log(h) for h in hs]
    ys = [math.log(e) for e in errors]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


# Lamina's checkpoint digest, recomputed as it computes it (for tests that edit a checkpoint
# consistently, as a careless script might).
M = (1 << 64) - 1


def mix(x):
    x = (x + 0x9e3779b97f4a7c15) & M
    x = ((x ^ (x >> 30)) * 0xbf58476d1ce4e5b9) & M
    x = ((x ^ (x >> 27)) * 0x94d049bb133111eb) & M
    return x ^ (x >> 31)


def fnv1a(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & M
    return h


def reseal(path):
    """Recomputes the digest of the root attributes as Lamina does (name and stored bytes)."""
    import h5py
    import numpy as np
    with h5py.File(path, "r+") as f:
        total = 0
        for name in list(f.attrs):
            if name == "archive.digest":
                continue
            aid = h5py.h5a.open(f.id, name.encode())
            t = aid.get_type()
            buf = np.empty(aid.shape, dtype=f"V{t.get_size()}")
            aid.read(buf, mtype=t)
            total = (total + mix(fnv1a(name.encode()) ^ mix(fnv1a(buf.tobytes())))) & M
        f.attrs.modify("archive.digest", np.bytes_(f"{total:016x}".encode()))


failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message)
    if not condition:
        failures.append(message)


def finish():
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")
