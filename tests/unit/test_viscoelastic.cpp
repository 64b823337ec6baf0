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

namespace {
// The material state of one point: director, carried stress, bending moment.
lamina::MaterialPoint state(const double *n, const double *carried, const double *moment = nullptr) {
  lamina::MaterialPoint p{{0, 0}, 0};
  p.director = n, p.history = carried, p.coupleStress = moment;
  return p;
}
// R s R^T with R = [[c, -sn], [sn, c]], th = -angle (dR/dt = W R, W = [[0, w], [-w, 0]]).
void rotatedByMatrix(const double s[3], double angle, double out[3]) {
  const double c = std::cos(-angle), sn = std::sin(-angle);
  const double R[2][2] = {{c, -sn}, {sn, c}}, S[2][2] = {{s[0], s[2]}, {s[2], s[1]}};
  double RS[2][2] = {{0}}, RSRt[2][2] = {{0}};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) RS[i][j] += R[i][k] * S[k][j];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) RSRt[i][j] += RS[i][k] * R[j][k];
  out[0] = RSRt[0][0], out[1] = RSRt[1][1], out[2] = RSRt[0][1];
}
} // namespace

TEST(Maxwell, StressRotationIsExact) {
  const double s[3] = {1.3, -0.4, 0.7};
  for (double angle : {1e-4, 0.3, 2.0}) {
    double out[3], ref[3];
    rotateStress(s, angle, out);
    rotatedByMatrix(s, angle, ref);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], ref[i], 1e-14);
    EXPECT_NEAR(out[0] + out[1], s[0] + s[1], 1e-14);  // trace kept
  }
  // First order: s + dt (W s - s W) = (s11 + 2 w dt s12, s22 - 2 w dt s12, s12 + w dt (s22 - s11)).
  const double a = 1e-5;
  double out[3];
  rotateStress(s, a, out);
  EXPECT_NEAR(out[0], s[0] + 2 * a * s[2], 1e-9);
  EXPECT_NEAR(out[2], s[2] + a * (s[1] - s[0]), 1e-9);
}

TEST(Maxwell, StressRotationDerivative) {
  const double s[3] = {1.3, -0.4, 0.7}, a = 0.37, h = 1e-6;
  double d[3], plus[3], minus[3];
  rotateStressDerivative(s, a, d);
  rotateStress(s, a + h, plus);
  rotateStress(s, a - h, minus);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(d[i], (plus[i] - minus[i]) / (2 * h), 1e-9);
}

TEST(Maxwell, CarriedStressIsDeviatoric) {
  const double s[3] = {1.3, -0.4, 0.7};
  double carried[3];
  lamina::carryStress(s, 0.8, 0.1, carried);
  EXPECT_NEAR(carried[0] + carried[1], 0, 1e-15);
  double ref[3];
  rotatedByMatrix(s, 0.08, ref);
  EXPECT_NEAR(carried[0] - carried[1], ref[0] - ref[1], 1e-14);
  EXPECT_NEAR(carried[2], ref[2], 1e-14);
}

