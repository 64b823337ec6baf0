#include "lamina/voigt.hpp"

#include <cmath>

namespace lamina {
namespace rheology {

template <int dim> void Voigt<dim>::isotropicViscous(double eta, Matrix C) {
  for (int I = 0; I < size; ++I)
    for (int J = 0; J < size; ++J) C[I][J] = 0.0;
  for (int I = 0; I < size; ++I) C[I][I] = isShear(I) ? eta : 2.0 * eta;  // s_ij = eta (2 D_ij)
}

// In the mixed Voigt form C_IJ = C_ijkl with (ij) = I, (kl) = J: the engineering shear 2 D_kl
// collects the two equal terms C_ijkl D_kl + C_ijlk D_lk.
template <int dim> void Voigt<dim>::layerProjector(const double n[dim], Matrix L) {
  auto delta = [](int a, int b) { return a == b ? 1.0 : 0.0; };
  for (int I = 0; I < size; ++I) {
    int i, j;
    index(I, &i, &j);
    for (int J = 0; J < size; ++J) {
      int k, l;
      index(J, &k, &l);
      L[I][J] = 0.5 * (n[i] * n[k] * delta(j, l) + n[j] * n[k] * delta(i, l) + n[i] * n[l] * delta(j, k) + n[j] * n[l] * delta(i, k)) -
                2 * n[i] * n[j] * n[k] * n[l];
    }
  }
}

// The 2-D closed form (rheology.hpp, layerProjector): the same tensor, written out; kept so that
// 2-D results stay bit-identical (the generic form agrees to round-off, test_voigt.cpp).
template <> void Voigt<2>::layerProjector(const double n[2], Matrix L) {
  const double n1 = n[0], n2 = n[1];
  const double d0 = 2 * n1 * n1 * n2 * n2, d1 = n1 * n2 * n2 * n2 - n1 * n1 * n1 * n2;
  const double rows[3][3] = {{d0, -d0, d1}, {-d0, d0, -d1}, {d1, -d1, 0.5 - d0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) L[i][j] = rows[i][j];
}

template <int dim> void Voigt<dim>::layeredViscous(double eta, double etaS, const double n[dim], Matrix C) {
  isotropicViscous(eta, C);
  if (etaS == eta) return;  // isotropic material: nothing to add
  Matrix L;
  layerProjector(n, L);
  for (int I = 0; I < size; ++I)
    for (int J = 0; J < size; ++J) C[I][J] -= 2 * (eta - etaS) * L[I][J];
}

template <int dim> double Voigt<dim>::strainRateInvariant(const double D[size]) {
  double T[dim][dim];
  toTensor(D, true, T);
  double trace = 0;
  for (int i = 0; i < dim; ++i) trace += T[i][i];
  double dd = 0;
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) {
      const double d = T[i][j] - (i == j ? trace / dim : 0.0);
      dd += d * d;
    }
  return std::sqrt(0.5 * dd);
}

// The 2-D form (rheology.hpp, strainRateInvariant): sqrt(((D11 - D22) / 2)^2 + D12^2).
template <> double Voigt<2>::strainRateInvariant(const double D[3]) {
  const double d = 0.5 * (D[0] - D[1]), s = 0.5 * D[2];
  return std::sqrt(d * d + s * s);
}

template <int dim> void Voigt<dim>::deviator(const double s[size], double out[size]) {
  double p = 0;
  for (int I = 0; I < dim; ++I) p += s[I];
  p /= dim;
  for (int I = 0; I < size; ++I) out[I] = isShear(I) ? s[I] : s[I] - p;
}

template <> void Voigt<2>::deviator(const double s[3], double out[3]) {
  const double mean = 0.5 * (s[0] + s[1]);  // in-plane: the plane-strain mean stress
  out[0] = s[0] - mean, out[1] = s[1] - mean, out[2] = s[2];
}

template <int dim> void Voigt<dim>::materialNormalRate(const double L[dim][dim], const double m[dim], double mdot[dim]) {
  for (int j = 0; j < dim; ++j) {
    double r = 0;
    for (int i = 0; i < dim; ++i) r += L[i][j] * m[i];
    mdot[j] = -r;
  }
}

template <int dim> void Voigt<dim>::toTensor(const double v[size], bool engineering, double T[dim][dim]) {
  for (int I = 0; I < size; ++I) {
    int i, j;
    index(I, &i, &j);
    T[i][j] = T[j][i] = isShear(I) && engineering ? 0.5 * v[I] : v[I];
  }
}

template <int dim> void Voigt<dim>::fromTensor(const double T[dim][dim], bool engineering, double v[size]) {
  for (int I = 0; I < size; ++I) {
    int i, j;
    index(I, &i, &j);
    v[I] = isShear(I) && engineering ? 2 * T[i][j] : T[i][j];
  }
}

template <int dim> void Voigt<dim>::continuumSpin(const double L[dim][dim], double W[dim][dim]) {
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) W[i][j] = 0.5 * (L[i][j] - L[j][i]);
}

template <int dim> void Voigt<dim>::directorSpin(const double L[dim][dim], const double n[dim], double W[dim][dim]) {
  continuumSpin(L, W);
  double D[dim][dim];
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) D[i][j] = 0.5 * (L[i][j] + L[j][i]);
  double Dn[dim] = {};
  for (int i = 0; i < dim; ++i)
    for (int k = 0; k < dim; ++k) Dn[i] += D[i][k] * n[k];
  // (D lambda - lambda D)_ij = (Dn)_i n_j - n_i (Dn)_j
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) W[i][j] -= Dn[i] * n[j] - n[i] * Dn[j];
}

