// The two-relaxation-time Maxwell law (chi_n != chi_s) against an independent integration of the
// continuous law. The step under test is the particles' own: carryStress (corotation by the spin),
// evaluateMaterial (effective layered C, mode-split history) and blendStress, with dt = dt_e. The
// reference shares none of it: the layered Maxwell law written with 2 x 2 tensors in the
// director frame t = (-n2, n1),
//   P_m S_rate / mu_m + P_m S / eta_m = 2 P_m D,  m = n (normal), s (layer-parallel shear),
//   P_s X = (t.X.n) (t n + n t),  P_n X = X - P_s X  (on deviators),
//   S_rate = dS/dt - W S + S W,  W = [[0, w], [-w, 0]],
// w the continuum spin (Jaumann) or the director's angular rate (director rate), and the director
// the unit normal of material lines, dm/dt = -L^T m, both integrated by RK4 on 20000 sub-steps.
// The backward-Euler step converges to it at first order in dt; a wrong split (reflected or
// swapped modes, a wrong chi) leaves an O(1) error.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "lamina/material_model.hpp"
#include "lamina/rheology.hpp"

namespace {

using Tensor = std::array<double, 4>;  // S00, S01, S10, S11

struct Law {
  double eta, etaS, mu, muS;
  bool jaumann;
  double L[2][2];
};

Tensor mul(const Tensor &a, const Tensor &b) {
  return {a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3], a[2] * b[0] + a[3] * b[2], a[2] * b[1] + a[3] * b[3]};
}

// Layer-parallel shear part of a symmetric tensor X: (t.X.n)(t n + n t).
Tensor shearPart(const Tensor &X, const double n[2]) {
  const double t[2] = {-n[1], n[0]};
  const double tXn = t[0] * (X[0] * n[0] + X[1] * n[1]) + t[1] * (X[2] * n[0] + X[3] * n[1]);
  return {2 * tXn * t[0] * n[0], tXn * (t[0] * n[1] + n[0] * t[1]), tXn * (t[1] * n[0] + n[1] * t[0]), 2 * tXn * t[1] * n[1]};
}

// Angular rate of the material normal m (dm/dt = -L^T m), as the spin w of W = [[0, w], [-w, 0]].
double normalSpin(const double L[2][2], const double n[2]) {
  const double dn[2] = {-(L[0][0] * n[0] + L[1][0] * n[1]), -(L[0][1] * n[0] + L[1][1] * n[1])};
  return -(n[0] * dn[1] - n[1] * dn[0]);
}

// Right-hand side of the continuous law for the state (S, n).
void rate(const Law &law, const Tensor &S, const double n[2], Tensor &dS, double dn[2]) {
  const Tensor D = {law.L[0][0], 0.5 * (law.L[0][1] + law.L[1][0]), 0.5 * (law.L[0][1] + law.L[1][0]), law.L[1][1]};
  const double w = law.jaumann ? 0.5 * (law.L[0][1] - law.L[1][0]) : normalSpin(law.L, n);
  const Tensor W = {0, w, -w, 0};
  const Tensor Ds = shearPart(D, n), Ss = shearPart(S, n);
  const Tensor WS = mul(W, S), SW = mul(S, W);
  for (int i = 0; i < 4; ++i) {
    const double Dn = D[i] - Ds[i], Sn = S[i] - Ss[i];
    const double objective = law.mu * (2 * Dn - Sn / law.eta) + law.muS * (2 * Ds[i] - Ss[i] / law.etaS);
    dS[i] = objective + WS[i] - SW[i];
  }
  dn[0] = -(law.L[0][0] * n[0] + law.L[1][0] * n[1]);
  dn[1] = -(law.L[0][1] * n[0] + law.L[1][1] * n[1]);
}

void normalise(double n[2]) {
  const double l = std::hypot(n[0], n[1]);
  n[0] /= l, n[1] /= l;
}

// RK4 of the continuous law from (S, n) over time T in `steps` steps (stress optional).
void integrate(const Law &law, Tensor *S, double n[2], double T, int steps) {
  const double h = T / steps;
  Tensor zero{0, 0, 0, 0};
  Tensor &s = S ? *S : zero;
  for (int k = 0; k < steps; ++k) {
    Tensor k1, k2, k3, k4, s2, s3, s4;
    double d1[2], d2[2], d3[2], d4[2], n2[2], n3[2], n4[2];
    rate(law, s, n, k1, d1);
    for (int i = 0; i < 4; ++i) s2[i] = s[i] + 0.5 * h * k1[i];
    for (int i = 0; i < 2; ++i) n2[i] = n[i] + 0.5 * h * d1[i];
    normalise(n2);
    rate(law, s2, n2, k2, d2);
    for (int i = 0; i < 4; ++i) s3[i] = s[i] + 0.5 * h * k2[i];
    for (int i = 0; i < 2; ++i) n3[i] = n[i] + 0.5 * h * d2[i];
    normalise(n3);
    rate(law, s3, n3, k3, d3);
    for (int i = 0; i < 4; ++i) s4[i] = s[i] + h * k3[i];
    for (int i = 0; i < 2; ++i) n4[i] = n[i] + h * d3[i];
    normalise(n4);
    rate(law, s4, n4, k4, d4);
    for (int i = 0; i < 4; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    for (int i = 0; i < 2; ++i) n[i] += h / 6 * (d1[i] + 2 * d2[i] + 2 * d3[i] + d4[i]);
    normalise(n);
  }
}

// Director-frame components: a = (S_tt - S_nn) / 2 (normal mode), b = S_tn (layer-shear mode).
void frame(const double s[3], const double n[2], double *a, double *b) {
  const double t[2] = {-n[1], n[0]};
  auto quad = [s](const double u[2], const double v[2]) { return s[0] * u[0] * v[0] + s[2] * (u[0] * v[1] + u[1] * v[0]) + s[1] * u[1] * v[1]; };
  *a = 0.5 * (quad(t, t) - quad(n, n));
  *b = quad(t, n);
}

// The particles' step N times with dt = dt_e = T / N; the director between steps from the same
// RK4 (its own code path, Particles::move, is checked in tests/mpi/rotation_advection.py).
void particleSteps(const Law &law, double theta0, double T, int N, double s[3], double n[2]) {
  lamina::Material m;
  m.eta = law.eta, m.etaS = law.etaS, m.mu = law.mu, m.muS = law.muS;
  lamina::selectLaw(m);
  const double dt = T / N, D[3] = {law.L[0][0], law.L[1][1], law.L[0][1] + law.L[1][0]};
  n[0] = -std::sin(theta0), n[1] = std::cos(theta0);
  s[0] = s[1] = s[2] = 0;
  for (int k = 0; k < N; ++k) {
    const double spin = law.jaumann ? lamina::rheology::continuumSpin(law.L) : lamina::rheology::directorSpin(law.L, n);
    double carried[3];
    lamina::carryStress(s, spin, dt, carried);
    lamina::MaterialPoint p{{0, 0}, 0};
    p.director = n, p.history = carried;
    lamina::blendStress(lamina::evaluateMaterial(m, p, D, 0, dt), carried, dt, dt, s);
    integrate(law, nullptr, n, dt, 200);
  }
}

} // namespace

