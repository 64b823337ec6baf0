// The aniso_mms scene's layered tensor and body force against an independent construction: the
// law written as tensors, sigma = 2 eta D - 2 (eta - eta_s) [n (D n) + (D n) n - 2 (n.D.n) n n]
// (doc/theory.md §7), differentiated by central differences of the exact stress. An MMS whose
// forcing and assembly share a wrong C still converges, so this is what ties the layered law
// inside the assembly (tests/mpi/layered.py's aniso_mms rates) to the physics.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "lamina/scene.hpp"

using namespace lamina;

namespace {
const double kEta = 1.0, kEtaS = 0.1;  // the scene's defaults: eta = 1, ratio 10

void exact(double x, double y, double u[2], double *p) {  // Donea-Huerta
  auto F = [](double s) { return s * s * (1 - s) * (1 - s); };
  auto dF = [](double s) { return 2 * s - 6 * s * s + 4 * s * s * s; };
  u[0] = F(x) * dF(y);
  u[1] = -dF(x) * F(y);
  *p = x * (1 - x) - 1.0 / 6.0;
}

void director(double x, double y, double n[2]) {  // the scene's field, angle from the y axis
  const double phi = M_PI / 6 + 0.6 * std::sin(M_PI * x) * std::sin(M_PI * y);
  n[0] = std::sin(phi), n[1] = std::cos(phi);
}

// Deviatoric layered stress of the symmetric strain rate D = [[a, c], [c, b]].
void layered(const double n[2], double a, double b, double c, double s[3]) {
  const double Dn[2] = {a * n[0] + c * n[1], c * n[0] + b * n[1]}, nDn = n[0] * Dn[0] + n[1] * Dn[1];
  const double L00 = 2 * n[0] * Dn[0] - 2 * nDn * n[0] * n[0], L11 = 2 * n[1] * Dn[1] - 2 * nDn * n[1] * n[1];
  const double L01 = n[0] * Dn[1] + Dn[0] * n[1] - 2 * nDn * n[0] * n[1];
  s[0] = 2 * kEta * a - 2 * (kEta - kEtaS) * L00;
  s[1] = 2 * kEta * b - 2 * (kEta - kEtaS) * L11;
  s[2] = 2 * kEta * c - 2 * (kEta - kEtaS) * L01;
}

void stress(double x, double y, double s[3]) {
  const double h = 1e-5;
  double up[2], um[2], vp[2], vm[2], u[2], p, t;
  exact(x + h, y, up, &t);
  exact(x - h, y, um, &t);
  exact(x, y + h, vp, &t);
  exact(x, y - h, vm, &t);
  exact(x, y, u, &p);
  const double ux = (up[0] - um[0]) / (2 * h), vy = (vp[1] - vm[1]) / (2 * h);
  const double uy = (vp[0] - vm[0]) / (2 * h), vx = (up[1] - um[1]) / (2 * h);
  double n[2];
  director(x, y, n);
  layered(n, ux, vy, 0.5 * (uy + vx), s);
  s[0] -= p, s[1] -= p;
}
} // namespace

TEST(AnisoMmsScene, TensorAndForceFromTheTensorLaw) {
  auto scene = SceneRegistry::instance().create("aniso_mms");
  ASSERT_TRUE(scene);
  const double H = 1e-3;
  for (double x : {0.11, 0.37, 0.5, 0.83})
    for (double y : {0.07, 0.42, 0.66, 0.95}) {
      Coefficient c;
      Material scratch;
      sceneCoefficient(*scene, MaterialModel{}, MaterialPoint{{x, y}, 0}, c, scratch);
      // C (Voigt, engineering shear) applied to three strain rates equals the tensor law.
      double n[2];
      director(x, y, n);
      for (const auto &D : {std::array<double, 3>{0.3, -0.3, 0.0}, std::array<double, 3>{0.0, 0.0, 0.8}, std::array<double, 3>{-0.2, 0.2, 0.5}}) {
        double s[3];
        layered(n, D[0], D[1], 0.5 * D[2], s);
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.C[i][0] * D[0] + c.C[i][1] * D[1] + c.C[i][2] * D[2], s[i], 1e-13);
      }
      double dsx[3] = {0, 0, 0}, dsy[3] = {0, 0, 0};
      const double offset[4] = {2, 1, -1, -2}, weight[4] = {-1, 8, -8, 1};
      for (int k = 0; k < 4; ++k) {
        double sx[3], sy[3];
        stress(x + offset[k] * H, y, sx);
        stress(x, y + offset[k] * H, sy);
        for (int i = 0; i < 3; ++i) dsx[i] += weight[k] * sx[i] / (12 * H), dsy[i] += weight[k] * sy[i] / (12 * H);
      }
      EXPECT_NEAR(c.f[0], -(dsx[0] + dsy[2]), 1e-6 * (1 + std::fabs(c.f[0]))) << x << " " << y;
      EXPECT_NEAR(c.f[1], -(dsx[2] + dsy[1]), 1e-6 * (1 + std::fabs(c.f[1]))) << x << " " << y;
    }
}
