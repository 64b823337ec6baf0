// The hexahedral Q1-P0 element and the dimension-generic Stokes kernels (element.hpp,
// kernels.hpp at dim = 3): shape functions, the map of a non-affine hexahedron against linear
// fields it must reproduce exactly, and the element matrix against rigid modes, energies and the
// divergence of linear fields.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lamina/kernels.hpp"
#include "lamina/voigt.hpp"

using namespace lamina;
using G3 = kernels::PointGeometryT<3>;

namespace {
// A distorted (non-affine) hexahedron: the unit cube's corners moved by fixed offsets.
void hexNodes(double X[8][3]) {
  const double offset[8][3] = {{0.02, -0.03, 0.01}, {0.1, 0.05, -0.04}, {-0.06, 0.08, 0.03}, {0.07, 0.12, 0.05},
                               {0.03, -0.02, 0.15}, {0.15, 0.04, 0.2}, {-0.05, 0.1, 0.18}, {0.2, 0.25, 0.3}};
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) X[k][d] = ((k >> d) & 1) * (d == 0 ? 2.0 : d == 1 ? 1.5 : 1.0) + offset[k][d];
}
// v = A x + b at node positions.
void linearField(const double A[3][3], const double b[3], const double X[8][3], double v[8][3]) {
  for (int k = 0; k < 8; ++k)
    for (int i = 0; i < 3; ++i) v[k][i] = b[i] + A[i][0] * X[k][0] + A[i][1] * X[k][1] + A[i][2] * X[k][2];
}
double volume(const ElementTypeT<3> &el, const double X[8][3]) {
  double V = 0;
  for (const ReferencePointT<3> &r : el.errorRule()) {
    G3 g;
    kernels::mapPoint(el, X, r.xi, g);
    V += r.weight * g.detJ;
  }
  return V;
}
} // namespace

