// The dimension-generic viscous algebra (include/lamina/voigt.hpp) against the tensor form of the
// layered law, the 2-D closed forms, and closed forms in 3-D: a layered slab in simple shear with
// its normal tilted out of the shear plane, and the material normal after a shear strain of 3.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/rheology.hpp"
#include "lamina/voigt.hpp"

using lamina::rheology::Voigt;
using V3 = Voigt<3>;

namespace {
void unitNormal(double theta, double phi, double n[3]) {
  n[0] = std::sin(theta) * std::cos(phi), n[1] = std::cos(theta), n[2] = std::sin(theta) * std::sin(phi);
}
void apply(const V3::Matrix C, const double D[6], double s[6]) {
  for (int I = 0; I < 6; ++I) {
    s[I] = 0;
    for (int J = 0; J < 6; ++J) s[I] += C[I][J] * D[J];
  }
}
} // namespace

TEST(Voigt, ThreeDLayeredLawIsTheTensorForm) {
  // s = 2 eta D - 2 (eta - eta_s) (n (x) Dn + Dn (x) n - 2 (n . Dn) n (x) n), evaluated as tensors.
  const double eta = 7, etaS = 0.3;
  for (auto [theta, phi] : {std::pair{0.3, 0.0}, {1.1, 0.7}, {2.0, -2.4}, {0.0, 0.0}}) {
    double n[3];
    unitNormal(theta, phi, n);
    const double Dt[3][3] = {{0.4, 0.13, -0.21}, {0.13, -0.9, 0.37}, {-0.21, 0.37, 0.5}};
    double D[6], s[6], T[3][3], Dn[3] = {0, 0, 0}, nDn = 0;
    V3::fromTensor(Dt, true, D);
    V3::Matrix C;
    V3::layeredViscous(eta, etaS, n, C);
    apply(C, D, s);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Dn[i] += Dt[i][j] * n[j];
    for (int i = 0; i < 3; ++i) nDn += n[i] * Dn[i];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) T[i][j] = 2 * eta * Dt[i][j] - 2 * (eta - etaS) * (n[i] * Dn[j] + Dn[i] * n[j] - 2 * nDn * n[i] * n[j]);
    double expect[6];
    V3::fromTensor(T, false, expect);
    for (int I = 0; I < 6; ++I) EXPECT_NEAR(s[I], expect[I], 1e-13) << theta << " " << phi << " " << I;
    // C is symmetric (a viscous potential).
    for (int I = 0; I < 6; ++I)
      for (int J = 0; J < 6; ++J) EXPECT_NEAR(C[I][J], C[J][I], 1e-15 * 2 * eta);  // round-off of entries of order 2 eta
  }
}

