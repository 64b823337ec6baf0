"""Long output paths (issue 25, item 3): Open MPI 4.1's lockedfile shared-file-pointer component
aborts every collective HDF5 open below a path of more than about 216 characters ("buffer
overflow detected"); Lamina excludes that component itself. On 2 ranks, output, checkpoint and
restart under paths of 300 and 1000 characters (components under 255) complete, and the step
files and the checkpoint read back."""
import json
import os
import subprocess
import tempfile

import h5py

from lamina_test import ENV, check, command, finish

env = {k: v for k, v in ENV.items() if k != "OMPI_MCA_sharedfp"}  # what a user has: nothing set
with tempfile.TemporaryDirectory() as tmp:
    for length in (300, 1000):
        out = tmp
        while len(out) < length - 10:
            out = os.path.join(out, "d" * min(200, length - 10 - len(out) - 1))
        out = os.path.join(out, "run")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        summary = os.path.join(out + "_s.json")
        base = ["-scene", "fold", "-mx", 16, "-my", 8, "-output_dir", out, "-summary", summary]
        p = subprocess.run(command(base + ["-max_steps", 2, "-checkpoint_every", 2], 2), env=env, capture_output=True, text=True, timeout=120)
        q = subprocess.run(command(["-restart", os.path.join(out, "checkpoint"), "-max_steps", 4, "-output_dir", out, "-summary", summary], 2), env=env,
                           capture_output=True, text=True, timeout=120)
        s = json.load(open(summary)) if os.path.exists(summary) else {}
        readable = True
        try:
            for f in ("fold_00004.h5", os.path.join("checkpoint", "checkpoint.h5")):
                with h5py.File(os.path.join(out, f), "r") as h:
                    readable = readable and len(h.keys()) > 0
        except OSError:
            readable = False
        check(p.returncode == 0 and q.returncode == 0 and s.get("status") == "complete" and s.get("steps") == 4 and readable,
              f"path of {len(out)} characters: run {p.returncode}, restart {q.returncode}, status {s.get('status')!r}, files read back {readable}")
finish()
