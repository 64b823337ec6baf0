#include <cmath>
#include <stdexcept>
#include <utility>

#include "lamina/solcx.hpp"

namespace lamina {

namespace {

// Derivatives 0..3 of g = (x - c)^m exp(s k (x - c)), m in {0, 1}, s = +-1.
void basis(double x, double c, int m, double s, double k, double d[4]) {
  const double t = x - c, e = std::exp(s * k * t), sk = s * k;
  double pw = 1.0;  // (s k)^n
  for (int n = 0; n < 4; ++n) {
    d[n] = (m == 0) ? pw * e : pw * t * e + n * (n ? pw / sk : 0.0) * e;
    pw *= sk;
  }
}

// Particular part of Phi for the forcing: -pi sin(pi x) / (pi^2 + k^2)^2.
void particular(double x, double k, double d[4]) {
  const double A = -M_PI / std::pow(M_PI * M_PI + k * k, 2);
  const double s = std::sin(M_PI * x), c = std::cos(M_PI * x), pi = M_PI;
  d[0] = A * s;
  d[1] = A * pi * c;
  d[2] = -A * pi * pi * s;
  d[3] = -A * pi * pi * pi * c;
}

// Dense Gaussian elimination with partial pivoting (8 x 8).
void solveDense(double A[8][8], double b[8]) {
  for (int c = 0; c < 8; ++c) {
    int piv = c;
    for (int r = c + 1; r < 8; ++r)
      if (std::fabs(A[r][c]) > std::fabs(A[piv][c])) piv = r;
    if (A[piv][c] == 0.0) throw std::runtime_error("SolCxReference: singular system");
    for (int j = 0; j < 8; ++j) std::swap(A[c][j], A[piv][j]);
    std::swap(b[c], b[piv]);
    for (int r = c + 1; r < 8; ++r) {
      const double f = A[r][c] / A[c][c];
      for (int j = c; j < 8; ++j) A[r][j] -= f * A[c][j];
      b[r] -= f * b[c];
    }
  }
  for (int c = 7; c >= 0; --c) {
    for (int j = c + 1; j < 8; ++j) b[c] -= A[c][j] * b[j];
    b[c] /= A[c][c];
  }
}

} // namespace

// Side s uses exp(+k(x - right end)) and exp(-k(x - left end)) so no basis function exceeds one.
static void sideBasis(int side, double xc, double k, double x, double d[4][4]) {
  const double left = side == 0 ? 0.0 : xc, right = side == 0 ? xc : 1.0;
  basis(x, right, 0, +1, k, d[0]);
  basis(x, right, 1, +1, k, d[1]);
  basis(x, left, 0, -1, k, d[2]);
  basis(x, left, 1, -1, k, d[3]);
}

SolCxReference::SolCxReference(double eta0, double eta1, double xc, int nz)
    : eta0_(eta0), eta1_(eta1), xc_(xc), k_(nz * M_PI) {
  // Unknowns: c[side][i]. Phi_side = sum c phi_i + particular; Psi = Phi / eta_side.
  // Rows: walls (Psi = 0, Psi'' = 0 at x = 0, 1) and at xc continuity of Psi, Psi',
  // sigma_xy ~ (Phi'' + k^2 Phi) and sigma_xx ~ -(Phi''' - k^2 Phi')/k + 2 k Phi'.
  double A[8][8] = {}, b[8] = {};
  const double k = k_, eta[2] = {eta0, eta1};
  auto row = [&](int r, int side, double x, auto &&functional, double sign) {
    double d[4][4], dp[4];
    sideBasis(side, xc, k, x, d);
    particular(x, k, dp);
    for (int i = 0; i < 4; ++i) A[r][4 * side + i] += sign * functional(d[i], eta[side]);
    b[r] -= sign * functional(dp, eta[side]);
  };
  auto value = [](const double *d, double e) { return d[0] / e; };
  auto slope = [](const double *d, double e) { return d[1] / e; };
  auto curvature = [](const double *d, double) { return d[2]; };
  auto shear = [k](const double *d, double) { return d[2] + k * k * d[0]; };
  auto normal = [k](const double *d, double) { return -(d[3] - k * k * d[1]) / k + 2 * k * d[1]; };
  row(0, 0, 0.0, value, 1);
  row(1, 0, 0.0, curvature, 1);
  row(2, 1, 1.0, value, 1);
  row(3, 1, 1.0, curvature, 1);
  row(4, 0, xc, value, 1), row(4, 1, xc, value, -1);
  row(5, 0, xc, slope, 1), row(5, 1, xc, slope, -1);
  row(6, 0, xc, shear, 1), row(6, 1, xc, shear, -1);
  row(7, 0, xc, normal, 1), row(7, 1, xc, normal, -1);
  solveDense(A, b);
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 4; ++i) c_[s][i] = b[4 * s + i];
}

void SolCxReference::phi(double x, double d[4]) const {
  const int side = x < xc_ ? 0 : 1;
  double bas[4][4];
  sideBasis(side, xc_, k_, x, bas);
  particular(x, k_, d);
  for (int i = 0; i < 4; ++i)
    for (int n = 0; n < 4; ++n) d[n] += c_[side][i] * bas[i][n];
}

void SolCxReference::evaluate(const double x[2], double u[2], double *p) const {
  double d[4];
  phi(x[0], d);
  const double eta = viscosity(x[0]), k = k_;
  u[0] = k * d[0] / eta * std::cos(k * x[1]);
  u[1] = -d[1] / eta * std::sin(k * x[1]);
  *p = (d[3] - k * k * d[1] - std::cos(M_PI * x[0])) / k * std::cos(k * x[1]);
}

} // namespace lamina
