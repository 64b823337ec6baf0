// The mms scene's body force checked independently: f = -div(sigma(u_exact, p_exact)) by central
// differences of the exact stress, at scattered points.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/scene.hpp"

using namespace lamina;

namespace {
void exact(double x, double y, double u[2], double *p) {
  auto F = [](double s) { return s * s * (1 - s) * (1 - s); };
  auto dF = [](double s) { return 2 * s - 6 * s * s + 4 * s * s * s; };
  u[0] = F(x) * dF(y);
  u[1] = -dF(x) * F(y);
  *p = x * (1 - x) - 1.0 / 6.0;
}
} // namespace

TEST(MmsScene, ForceIsMinusDivergenceOfExactStress) {
  auto scene = SceneRegistry::instance().create("mms");
  ASSERT_TRUE(scene);
  const double h = 1e-5, H = 1e-3;
  auto stress = [&](double x, double y, double s[3]) {
    double up[2], um[2], vp[2], vm[2], u[2], p, t;
    exact(x + h, y, up, &t);
    exact(x - h, y, um, &t);
    exact(x, y + h, vp, &t);
    exact(x, y - h, vm, &t);
    exact(x, y, u, &p);
    const double X[2] = {x, y};
    Coefficient c;
    Material scratch;
    sceneCoefficient(*scene, MaterialModel{}, MaterialPoint{{X[0], X[1]}, 0}, c, scratch);
    const double ux = (up[0] - um[0]) / (2 * h), vy = (vp[1] - vm[1]) / (2 * h);
    const double uy = (vp[0] - vm[0]) / (2 * h), vx = (up[1] - um[1]) / (2 * h);
    s[0] = -p + 2 * c.eta * ux;
    s[1] = -p + 2 * c.eta * vy;
    s[2] = c.eta * (uy + vx);
  };
  for (double x : {0.11, 0.37, 0.5, 0.83})
    for (double y : {0.07, 0.42, 0.66, 0.95}) {
      // Fourth-order central differences of the stress: truncation far below the tolerance.
      double dsx[3] = {0, 0, 0}, dsy[3] = {0, 0, 0};
      const double offset[4] = {2, 1, -1, -2}, weight[4] = {-1, 8, -8, 1};
      for (int k = 0; k < 4; ++k) {
        double sx[3], sy[3];
        stress(x + offset[k] * H, y, sx);
        stress(x, y + offset[k] * H, sy);
        for (int c = 0; c < 3; ++c) {
          dsx[c] += weight[k] * sx[c] / (12 * H);
          dsy[c] += weight[k] * sy[c] / (12 * H);
        }
      }
      const double X[2] = {x, y};
      Coefficient c;
      Material scratch;
      sceneCoefficient(*scene, MaterialModel{}, MaterialPoint{{X[0], X[1]}, 0}, c, scratch);
      EXPECT_NEAR(c.f[0], -(dsx[0] + dsy[2]), 1e-6 * (1 + std::fabs(c.f[0])));
      EXPECT_NEAR(c.f[1], -(dsx[2] + dsy[1]), 1e-6 * (1 + std::fabs(c.f[1])));
      // The viscosity ratio across the box is 100 (default).
      EXPECT_NEAR(c.eta, std::pow(100.0, 0.5 * (x + y)), 1e-12 * c.eta);
    }
}
