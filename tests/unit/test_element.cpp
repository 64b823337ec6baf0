#include <gtest/gtest.h>

#include <cmath>

#include "lamina/element.hpp"

using namespace lamina;

TEST(Gauss, IntegratesPolynomialsOfDegree2nMinus1Exactly) {
  for (int n = 1; n <= 5; ++n) {
    const auto rule = gaussRule(n);
    ASSERT_EQ((int)rule.size(), n * n);
    for (int px = 0; px <= 2 * n - 1; ++px)
      for (int py = 0; py <= 2 * n - 1; ++py) {
        double sum = 0;
        for (const auto &q : rule) sum += q.weight * std::pow(q.xi[0], px) * std::pow(q.xi[1], py);
        const double ex = (px % 2 ? 0 : 2.0 / (px + 1)) * (py % 2 ? 0 : 2.0 / (py + 1));
        EXPECT_NEAR(sum, ex, 1e-14) << "n=" << n << " px=" << px << " py=" << py;
      }
  }
}

TEST(Q1P0, ShapeFunctionsInterpolateAndSumToOne) {
  auto el = createElementType("q1p0");
  ASSERT_TRUE(el);
  EXPECT_EQ(el->nodesPerElement(), 4);
  EXPECT_EQ(el->pressureDofsPerElement(), 1);
  const double corner[4][2] = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
  double N[kMaxElementNodes], dN[kMaxElementNodes][2];
  for (int a = 0; a < 4; ++a) {
    el->shape(corner[a], N, dN);
    for (int b = 0; b < 4; ++b) EXPECT_DOUBLE_EQ(N[b], a == b ? 1.0 : 0.0);
  }
  const double xi[2] = {0.3, -0.7};
  el->shape(xi, N, dN);
  double s = 0, sx = 0, sy = 0, lin = 0;
  for (int a = 0; a < 4; ++a) {
    s += N[a];
    sx += dN[a][0];
    sy += dN[a][1];
    lin += dN[a][0] * corner[a][0];  // d/dxi of the interpolated xi is 1
  }
  EXPECT_NEAR(s, 1, 1e-15);
  EXPECT_NEAR(sx, 0, 1e-15);
  EXPECT_NEAR(sy, 0, 1e-15);
  EXPECT_NEAR(lin, 1, 1e-15);
  // Derivatives against central differences.
  const double h = 1e-6;
  for (int d = 0; d < 2; ++d) {
    double xp[2] = {xi[0], xi[1]}, xm[2] = {xi[0], xi[1]}, Np[4], Nm[4], tmp[4][2];
    xp[d] += h;
    xm[d] -= h;
    el->shape(xp, Np, tmp);
    el->shape(xm, Nm, tmp);
    for (int a = 0; a < 4; ++a) EXPECT_NEAR((Np[a] - Nm[a]) / (2 * h), dN[a][d], 1e-9);
  }
}

TEST(Element, UnknownNameGivesNull) { EXPECT_FALSE(createElementType("q7")); }
