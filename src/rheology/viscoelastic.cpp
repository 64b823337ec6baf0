#include <cmath>

#include "lamina/rheology.hpp"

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

void corotate(const double s[3], double w, double dt, double out[3]) {
  // (W s - s W) for s = [[a, c], [c, b]], W = [[0, w], [-w, 0]]: (2 w c, -2 w c, w (b - a)).
  const double a = s[0], b = s[1], c = s[2];
  out[0] = a + dt * 2 * w * c;
  out[1] = b - dt * 2 * w * c;
  out[2] = c + dt * w * (b - a);
}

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

} // namespace rheology
} // namespace lamina
