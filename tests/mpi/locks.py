"""Locks on clusters (issue 25, item 13), on 2 ranks. A directory's lock names host and pid:
- a lock of another host (a job this host cannot see) that is recent is refused with one line
  naming -output_lock_takeover; with that option it is taken over (said in a note);
- a lock of another host idle for longer than -output_lock_stale hours (default 6) is taken
  over by itself; the idle time is the lock's modification time, which a running job renews
  every step (its heartbeat is checked here);
- a lock of a live process on this host is never taken, even with -output_lock_takeover; one
  of a dead process on this host is taken over;
- -output_lock_takeover is not inherited by a restart."""
import os
import socket
import subprocess
import tempfile
import time

from lamina_test import ENV, check, command, finish

BASE = ["-scene", "fold", "-mx", 16, "-my", 8, "-max_steps", 2, "-particles_per_cell_dim", 2]


def lamina(args):
    p = subprocess.run(command(BASE + args, 2), env=ENV, capture_output=True, text=True, timeout=120)
    text = p.stdout + p.stderr
    return p.returncode, [l for l in text.splitlines() if l.startswith("lamina: error:")], text


def locked(d, host, pid, age_hours):
    os.makedirs(d, exist_ok=True)
    lock = os.path.join(d, ".lamina.lock")
    with open(lock, "w") as f:
        f.write(f"{host} {pid} {int(time.time() - 3600 * age_hours)}\n")
    then = time.time() - 3600 * age_hours
    os.utime(lock, (then, then))
    return lock


with tempfile.TemporaryDirectory() as tmp:
    d = os.path.join(tmp, "a")
    lock = locked(d, "node-17.cluster", 4242, 0.5)
    rc, errors, _ = lamina(["-output_dir", d])
    check(rc != 0 and len(errors) == 1 and "node-17.cluster" in errors[0] and "-output_lock_takeover" in errors[0] and os.path.exists(lock),
          f"a recent lock of another host: refused, lock kept ({errors})")
    rc, errors, text = lamina(["-output_dir", d, "-output_lock_takeover"])
    check(rc == 0 and "took over the lock" in text and not os.path.exists(lock), "with -output_lock_takeover: taken over, said, released at the end")

    d = os.path.join(tmp, "b")
    lock = locked(d, "node-17.cluster", 4242, 7)
    rc, errors, text = lamina(["-output_dir", d])
    check(rc == 0 and "took over the lock" in text, f"a lock of another host idle 7 h (> 6): taken over ({errors})")
    lock = locked(d, "node-17.cluster", 4242, 2)
    rc, errors, _ = lamina(["-output_dir", d, "-output_lock_stale", 1.5, "-overwrite"])
    check(rc == 0, "-output_lock_stale 1.5: a lock idle 2 h is taken over")
    rc, errors, _ = lamina(["-output_dir", d, "-output_lock_stale", 0])
    check(rc != 0 and len(errors) == 1 and "-output_lock_stale" in errors[0], f"-output_lock_stale 0: refused ({errors})")

    d = os.path.join(tmp, "c")
    sleeper = subprocess.Popen(["sleep", "60"])
    lock = locked(d, socket.gethostname(), sleeper.pid, 10)
    rc, errors, _ = lamina(["-output_dir", d, "-output_lock_takeover"])
    check(rc != 0 and len(errors) == 1 and "running process on this host" in errors[0] and os.path.exists(lock),
          f"a live process on this host: never taken, even with -output_lock_takeover ({errors})")
    sleeper.kill()
    sleeper.wait()
    rc, errors, _ = lamina(["-output_dir", d])
    check(rc == 0, f"the same lock once that process is dead: taken over ({errors})")

    # Heartbeat: a running job renews its lock's time. The job must outlive the 3-s wait: a fixed
    # step of 1e-5 makes its 60% about 30 times longer than the default step's (which a quiet
    # machine ran in about 3 s, so the lock was sometimes gone before it was read).
    d = os.path.join(tmp, "d")
    job = subprocess.Popen(command(["-scene", "fold", "-mx", 32, "-my", 16, "-max_steps", 100000, "-max_shortening", 0.6, "-dt", 1e-5, "-output_every", 0,
                                    "-checkpoint_every", 100000, "-output_dir", d], 1), env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    lock = os.path.join(d, ".lamina.lock")
    while job.poll() is None and not os.path.exists(lock):
        time.sleep(0.05)
    written = int(open(lock).read().split()[2])
    time.sleep(3)
    renewed = os.stat(lock).st_mtime
    job.terminate()
    job.wait()
    check(renewed - written >= 2, f"a running job's lock is renewed ({renewed - written:.1f} s after it was written)")

    # -output_lock_takeover is not inherited: a restart of a run that used it is refused again.
    d = os.path.join(tmp, "e")
    locked(d, "node-17.cluster", 4242, 0.1)
    rc, _, _ = lamina(["-output_dir", d, "-output_lock_takeover", "-checkpoint_every", 2])
    locked(d, "node-17.cluster", 4243, 0.1)
    rc, errors, _ = lamina(["-restart", os.path.join(d, "checkpoint"), "-max_steps", 4])
    check(rc != 0 and len(errors) == 1 and "-output_lock_takeover" in errors[0], f"not inherited by a restart ({errors})")
finish()
