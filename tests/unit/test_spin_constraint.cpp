// The couple-stress spin constraint (doc/theory.md §9): the Maxwell law holds the relative
// rotation whatever the elastic step, the viscous law of issue 14 lets it grow like 1/dt_e; and
// the clamped-layer critical load of the bending-aware load monitor (doc/theory.md §12) against
// an independent finite-difference solve.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "lamina/material_model.hpp"
#include "lamina/rheology.hpp"

using namespace lamina;

namespace {
// Paper case 3's layer: eta/eta_s = 100, relaxation time 1 in every mode, t = 0.024, P_bar = 1000.
Material caseThree(SpinConstraint law) {
  Material m;
  m.eta = 1000, m.etaS = 10, m.mu = 1000, m.thickness = 0.024, m.penalty = 1000;
  m.spinConstraint = law;
  selectLaw(m);
  return m;
}

// The relative rotation accumulated over [0, T] in steps dt_e = T / steps while the bending
// demands a constant multiplier (torque) lambda: each step the multiplier is
// lambda = 2 P (W^n + phi3) + chi_P lambda_old, so the relative spin is (lambda - history) / (2 P).
double relativeRotation(const Material &m, double lambda, double T, int steps) {
  const double dt = T / steps;
  double carried = 0, rotation = 0;
  for (int n = 0; n < steps; ++n) {
    MaterialPoint p{{0, 0}, 0};
    p.spinStress = &carried;
    const MaterialResponse r = evaluateMaterial(m, p, nullptr, 0.0, dt);
    rotation += dt * (lambda - r.penaltyHistory) / (2 * r.penalty);
    carried = lambda;
  }
  return rotation;
}
} // namespace

TEST(SpinConstraint, MaxwellElementHoldsTheRelativeRotationWhateverTheStep) {
  // A Maxwell element of viscosity P_bar eta_s and modulus P_bar mu_s under a constant torque:
  // rotation lambda / (2 G) + lambda T / (2 P_v), exactly, for every backward-Euler step.
  const Material m = caseThree(SpinConstraint::Maxwell);
  const double lambda = 3.0, T = 0.04, G = m.penalty * m.layerShearModulus(), Pv = m.penalty * m.etaS;
  for (int steps : {1, 2, 8, 64, 512}) EXPECT_NEAR(relativeRotation(m, lambda, T, steps), lambda / (2 * G) + lambda * T / (2 * Pv), 1e-15) << steps;
}

TEST(SpinConstraint, ViscousLawOfTheStepFadesAsTheStepShrinks) {
  // The issue-14 law: P = P_bar eta_s,eff without history, so the same torque turns the layers
  // against the director by lambda T (tau + dt_e) / (2 P_v dt_e): refining dt_e switches the
  // constraint off (the regression: this is why case3_cs/case4_cs did not converge in dt).
  const Material m = caseThree(SpinConstraint::Viscous);
  const double lambda = 3.0, T = 0.04, Pv = m.penalty * m.etaS, tau = m.etaS / m.layerShearModulus();
  double previous = 0;
  for (int steps : {1, 2, 8, 64, 512}) {
    const double dt = T / steps, rotation = relativeRotation(m, lambda, T, steps);
    EXPECT_NEAR(rotation, lambda * T * (tau + dt) / (2 * Pv * dt), 1e-12 * rotation) << steps;
    EXPECT_GT(rotation, 1.9 * previous);
    previous = rotation;
  }
}

TEST(SpinConstraint, ViscousMaterialsAndTheExactConstraint) {
  // Without elasticity both laws are the penalty P_bar eta_s with no history (Fig. 6b unchanged).
  for (SpinConstraint law : {SpinConstraint::Maxwell, SpinConstraint::Viscous}) {
    Material m = caseThree(law);
    m.mu = 0;
    selectLaw(m);
    double carried = 5;
    MaterialPoint p{{0, 0}, 0};
    p.spinStress = &carried;
    const MaterialResponse r = evaluateMaterial(m, p, nullptr, 0.0, 0.01);
    EXPECT_EQ(r.penalty, 1000 * 10.0);
    EXPECT_EQ(r.penaltyHistory, 0.0);
    EXPECT_FALSE(r.exactConstraint);
  }
  const MaterialResponse exact = evaluateMaterial(caseThree(SpinConstraint::Exact), MaterialPoint{{0, 0}, 0}, nullptr, 0.0, 0.01);
  EXPECT_TRUE(exact.exactConstraint);
  EXPECT_EQ(exact.penalty, 0.0);
  Material plain = caseThree(SpinConstraint::Exact);
  plain.thickness = 0;  // no couple stresses: no constraint at all
  selectLaw(plain);
  const MaterialResponse none = evaluateMaterial(plain, MaterialPoint{{0, 0}, 0}, nullptr, 0.0, 0.01);
  EXPECT_FALSE(none.exactConstraint);
  EXPECT_EQ(none.penalty, 0.0);
}

