#!/usr/bin/python3
"""Stop signals against the scheduler's grace period (issue 25): on 2 ranks, a run is signalled
through mpiexec in the middle of a step (after step 2's line), as a batch system does before
the wall-time limit, and the time to exit, the checkpoint and the summary status are recorded.
SIGUSR1 (forwarded by Open MPI at once, no kill follows) and SIGTERM (Open MPI forwards it
about odls_base_sigkill_timeout = 1 s later and sends SIGKILL about as long after that). Also
one step and one checkpoint write. Medians of
--repeat runs. Usage: scripts/bench/stop_signal.py [--repeat 3] [--cases fold256,fold512,fig6b256]"""
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time

from common import ENV, LAMINA

args = sys.argv[1:]
repeat = int(args[args.index("--repeat") + 1]) if "--repeat" in args else 3
chosen = (args[args.index("--cases") + 1] if "--cases" in args else "fold256,fold512,fig6b256").split(",")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CASES = {
    "fold256": ["-scene", "fold", "-mx", "256", "-my", "128"],
    "fold512": ["-scene", "fold", "-mx", "512", "-my", "256"],
    "fig6b256": ["-options_file", os.path.join(SRC, "input/paper/uniform/fig6b.opts"), "-mx", "256", "-my", "128"],
}
MODES = {"SIGUSR1": (signal.SIGUSR1, []), "SIGTERM": (signal.SIGTERM, [])}


def one(case, sig, mpi):
    with tempfile.TemporaryDirectory() as tmp:
        out, summary = os.path.join(tmp, "out"), os.path.join(tmp, "s.json")
        cmd = ["mpiexec", "-n", "2"] + mpi + [LAMINA] + CASES[case] + ["-max_steps", "50", "-output_every", "0", "-checkpoint_every", "1000",
                                                                       "-output_dir", out, "-summary", summary]
        p = subprocess.Popen(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        walls, text = [], ""
        for line in p.stdout:
            text += line
            m = re.search(r"^step +(\d+) .* wall ([\d.]+) s", line)
            if m:
                walls.append(float(m.group(2)))
                if int(m.group(1)) == 2:
                    break
        time.sleep(0.3 * (walls[-1] - walls[-2]))  # inside step 3
        start = time.time()
        p.send_signal(sig)
        text += p.communicate()[0]
        elapsed = time.time() - start
        write = re.findall(r"checkpoint: step \d+ written to .* \(([\d.]+) s\)", text)
        status = json.load(open(summary)).get("status") if os.path.exists(summary) else "none"
        return elapsed, walls[-1] - walls[-2], float(write[0]) if write else None, status, os.path.exists(os.path.join(out, ".lamina.lock"))


for case in chosen:
    print(f"\n{case} (2 ranks), medians of {repeat}")
    print("| signal to mpiexec | exit after (s) | one step (s) | checkpoint write (s) | checkpoint | summary | lock left |")
    print("|---|---|---|---|---|---|---|")
    for mode, (sig, mpi) in MODES.items():
        runs = [one(case, sig, mpi) for _ in range(repeat)]
        exits, steps = [r[0] for r in runs], [r[1] for r in runs]
        writes = [r[2] for r in runs if r[2] is not None]
        print(f"| {mode} | {statistics.median(exits):.2f} | {statistics.median(steps):.2f} | "
              f"{statistics.median(writes) if writes else float('nan'):.2f} | {len(writes)}/{repeat} written | "
              f"{', '.join(sorted(set(r[3] for r in runs)))} | {sum(r[4] for r in runs)}/{repeat} |", flush=True)
