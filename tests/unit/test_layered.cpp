// Layered viscosity (paper eq. 4, 8) and director spin (eq. 1) against closed forms
// (../shared/notes/benchmarks.md sections 1, 2), independent of the implementation's algebra.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/material_model.hpp"
#include "lamina/rheology.hpp"
#include "lamina/scene.hpp"

using namespace lamina::rheology;

namespace {
constexpr double kEta = 7.0, kEtaS = 0.35;
double rel(double a, double b) { return std::fabs(a - b) / std::max(1.0, std::fabs(b)); }
void applyVoigt(const Matrix3 C, const double D[3], double s[3]) {
  for (int i = 0; i < 3; ++i) s[i] = C[i][0] * D[0] + C[i][1] * D[1] + C[i][2] * D[2];
}
} // namespace

class LayeredSweep : public ::testing::TestWithParam<int> {};

// 25 angles from 0 to 180 degrees (7.5 degree steps), plus off-grid ones below.
TEST_P(LayeredSweep, ClosedFormsInSimpleAndPureShear) {
  const double theta = GetParam() * M_PI / 24.0 + (GetParam() % 3) * 1e-3;
  const double n[2] = {std::sin(theta), std::cos(theta)};
  Matrix3 C;
  layeredViscous(kEta, kEtaS, n, C);
  // Simple shear v_x = g y: (D11, D22, 2 D12) = (0, 0, g).
  const double g = 1.7, Dss[3] = {0, 0, g};
  double s[3];
  applyVoigt(C, Dss, s);
  const double c2 = std::cos(2 * theta);
  EXPECT_LT(rel(s[2], g * (kEta - (kEta - kEtaS) * c2 * c2)), 1e-13);
  EXPECT_LT(rel(s[0], -0.5 * (kEta - kEtaS) * std::sin(4 * theta) * g), 1e-13);
  EXPECT_LT(rel(s[1], -s[0]), 1e-13);
  // Pure shear D11 = -D22 = e.
  const double e = 0.3, Dps[3] = {e, -e, 0};
  applyVoigt(C, Dps, s);
  const double s2 = std::sin(2 * theta);
  EXPECT_LT(rel(s[0] / (2 * e), kEta - (kEta - kEtaS) * s2 * s2), 1e-13);
  // Projector: [Lambda] diag(1, 1, 2) [Lambda] = [Lambda].
  Matrix3 L;
  layerProjector(n, L);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double lsl = 0;
      for (int k = 0; k < 3; ++k) lsl += L[i][k] * (k == 2 ? 2.0 : 1.0) * L[k][j];
      EXPECT_NEAR(lsl, L[i][j], 1e-14);
    }
  // Symmetric, and the stress of any rate is deviatoric in the layered part: rows 0 + 1 = 0.
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(L[0][j] + L[1][j], 0.0, 1e-15);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(C[i][j], C[j][i], 1e-14);
}

INSTANTIATE_TEST_SUITE_P(Angles, LayeredSweep, ::testing::Range(0, 25));

TEST(Layered, NormalToLayersGivesShearViscosityEtaS) {
  const double n[2] = {0, 1};
  Matrix3 C;
  layeredViscous(kEta, kEtaS, n, C);
  const double D[3] = {0, 0, 2.0}, *d = D;
  double s[3];
  applyVoigt(C, d, s);
  EXPECT_NEAR(s[2], kEtaS * 2.0, 1e-14 * kEta);
}

