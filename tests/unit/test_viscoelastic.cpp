// Maxwell update pieces (pure functions): the effective viscosity and history factor, the
// corotation, the mode split of the history, and the director spin special cases.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/material_model.hpp"
#include "lamina/rheology.hpp"

using namespace lamina::rheology;

TEST(Maxwell, RecurrenceReachesViscousStressGeometrically) {
  // s_{n+1} = 2 eta_eff D + chi s_n  =>  s_n = 2 eta D (1 - chi^n), chi = eta / (eta + mu dt_e).
  const double eta = 100, mu = 20, dt = 0.37, D = 0.01;
  double etaEff, chi;
  maxwellFactors(eta, mu, dt, &etaEff, &chi);
  EXPECT_NEAR(chi, eta / (eta + mu * dt), 1e-15);
  EXPECT_NEAR(etaEff, eta * dt / (eta / mu + dt), 1e-12);
  double s = 0;
  for (int n = 1; n <= 40; ++n) {
    s = 2 * etaEff * D + chi * s;
    EXPECT_NEAR(s, 2 * eta * D * (1 - std::pow(chi, n)), 1e-13);
  }
  maxwellFactors(eta, 0, dt, &etaEff, &chi);  // purely viscous
  EXPECT_EQ(etaEff, eta);
  EXPECT_EQ(chi, 0);
}

TEST(Maxwell, CorotationIsARotationToFirstOrder) {
  // Exact rotation by angle w dt of s, compared with the first-order corotation.
  const double s[3] = {1.3, -0.4, 0.7}, w = 0.8, dt = 1e-4;
  double out[3];
  corotate(s, w, dt, out);
  const double th = -w * dt;  // dR/dt = W R with W = [[0, w], [-w, 0]]: clockwise for w > 0
  const double c = std::cos(th), sn = std::sin(th);
  const double R[2][2] = {{c, -sn}, {sn, c}}, S[2][2] = {{s[0], s[2]}, {s[2], s[1]}};
  double RS[2][2] = {{0}}, RSRt[2][2] = {{0}};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) RS[i][j] += R[i][k] * S[k][j];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) RSRt[i][j] += RS[i][k] * R[j][k];
  EXPECT_NEAR(out[0], RSRt[0][0], 1e-7);
  EXPECT_NEAR(out[1], RSRt[1][1], 1e-7);
  EXPECT_NEAR(out[2], RSRt[0][1], 1e-7);
  EXPECT_NEAR(out[0] + out[1], s[0] + s[1], 1e-15);  // trace kept
}

TEST(Maxwell, HistoryModesSplitByTheLayerProjector) {
  const double n[2] = {std::sin(0.3), std::cos(0.3)}, s[3] = {0.5, -0.5, 0.2};
  double equal[3], split[3], pure[3];
  historyStress(s, n, 0.4, 0.4, equal);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(equal[i], 0.4 * s[i], 1e-15);
  historyStress(s, n, 0.4, 0.9, split);
  historyStress(s, n, 0.0, 1.0, pure);  // the layer-shear part alone: a projection
  double again[3];
  historyStress(pure, n, 0.0, 1.0, again);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(again[i], pure[i], 1e-14);
  // n = (0, 1): the layer-shear mode is s12.
  const double up[2] = {0, 1};
  historyStress(s, up, 0.0, 1.0, pure);
  EXPECT_NEAR(pure[0], 0, 1e-15);
  EXPECT_NEAR(pure[1], 0, 1e-15);
  EXPECT_NEAR(pure[2], s[2], 1e-15);
}

TEST(Maxwell, DirectorSpinSpecialCases) {
  const double g = 1.5, L[2][2] = {{0, g}, {0, 0}};  // v_x = g y: W_12 = g / 2
  const double n01[2] = {0, 1}, n10[2] = {1, 0};
  EXPECT_NEAR(continuumSpin(L), 0.5 * g, 1e-15);
  EXPECT_NEAR(directorSpin(L, n01), 0, 1e-15);    // W^n = 0
  EXPECT_NEAR(directorSpin(L, n10), g, 1e-15);    // W^n = 2 W
}

// The material model's one entry point: the Maxwell effective viscosities per mode in the layered
// C, the history stress passed through, and the updated stress C D + history.
TEST(MaterialModel, EntryPointGivesEffectiveTensorHistoryAndStress) {
  lamina::Material m;
  m.eta = 100, m.etaS = 10, m.mu = 50;  // mu_s follows eta_s / eta: the same relaxation time
  const double dtE = 0.5, n[2] = {0.6, 0.8}, history[3] = {0.3, -0.2, 0.1}, D[3] = {0.4, -0.4, 0.25};
  const lamina::MaterialResponse r = lamina::evaluateMaterial(m, n, history, D, dtE);
  double etaEff, chi, etaSEff, chiS;
  maxwellFactors(m.eta, m.mu, dtE, &etaEff, &chi);
  maxwellFactors(m.etaS, m.mu * m.etaS / m.eta, dtE, &etaSEff, &chiS);
  EXPECT_NEAR(etaEff, 100 * 0.5 / (2 + 0.5), 1e-13);
  Matrix3 C;
  layeredViscous(etaEff, etaSEff, n, C);
  for (int i = 0; i < 3; ++i) {
    double s = history[i];
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(r.C[i][j], C[i][j], 1e-13);
      s += C[i][j] * D[j];
    }
    EXPECT_NEAR(r.history[i], history[i], 0.0);
    EXPECT_NEAR(r.stress[i], s, 1e-13);
  }
  EXPECT_NEAR(r.eta, etaEff, 1e-13);
  // Purely viscous (mu = 0) or no elastic step: the raw viscosities, whatever dt_e is.
  m.mu = 0;
  const lamina::MaterialResponse v = lamina::evaluateMaterial(m, n, nullptr, D, dtE);
  layeredViscous(m.eta, m.etaS, n, C);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(v.C[i][j], C[i][j], 1e-13);
  EXPECT_EQ(v.history[0], 0.0);
}
