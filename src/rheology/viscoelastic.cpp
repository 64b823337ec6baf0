#include <algorithm>
#include <cmath>

#include "lamina/rheology.hpp"
#include "lamina/voigt.hpp"

namespace lamina {
namespace rheology {

void maxwellFactors(double eta, double mu, double dtE, double *etaEff, double *chi) {
  if (mu <= 0) {
    *etaEff = eta;
    *chi = 0;
    return;
  }
  const double alpha = eta / mu;  // relaxation time
  *etaEff = eta * dtE / (alpha + dtE);
  *chi = alpha / (alpha + dtE);
}

void rotateStress(const double s[3], double angle, double out[3]) {
  // R s R^T for R = exp(angle [[0, 1], [-1, 0]]), in double angles: the mean stress is kept and
  // the deviator (a - b)/2, s12 turns by 2 angle.
  const double mean = 0.5 * (s[0] + s[1]), half = 0.5 * (s[0] - s[1]), c = std::cos(2 * angle), sn = std::sin(2 * angle);
  out[0] = mean + half * c + s[2] * sn;
  out[1] = mean - half * c - s[2] * sn;
  out[2] = -half * sn + s[2] * c;
}

void rotateStressDerivative(const double s[3], double angle, double out[3]) {
  const double half = 0.5 * (s[0] - s[1]), c = std::cos(2 * angle), sn = std::sin(2 * angle);
  out[0] = 2 * (-half * sn + s[2] * c);
  out[1] = -out[0];
  out[2] = 2 * (-half * c - s[2] * sn);
}

void deviator(const double s[3], double out[3]) { Voigt<2>::deviator(s, out); }

void historyStress(const double sHat[3], const double n[2], double chiN, double chiS, double out[3]) {
  if (chiN == chiS) {  // equal relaxation times: no need to split the modes
    for (int i = 0; i < 3; ++i) out[i] = chiN * sHat[i];
    return;
  }
  Matrix3 L;
  layerProjector(n, L);
  double shear[3];
  for (int i = 0; i < 3; ++i) shear[i] = L[i][0] * sHat[0] + L[i][1] * sHat[1] + 2 * L[i][2] * sHat[2];
  for (int i = 0; i < 3; ++i) out[i] = chiN * (sHat[i] - shear[i]) + chiS * shear[i];
}

double continuumSpin(const double L[2][2]) { return 0.5 * (L[0][1] - L[1][0]); }

double directorSpin(const double L[2][2], const double n[2]) {
  const double D[2][2] = {{L[0][0], 0.5 * (L[0][1] + L[1][0])}, {0.5 * (L[0][1] + L[1][0]), L[1][1]}};
  const double lam[2][2] = {{n[0] * n[0], n[0] * n[1]}, {n[1] * n[0], n[1] * n[1]}};
  const double Dl12 = D[0][0] * lam[0][1] + D[0][1] * lam[1][1], lD12 = lam[0][0] * D[0][1] + lam[0][1] * D[1][1];
  return continuumSpin(L) - (Dl12 - lD12);
}

double layerCompression(const double s[3], const double n[2]) {
  const double t[2] = {-n[1], n[0]};
  auto normal = [s](const double a[2]) { return s[0] * a[0] * a[0] + 2 * s[2] * a[0] * a[1] + s[1] * a[1] * a[1]; };
  return std::max(0.0, normal(n) - normal(t));  // > 0: compressed along the layering
}

double internalBucklingRatio(const double s[3], const double n[2], double muS, bool jaumann) {
  return (jaumann ? 0.5 : 1.0) * layerCompression(s, n) / muS;
}

} // namespace rheology
} // namespace lamina
