// The Donea-Huerta manufactured velocity and pressure (benchmarks.md section 6), shared by the
// mms and aniso_mms scenes: u = F(x) F'(y), v = -F'(x) F(y), F(s) = s^2 (1 - s)^2,
// p = x (1 - x) - 1/6.
#pragma once
#include "lamina/stokes.hpp"

namespace lamina {

// F and its first three derivatives at s.
inline void doneaHuertaPolynomial(double s, double F[4]) {
  F[0] = s * s * (1 - s) * (1 - s);
  F[1] = 2 * s - 6 * s * s + 4 * s * s * s;
  F[2] = 2 - 12 * s + 12 * s * s;
  F[3] = -12 + 24 * s;
}

inline void doneaHuertaExact(const double x[2], double u[2], double *p) {
  double Fx[4], Fy[4];
  doneaHuertaPolynomial(x[0], Fx);
  doneaHuertaPolynomial(x[1], Fy);
  u[0] = Fx[0] * Fy[1];
  u[1] = -Fx[1] * Fy[0];
  *p = x[0] * (1 - x[0]) - 1.0 / 6.0;
}

// Both velocity components prescribed on every wall from the exact solution (zero there).
inline BoundaryConditions doneaHuertaWalls() {
  BoundaryConditions bc;
  bc.wall = {WallType::Velocity, WallType::Velocity, WallType::Velocity, WallType::Velocity};
  bc.velocity = [](const double x[2], double v[2]) {
    double p;
    doneaHuertaExact(x, v, &p);
  };
  return bc;
}

} // namespace lamina