TEST(MaxwellModes, DirectorSpinIsTheMaterialNormalsRate) {
  const double L[2][2] = {{0.3, 0.5}, {-0.2, -0.3}};
  for (double th : {0.0, 0.4, 1.3, 2.5}) {
    const double n[2] = {-std::sin(th), std::cos(th)};
    EXPECT_NEAR(lamina::rheology::directorSpin(L, n), normalSpin(L, n), 1e-14) << th;
  }
}

// Two relaxation times (eta/mu = 2, eta_s/mu_s = 0.5), a shear with stretching (not nilpotent:
// the director turns), four initial director angles, both stress rates: every component
// converges to the continuous law at first order (errors 0.3-7% at 60 steps), and the Richardson
// value of each mode, 2 x(dt) - x(2 dt), agrees to 2e-3 (measured 1e-6 to 4.4e-4).
TEST(MaxwellModes, TwoRelaxationTimesConvergeToTheContinuousLaw) {
  const double T = 3.0;
  for (bool jaumann : {false, true})
    for (double theta0 : {0.3, 1.0, 1.8, 2.6}) {
      const Law law{100, 10, 50, 20, jaumann, {{0.1, 0.8}, {0.0, -0.1}}};
      Tensor S{0, 0, 0, 0};
      double nRef[2] = {-std::sin(theta0), std::cos(theta0)};
      integrate(law, &S, nRef, T, 20000);
      const double ref[3] = {S[0], S[3], S[1]};
      double aRef, bRef;
      frame(ref, nRef, &aRef, &bRef);
      const double scale = std::max(std::fabs(aRef), std::fabs(bRef));
      ASSERT_GT(std::fabs(aRef), 1.0);  // both modes carry stress
      ASSERT_GT(std::fabs(bRef), 2.0);
      double errors[3], modes[3][2];
      const int Ns[3] = {60, 120, 240};
      for (int r = 0; r < 3; ++r) {
        double s[3], n[2];
        particleSteps(law, theta0, T, Ns[r], s, n);
        frame(s, n, &modes[r][0], &modes[r][1]);
        double e = std::max(std::fabs(modes[r][0] - aRef), std::fabs(modes[r][1] - bRef));
        for (int i = 0; i < 3; ++i) e = std::max(e, std::fabs(s[i] - ref[i]));
        EXPECT_NEAR(s[0] + s[1], 0, 1e-12);
        errors[r] = e / scale;
      }
      // First order: the Richardson value 2 x(dt) - x(2 dt) of each mode is second order.
      const double aR = 2 * modes[2][0] - modes[1][0], bR = 2 * modes[2][1] - modes[1][1];
      EXPECT_NEAR(aR, aRef, 2e-3 * std::fabs(aRef)) << "normal mode, jaumann " << jaumann << " theta0 " << theta0;
      EXPECT_NEAR(bR, bRef, 2e-3 * std::fabs(bRef)) << "layer-shear mode, jaumann " << jaumann << " theta0 " << theta0;
      const double slope1 = std::log2(errors[0] / errors[1]), slope2 = std::log2(errors[1] / errors[2]);
      EXPECT_GT(slope1, 0.85) << "jaumann " << jaumann << " theta0 " << theta0 << " errors " << errors[0] << " " << errors[1] << " " << errors[2];
      EXPECT_LT(slope1, 1.15);
      EXPECT_GT(slope2, 0.85);
      EXPECT_LT(slope2, 1.15);
    }
}

// The same law with chi_n = chi_s (mu_s = mu eta_s / eta): the split and the shortcut agree, so
// the two-time answer above is not the one-time answer in disguise.
TEST(MaxwellModes, TwoTimesDifferFromOneTime) {
  const Law two{100, 10, 50, 20, false, {{0.1, 0.8}, {0.0, -0.1}}}, one{100, 10, 50, 5, false, {{0.1, 0.8}, {0.0, -0.1}}};
  double s2[3], s1[3], n[2];
  particleSteps(two, 1.0, 3.0, 240, s2, n);
  particleSteps(one, 1.0, 3.0, 240, s1, n);
  double a2, b2, a1, b1;
  frame(s2, n, &a2, &b2);
  frame(s1, n, &a1, &b1);
  EXPECT_GT(std::fabs(b2 - b1), 0.2 * std::fabs(b1));
}