// Rotation invariance: C(R n) = T C(n) T^T, with T the Voigt stress rotation.
TEST(Layered, RotationInvariance) {
  const double theta = 0.41, phi = 1.13;
  const double n[2] = {std::sin(theta), std::cos(theta)};
  const double c = std::cos(phi), s = std::sin(phi);
  const double rn[2] = {c * n[0] - s * n[1], s * n[0] + c * n[1]};
  // Stress s' = R s R^T in Voigt (s11, s22, s12); rate D' = R D R^T with (D11, D22, 2 D12).
  const double Ts[3][3] = {{c * c, s * s, -2 * c * s}, {s * s, c * c, 2 * c * s}, {c * s, -c * s, c * c - s * s}};
  const double Td[3][3] = {{c * c, s * s, -c * s}, {s * s, c * c, c * s}, {2 * c * s, -2 * c * s, c * c - s * s}};
  Matrix3 C, Cr;
  layeredViscous(kEta, kEtaS, n, C);
  layeredViscous(kEta, kEtaS, rn, Cr);
  const double D[3] = {0.3, -0.1, 0.7};
  double Dr[3] = {0, 0, 0}, sv[3], sr[3], srot[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Dr[i] += Td[i][j] * D[j];
  applyVoigt(C, D, sv);
  applyVoigt(Cr, Dr, sr);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) srot[i] += Ts[i][j] * sv[j];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sr[i], srot[i], 1e-13);
}

TEST(Director, SpinSpecialCasesAndMaterialLine) {
  const double g = 2.0, L[2][2] = {{0, g}, {0, 0}};  // simple shear v_x = g y
  double nd[2];
  const double n01[2] = {0, 1};
  directorRate(L, n01, nd);  // W^n = 0
  EXPECT_NEAR(nd[0], 0, 1e-15);
  EXPECT_NEAR(nd[1], 0, 1e-15);
  const double n10[2] = {1, 0};
  directorRate(L, n10, nd);  // W^n = 2 W: n_dot = (0, -g)
  EXPECT_NEAR(nd[0], 0, 1e-15);
  EXPECT_NEAR(nd[1], -g, 1e-15);
  // W^n n = W n - (D lambda - lambda D) n equals the implemented form for a general L.
  const double Lg[2][2] = {{0.3, -1.2}, {0.5, -0.3}};
  const double n[2] = {0.6, 0.8};
  const double D[2][2] = {{0.3, -0.35}, {-0.35, -0.3}}, W[2][2] = {{0, -0.85}, {0.85, 0}};
  double Dn[2] = {D[0][0] * n[0] + D[0][1] * n[1], D[1][0] * n[0] + D[1][1] * n[1]};
  const double nDn = n[0] * Dn[0] + n[1] * Dn[1];
  // (D lambda - lambda D) n = D n (n.n) - n (n . D n) = D n - nDn n.
  const double expected[2] = {W[0][0] * n[0] + W[0][1] * n[1] - (Dn[0] - nDn * n[0]),
                              W[1][0] * n[0] + W[1][1] * n[1] - (Dn[1] - nDn * n[1])};
  directorRate(Lg, n, nd);
  EXPECT_NEAR(nd[0], expected[0], 1e-15);
  EXPECT_NEAR(nd[1], expected[1], 1e-15);
  EXPECT_NEAR(nd[0] * n[0] + nd[1] * n[1], 0, 1e-15);  // unit length preserved
}

TEST(Director, PerturbedLayerNormalIsNormalToTheCurve) {
  const double A = 0.03, q = 2 * M_PI / 0.7;
  for (double x : {0.0, 0.1, 0.33, 0.5, 0.91}) {
    double n[2];
    lamina::perturbedLayerNormal(x, A, q, n);
    const double h = 1e-6;  // tangent of y = A cos(q x) by central differences
    const double t[2] = {2 * h, A * std::cos(q * (x + h)) - A * std::cos(q * (x - h))};
    EXPECT_NEAR(n[0] * t[0] + n[1] * t[1], 0, 1e-12);
    EXPECT_NEAR(std::hypot(n[0], n[1]), 1, 1e-15);
    EXPECT_GT(n[1], 0);
  }
}

// The shear viscosity along the layering, against the material's own parameters: eta_s for a
// layered C at any director angle, eta for an isotropic one (used to scale the Cosserat
// multiplier's Schur preconditioner, doc/theory.md §11).
TEST(LayerShearViscosity, EtaSAlongTheLayersEtaWhenIsotropic) {
  for (double theta : {0.0, 0.3, 1.1, 2.0, 3.0}) {
    const double n[2] = {std::sin(theta), std::cos(theta)};
    Matrix3 C;
    layeredViscous(kEta, kEtaS, n, C);
    EXPECT_NEAR(layerShearViscosity(C, n), kEtaS, 1e-12) << "theta " << theta;
    isotropicViscous(kEta, C);
    EXPECT_NEAR(layerShearViscosity(C, n), kEta, 1e-12) << "theta " << theta;
  }
}