// Frame indifference of the whole step, with dt < dt_e (the blended update): a homogeneous pure
// shear D0 of a layered Maxwell material (n = (0, 1) along the compression axis, so the
// director does not turn), and the same flow seen from a frame turning at rate Omega: velocity
// gradient Q D0 Q^T + Omega J, director Q n, Q = exp(Omega t J). The stress of the turning copy
// must be Q s Q^T of the original's at every step, to round-off. Rotating the carried stress at
// chi Omega instead (the earlier blend, chi = alpha/(alpha + dt_e)) misses by ~(1 - chi) Omega t.
TEST(Maxwell, BlendedStepIsFrameIndifferent) {
  lamina::Material m;
  m.eta = 10, m.etaS = 2, m.mu = 5;
  lamina::selectLaw(m);
  const double dtE = 0.4, dt = 0.05, omega = 0.7, e = 0.3;
  const double D0[3] = {e, -e, 0};
  double s0[3] = {0, 0, 0}, s1[3] = {0, 0, 0};
  double worst = 0, scale = 0;
  for (int step = 1; step <= 60; ++step) {
    const double t = step * dt;
    // Original: no spin, n = (0, 1).
    const double n0[2] = {0, 1};
    double c0[3];
    lamina::carryStress(s0, 0.0, dt, c0);
    lamina::blendStress(lamina::evaluateMaterial(m, state(n0, c0), D0, 0, dtE), c0, dt, dtE, s0);
    // Turning copy at time t: D = Q D0 Q^T (the Voigt D rotates as a stress with a halved
    // shear), n = Q n0, spin omega.
    double Dq[3], Dt[3] = {D0[0], D0[1], 0.5 * D0[2]};
    rotateStress(Dt, omega * t, Dq);
    const double D1[3] = {Dq[0], Dq[1], 2 * Dq[2]};
    const double n1[2] = {n0[0] * std::cos(omega * t) + n0[1] * std::sin(omega * t), -n0[0] * std::sin(omega * t) + n0[1] * std::cos(omega * t)};
    // The spin the particles use: the director spin of L = D + W, W_12 = omega.
    const double L1[2][2] = {{Dq[0], Dq[2] + omega}, {Dq[2] - omega, Dq[1]}};
    const double spin = directorSpin(L1, n1);
    EXPECT_NEAR(spin, omega, 1e-14);
    double c1[3];
    lamina::carryStress(s1, spin, dt, c1);
    lamina::blendStress(lamina::evaluateMaterial(m, state(n1, c1), D1, 0, dtE), c1, dt, dtE, s1);
    double expect[3];
    rotateStress(s0, omega * t, expect);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::fabs(s1[i] - expect[i])), scale = std::max(scale, std::fabs(expect[i]));
  }
  EXPECT_GT(scale, 0.1);
  EXPECT_LT(worst / scale, 1e-13);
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
// C, the history chi s_hat of the carried stress, and the updated stress C D + history.
TEST(MaterialModel, EntryPointGivesEffectiveTensorHistoryAndStress) {
  lamina::Material m;
  m.eta = 100, m.etaS = 10, m.mu = 50;  // mu_s follows eta_s / eta: the same relaxation time
  lamina::selectLaw(m);
  const double dtE = 0.5, n[2] = {0.6, 0.8}, history[3] = {0.25, -0.25, 0.1}, D[3] = {0.4, -0.4, 0.25};
  const lamina::MaterialResponse r = lamina::evaluateMaterial(m, state(n, history), D, 0, dtE);
  double etaEff, chi, etaSEff, chiS;
  maxwellFactors(m.eta, m.mu, dtE, &etaEff, &chi);
  maxwellFactors(m.etaS, m.mu * m.etaS / m.eta, dtE, &etaSEff, &chiS);
  EXPECT_NEAR(etaEff, 100 * 0.5 / (2 + 0.5), 1e-13);
  Matrix3 C;
  layeredViscous(etaEff, etaSEff, n, C);
  for (int i = 0; i < 3; ++i) {
    double s = chi * history[i];
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(r.C[i][j], C[i][j], 1e-13);
      s += C[i][j] * D[j];
    }
    EXPECT_NEAR(r.history[i], chi * history[i], 1e-15);  // equal relaxation times: chi s_hat
    EXPECT_NEAR(r.stress[i], s, 1e-13);
  }
  EXPECT_NEAR(r.eta, etaEff, 1e-13);
  // Purely viscous (mu = 0) or no elastic step: the raw viscosities, whatever dt_e is.
  m.mu = 0;
  lamina::selectLaw(m);
  const lamina::MaterialResponse v = lamina::evaluateMaterial(m, state(n, nullptr), D, 0, dtE);
  layeredViscous(m.eta, m.etaS, n, C);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(v.C[i][j], C[i][j], 1e-13);
  EXPECT_EQ(v.history[0], 0.0);
}

