// Exact SolCx reference (Zhong 1996 set-up): free slip unit box, viscosity eta0 for x < xc and
// eta1 beyond, body force (0, sin(nz pi y) cos(pi x)). The y-dependence is a single Fourier mode,
// so the stream function is psi = Psi(x) sin(k y), k = nz pi, and Psi solves a constant-
// coefficient fourth-order ODE on each side of the jump. Derivation: doc/theory.md.
#pragma once

namespace lamina {

class SolCxReference {
public:
  SolCxReference(double eta0, double eta1, double xc, int nz);
  void evaluate(const double x[2], double u[2], double *p) const;
  // Phi = eta Psi and its derivatives 0..3 on the side of the jump where x lies.
  void phi(double x, double d[4]) const;
  double viscosity(double x) const { return x < xc_ ? eta0_ : eta1_; }
  double wavenumber() const { return k_; }

private:
  double eta0_, eta1_, xc_, k_;
  double c_[2][4];  // homogeneous coefficients per side
};

} // namespace lamina
