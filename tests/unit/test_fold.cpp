// Fold diagnostics: the thick-plate formula against the values of benchmarks.md §5, the cosine
// spectrum and amplitude of tracer lines.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/fletcher.hpp"
#include "lamina/tracers.hpp"

using namespace lamina;

TEST(Fletcher, TabulatedValues) {
  const double lambda[] = {5, 10, 15, 20, 25, 30}, q[] = {6.281, 18.743, 24.235, 23.695, 21.321, 18.835};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(fletcherGrowthRate(100, lambda[i]), q[i], 5e-4) << "lambda/H " << lambda[i];
  // The maximum, 24.47 at lambda/H = 16.55.
  EXPECT_NEAR(fletcherGrowthRate(100, 16.55), 24.47, 5e-3);
  EXPECT_LT(fletcherGrowthRate(100, 16.0), fletcherGrowthRate(100, 16.55));
  EXPECT_LT(fletcherGrowthRate(100, 17.1), fletcherGrowthRate(100, 16.55));
}

TEST(Tracers, CosineSpectrumOfSeededModes) {
  // y = 0.3 + 0.01 cos(4 pi x / L) - 0.002 cos(20 pi x / L) on [1, 3] (L = 2), points unevenly
  // spaced and out of order: a_4 = 0.01 and a_20 = -0.002 within the trapezoid error.
  TracerLine line{"t", {}, {}, {}, 0};
  const double x0 = 1, x1 = 3, L = 2;
  for (int i = 2000; i >= 0; --i) {
    const double s = i / 2000.0, x = x0 + L * (s - 0.05 * std::sin(2 * M_PI * s) / (2 * M_PI));
    line.x.push_back(x);
    line.y.push_back(0.3 + 0.01 * std::cos(4 * M_PI * (x - x0) / L) - 0.002 * std::cos(20 * M_PI * (x - x0) / L));
  }
  const auto a = cosineSpectrum(line, x0, x1, 24);
  for (int m = 1; m <= 24; ++m) {
    const double expected = m == 4 ? 0.01 : m == 20 ? -0.002 : 0.0;
    EXPECT_NEAR(a[m - 1], expected, 2e-6) << "mode " << m;
  }
}

TEST(Tracers, AmplitudeIsHalfPeakToPeak) {
  TracerLine line{"t", {0, 0.25, 0.5, 0.75, 1}, {0.31, 0.3, 0.29, 0.3, 0.31}, {}, 5};
  EXPECT_NEAR(lineAmplitude(line), 0.01, 1e-15);
}
