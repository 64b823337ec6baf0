"""Bad input gives one clear error line naming the problem, a non-zero exit and no output."""
import os
import shutil
import subprocess

from lamina_test import command, ENV, check, finish, lamina_lines

cases = [
    (["-scene", "solcx", "-mx", "0"], "-mx"),
    (["-scene", "nope"], "-scene"),
    (["-scene", "solcx", "-solcx_eta0", "-1"], "-solcx_eta0"),
    (["-scene", "sinker", "-sinker_eta1", "nan"], "-sinker_eta1"),
    (["-scene", "mms", "-my", "-3"], "-my"),
    (["-scene", "solcx", "-options_file", "does/not/exist.opts"], "-options_file"),
    (["-scene", "solcx", "-x1", "-1"], "-x1"),
    (["-scene", "rotation", "-particles_per_cell_dim", "0"], "-particles_per_cell_dim"),
    (["-scene", "rotation", "-courant", "2"], "-courant"),
    (["-scene", "fold", "-fold_De", "5", "-mat_2_mu_s", "2000"], "-mat_2_mu_s"),  # above the mu -fold_De gives (10 for the default layer)
    (["-scene", "rayleigh_taylor", "-rayleigh_taylor_end_time", "-5"], "-rayleigh_taylor_end_time"),
    (["-scene", "compressible_layer", "-mat_1_eta_s", "5"], "-mat_1_eta_s"),
    (["-scene", "compressible_layer", "-mat_0_eta", "-1"], "-mat_0_eta"),
    (["-scene", "compressible_layer", "-mat_0_bulk_viscosity", "nan"], "-mat_0_bulk_viscosity"),
    (["-scene", "aniso_shear", "-aniso_shear_eta_s", "20"], "-aniso_shear_eta_s"),
    (["-scene", "fold", "-fold_q", "-1"], "-fold_q"),
    (["-scene", "fold", "-fold_height", "0.3"], "-fold_height"),
    (["-scene", "fold", "-max_shortening", "1.5"], "-max_shortening"),
    (["-scene", "fold", "-fold_De", "nan"], "-fold_De"),
    (["-scene", "fletcher", "-my", "33", "-fletcher_layer_elements", "8"], "-fletcher_layer_elements"),  # 33 - 8 is odd (the default, -my/8, fits the parity)
    (["-scene", "fletcher", "-quadrature", "particles"], "-quadrature"),
    # Solver presets naming a split the system does not have (issue 11).
    (["-scene", "fold", "-mx", "16", "-my", "8", "-mat_2_thickness", "0.024", "-stokes_fieldsplit_p_pc_type", "jacobi"],
     "-stokes_fieldsplit_p_pc_type"),
    (["-scene", "solcx", "-mx", "8", "-my", "8", "-stokes_fieldsplit_phi_p_pc_type", "shell"], "-stokes_fieldsplit_phi_p_pc_type"),
]
for ranks in (1, 2):
    for args, option in cases:
        out = "bad_out"
        shutil.rmtree(out, ignore_errors=True)
        full = args + ["-output_dir", out, "-summary", "bad_summary.json"]
        if os.path.exists("bad_summary.json"):
            os.remove("bad_summary.json")
        proc = subprocess.run(command(full, ranks), env=ENV, capture_output=True, text=True)
        lines = lamina_lines(proc.stderr)
        name = " ".join(args)
        check(proc.returncode != 0, f"[{ranks}] {name}: non-zero exit ({proc.returncode})")
        check(len(lines) == 1 and option in lines[0] and lines[0].startswith("lamina: error:"),
              f"[{ranks}] {name}: one error line naming {option}: {lines}")
        check(not os.path.exists(out) and not os.path.exists("bad_summary.json"), f"[{ranks}] {name}: no output left")
# -help lists the options of every scene, the mesh and the solver, with defaults.
proc = subprocess.run(command(["-help", "-output_every", "0", "-mx", "4", "-my", "4"], 1), env=ENV, capture_output=True, text=True)
for opt in ("-scene", "-mx <now 4", "-output_dir", "-summary", "-mms_eta_ratio", "-solcx_eta1 <1e+06", "-sinker_eta1",
            "-stokes_ksp_type", "-stokes_fieldsplit_u_pc_hypre_boomeramg", "-fold_V <10.", "-max_shortening",
            "-fletcher_lambda <20."):
    check(opt in proc.stdout, f"-help lists {opt}")
finish()