namespace {
// Independent check of the clamped-layer load: second-order finite differences of the energy
// int a psi''^2 + b psi'^2 + c psi^2 on [0, H] (psi = 0 at the ends, psi' = 0 by mirrored ghost
// points) on a fine grid (the clamps carry boundary layers of width ~ H / 200 in case 3), and the
// smallest P at which E0 - P E1 has a negative eigenvalue, found by bisection on the inertia (the
// negative pivots of an LDL^T factorisation of the pentadiagonal matrix; Sylvester's law).
struct Energy {
  double a, b, c;
};
using Band = std::vector<std::array<double, 5>>;  // row i: columns i-2 .. i+2
Band fdMatrix(const Energy &e, double H, int M) {
  const double h = H / M;
  const int n = M - 1;  // unknowns psi_1 .. psi_{M-1}
  Band A(n, {0, 0, 0, 0, 0});
  auto add = [&](const std::vector<std::pair<int, double>> &row, double w) {  // w (sum c_i psi_i)^2
    for (auto [i, ci] : row)
      for (auto [j, cj] : row)
        if (i >= 1 && i <= n && j >= 1 && j <= n) A[i - 1][j - i + 2] += w * ci * cj;
  };
  for (int i = 0; i <= M; ++i) {  // psi'' at node i (ghosts psi_{-1} = psi_1, psi_{M+1} = psi_{M-1})
    const int lo = i == 0 ? 1 : i - 1, hi = i == M ? M - 1 : i + 1;
    add({{lo, 1 / (h * h)}, {i, -2 / (h * h)}, {hi, 1 / (h * h)}}, e.a * h * (i == 0 || i == M ? 0.5 : 1.0));
    add({{i, 1.0}}, e.c * h);
  }
  for (int i = 0; i < M; ++i) add({{i, -1 / h}, {i + 1, 1 / h}}, e.b * h);
  return A;
}
int negativeEigenvalues(Band A) {
  const int n = (int)A.size();
  int negative = 0;
  for (int k = 0; k < n; ++k) {
    const double d = A[k][2];
    negative += d < 0;
    for (int i = k + 1; i < std::min(n, k + 3); ++i) {
      const double f = A[i][k - i + 2] / d;
      for (int j = k; j < std::min(n, k + 3); ++j) A[i][j - i + 2] -= f * A[k][j - k + 2];
    }
  }
  return negative;
}
double fdCriticalLoad(const rheology::LayerModuli &m, double H, double k, bool jaumann, int M) {
  const double k2 = k * k, Beff = 2 * m.penaltyModulus * m.bending / (2 * m.penaltyModulus + m.bending * k2);
  const Energy e0{m.muS, (4 * m.mu - 2 * m.muS) * k2, m.muS * k2 * k2 + Beff * k2 * k2 * k2};
  const Energy e1 = jaumann ? Energy{-0.5, 0, 0.5 * k2 * k2} : Energy{0, -k2, k2 * k2};  // the load's part, per unit P
  const Band A0 = fdMatrix(e0, H, M), A1 = fdMatrix(e1, H, M);
  auto unstable = [&](double P) {
    Band A = A0;
    for (size_t i = 0; i < A.size(); ++i)
      for (int d = 0; d < 5; ++d) A[i][d] -= P * A1[i][d];
    return negativeEigenvalues(A) > 0;
  };
  double lo = 0, hi = 1;
  while (!unstable(hi))
    if ((hi *= 2) > 1e15) return INFINITY;  // no clamped mode at this k is destabilised
  for (int it = 0; it < 40; ++it) (unstable(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}
// Richardson on M = 1000, 2000 (second order; finer grids lose the inertia to round-off: the
// psi'' entries grow like M^3).
double fdCriticalLoad(const rheology::LayerModuli &m, double H, double k, bool jaumann) {
  return (4 * fdCriticalLoad(m, H, k, jaumann, 2000) - fdCriticalLoad(m, H, k, jaumann, 1000)) / 3;
}
} // namespace

TEST(ClampedLayer, CriticalLoadAgreesWithFiniteDifferences) {
  // Case 3's elastic layer: mu = 1000, mu_s = 10, B = (mu - mu_s) t^2 / 3 (t = 0.024), spin
  // modulus P_bar mu_s = 1e4, beam thickness H = 0.12.
  const rheology::LayerModuli m{1000, 10, 990 * 0.024 * 0.024 / 3, 1e4};
  const double H = 0.12;
  for (bool jaumann : {false, true})
    for (double kH : {8.0, 20.0, 40.0}) {
      const double k = kH / H, exact = rheology::clampedLayerCriticalLoadAt(m, H, k, jaumann), fd = fdCriticalLoad(m, H, k, jaumann);
      EXPECT_NEAR(exact / fd, 1.0, 1e-4) << "k H " << kH << (jaumann ? " jaumann" : " director") << ": " << exact << " vs " << fd;
    }
  double k;
  const double Pc = rheology::clampedLayerCriticalLoad(m, H, false, &k);
  for (double kH : {4.0, 6.0, 10.0, 14.0, 30.0}) EXPECT_LE(Pc, rheology::clampedLayerCriticalLoadAt(m, H, kH / H, false) * (1 + 1e-12));
  EXPECT_NEAR(Pc / fdCriticalLoad(m, H, k, false), 1.0, 1e-4);
  EXPECT_GT(Pc, 100 * m.muS);  // the bending holds the layer far beyond mu_s (the unregularised load)
}

TEST(ClampedLayer, WithoutBendingTheInternalBucklingLoad) {
  // B = 0: the long waves go at mu_s (director rate) or 2 mu_s (Jaumann), Lambda = 1 of
  // internalBucklingRatio; a vanishing B approaches it from above.
  rheology::LayerModuli m{1000, 10, 0, 1e4};
  EXPECT_EQ(rheology::clampedLayerCriticalLoad(m, 0.12, false, nullptr), 10.0);
  EXPECT_EQ(rheology::clampedLayerCriticalLoad(m, 0.12, true, nullptr), 20.0);
  m.bending = 1e-9;
  const double small = rheology::clampedLayerCriticalLoad(m, 0.12, false, nullptr);
  EXPECT_GT(small, 10.0);
  EXPECT_LT(small, 10.5);
  // A stiffer spin constraint holds more: the exact constraint bounds the Maxwell element's load.
  const rheology::LayerModuli soft{1000, 10, 0.19, 1e3}, hard{1000, 10, 0.19, 1e8}, exact{1000, 10, 0.19, INFINITY};
  const double Ps = rheology::clampedLayerCriticalLoad(soft, 0.12, false, nullptr), Ph = rheology::clampedLayerCriticalLoad(hard, 0.12, false, nullptr),
               Pe = rheology::clampedLayerCriticalLoad(exact, 0.12, false, nullptr);
  EXPECT_LT(Ps, Ph);
  EXPECT_NEAR(Ph / Pe, 1.0, 1e-4);
}

TEST(KelvinVoigt, ParallelViscosityStiffensTheStepButIsNotStored) {
  // sigma = sigma_Maxwell + 2 eta_p D: the step's matrix gains 2 eta_p diag(1, 1, 1/2) and the
  // Schur scale eta_p; the stored (Maxwell) stress C_eff D + history is unchanged.
  Material m = caseThree(SpinConstraint::Maxwell);
  const double n[2] = {0.6, 0.8}, D[3] = {0.3, -0.3, 0.7}, old[3] = {2.0, -1.0, 0.5};
  MaterialPoint p{{0, 0}, 0};
  p.director = n;
  p.history = old;
  const MaterialResponse plain = evaluateMaterial(m, p, D, 0.0, 0.01);
  m.etaParallel = 3.5;
  const MaterialResponse kv = evaluateMaterial(m, p, D, 0.0, 0.01);
  const double Iv[3] = {1, 1, 0.5};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(kv.C[i][j] - plain.C[i][j], i == j ? 2 * 3.5 * Iv[i] : 0.0, 1e-12);
    EXPECT_EQ(kv.stress[i], plain.stress[i]);
    EXPECT_EQ(kv.history[i], plain.history[i]);
  }
  EXPECT_NEAR(kv.eta - plain.eta, 3.5, 1e-12);
  EXPECT_EQ(kv.penalty, plain.penalty);
}
