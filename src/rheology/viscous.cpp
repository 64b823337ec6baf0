#include <algorithm>
#include <cmath>

#include "lamina/rheology.hpp"
#include "lamina/voigt.hpp"

namespace lamina {
namespace rheology {


double layerShearViscosity(const Matrix3 C, const double n[2]) {
  const double t[2] = {-n[1], n[0]};
  const double v[3] = {n[0] * t[0], n[1] * t[1], n[0] * t[1] + n[1] * t[0]};
  double s = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += v[i] * C[i][j] * v[j];
  return s;
}


void directorRate(const double L[2][2], const double n[2], double ndot[2]) {
  materialNormalRate(L, n, ndot);
  const double D[2][2] = {{L[0][0], 0.5 * (L[0][1] + L[1][0])}, {0.5 * (L[0][1] + L[1][0]), L[1][1]}};
  const double nDn = n[0] * (D[0][0] * n[0] + D[0][1] * n[1]) + n[1] * (D[1][0] * n[0] + D[1][1] * n[1]);
  ndot[0] += nDn * n[0];
  ndot[1] += nDn * n[1];
}


double PowerLaw::rate(double eII) const { return eMin > 0 ? std::sqrt(eII * eII + eMin * eMin) : eII; }

double powerLawFactor(const PowerLaw &law, double eII) {
  if (law.n == 1) return 1;
  double f = std::pow(std::max(law.rate(eII), 1e-12 * law.eRef) / law.eRef, 1 / law.n - 1);
  if (law.fMax > 0) f = std::min(f, law.fMax);
  if (law.fMin > 0) f = std::max(f, law.fMin);
  return f;
}

double powerLawSlope(const PowerLaw &law, double eII) {
  const double e = law.rate(eII);
  if (law.n == 1 || e <= 1e-12 * law.eRef) return 0;
  const double f = std::pow(e / law.eRef, 1 / law.n - 1);
  if ((law.fMax > 0 && f >= law.fMax) || (law.fMin > 0 && f <= law.fMin)) return 0;
  return 1 / law.n - 1;
}

void addPowerLawTangent(const PowerLaw &law, const double D[3], Matrix3 C) {
  const double d = 0.5 * (D[0] - D[1]), s = 0.5 * D[2], e = law.rate(std::sqrt(d * d + s * s)), e2 = e * e;
  const double slope = powerLawSlope(law, std::sqrt(d * d + s * s));
  if (slope == 0 || e2 == 0) return;
  // d ln e / d(D11, D22, 2 D12) = (d / 2, -d / 2, s / 2) / e^2 (e^2 = e_II^2 + eMin^2)
  const double g[3] = {0.5 * slope * d / e2, -0.5 * slope * d / e2, 0.5 * slope * s / e2};
  double stress[3];
  for (int i = 0; i < 3; ++i) stress[i] = C[i][0] * D[0] + C[i][1] * D[1] + C[i][2] * D[2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C[i][j] += stress[i] * g[j];
}

template <int dim> void addPowerLawTangentDim(const PowerLaw &law, const double D[], double C[][Voigt<dim>::size]) {
  constexpr int V = Voigt<dim>::size;
  const double eII = Voigt<dim>::strainRateInvariant(D), e = law.rate(eII), e2 = e * e, slope = powerLawSlope(law, eII);
  if (slope == 0 || e2 == 0) return;
  double trace = 0;
  for (int I = 0; I < dim; ++I) trace += D[I];
  double g[V], stress[V];
  for (int I = 0; I < V; ++I) g[I] = slope * (I < dim ? D[I] - trace / dim : 0.5 * D[I]) / (2 * e2);
  for (int I = 0; I < V; ++I) {
    stress[I] = 0;
    for (int J = 0; J < V; ++J) stress[I] += C[I][J] * D[J];
  }
  for (int I = 0; I < V; ++I)
    for (int J = 0; J < V; ++J) C[I][J] += stress[I] * g[J];
}
template void addPowerLawTangentDim<2>(const PowerLaw &, const double[], double[][3]);
template void addPowerLawTangentDim<3>(const PowerLaw &, const double[], double[][6]);

bool isPositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

} // namespace rheology
} // namespace lamina