template <int dim> void Voigt<dim>::rotateStress(const double s[size], const double W[dim][dim], double dt, double out[size]) {
  double R[dim][dim];
  if constexpr (dim == 2) {
    const double angle = W[0][1] * dt, c = std::cos(angle), sn = std::sin(angle);
    R[0][0] = c, R[0][1] = sn, R[1][0] = -sn, R[1][1] = c;  // exp(angle [[0, 1], [-1, 0]])
  } else {
    double K[3][3], K2[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) K[i][j] = W[i][j] * dt;
    const double theta = std::sqrt(K[0][1] * K[0][1] + K[0][2] * K[0][2] + K[1][2] * K[1][2]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) K2[i][j] = K[i][0] * K[0][j] + K[i][1] * K[1][j] + K[i][2] * K[2][j];
    // sin(t)/t and (1 - cos t)/t^2, by their series where t is small (no cancellation).
    const double t2 = theta * theta, a = theta < 1e-4 ? 1 - t2 / 6 : std::sin(theta) / theta,
                 b = theta < 1e-4 ? 0.5 - t2 / 24 : (1 - std::cos(theta)) / t2;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R[i][j] = (i == j ? 1.0 : 0.0) + a * K[i][j] + b * K2[i][j];
  }
  double S[dim][dim], RS[dim][dim], T[dim][dim];
  toTensor(s, false, S);
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) {
      RS[i][j] = 0;
      for (int k = 0; k < dim; ++k) RS[i][j] += R[i][k] * S[k][j];
    }
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) {
      T[i][j] = 0;
      for (int k = 0; k < dim; ++k) T[i][j] += RS[i][k] * R[j][k];
    }
  fromTensor(T, false, out);
}

template <int dim> void Voigt<dim>::historyStress(const double sHat[size], const double n[dim], double chiN, double chiS, double out[size]) {
  double S[dim][dim], sn[dim] = {}, nsn = 0, P[dim][dim], shear[size];
  toTensor(sHat, false, S);
  for (int i = 0; i < dim; ++i)
    for (int k = 0; k < dim; ++k) sn[i] += S[i][k] * n[k];
  for (int i = 0; i < dim; ++i) nsn += n[i] * sn[i];
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) P[i][j] = n[i] * sn[j] + sn[i] * n[j] - 2 * nsn * n[i] * n[j];
  fromTensor(P, false, shear);
  for (int I = 0; I < size; ++I) out[I] = chiN * (sHat[I] - shear[I]) + chiS * shear[I];
}

template struct Voigt<2>;
template struct Voigt<3>;

} // namespace rheology
} // namespace lamina