// Power law (doc/theory.md §13): the factor (e_II / e_ref)^(1/n - 1) on both viscosities, with the
// invariant of simple and pure shear, the cut-offs as bounds on eta f, and n = 1 exactly linear.
TEST(PowerLaw, FactorInvariantAndCutOffs) {
  const double simple[3] = {0, 0, 0.8}, pure[3] = {0.3, -0.3, 0};
  EXPECT_NEAR(strainRateInvariant(simple), 0.4, 1e-15);  // shear rate g: e_II = g / 2
  EXPECT_NEAR(strainRateInvariant(pure), 0.3, 1e-15);
  EXPECT_EQ(powerLawFactor(PowerLaw{1, 2.0, 0, 0, 0}, 0.4), 1.0);
  EXPECT_NEAR(powerLawFactor(PowerLaw{3, 2.0, 0, 0, 0}, 0.4), std::pow(0.2, -2.0 / 3), 1e-13);
  EXPECT_NEAR(powerLawFactor(PowerLaw{5, 2.0, 0, 0, 0}, 2.0), 1.0, 1e-15);  // at the reference rate
  // The stress 2 eta f e_II grows as e_II^(1/n): a decade of rate, 10^(1/3) in stress.
  const double s1 = powerLawFactor(PowerLaw{3, 1, 0, 0, 0}, 0.1) * 0.1, s2 = powerLawFactor(PowerLaw{3, 1, 0, 0, 0}, 1.0) * 1.0;
  EXPECT_NEAR(s2 / s1, std::pow(10.0, 1.0 / 3), 1e-12);
  EXPECT_NEAR(powerLawFactor(PowerLaw{3, 1, 0, 0, 1e3 / 10.0}, 1e-6), 100.0, 1e-12);  // eta f <= eta_max
  EXPECT_NEAR(powerLawFactor(PowerLaw{3, 1, 0, 2 / 10.0, 0}, 1e6), 0.2, 1e-12);       // eta f >= eta_min
  EXPECT_TRUE(std::isfinite(powerLawFactor(PowerLaw{3, 1, 0, 0, 0}, 0.0)));    // a point at rest: floored rate
  // The regularised rate e = sqrt(e_II^2 + e_min^2): at rest f = (e_min / e_ref)^(1/n - 1), far
  // above e_min the plain law, and at e_II = e_min the rate sqrt(2) e_min.
  const PowerLaw smooth{3, 1, 0.1, 0, 0};
  EXPECT_NEAR(powerLawFactor(smooth, 0.0), std::pow(0.1, -2.0 / 3), 1e-12);
  EXPECT_NEAR(powerLawFactor(smooth, 0.1), std::pow(std::sqrt(2.0) * 0.1, -2.0 / 3), 1e-12);
  EXPECT_NEAR(powerLawFactor(smooth, 100.0) / powerLawFactor(PowerLaw{3, 1, 0, 0, 0}, 100.0), 1.0, 1e-6);
}

