"""The option layer's accepting path (tests/mpi/input_handling.py has the refusing one): a valid
value of each kind takes effect, and the order of sources is PETSc's (the later wins: an
-options_file is read where it stands on the command line; PETSC_OPTIONS comes before the
command line). Each value is read back from what the run did, not from an echo of the option:
- real: -fold_q 4 seeds mode 8 (q L / pi), -fold_amplitude 0.1 a seed of 0.1 h;
- int: -mx 24 -my 20 give that mesh;
- enum: -fold_perturb director starts the tracer lines flat (amplitude 0) with a non-zero
  response, interfaces starts them at A;
- bool: -director_fixed (and "-director_fixed true") changes the fold after 10 steps,
  "-director_fixed false" gives the default run to the bit;
- string: -fold_csv writes the series there with output off;
- material options (-mat_2_eta) reach the layer: a stiffer layer responds faster."""
import os
import tempfile

from lamina_test import ENV, run, check, finish

BASE = ["-scene", "fold", "-mx", 32, "-my", 20, "-max_steps", 0]


def diag(args, env=None):
    if env:
        ENV.update(env)
    try:
        return run(BASE + args)
    finally:
        for k in env or {}:
            ENV.pop(k)


s = diag(["-fold_q", 4])
check(s["diagnostics"]["seeded_mode"] == 8, f"real: -fold_q 4 seeds mode 8 (got {s['diagnostics']['seeded_mode']})")
s = diag(["-fold_amplitude", 0.1])
check(abs(s["diagnostics"]["seed_amplitude"] - 0.012) < 1e-15, f"real: -fold_amplitude 0.1 gives a seed 0.1 h = 0.012 ({s['diagnostics']['seed_amplitude']})")
s = diag(["-mx", 24, "-my", 20])
check(s["mx"] == 24 and s["my"] == 20, f"int: -mx 24 -my 20 give a {s['mx']} x {s['my']} mesh")
d = diag(["-fold_perturb", "director"])["diagnostics"]
i = diag(["-fold_perturb", "interfaces"])["diagnostics"]
check(d["amplitude"]["mid"][0] == 0 and abs(d["seed_response"][0]) > 1, f"enum: director seed: flat lines, response {d['seed_response'][0]:.3f}")
check(abs(i["amplitude"]["mid"][0] - 0.006) < 1e-4, f"enum: interface seed: lines start at A = 0.006 ({i['amplitude']['mid'][0]:.6f})")

steps = ["-max_steps", 10]
default = diag(steps)["diagnostics"]["amplitude"]["mid"]
fixed = diag(steps + ["-director_fixed"])["diagnostics"]["amplitude"]["mid"]
fixed_true = diag(steps + ["-director_fixed", "true"])["diagnostics"]["amplitude"]["mid"]
fixed_false = diag(steps + ["-director_fixed", "false"])["diagnostics"]["amplitude"]["mid"]
check(fixed == fixed_true and fixed[-1] != default[-1], f"bool: -director_fixed changes the run ({fixed[-1]:.6f} against {default[-1]:.6f})")
check(fixed_false == default, "bool: -director_fixed false is the default run")

with tempfile.TemporaryDirectory() as tmp:
    csv = os.path.join(tmp, "series.csv")
    diag(["-fold_csv", csv])
    rows = open(csv).read().splitlines() if os.path.exists(csv) else []
    check(len(rows) == 2 and rows[0].startswith("step,time"), f"string: -fold_csv writes the series ({len(rows)} lines)")

    opts = os.path.join(tmp, "q4.opts")
    with open(opts, "w") as f:
        f.write("# a comment\n-fold_q 4\n")
    after = diag(["-options_file", opts, "-fold_q", 6])["diagnostics"]["seeded_mode"]
    before = diag(["-fold_q", 6, "-options_file", opts])["diagnostics"]["seeded_mode"]
    check(after == 12 and before == 8, f"order: the later source wins (file then -fold_q 6: mode {after}; -fold_q 6 then file: mode {before})")
    env = diag([], {"PETSC_OPTIONS": "-fold_q 4"})["diagnostics"]["seeded_mode"]
    both = diag(["-fold_q", 6], {"PETSC_OPTIONS": "-fold_q 4"})["diagnostics"]["seeded_mode"]
    check(env == 8 and both == 12, f"order: PETSC_OPTIONS is read (mode {env}) and the command line overrides it (mode {both})")

soft = diag(["-fold_perturb", "director", "-fold_amplitude", 1e-3])["diagnostics"]["seed_response"][0]
stiff = diag(["-fold_perturb", "director", "-fold_amplitude", 1e-3, "-mat_2_eta", 100])["diagnostics"]["seed_response"][0]
check(stiff > 1.5 * soft, f"material: -mat_2_eta 100 reaches the layer (response {soft:.3f} -> {stiff:.3f})")
finish()