TEST(Voigt, ThreeDModes) {
  // Shear along the planes normal to n sees eta_s for every direction t in them; a stretch with n
  // as a principal direction sees eta.
  const double eta = 5, etaS = 0.5;
  double n[3];
  unitNormal(0.8, 0.4, n);
  const double a[3] = {1, 0, 0}, b[3] = {0, 0, 1};
  double t1[3], t2[3];  // two directions in the plane: Gram-Schmidt
  for (auto [src, dst] : {std::pair{a, t1}, {b, t2}}) {
    double d = 0;
    for (int i = 0; i < 3; ++i) d += src[i] * n[i];
    double len = 0;
    for (int i = 0; i < 3; ++i) dst[i] = src[i] - d * n[i], len += dst[i] * dst[i];
    for (int i = 0; i < 3; ++i) dst[i] /= std::sqrt(len);
  }
  V3::Matrix C;
  V3::layeredViscous(eta, etaS, n, C);
  for (const double *t : {t1, t2}) {
    double Dt[3][3], D[6], s[6], st[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Dt[i][j] = 0.5 * (n[i] * t[j] + t[i] * n[j]);
    V3::fromTensor(Dt, true, D);
    apply(C, D, s);
    V3::toTensor(s, false, st);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(st[i][j], 2 * etaS * Dt[i][j], 1e-14);
  }
  // Stretch along n against the plane: D = n n - (I - n n) / 2 (traceless).
  double Dt[3][3], D[6], s[6], st[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Dt[i][j] = n[i] * n[j] - 0.5 * ((i == j) - n[i] * n[j]);
  V3::fromTensor(Dt, true, D);
  apply(C, D, s);
  V3::toTensor(s, false, st);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(st[i][j], 2 * eta * Dt[i][j], 1e-13);
}

TEST(Voigt, SimpleShearOfASlabTiltedOutOfTheShearPlane) {
  // v = (g y, 0, 0): s_xy = g [eta - (eta - eta_s)(n_x^2 + n_y^2 - 4 n_x^2 n_y^2)], worked by hand
  // from the tensor form; n = e_y: eta_s g (shear along the layers), n = e_z: eta g.
  const double eta = 100, etaS = 1, g = 0.8;
  for (auto [theta, phi] : {std::pair{0.0, 0.0}, {0.5, 1.2}, {1.0, 0.6}, {M_PI / 2, M_PI / 2}}) {
    double n[3];
    unitNormal(theta, phi, n);
    const double D[6] = {0, 0, 0, 0, 0, g};
    V3::Matrix C;
    V3::layeredViscous(eta, etaS, n, C);
    double s[6];
    apply(C, D, s);
    const double nx2 = n[0] * n[0], ny2 = n[1] * n[1];
    EXPECT_NEAR(s[5], g * (eta - (eta - etaS) * (nx2 + ny2 - 4 * nx2 * ny2)), 1e-12) << theta;
  }
  double n[3];
  unitNormal(0, 0, n);  // e_y
  V3::Matrix C;
  V3::layeredViscous(eta, etaS, n, C);
  EXPECT_NEAR(C[5][5] * g, etaS * g, 1e-12);
}

TEST(Voigt, InPlaneThreeDEqualsTheTwoDClosedForms) {
  // A normal in the x-y plane: the in-plane block (11, 22, 12) of the 3-D law is the 2-D law.
  const int in[3] = {0, 1, 5};
  for (double a : {0.0, 0.3, 1.2, 2.9}) {
    const double n2[2] = {std::sin(a), std::cos(a)}, n3[3] = {n2[0], n2[1], 0};
    lamina::rheology::Matrix3 L2;
    lamina::rheology::layerProjector(n2, L2);
    V3::Matrix L3;
    V3::layerProjector(n3, L3);
    for (int I = 0; I < 3; ++I)
      for (int J = 0; J < 3; ++J) EXPECT_NEAR(L3[in[I]][in[J]], L2[I][J], 1e-15) << a;
  }
  // Invariants: plane strain and simple shear as in 2-D; the 3-D deviator removes trace / 3.
  const double D2[3] = {0.3, -0.3, 0.8}, D3[6] = {0.3, -0.3, 0, 0, 0, 0.8};
  EXPECT_NEAR(V3::strainRateInvariant(D3), lamina::rheology::strainRateInvariant(D2), 1e-15);
  const double axial[6] = {1, -0.5, -0.5, 0, 0, 0};  // uniaxial: e_II = sqrt(3) / 2
  EXPECT_NEAR(V3::strainRateInvariant(axial), std::sqrt(3.0) / 2, 1e-15);
  double dev[6];
  const double s[6] = {3, 1, 2, 0.5, -0.5, 0.25};
  V3::deviator(s, dev);
  EXPECT_NEAR(dev[0] + dev[1] + dev[2], 0, 1e-15);
  EXPECT_EQ(dev[3], 0.5);
}

TEST(Voigt, MaterialNormalInThreeDSimpleShear) {
  // v = (g y, 0, 0): a material plane's normal goes as F^-T m0 = (m0x, m0y - gamma m0x, m0z).
  // RK4 of m_dot = -L^T m is exact here (L^T nilpotent); after gamma = 3 the director, normalised,
  // equals the closed form.
  const double g = 1.5, T = 2.0;  // gamma = 3
  const double L[3][3] = {{0, g, 0}, {0, 0, 0}, {0, 0, 0}};
  double m[3];
  unitNormal(0.7, 0.9, m);
  const double m0[3] = {m[0], m[1], m[2]};
  const int steps = 20;
  const double dt = T / steps;
  for (int k = 0; k < steps; ++k) {
    double k1[3], k2[3], k3[3], k4[3], y[3];
    V3::materialNormalRate(L, m, k1);
    for (int i = 0; i < 3; ++i) y[i] = m[i] + 0.5 * dt * k1[i];
    V3::materialNormalRate(L, y, k2);
    for (int i = 0; i < 3; ++i) y[i] = m[i] + 0.5 * dt * k2[i];
    V3::materialNormalRate(L, y, k3);
    for (int i = 0; i < 3; ++i) y[i] = m[i] + dt * k3[i];
    V3::materialNormalRate(L, y, k4);
    for (int i = 0; i < 3; ++i) m[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  const double expect[3] = {m0[0], m0[1] - g * T * m0[0], m0[2]};
  const double a = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]), b = std::sqrt(expect[0] * expect[0] + expect[1] * expect[1] + expect[2] * expect[2]);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m[i] / a, expect[i] / b, 1e-14);
  EXPECT_GT(std::fabs(expect[1] / b - m0[1]), 0.1);  // the director has turned
}

namespace {
void dirRate3(const double L[3][3], const double n[3], double ndot[3]) {
  // Paper eq. (1): n_dot = -L^T n + (n . D n) n.
  double nDn = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) nDn += n[i] * 0.5 * (L[i][j] + L[j][i]) * n[j];
  for (int j = 0; j < 3; ++j) {
    ndot[j] = nDn * n[j];
    for (int i = 0; i < 3; ++i) ndot[j] -= L[i][j] * n[i];
  }
}
// exp(M) by its Taylor series (40 terms: |M| < 2 here), independent of Rodrigues' formula.
void expSeries(const double M[3][3], double E[3][3]) {
  double term[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) E[i][j] = term[i][j];
  for (int k = 1; k < 40; ++k) {
    double next[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) next[i][j] += term[i][l] * M[l][j] / k;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) term[i][j] = next[i][j], E[i][j] += term[i][j];
  }
}
} // namespace

