"""Signals from the scheduler (issue 25, item 5), on 2 ranks, sent to mpiexec as a batch
system does:
- SIGUSR1 (Open MPI forwards it at once and kills nothing): the run finishes its step, writes
  the checkpoint, the summary says "stopped", the lock is released, exit status 3; the
  checkpoint restarts;
- the batch-script pattern (Slurm --signal=B:USR1@T sends it to the script's shell, which
  forwards it to mpiexec with a trap): the same;
- (SIGTERM through mpiexec, even with odls_base_sigkill_timeout raised, is not tested: when
  Open MPI forwards it varies, and a clean-clone CI run was killed at 10.0 s with 5 s;
  scripts/bench/stop_signal.py measures it);
- a job killed outright (SIGKILL after the grace): the summary still says "running" and the
  lock names this host and a pid that no longer exists; the next run takes the lock over by
  itself and the restart from the last checkpoint completes."""
import json
import os
import re
import signal
import socket
import subprocess
import tempfile
import time

from lamina_test import ENV, LAMINA, check, command, finish

RUN = ["-scene", "fold", "-mx", 64, "-my", 32, "-max_steps", 100000, "-max_shortening", 0.6, "-output_every", 0, "-checkpoint_every", 5]


def started(p):
    """Reads the run's output until its third step, returns that text."""
    text = ""
    for line in p.stdout:
        text += line
        if re.match(r"^step +3 ", line):
            break
    return text


def summary(path):
    return json.load(open(path)) if os.path.exists(path) else {}


with tempfile.TemporaryDirectory() as tmp:
    cases = {
        "SIGUSR1 to mpiexec": (["mpiexec", "-n", "2", LAMINA], signal.SIGUSR1),
    }
    script = os.path.join(tmp, "job.sh")
    with open(script, "w") as f:  # what a batch script does with Slurm's --signal=B:USR1@300
        f.write("#!/bin/bash\ntrap 'kill -USR1 $pid' USR1\nmpiexec -n 2 \"$@\" &\npid=$!\nwait $pid\nwait $pid\n")
    cases["SIGUSR1 to a batch script that forwards it"] = (["bash", script, LAMINA], signal.SIGUSR1)
    for name, (launcher, sig) in cases.items():
        out, s = os.path.join(tmp, f"out{len(name)}"), os.path.join(tmp, f"s{len(name)}.json")
        p = subprocess.Popen(launcher + [str(a) for a in RUN + ["-output_dir", out, "-summary", s]], env=ENV, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
        started(p)
        t0 = time.time()
        p.send_signal(sig)
        text = p.communicate(timeout=120)[0]
        elapsed = time.time() - t0
        ck = os.path.join(out, "checkpoint", "checkpoint.h5")
        stopped = re.search(r"stopped by signal (\d+) before step (\d+)", text)
        status = summary(s).get("status")  # before the restart rewrites it
        again = subprocess.run(command(["-restart", ck, "-max_steps", int(stopped.group(2)) + 2 if stopped else 0,
                                        "-output_dir", out], 2), env=ENV, capture_output=True, text=True) if stopped else None
        rc_ok = p.returncode == 3 if sig == signal.SIGUSR1 else p.returncode != 0
        check(stopped and rc_ok and status == "stopped" and os.path.exists(ck) and not os.path.exists(os.path.join(out, ".lamina.lock"))
              and again.returncode == 0 and elapsed < 20,
              f"{name}: stopped in {elapsed:.1f} s (exit {p.returncode}), checkpoint, summary {status!r}, lock released, restart exit "
              f"{again.returncode if again else None}")

    # Killed outright: what is left, and the recovery.
    out, s = os.path.join(tmp, "killed"), os.path.join(tmp, "killed.json")
    p = subprocess.Popen(command(RUN + ["-output_dir", out, "-summary", s, "-checkpoint_every", 2], 2), env=ENV, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    started(p)
    ranks = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True).stdout.split()
    for pid in ranks:  # both ranks at once, as SIGKILL after the grace does
        os.kill(int(pid), signal.SIGKILL)
    p.communicate()
    deadline = time.time() + 10
    while time.time() < deadline and any(os.path.exists(f"/proc/{pid}") for pid in ranks):
        time.sleep(0.1)
    lock = os.path.join(out, ".lamina.lock")
    host, pid = (open(lock).read().split()[:2] + ["", ""])[:2] if os.path.exists(lock) else ("", "0")
    alive = True
    try:
        os.kill(int(pid), 0)
    except (ProcessLookupError, ValueError):
        alive = False
    check(summary(s).get("status") == "running" and host == socket.gethostname() and not alive,
          f"killed: summary {summary(s).get('status')!r}, lock names host {host!r} and pid {pid} (alive: {alive})")
    again = subprocess.run(command(["-restart", os.path.join(out, "checkpoint"), "-max_steps", 6, "-output_dir", out, "-summary", s], 2),
                           env=ENV, capture_output=True, text=True)
    check(again.returncode == 0 and summary(s).get("status") == "complete" and not os.path.exists(lock),
          f"the restart takes the dead run's lock over and completes (exit {again.returncode}, {summary(s).get('status')!r})")
finish()
