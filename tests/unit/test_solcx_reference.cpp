// The SolCx reference checked against the PDE itself: central differences of the exact fields
// satisfy incompressibility and momentum away from the jump, and the wall and interface
// conditions hold. Independent of the derivation in solcx_reference.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/solcx.hpp"

using namespace lamina;

namespace {

struct Fields {
  const SolCxReference &ref;
  void at(double x, double y, double u[2], double *p) const {
    const double X[2] = {x, y};
    ref.evaluate(X, u, p);
  }
  // Stress tensor (sxx, syy, sxy) by central differences of velocity.
  void stress(double x, double y, double h, double s[3]) const {
    double up[2], um[2], vp[2], vm[2], p, tmp;
    at(x + h, y, up, &tmp);
    at(x - h, y, um, &tmp);
    at(x, y + h, vp, &tmp);
    at(x, y - h, vm, &tmp);
    double u[2];
    at(x, y, u, &p);
    const double eta = ref.viscosity(x);
    const double ux = (up[0] - um[0]) / (2 * h), vy = (vp[1] - vm[1]) / (2 * h);
    const double uy = (vp[0] - vm[0]) / (2 * h), vx = (up[1] - um[1]) / (2 * h);
    s[0] = -p + 2 * eta * ux;
    s[1] = -p + 2 * eta * vy;
    s[2] = eta * (uy + vx);
  }
};

} // namespace

class SolCxPde : public ::testing::TestWithParam<std::tuple<double, double, double, int>> {};

TEST_P(SolCxPde, SatisfiesStokesAndInterfaceConditions) {
  const auto [eta0, eta1, xc, nz] = GetParam();
  SolCxReference ref(eta0, eta1, xc, nz);
  Fields f{ref};
  const double h = 1e-4;
  double umax = 0;
  for (int i = 1; i < 20; ++i)
    for (int j = 1; j < 20; ++j) {
      double u[2], p;
      f.at(i / 20.0, j / 20.0, u, &p);
      umax = std::fmax(umax, std::fmax(std::fabs(u[0]), std::fabs(u[1])));
    }
  for (int i = 1; i < 20; ++i)
    for (int j = 1; j < 20; ++j) {
      const double x = i / 20.0 + 0.013, y = j / 20.0 + 0.007;
      if (std::fabs(x - xc) < 5 * h) continue;
      double up[2], um[2], vp[2], vm[2], tmp;
      f.at(x + h, y, up, &tmp);
      f.at(x - h, y, um, &tmp);
      f.at(x, y + h, vp, &tmp);
      f.at(x, y - h, vm, &tmp);
      EXPECT_NEAR((up[0] - um[0] + vp[1] - vm[1]) / (2 * h), 0, 1e-6 * umax / 0.05);
      // div(sigma) + f = 0, stresses differentiated by a second central difference.
      // Fourth-order central differences of the stress; the force has unit amplitude.
      const double H = 2e-3, offset[4] = {2, 1, -1, -2}, weight[4] = {-1, 8, -8, 1};
      if (std::fabs(x - xc) < 3 * H) continue;
      double dsx[3] = {0, 0, 0}, dsy[3] = {0, 0, 0};
      for (int k = 0; k < 4; ++k) {
        double sx[3], sy[3];
        f.stress(x + offset[k] * H, y, h, sx);
        f.stress(x, y + offset[k] * H, h, sy);
        for (int c = 0; c < 3; ++c) {
          dsx[c] += weight[k] * sx[c] / (12 * H);
          dsy[c] += weight[k] * sy[c] / (12 * H);
        }
      }
      const double fy = std::sin(nz * M_PI * y) * std::cos(M_PI * x);
      EXPECT_NEAR(dsx[0] + dsy[2], 0, 1e-6);
      EXPECT_NEAR(dsx[2] + dsy[1] + fy, 0, 1e-6);
    }
  // Walls: u = 0 and sigma_xy = 0 at x = 0, 1; v = 0 at y = 0, 1.
  for (int j = 0; j <= 10; ++j) {
    const double y = j / 10.0;
    double u[2], p, s[3];
    f.at(0, y, u, &p);
    EXPECT_NEAR(u[0], 0, 1e-14);
    f.at(1, y, u, &p);
    EXPECT_NEAR(u[0], 0, 1e-14);
    f.at(y, 0, u, &p);
    EXPECT_NEAR(u[1], 0, 1e-14);
    f.at(y, 1, u, &p);
    EXPECT_NEAR(u[1], 0, 1e-12 * umax);
    f.stress(1e-5, y, 1e-6, s);
    EXPECT_NEAR(s[2], 0, 1e-4);
  }
  // Interface: velocity and traction (sxx, sxy) continuous across x = xc.
  for (int j = 1; j < 10; ++j) {
    const double y = j / 10.0 + 0.01, e = 1e-9;
    double uL[2], uR[2], pL, pR, d[4];
    f.at(xc - e, y, uL, &pL);
    f.at(xc + e, y, uR, &pR);
    EXPECT_NEAR(uL[0], uR[0], 1e-7 * umax);
    EXPECT_NEAR(uL[1], uR[1], 1e-7 * umax);
    double dl[4], dr[4];
    ref.phi(xc - e, dl);
    ref.phi(xc + e, dr);
    const double k = ref.wavenumber();
    EXPECT_NEAR(dl[2] + k * k * dl[0], dr[2] + k * k * dr[0], 1e-8);
    EXPECT_NEAR(-(dl[3] - k * k * dl[1]) / k + 2 * k * dl[1], -(dr[3] - k * k * dr[1]) / k + 2 * k * dr[1], 1e-8);
    (void)d;
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, SolCxPde,
                         ::testing::Values(std::make_tuple(1.0, 1e6, 0.5, 2), std::make_tuple(1.0, 1.0, 0.5, 1),
                                           std::make_tuple(1e3, 1.0, 0.3, 3)));
