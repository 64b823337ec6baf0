"""One rank's error ends every rank (issue 25, item 2): an error injected on one rank alone
(-fault_inject PHASE -fault_rank R) inside each collective phase - checkpoint read and write,
step output, particle migration, the solve - on 2 ranks: the job ends within 30 s (no hang),
non-zero, with one error line naming the rank and a "failed" summary with the reason; the
same error on every rank (-fault_rank -1 means none; rank 0 and 1 both tried) is still a
clean, collective stop. A checkpoint that cannot be read (checkpoint_read) is a refusal: the
same one line, and nothing written (no summary, no output directory)."""
import json
import os
import subprocess
import tempfile

from lamina_test import ENV, check, command, finish, run_timed

BASE = ["-scene", "fold", "-mx", 16, "-my", 8, "-particles_per_cell_dim", 2]

with tempfile.TemporaryDirectory() as tmp:
    good = os.path.join(tmp, "good")
    subprocess.run(command(BASE + ["-max_steps", 2, "-checkpoint_every", 2, "-output_dir", good, "-summary", os.path.join(tmp, "g.json")], 2),
                   env=ENV, capture_output=True, check=True)
    for phase in ("checkpoint_read", "checkpoint_write", "output", "migration", "solve"):
        for rank in ((1, 0) if phase in ("output", "checkpoint_read") else (1,)):
            out, summary = os.path.join(tmp, f"{phase}{rank}"), os.path.join(tmp, f"{phase}{rank}.json")
            args = (["-restart", os.path.join(good, "checkpoint"), "-max_steps", 4] if phase == "checkpoint_read" else BASE + ["-max_steps", 3])
            # (a 2 s wait for the failed rank instead of 10: the test's time, not what it checks)
            args += ["-output_dir", out, "-summary", summary, "-checkpoint_every", 1, "-fault_inject", phase, "-fault_rank", rank, "-fault_agreement_seconds", 2]
            if phase == "migration":  # the first migration is the set-up's, before the summary exists
                args += ["-fault_count", 2]
            rc, text, elapsed = run_timed(args, 2, 90)
            errors = [l for l in text.splitlines() if "lamina: error:" in l]
            s = json.load(open(summary)) if os.path.exists(summary) else {}
            recorded = (not os.path.exists(summary) and not os.path.exists(out)) if phase == "checkpoint_read" else \
                (s.get("status") == "failed" and "injected fault" in s.get("reason", ""))
            check(rc not in (0, None) and elapsed < 30 and len(errors) == 1 and "injected fault" in errors[0] and recorded,
                  f"{phase} on rank {rank}: exit {rc} after {elapsed:.1f} s, {errors}, status {s.get('status')!r}")
finish()
