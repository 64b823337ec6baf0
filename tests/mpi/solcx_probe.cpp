// Compares lamina::SolCxReference with evaluate_solCx from PETSc's ex43-solcx.h (path given by
// the driver as EX43_SOLCX_HEADER) on a grid of points. Prints the max velocity and pressure differences, each
// relative to the field's max, and the sign relating the two force conventions.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <petscsys.h>

#include EX43_SOLCX_HEADER
#include "lamina/solcx.hpp"

int main(int argc, char **argv) {
  const double eta0 = std::atof(argv[1]), eta1 = std::atof(argv[2]), xc = std::atof(argv[3]);
  const int nz = std::atoi(argv[4]);
  lamina::SolCxReference ref(eta0, eta1, xc, nz);
  struct Sample { double vel[2], pres, u[2], p; };
  std::vector<Sample> samples;
  const int n = 41;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double pos[2] = {(i + 0.37) / n, (j + 0.61) / n}, stress[3], strain[3];
      Sample s;
      evaluate_solCx(pos, eta0, eta1, xc, nz, s.vel, &s.pres, stress, strain);
      ref.evaluate(pos, s.u, &s.p);
      samples.push_back(s);
    }
  double du = 0, dp = 0, umax = 0, pmax = 0, dot = 0;
  for (const Sample &s : samples) {
    dot += s.u[0] * s.vel[0] + s.u[1] * s.vel[1];
    umax = std::fmax(umax, std::fmax(std::fabs(s.vel[0]), std::fabs(s.vel[1])));
    pmax = std::fmax(pmax, std::fabs(s.pres));
  }
  const double sign = dot >= 0 ? 1.0 : -1.0;  // the codes may differ in the sign of the force
  for (const Sample &s : samples) {
    du = std::fmax(du, std::fmax(std::fabs(sign * s.u[0] - s.vel[0]), std::fabs(sign * s.u[1] - s.vel[1])));
    dp = std::fmax(dp, std::fabs(sign * s.p - s.pres));
  }
  std::printf("%.3e %.3e %.0f\n", du / umax, dp / pmax, sign);
  return 0;
}