TEST(Hex, ShapeFunctionsAndRules) {
  auto el = createElementType<3>("q1p0");
  ASSERT_TRUE(el);
  EXPECT_EQ(el->nodesPerElement(), 8);
  EXPECT_EQ(el->assemblyRule().size(), 8u);
  double w = 0;
  for (const ReferencePointT<3> &r : el->errorRule()) w += r.weight;
  EXPECT_NEAR(w, 8.0, 1e-14);  // the reference cube's volume
  const double xi[3] = {0.3, -0.7, 0.45};
  double N[8], dN[8][3], sum = 0, dsum[3] = {0, 0, 0};
  el->shape(xi, N, dN);
  for (int k = 0; k < 8; ++k) {
    sum += N[k];
    for (int d = 0; d < 3; ++d) dsum[d] += dN[k][d];
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(dsum[d], 0.0, 1e-15);
  for (int c = 0; c < 8; ++c) {  // N_k(corner c) = delta_kc
    const double corner[3] = {(c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0};
    el->shape(corner, N, dN);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(N[k], k == c ? 1.0 : 0.0);
  }
}

TEST(Hex, MapReproducesLinearFieldsOnADistortedHex) {
  // Q1 contains the linear fields on any trilinear map: the strain rate of v = A x + b is
  // sym(A) at every point, which checks the 3-D Jacobian inverse; the volume of an affine
  // (parallelepiped) element is 8 |det|.
  auto el = createElementType<3>("q1p0");
  double X[8][3], v[8][3];
  hexNodes(X);
  const double A[3][3] = {{0.3, -1.2, 0.5}, {0.7, 0.1, -0.4}, {-0.9, 0.25, -0.4}}, b[3] = {1, -2, 0.5};
  linearField(A, b, X, v);
  for (const ReferencePointT<3> &r : el->errorRule()) {
    G3 g;
    kernels::mapPoint(*el, X, r.xi, g);
    EXPECT_GT(g.detJ, 0);
    double D[6];
    kernels::strainRate(g, 8, v, D);
    double expect[3][3], e[6];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) expect[i][j] = 0.5 * (A[i][j] + A[j][i]);
    rheology::Voigt<3>::fromTensor(expect, true, e);
    for (int I = 0; I < 6; ++I) EXPECT_NEAR(D[I], e[I], 1e-13) << I;
    double x[3];  // the position is the map's: x = sum N X, compared with mapPosition
    kernels::mapPosition(*el, X, r.xi, x);
    for (int d = 0; d < 3; ++d) EXPECT_EQ(x[d], g.x[d]);
  }
  const double M[3][3] = {{1.0, 0.3, 0.1}, {-0.2, 0.8, 0.25}, {0.05, -0.1, 0.6}};
  double P[8][3];
  for (int k = 0; k < 8; ++k) {
    const double xi[3] = {(k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0};
    for (int i = 0; i < 3; ++i) P[k][i] = M[i][0] * xi[0] + M[i][1] * xi[1] + M[i][2] * xi[2];
  }
  const double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  EXPECT_NEAR(volume(*el, P), 8 * det, 1e-13);
}

TEST(Hex, ElementMatrixRigidModesEnergyAndDivergence) {
  auto el = createElementType<3>("q1p0");
  double X[8][3];
  hexNodes(X);
  const double eta = 3, etaS = 0.2, n[3] = {0.36, 0.48, 0.8};  // |n| = 1
  CoefficientT<3> c{};
  rheology::Voigt<3>::layeredViscous(eta, etaS, n, c.C);
  c.eta = eta;
  kernels::ElementSystemT<3> es(8, 3, 1, 1);
  double Np[1] = {1};
  for (const ReferencePointT<3> &r : el->assemblyRule()) {
    G3 g;
    kernels::mapPoint(*el, X, r.xi, g);
    kernels::addViscousPressure(g, c, Np, r.weight * g.detJ, es);
  }
  const int nu = es.nu();
  auto energy = [&](const double v[8][3]) {
    double e = 0;
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nu; ++j) e += v[i / 3][i % 3] * es.e(i, j) * v[j / 3][j % 3];
    return e;
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nu; ++j) EXPECT_NEAR(es.e(i, j), es.e(j, i), 1e-13);
  // Rigid modes (3 translations, 3 rotations v = w x x) carry no viscous energy: K v = 0.
  const double zero[3] = {0, 0, 0};
  for (int m = 0; m < 6; ++m) {
    double A[3][3] = {}, b[3] = {0, 0, 0}, v[8][3];
    if (m < 3) b[m] = 1;
    else {
      const int i = (m - 3 + 1) % 3, j = (m - 3 + 2) % 3;
      A[i][j] = 1, A[j][i] = -1;
    }
    linearField(A, m < 3 ? b : zero, X, v);
    for (int row = 0; row < nu; ++row) {
      double Kv = 0;
      for (int col = 0; col < nu; ++col) Kv += es.e(row, col) * v[col / 3][col % 3];
      EXPECT_NEAR(Kv, 0.0, 1e-12) << m << " " << row;
    }
  }
  // A linear field's energy is V D^T C D (D constant), and its pressure row is -V div v.
  const double A[3][3] = {{0.2, 0.5, -0.3}, {0.1, -0.6, 0.4}, {0.7, -0.2, 0.1}};
  double v[8][3], Dt[3][3], D[6], CD[6];
  linearField(A, zero, X, v);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Dt[i][j] = 0.5 * (A[i][j] + A[j][i]);
  rheology::Voigt<3>::fromTensor(Dt, true, D);
  double expected = 0;
  for (int I = 0; I < 6; ++I) {
    CD[I] = 0;
    for (int J = 0; J < 6; ++J) CD[I] += c.C[I][J] * D[J];
    expected += D[I] * CD[I];
  }
  const double V = volume(*el, X);
  EXPECT_NEAR(energy(v), V * expected, 1e-12 * V * expected);
  double pressureRow = 0;
  for (int i = 0; i < nu; ++i) pressureRow += es.e(es.pressure(0), i) * v[i / 3][i % 3];
  EXPECT_NEAR(pressureRow, -V * (A[0][0] + A[1][1] + A[2][2]), 1e-13);
  // Shear along the layer planes sees eta_s: D = (n t + t n) / 2 with t in the plane.
  const double t[3] = {0.8, 0.0, -0.36};  // n . t = 0, |t| = 0.8844
  double vs[8][3], St[3][3];  // v = (n . x) t: grad v = t n^T
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) St[i][j] = t[i] * n[j];
  linearField(St, zero, X, vs);
  double tt = 0;
  for (int i = 0; i < 3; ++i) tt += t[i] * t[i];
  // D = (t n^T + n t^T) / 2, D : D = |t|^2 / 2 (n . t = 0), energy = 2 eta_s D : D V = eta_s |t|^2 V.
  EXPECT_NEAR(energy(vs), etaS * tt * V, 1e-12);
}
