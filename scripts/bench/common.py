"""Shared helpers of the benchmark scripts: build paths, running with -log_view, medians."""
import os
import re
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.path.join(ROOT, "build")
LAMINA = os.path.join(BUILD, "lamina")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")


def run_logged(cmd, ranks=1):
    """Runs cmd (list) under mpiexec with -log_view as a flame graph; returns (stdout, wall
    seconds, exclusive seconds per event, top-level inclusive seconds per event)."""
    with tempfile.TemporaryDirectory() as tmp:
        flame = os.path.join(tmp, "flame.txt")
        full = ["mpiexec", "-n", str(ranks)] + cmd + ["-log_view", f":{flame}:ascii_flamegraph"]
        t0 = time.perf_counter()
        proc = subprocess.run(full, env=ENV, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(" ".join(full) + "\n" + proc.stdout[-3000:] + proc.stderr[-3000:])
        with open(flame) as f:
            text = f.read()
    return proc.stdout, wall, exclusive_times(text), top_level_times(text)


def exclusive_times(flame):
    """Self seconds of each event (time not spent in events nested inside it)."""
    times = {}
    for line in flame.splitlines():
        stack, _, us = line.rpartition(" ")
        if stack:
            ev = stack.split(";")[-1]
            times[ev] = times.get(ev, 0.0) + float(us) * 1e-6
    return times


def top_level_times(flame):
    """Inclusive seconds of each event called at top level (not nested in another event), from
    PETSc's ascii_flamegraph output (lines 'ev;sub;subsub self_microseconds'). Nested calls of
    the same event (a sub-KSP's KSPSetUp inside KSPSolve) are not counted twice."""
    times = {}
    for line in flame.splitlines():
        stack, _, us = line.rpartition(" ")
        if not stack:
            continue
        top = stack.split(";")[0]
        times[top] = times.get(top, 0.0) + float(us) * 1e-6
    return times


def log_events(text):
    """Max time per event over all stages of a -log_view (sums an event over stages)."""
    events = {}
    for line in text.splitlines():
        m = re.match(r"^(\w+)\s+(\d+)\s+\S+\s+([0-9.eE+-]+)\s", line)
        if m:
            events[m.group(1)] = events.get(m.group(1), 0.0) + float(m.group(3))
    return events


def median(values):
    return statistics.median(values)
