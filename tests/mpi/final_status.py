"""Every failure ends with a final summary status: a run that fails (a Courant stop, an element
that empties, a Stokes solve that does not converge), on 1 and 2 ranks, exits non-zero with one
error line and leaves "failed" with that line as its "reason" - never "running", which means
only that the process died (the lock names its host and pid). A refusal (options no module used,
found after the first solve) exits the same way but writes nothing: no summary, no directory."""
import json
import os
import subprocess
import tempfile

from lamina_test import ENV, check, command, finish

CASES = {
    "Courant stop": (["-scene", "fold", "-mx", 16, "-my", 8, "-dt", 0.05, "-dt_max", 1, "-max_steps", 5], "Courant"),
    "empty element": (["-scene", "rayleigh_taylor", "-mx", 16, "-my", 16, "-particles_per_cell_dim", 1, "-particles_min", 0, "-max_steps", 400,
                       "-output_every", 50], "holds no particle"),
    "unused option": (["-scene", "sinker", "-mx", 8, "-my", 8, "-max_steps", 2, "-drho_typo", 1], "not used"),
    "Stokes not converged": (["-scene", "fold", "-mx", 16, "-my", 8, "-max_steps", 3, "-stokes_ksp_max_it", 2], "did not converge"),
}

for ranks in (1, 2):
    for name, (args, phrase) in CASES.items():
        with tempfile.TemporaryDirectory() as tmp:
            summary = os.path.join(tmp, "s.json")
            full = args + ["-output_dir", os.path.join(tmp, "out"), "-summary", summary]
            if "-output_every" not in full:
                full += ["-output_every", 1]
            p = subprocess.run(command(full, ranks), env=ENV, capture_output=True, text=True, timeout=300)
            errors = [l for l in (p.stdout + p.stderr).splitlines() if "lamina: error:" in l]
            s = json.load(open(summary)) if os.path.exists(summary) else {}
            refused = name == "unused option"
            written = (not os.path.exists(summary) and not os.path.exists(os.path.join(tmp, "out"))) if refused else \
                (s.get("status") == "failed" and phrase in s.get("reason", ""))
            check(p.returncode != 0 and len(errors) == 1 and phrase in errors[0] and written,
                  f"{ranks} rank(s), {name}: exit {p.returncode}, status {s.get('status')!r}, reason {s.get('reason', '')[:70]!r}")
finish()
