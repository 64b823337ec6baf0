"""Checkpoint and restart (issue 12): a restarted run continues bit for bit on the same rank
count (fold case 1, case 3 with both stress rates and monolithic corotation, Fig. 6b, and
Rayleigh-Taylor with population control active after the restart) and to solver tolerance on another; SIGTERM checkpoints and stops; a checkpoint killed
while being written leaves the previous one usable; physics changes are refused."""
import os
import signal
import subprocess
import tempfile
import time

from continuation import continuation, identical, lamina, launch, other_rank_counts, summary
from lamina_test import SOURCE, check, finish

FOLD = ["-scene", "fold", "-mx", 64, "-my", 32, "-output_every", 10]
PAPER = os.path.join(SOURCE, "input", "paper")

with tempfile.TemporaryDirectory() as tmp:
    # Bit-identical continuation on the same rank count.
    for ranks in (1, 2):
        continuation(f"fold case 1 64 x 32 on {ranks}", FOLD, 20, ranks, tmp)
    continuation("case 3 (visco-elastic) 64 x 32", ["-options_file", os.path.join(PAPER, "case3_q2.opts"), "-mx", 64, "-my", 32,
                                                    "-output_every", 3], 6, 1, tmp)
    # The paper's set-up with the iterative solver (MUMPS on 2 ranks differs by 1e-15 from run to
    # run) on the layer-following mesh: couple stresses and the moving mesh across a restart.
    continuation("fig6b (couple stresses, layer-following mesh) 64 x 32", ["-options_file", os.path.join(PAPER, "uniform", "fig6b.opts"),
                                                     "-fold_layer_share", 0.5, "-mx", 64, "-my", 32,
                                                     "-output_every", 3], 6, 2, tmp)

    continuation("case 3, Jaumann, monolithic corotation 64 x 32", ["-options_file", os.path.join(PAPER, "case3_q2.opts"), "-mx", 64,
                 "-my", 32, "-stress_rate", "jaumann", "-corotation_coupling", "monolithic", "-output_every", 3], 6, 1, tmp)
    # Population control across the restart: thinning to 12 and refilling to 10 per element keep
    # adding and removing particles after step 60 (the straight run's totals minus the first half's).
    rt = ["-scene", "rayleigh_taylor", "-mx", 16, "-my", 16, "-particles_max", 12, "-particles_min", 10, "-output_every", 60]
    straight, _ = continuation("Rayleigh-Taylor 16 x 16, population control", rt, 120, 2, tmp)
    half = os.path.join(tmp, "rt_half")
    lamina(rt + ["-max_steps", 60], 2, half)
    s0, s1 = summary(straight), summary(half)
    added, removed = s0["particles_added"] - s1["particles_added"], s0["particles_removed"] - s1["particles_removed"]
    check(added > 0 and removed > 0, f"Rayleigh-Taylor: after the restart step population control added {added} and removed {removed} particles")

    # Another rank count: a 2-rank checkpoint continued on 1 and 3 ranks, to solver tolerance. At
    # rtol 1e-12 the pressure of straight runs on 2 and 3 ranks already differs by 1e-8
    # (doc/verification.md); 1e-13 leaves room to see an error of the restart itself.
    other_rank_counts("fold case 1 64 x 32 at rtol 1e-13", FOLD + ["-stokes_ksp_rtol", "1e-13"], 20, (1, 3), tmp, "fold_00020.h5")

    # SIGTERM mid-run: finish the step, checkpoint, keep series and summary, exit 3; the restart
    # reaches the straight run's end state.
    out = os.path.join(tmp, "sigterm")
    p = launch(FOLD + ["-max_steps", 20, "-output_every", 2], 1, out)
    csv = os.path.join(out, "fold_series.csv")
    while p.poll() is None and not os.path.exists(os.path.join(out, "fold_00004.h5")):
        time.sleep(0.01)
    # As a batch system does: the signal goes to the ranks (the processes mpiexec started).
    ranks = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True).stdout.split()
    for pid in ranks:
        os.kill(int(pid), signal.SIGTERM)
    text, _ = p.communicate()
    s = summary(out) if os.path.exists(os.path.join(out, "s.json")) else {}
    rows = len(open(csv).read().splitlines()) - 1 if os.path.exists(csv) else 0
    check(p.returncode == 3 and "-restart" in text and s.get("status") == "stopped" and rows == s["steps"] and
          os.path.exists(os.path.join(out, "checkpoint", "checkpoint.h5")),
          f"SIGTERM at step {s.get('steps')}: exit {p.returncode}, checkpoint written, summary '{s.get('status')}', "
          f"series {rows} rows, one line saying how to restart")
    rc, _ = lamina(["-restart", os.path.join(out, "checkpoint"), "-max_steps", 20, "-output_every", 10], 1, out)
    fold_straight = os.path.join(tmp, "fold case 1 64 x 32 on 1_straight")
    diff = identical(os.path.join(fold_straight, "fold_00020.h5"), os.path.join(out, "fold_00020.h5")) if rc == 0 else ["(failed)"]
    check(rc == 0 and not diff and summary(out)["status"] == "complete",
          f"restart after SIGTERM reaches the straight run's step 20 bit for bit (differing: {diff or 'none'})")

    # SIGKILL while a checkpoint is being written: the previous one restarts cleanly.
    out = os.path.join(tmp, "sigkill")
    ckpt = os.path.join(out, "checkpoint", "checkpoint.h5")
    p = launch(FOLD + ["-max_steps", 200, "-checkpoint_every", 1, "-output_every", 0], 1, out)
    while p.poll() is None and not os.path.exists(ckpt):
        time.sleep(0.001)
    while p.poll() is None and not os.path.exists(ckpt + ".tmp"):
        time.sleep(0.0005)
    os.killpg(p.pid, signal.SIGKILL)
    p.communicate()
    killed_mid_write = os.path.exists(ckpt + ".tmp")
    rc, text = lamina(["-restart", os.path.join(out, "checkpoint"), "-max_steps", 24, "-checkpoint_every", 0], 1, out)
    s = summary(out) if rc == 0 else {}
    check(killed_mid_write and rc == 0 and s.get("status") == "complete" and s.get("particles_lost") == 0,
          f"SIGKILL during a checkpoint write (partial file left: {killed_mid_write}): the previous checkpoint restarts and "
          f"the run completes (rc {rc}, particles lost {s.get('particles_lost')})")

    # A solver failure mid-run names the step; the summary says failed and the series keeps every
    # good step (at most 27 iterations: fold 64 x 32 needs 27 at first, 28 from step 9).
    out = os.path.join(tmp, "failure")
    rc, text = lamina(FOLD + ["-max_steps", 40, "-output_every", 5, "-stokes_ksp_max_it", 27], 1, out)
    lines = [l for l in text.splitlines() if "error" in l]
    s = summary(out) if os.path.exists(os.path.join(out, "s.json")) else {}
    rows = len(open(os.path.join(out, "fold_series.csv")).read().splitlines()) - 1 if s else 0
    check(rc != 0 and len(lines) == 1 and f"step {s.get('steps')}: Stokes solve did not converge: DIVERGED_ITS" in lines[0] and
          s.get("status") == "failed" and rows == s.get("steps"),
          f"solver failure at step {s.get('steps')}: {lines}, summary '{s.get('status')}', series {rows} rows (every good step)")

    # The same at the very first solve (no step observed yet): the summary is still written
    # ("failed", 0 steps) instead of the fold diagnostics reading an empty series (a crash before).
    out = os.path.join(tmp, "first_failure")
    rc, text = lamina(FOLD + ["-max_steps", 3, "-stokes_ksp_max_it", 3], 1, out)
    lines = [l for l in text.splitlines() if "error" in l]
    s = summary(out) if os.path.exists(os.path.join(out, "s.json")) else {}
    check(rc == 1 and len(lines) == 1 and "step 0: Stokes solve did not converge" in lines[0] and s.get("status") == "failed",
          f"solver failure at the first solve: rc {rc}, {lines}, summary '{s.get('status')}'")

    # A restart that changes the physics is refused with one line naming the option; a file that
    # is not a checkpoint too.
    out = os.path.join(tmp, "physics")
    lamina(FOLD + ["-max_steps", 2, "-checkpoint_every", 2], 1, out)
    rc, text = lamina(["-restart", os.path.join(out, "checkpoint"), "-fold_q", 4, "-max_steps", 4], 1, out)
    lines = [l for l in text.splitlines() if "error" in l]
    check(rc != 0 and len(lines) == 1 and "-fold_q" in lines[0], f"changed physics option refused: {lines}")
    rc, text = lamina(["-restart", os.path.join(out, "checkpoint"), "-stokes_ksp_rtol", "1e-10", "-max_steps", 4], 1, out)
    check(rc == 0, "solver and end options may change on restart")
    # Another solver on restart: the first run's split defaults (entered by Lamina, not given) are
    # not inherited, so the direct solver does not trip the unused-options check.
    rc, text = lamina(["-restart", os.path.join(out, "checkpoint"), "-options_file", os.path.join(SOURCE, "input", "solvers", "mumps.opts"), "-max_steps", 6], 1, out)
    lines = [l for l in text.splitlines() if "error" in l]
    check(rc == 0 and not lines, f"a restart may change the solver to MUMPS: rc {rc}, {lines}")
    # The run's output directory names its checkpoint too.
    rc, text = lamina(["-restart", out, "-max_steps", 8], 1, out)
    check(rc == 0 and "restart: step 6" in text, f"restart from the run's output directory: rc {rc}, {text.splitlines()[:1]}")
    rc, text = lamina(["-restart", os.path.join(out, "fold_00000.h5")], 1, out)
    lines = [l for l in text.splitlines() if "error" in l]
    check(rc != 0 and len(lines) == 1 and "-restart" in lines[0], f"an output file is not a checkpoint: {lines}")
    rc, text = lamina(["-restart", "/nonexistent/checkpoint.h5"], 1, out)
    lines = [l for l in text.splitlines() if "error" in l]
    check(rc != 0 and len(lines) == 1 and "-restart" in lines[0], f"missing checkpoint: {lines}")
finish()