TEST(Voigt, ThreeDDirectorSpinTurnsTheDirectorAsEquationOne) {
  const double L[3][3] = {{0.3, 1.1, -0.4}, {0.2, -0.5, 0.7}, {-0.6, 0.35, 0.2}};
  double n[3];
  unitNormal(0.9, -0.6, n);
  double W[3][3], ndot[3];
  V3::directorSpin(L, n, W);
  dirRate3(L, n, ndot);
  for (int i = 0; i < 3; ++i) {
    const double Wn = W[i][0] * n[0] + W[i][1] * n[1] + W[i][2] * n[2];
    EXPECT_NEAR(Wn, ndot[i], 1e-14);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(W[i][j], -W[j][i], 1e-15);
  }
  // In-plane flow and director: W^n_12 and W_12 are the 2-D spins.
  const double L2[2][2] = {{0.3, 1.1}, {0.2, -0.3}}, L3[3][3] = {{0.3, 1.1, 0}, {0.2, -0.3, 0}, {0, 0, 0}}, n2[2] = {0.6, 0.8}, n3[3] = {0.6, 0.8, 0};
  V3::directorSpin(L3, n3, W);
  EXPECT_NEAR(W[0][1], lamina::rheology::directorSpin(L2, n2), 1e-15);
  V3::continuumSpin(L3, W);
  EXPECT_NEAR(W[0][1], lamina::rheology::continuumSpin(L2), 1e-15);
}

TEST(Voigt, ThreeDCorotationIsTheExactRotation) {
  // R s R^T with R = exp(W dt) against the exponential's series; the in-plane case is the 2-D
  // closed form; a rotation and its inverse give the stress back.
  const double W[3][3] = {{0, 0.7, -0.3}, {-0.7, 0, 0.5}, {0.3, -0.5, 0}}, dt = 1.3;
  const double s[6] = {1.0, -0.4, 0.25, 0.3, -0.6, 0.8};
  double out[6];
  V3::rotateStress(s, W, dt, out);
  double M[3][3], R[3][3], S[3][3], T[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M[i][j] = W[i][j] * dt;
  expSeries(M, R);
  V3::toTensor(s, false, S);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) T[i][j] += R[i][k] * S[k][l] * R[j][l];
  double expect[6];
  V3::fromTensor(T, false, expect);
  for (int I = 0; I < 6; ++I) EXPECT_NEAR(out[I], expect[I], 1e-13) << I;
  const double minus[3][3] = {{0, -0.7, 0.3}, {0.7, 0, -0.5}, {-0.3, 0.5, 0}};
  double back[6];
  V3::rotateStress(out, minus, dt, back);
  for (int I = 0; I < 6; ++I) EXPECT_NEAR(back[I], s[I], 1e-14);
  const double Wp[3][3] = {{0, 0.45, 0}, {-0.45, 0, 0}, {0, 0, 0}}, sp[6] = {1.0, -0.4, 0.25, 0, 0, 0.8}, s2[3] = {1.0, -0.4, 0.8};
  double op[6], o2[3];
  V3::rotateStress(sp, Wp, dt, op);
  lamina::rheology::rotateStress(s2, 0.45 * dt, o2);
  EXPECT_NEAR(op[0], o2[0], 1e-14);
  EXPECT_NEAR(op[1], o2[1], 1e-14);
  EXPECT_NEAR(op[5], o2[2], 1e-14);
  EXPECT_NEAR(op[2], 0.25, 1e-15);
  const double tiny[3][3] = {{0, 1e-7, 0}, {-1e-7, 0, 2e-7}, {0, -2e-7, 0}};  // the series branch
  V3::rotateStress(s, tiny, 1.0, out);
  for (int I = 0; I < 6; ++I) EXPECT_NEAR(out[I], s[I], 1e-6);
}