// Newton's consistent tangent d s / d D of the layered power law against central differences of
// the secant stress s = f(e_II(D)) C(n) D (tilted director: the tangent is not symmetric), and
// the cut-offs: where eta_max holds the factor the tangent is the secant.
TEST(PowerLaw, ConsistentTangentAgainstDifferences) {
  const double theta = 0.6, n[2] = {std::sin(theta), std::cos(theta)};
  const double D[3] = {0.7, -0.4, 0.9};
  for (double exponent : {3.0, 5.0}) {
    for (auto [etaMax, rateMin] : {std::pair{0.0, 0.0}, {0.5, 0.0}, {0.0, 0.8}}) {
      // eta_max 0.5: below eta f at this rate (1.19, 0.83), so the cut-off holds; e_min 0.8, of
      // the order of e_II (0.96): the regularised law's tangent differs from the plain one
      lamina::Material m;
      m.eta = kEta, m.etaS = kEtaS, m.stressExponent = exponent, m.strainRateRef = 0.05, m.etaMax = etaMax, m.strainRateMin = rateMin;
      lamina::selectLaw(m);
      auto stress = [&](const double d[3], double s[3]) {
        lamina::MaterialPoint p{{0, 0}, 0};
        p.director = n, p.strainRate = d;
        const lamina::MaterialResponse r = lamina::evaluateMaterial(m, p, d, 0.0, 0.0);
        for (int i = 0; i < 3; ++i) s[i] = r.stress[i];
      };
      lamina::MaterialPoint p{{0, 0}, 0};
      p.director = n, p.strainRate = D, p.tangent = true;
      const lamina::MaterialResponse tangent = lamina::evaluateMaterial(m, p, nullptr, 0.0, 0.0);
      p.tangent = false;
      const lamina::MaterialResponse secant = lamina::evaluateMaterial(m, p, nullptr, 0.0, 0.0);
      double asymmetry = 0, differsFromSecant = 0;
      for (int j = 0; j < 3; ++j) {
        const double h = 1e-6;
        double Dp[3] = {D[0], D[1], D[2]}, Dm[3] = {D[0], D[1], D[2]}, sp[3], sm[3];
        Dp[j] += h, Dm[j] -= h;
        stress(Dp, sp), stress(Dm, sm);
        for (int i = 0; i < 3; ++i) {
          const double fd = (sp[i] - sm[i]) / (2 * h);
          EXPECT_NEAR(tangent.C[i][j], fd, 1e-7 * std::max(1.0, std::fabs(fd))) << "n " << exponent << " eta_max " << etaMax << " e_min " << rateMin << " entry " << i << j;
          asymmetry = std::max(asymmetry, std::fabs(tangent.C[i][j] - tangent.C[j][i]));
          differsFromSecant = std::max(differsFromSecant, std::fabs(tangent.C[i][j] - secant.C[i][j]));
        }
      }
      if (etaMax > 0) {
        EXPECT_EQ(differsFromSecant, 0.0);
      } else {
        EXPECT_GT(asymmetry, 1e-3);        // the layered tangent is not symmetric
        EXPECT_GT(differsFromSecant, 1e-2); // and not the Picard operator
      }
    }
  }
}

// The laminate average (-gauss_property laminate): an element half layer (eta 100, eta_s 10),
// half isotropic matrix (1), one director. The arithmetic average of C shears along the layers
// at (10 + 1) / 2; the laminate at the harmonic 2 / (1/10 + 1) (the two in series), while the
// modes with n as a principal direction keep the arithmetic (100 + 1) / 2.
#include "lamina/quadrature.hpp"
TEST(Laminate, HarmonicLayerShearArithmeticNormalModes) {
  const double theta = 0.4, n[2] = {std::sin(theta), std::cos(theta)};
  lamina::Coefficient avg{};
  lamina::rheology::Matrix3 layer, matrix;
  lamina::rheology::layeredViscous(100, 10, n, layer);
  lamina::rheology::layeredViscous(1, 1, n, matrix);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) avg.C[i][j] = 0.5 * (layer[i][j] + matrix[i][j]);
  avg.n[0] = 2 * n[0], avg.n[1] = 2 * n[1];  // unnormalised, as the quadrature's average leaves it
  avg.etaShear = 5.5;
  EXPECT_NEAR(lamina::rheology::layerShearViscosity(avg.C, n), 5.5, 1e-12);
  lamina::laminate(2 / (0.1 + 1) - 5.5, avg);
  EXPECT_NEAR(avg.etaShear, 2 / 1.1, 1e-14);
  EXPECT_NEAR(lamina::rheology::layerShearViscosity(avg.C, n), 2 / 1.1, 1e-12);
  lamina::rheology::Matrix3 expect;
  lamina::rheology::layeredViscous(50.5, 2 / 1.1, n, expect);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(avg.C[i][j], expect[i][j], 1e-12);
}