// Bending of the couple-stress layers (paper eq. 29, C.6, C.7): B = (eta - eta_s) t^2 / 3, made
// visco-elastic by the same backward-Euler split as the stress modes, so with one relaxation time
// B_eff = (eta_eff - eta_s,eff) t^2 / 3; at constant curvature rate the moment reaches B kappa as
// 1 - chi^n, like the stress of ve_buildup.
TEST(MaterialModel, BendingIsTheViscoElasticModeEtaMinusEtaS) {
  lamina::Material m;
  m.eta = 100, m.etaS = 10, m.mu = 50, m.thickness = 0.3;
  lamina::selectLaw(m);
  const double dtE = 0.5, plate = 0.3 * 0.3 / 3, n[2] = {0, 1}, kappa = 0.2;
  const lamina::LawModes mm = lamina::lawModes(m, lamina::MaterialPoint{}, dtE);
  EXPECT_NEAR(mm.bending, (mm.eta - mm.etaS) * plate, 1e-13);
  EXPECT_NEAR(mm.chiB, mm.chiN, 1e-15);
  double moment = 0;
  for (int k = 1; k <= 30; ++k) {
    const lamina::MaterialResponse r = lamina::evaluateMaterial(m, state(n, nullptr, &moment), nullptr, kappa, dtE);
    EXPECT_NEAR(r.bending, mm.bending, 0.0);
    moment = lamina::blendScalar(r.coupleStress, moment, dtE, dtE);
    EXPECT_NEAR(moment, (m.eta - m.etaS) * plate * kappa * (1 - std::pow(mm.chiN, k)), 1e-13);
  }
  // Viscous, or no couple stresses: B from the raw viscosities, or zero.
  m.mu = 0;
  lamina::selectLaw(m);
  EXPECT_NEAR(lamina::lawModes(m, lamina::MaterialPoint{}, dtE).bending, 90 * plate, 1e-13);
  EXPECT_EQ(lamina::lawModes(m, lamina::MaterialPoint{}, dtE).chiB, 0.0);
  m.thickness = 0;
  lamina::selectLaw(m);
  EXPECT_EQ(lamina::lawModes(m, lamina::MaterialPoint{}, dtE).bending, 0.0);
}

// The internal-buckling load ratio is where the Maxwell step loses its stiffness against a shear
// wave along the layering, v = n sin(k t.x): the layer-frame shear stress of the step's linear
// response (viscous C D plus the corotation of the carried stress, split by mode) is
// eta_s,eff k (1 - Lambda). Built from the step's own pieces, for both spins, a tilted layering
// and a stress with a shear part; compression along the layers only.
TEST(Maxwell, InternalBucklingRatioIsWhereTheStepLosesShearStiffness) {
  const double eta = 100, etaS = 4, mu = 50, muS = 2, dtE = 0.01, k = 3;
  double etaEff, chiN, etaSEff, chiS;
  maxwellFactors(eta, mu, dtE, &etaEff, &chiN);
  maxwellFactors(etaS, muS, dtE, &etaSEff, &chiS);
  const double theta = 0.4, n[2] = {-std::sin(theta), std::cos(theta)}, t[2] = {n[1], -n[0]};
  Matrix3 C;
  layeredViscous(etaEff, etaSEff, n, C);
  for (bool jaumann : {false, true})
    for (double stt : {-3.0, -0.7, 0.0, 1.5})
      for (double stn : {0.0, 0.8}) {
        // s = stt (t t - n n) + stn (t n + n t), deviatoric, in global components.
        const double s[3] = {stt * (t[0] * t[0] - n[0] * n[0]) + 2 * stn * t[0] * n[0], stt * (t[1] * t[1] - n[1] * n[1]) + 2 * stn * t[1] * n[1],
                             stt * (t[0] * t[1] - n[0] * n[1]) + stn * (t[0] * n[1] + n[0] * t[1])};
        // L_ij = k n_i t_j at the wave's zero crossing: D = k (n t + t n) / 2.
        const double L[2][2] = {{k * n[0] * t[0], k * n[0] * t[1]}, {k * n[1] * t[0], k * n[1] * t[1]}};
        const double strainRate[3] = {L[0][0], L[1][1], L[0][1] + L[1][0]};
        const double spin = jaumann ? continuumSpin(L) : directorSpin(L, n);
        double dRot[3], corotation[3], response[3];
        rotateStressDerivative(s, 0.0, dRot);
        for (double &c : dRot) c *= dtE * spin;
        historyStress(dRot, n, chiN, chiS, corotation);
        for (int i = 0; i < 3; ++i) response[i] = C[i][0] * strainRate[0] + C[i][1] * strainRate[1] + C[i][2] * strainRate[2] + corotation[i];
        const double shear = t[0] * n[0] * response[0] + t[1] * n[1] * response[1] + (t[0] * n[1] + t[1] * n[0]) * response[2];
        const double lambda = internalBucklingRatio(s, n, muS, jaumann);
        EXPECT_NEAR(shear / (etaSEff * k), 1 - (stt < 0 ? lambda : -(jaumann ? 0.5 : 1.0) * 2 * stt / muS), 1e-12)
            << "jaumann " << jaumann << " stt " << stt << " stn " << stn;
        if (stt >= 0) EXPECT_EQ(lambda, 0.0);  // tension along the layers stiffens: no buckling
        else EXPECT_NEAR(lambda, (jaumann ? 0.5 : 1.0) * (-2 * stt) / muS, 1e-12);
      }
}
