// The critical load of a clamped layered elastic layer (doc/theory.md §12): the exact
// characteristic roots of the layer's Euler-Lagrange equation, the first symmetric clamped mode,
// minimised over the wavenumber.
#include <algorithm>
#include <cmath>
#include <limits>

#include "lamina/rheology.hpp"

namespace lamina {
namespace rheology {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The energy's coefficients int m psi''^2 + a psi'^2 + c psi^2 at load P and wavenumber k.
struct Coefficients {
  double m, a, c;
};
Coefficients coefficients(const LayerModuli &lm, double k, double P, bool jaumann) {
  const double k2 = k * k, k4 = k2 * k2;
  // Bending through the spin constraint: its modulus G in series with B (exact: B).
  const double Beff = std::isinf(lm.penaltyModulus) ? lm.bending : 2 * lm.penaltyModulus * lm.bending / (2 * lm.penaltyModulus + lm.bending * k2);
  if (jaumann) return {lm.muS + 0.5 * P, (4 * lm.mu - 2 * lm.muS) * k2, (lm.muS - 0.5 * P) * k4 + Beff * k4 * k2};
  return {lm.muS, (4 * lm.mu - 2 * lm.muS + P) * k2, (lm.muS - P) * k4 + Beff * k4 * k2};
}

// m psi'''' - a psi'' + c psi = 0 on [-H/2, H/2] with c < 0 has the roots +-alpha (real, a
// boundary layer of width 1/alpha at each clamp) and +-i beta (the buckle). The lowest clamped
// mode is symmetric, psi = A cosh(alpha n) + C cos(beta n): psi = psi' = 0 at n = h = H/2 where
// beta tan(beta h) + alpha tanh(alpha h) = 0, the first root of which lies at beta h in
// (pi/2, pi). Returns beta h minus that root (negative below the critical load).
double modeMismatch(const LayerModuli &lm, double H, double k, double P, bool jaumann) {
  const Coefficients e = coefficients(lm, k, P, jaumann);
  if (e.c >= 0) return -1;  // no oscillatory root: the energy is positive
  const double root = std::sqrt(e.a * e.a - 4 * e.m * e.c);
  const double alpha = std::sqrt((e.a + root) / (2 * e.m)), beta = std::sqrt((root - e.a) / (2 * e.m)), h = 0.5 * H;
  return beta * h - (M_PI - std::atan(alpha * std::tanh(alpha * h) / beta));
}

} // namespace

double clampedLayerCriticalLoadAt(const LayerModuli &lm, double H, double k, bool jaumann) {
  // The mismatch grows with P (beta does); bracket its zero, then bisect.
  double lo = 0, hi = std::max(lm.muS, 1e-300);
  while (modeMismatch(lm, H, k, hi, jaumann) < 0) {
    lo = hi;
    if ((hi *= 2) > 1e300) return kInfinity;
  }
  for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (modeMismatch(lm, H, k, mid, jaumann) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double clampedLayerCriticalLoad(const LayerModuli &lm, double H, bool jaumann, double *wavenumber) {
  const double c = jaumann ? 0.5 : 1.0;
  if (lm.bending <= 0 || H <= 0) {  // no length scale: the long waves go at the internal-buckling load
    if (wavenumber) *wavenumber = 0;
    return lm.muS / c;
  }
  // Scan k H over five decades, then refine the smallest by golden sections on log k.
  const int scan = 201;
  const double lo = std::log(0.1 / H), hi = std::log(1e4 / H);
  auto load = [&](double logk) { return clampedLayerCriticalLoadAt(lm, H, std::exp(logk), jaumann); };
  int best = 0;
  double bestLoad = kInfinity;
  for (int i = 0; i < scan; ++i) {
    const double P = load(lo + (hi - lo) * i / (scan - 1));
    if (P < bestLoad) bestLoad = P, best = i;
  }
  double a = lo + (hi - lo) * std::max(best - 1, 0) / (scan - 1), b = lo + (hi - lo) * std::min(best + 1, scan - 1) / (scan - 1);
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = load(x1), f2 = load(x2);
  for (int it = 0; it < 60; ++it) {
    if (f1 < f2) b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = load(x1);
    else a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = load(x2);
  }
  const double logk = 0.5 * (a + b), refined = load(logk);
  if (wavenumber) *wavenumber = refined < bestLoad ? std::exp(logk) : std::exp(lo + (hi - lo) * best / (scan - 1));
  return std::min(bestLoad, refined);
}

} // namespace rheology
} // namespace lamina