TEST(Voigt, ThreeDHistorySplitsTheLayerShearMode) {
  double n[3];
  unitNormal(1.2, 0.4, n);
  const double s[6] = {0.7, -0.2, 0.4, 0.15, -0.35, 0.5};
  double shearOnly[6], again[6];
  V3::historyStress(s, n, 0.0, 1.0, shearOnly);  // Pi s
  V3::historyStress(shearOnly, n, 0.0, 1.0, again);  // Pi is a projector
  for (int I = 0; I < 6; ++I) EXPECT_NEAR(again[I], shearOnly[I], 1e-14);
  double equal[6];
  V3::historyStress(s, n, 0.3, 0.3, equal);  // equal factors: chi s
  for (int I = 0; I < 6; ++I) EXPECT_NEAR(equal[I], 0.3 * s[I], 1e-15);
  // n (x) n (normal stress on the layer planes) has no layer-shear part; (n t + t n) is all of it.
  double Tn[3][3], vn[6], out[6];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Tn[i][j] = n[i] * n[j];
  V3::fromTensor(Tn, false, vn);
  V3::historyStress(vn, n, 0.0, 1.0, out);
  for (int I = 0; I < 6; ++I) EXPECT_NEAR(out[I], 0.0, 1e-15);
  // In-plane: the 2-D split.
  const double n2[2] = {0.28, 0.96}, n3[3] = {0.28, 0.96, 0}, s2[3] = {0.7, -0.2, 0.5}, s3[6] = {0.7, -0.2, 0, 0, 0, 0.5};
  double o2[3], o3[6];
  lamina::rheology::historyStress(s2, n2, 0.2, 0.9, o2);
  V3::historyStress(s3, n3, 0.2, 0.9, o3);
  EXPECT_NEAR(o3[0], o2[0], 1e-15);
  EXPECT_NEAR(o3[1], o2[1], 1e-15);
  EXPECT_NEAR(o3[5], o2[2], 1e-15);
}

TEST(Voigt, ThreeDPowerLawTangentIsTheDerivativeOfTheStress) {
  // s(D) = f(e(D)) C D with the 3-D layered C: the tangent against central differences, with
  // and without the rate floor; the 2-D form agrees with the dimension-generic one.
  double n[3];
  unitNormal(0.7, 1.9, n);
  const double D[6] = {0.4, -0.1, -0.3, 0.25, -0.5, 0.6};
  for (double eMin : {0.0, 0.5}) {
    lamina::rheology::PowerLaw law{3, 0.2, eMin, 0, 0};
    auto stress = [&](const double d[6], double s[6]) {
      V3::Matrix C;
      V3::layeredViscous(4, 0.5, n, C);
      const double f = lamina::rheology::powerLawFactor(law, V3::strainRateInvariant(d));
      for (int I = 0; I < 6; ++I) {
        s[I] = 0;
        for (int J = 0; J < 6; ++J) s[I] += f * C[I][J] * d[J];
      }
    };
    V3::Matrix T;
    V3::layeredViscous(4, 0.5, n, T);
    const double f = lamina::rheology::powerLawFactor(law, V3::strainRateInvariant(D));
    for (int I = 0; I < 6; ++I)
      for (int J = 0; J < 6; ++J) T[I][J] *= f;  // the secant
    lamina::rheology::addPowerLawTangentDim<3>(law, D, T);
    for (int J = 0; J < 6; ++J) {
      const double h = 1e-6;
      double Dp[6], Dm[6], sp[6], sm[6];
      for (int K = 0; K < 6; ++K) Dp[K] = Dm[K] = D[K];
      Dp[J] += h, Dm[J] -= h;
      stress(Dp, sp);
      stress(Dm, sm);
      for (int I = 0; I < 6; ++I) EXPECT_NEAR(T[I][J], (sp[I] - sm[I]) / (2 * h), 1e-7) << I << " " << J << " " << eMin;
    }
  }
  lamina::rheology::PowerLaw law{5, 1, 0.1, 0, 0};
  const double D2[3] = {0.3, -0.5, 0.4}, nn[2] = {0.6, 0.8};
  lamina::rheology::Matrix3 A, B;
  lamina::rheology::layeredViscous(3, 1, nn, A);
  lamina::rheology::layeredViscous(3, 1, nn, B);
  lamina::rheology::addPowerLawTangent(law, D2, A);
  lamina::rheology::addPowerLawTangentDim<2>(law, D2, B);
  for (int I = 0; I < 3; ++I)
    for (int J = 0; J < 3; ++J) EXPECT_NEAR(A[I][J], B[I][J], 1e-14);
}
