"""van Keken et al. (1997) isoviscous Rayleigh-Taylor at 64^2 on 2 ranks: vrms_max within 3% of
3.0916e-3 at t within 3% of 208.99; particles conserved (population control refills, counted),
every element keeps >= particles_min particles, and thinning caps the count when asked; 32^2 on
1 and 2 ranks agree to 1e-7 (measured 4e-10). No mesh rate: the error at 16^2, 32^2, 64^2 (-6.0%,
+2.1%, +1.4% in vrms_max) is not monotonic, and neither is the first solve's vrms (the particles'
volume fractions of the interface; doc/verification.md, issue 23)."""
from lamina_test import run, check, finish

r = run(["-scene", "rayleigh_taylor", "-mx", 64, "-my", 64, "-stokes_ksp_rtol", "1e-6", "-rayleigh_taylor_end_time", 240], ranks=2)
d = r["diagnostics"]
ev, et = d["vrms_max"] / 3.0916e-3 - 1, d["t_vrms_max"] / 208.99 - 1
print(f"vrms_max {d['vrms_max']:.5e} ({ev:+.2%}), t {d['t_vrms_max']:.2f} ({et:+.2%}), steps {r['steps']}, "
      f"added {r['particles_added']}, weights {r['particle_weights']}")
check(d["max_is_interior"] == 1, "the vrms maximum lies inside the run")
check(abs(ev) < 0.03, f"vrms_max within 3% ({ev:+.2%})")
check(abs(et) < 0.03, f"t_vrms_max within 3% ({et:+.2%})")
check(r["particles_lost"] == 0, "no particle lost")
check(r["particles_final"] == r["particles_initial"] + r["particles_added"] - r["particles_removed"], "count bookkeeping")
check(r["particle_weights"]["min_per_element"] >= 4, "population control keeps >= 4 particles per element")
# 1 and 2 ranks: the same run (particles migrating, population control adding) to the solver tolerance.
one, two = (run(["-scene", "rayleigh_taylor", "-mx", 32, "-my", 32, "-stokes_ksp_rtol", "1e-10", "-rayleigh_taylor_end_time", 260], ranks=n)
            for n in (1, 2))
a, b = one["diagnostics"], two["diagnostics"]
dv, dt = abs(a["vrms_max"] / b["vrms_max"] - 1), abs(a["t_vrms_max"] / b["t_vrms_max"] - 1)
check(dv < 1e-7 and dt < 1e-7 and one["steps"] == two["steps"] and one["particles_added"] == two["particles_added"],
      f"32^2 on 1 and 2 ranks: vrms_max and its time agree to {dv:.1e}, {dt:.1e}; {one['steps']} steps, {one['particles_added']} particles added on both")
t = run(["-scene", "rayleigh_taylor", "-mx", 16, "-my", 16, "-rayleigh_taylor_end_time", 250, "-particles_max", 20], ranks=2)
check(t["particle_weights"]["max_per_element"] <= 20 and t["particles_removed"] > 0,
      f"thinning: max {t['particle_weights']['max_per_element']} per element, {t['particles_removed']} removed")
finish()
