#include "lamina/element_map.hpp"

#include "lamina/voigt.hpp"

namespace lamina {
namespace kernels {

// x = sum_a N_a X_a: the map's position (mapPoint's and mapPosition's, one sum).
template <int dim> static void position(int nen, const double N[], const double X[][dim], double x[dim]) {
  for (int d = 0; d < dim; ++d) x[d] = 0;
  for (int a = 0; a < nen; ++a)
    for (int d = 0; d < dim; ++d) x[d] += N[a] * X[a][d];
}

template <int dim> void mapPosition(const ElementTypeT<dim> &el, const double X[][dim], const double xi[dim], double x[dim]) {
  double N[kMaxNodes<dim>], dN[kMaxNodes<dim>][dim];
  el.shape(xi, N, dN);
  position<dim>(el.nodesPerElement(), N, X, x);
}

template <int dim> void mapPoint(const ElementTypeT<dim> &el, const double X[][dim], const double xi[dim], PointGeometryT<dim> &g) {
  double dN[kMaxNodes<dim>][dim];
  el.shape(xi, g.N, dN);
  const int nen = el.nodesPerElement();
  double J[dim][dim] = {};  // J_de = dx_d / dxi_e
  position<dim>(nen, g.N, X, g.x);
  for (int a = 0; a < nen; ++a)
    for (int d = 0; d < dim; ++d)
      for (int e = 0; e < dim; ++e) J[d][e] += X[a][d] * dN[a][e];
  if constexpr (dim == 2) {
    g.detJ = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    const double inv = 1.0 / g.detJ;
    for (int a = 0; a < nen; ++a) {
      g.dNdx[a][0] = inv * (J[1][1] * dN[a][0] - J[1][0] * dN[a][1]);
      g.dNdx[a][1] = inv * (-J[0][1] * dN[a][0] + J[0][0] * dN[a][1]);
    }
  } else {
    // dN/dx = J^-T dN/dxi, J^-1 = adj(J) / det J (cofactors).
    double A[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
        A[j][i] = J[i1][j1] * J[i2][j2] - J[i1][j2] * J[i2][j1];  // adj(J)_ji = cofactor_ij
      }
    g.detJ = J[0][0] * A[0][0] + J[0][1] * A[1][0] + J[0][2] * A[2][0];
    const double inv = 1.0 / g.detJ;
    for (int a = 0; a < nen; ++a)
      for (int d = 0; d < 3; ++d) g.dNdx[a][d] = inv * (A[0][d] * dN[a][0] + A[1][d] * dN[a][1] + A[2][d] * dN[a][2]);
  }
}

template <int dim> void strainMatrix(const PointGeometryT<dim> &g, int a, double B[][dim]) {
  for (int I = 0; I < kVoigt<dim>; ++I) {
    int i, j;
    rheology::Voigt<dim>::index(I, &i, &j);
    for (int s = 0; s < dim; ++s) B[I][s] = i == j ? (s == i ? g.dNdx[a][i] : 0.0) : (s == i ? g.dNdx[a][j] : (s == j ? g.dNdx[a][i] : 0.0));
  }
}

template <int dim> void velocityGradient(const PointGeometryT<dim> &g, int nen, const double velocity[][dim], double L[][dim]) {
  for (int i = 0; i < dim; ++i)
    for (int k = 0; k < dim; ++k) L[i][k] = 0;
  for (int a = 0; a < nen; ++a)
    for (int i = 0; i < dim; ++i)
      for (int k = 0; k < dim; ++k) L[i][k] += velocity[a][i] * g.dNdx[a][k];
}

template <int dim> void scalarGradient(const PointGeometryT<dim> &g, int nen, const double values[], double grad[dim]) {
  for (int k = 0; k < dim; ++k) grad[k] = 0;
  for (int a = 0; a < nen; ++a)
    for (int k = 0; k < dim; ++k) grad[k] += g.dNdx[a][k] * values[a];
}

template <int dim> void strainRate(const PointGeometryT<dim> &g, int nen, const double velocity[][dim], double D[]) {
  double L[dim][dim];
  velocityGradient(g, nen, velocity, L);
  for (int I = 0; I < kVoigt<dim>; ++I) {
    int i, j;
    rheology::Voigt<dim>::index(I, &i, &j);
    D[I] = i == j ? L[i][i] : L[i][j] + L[j][i];
  }
}

#define LAMINA_MAP_FOR(D)                                                                                 \
  template void mapPoint<D>(const ElementTypeT<D> &, const double[][D], const double[D], PointGeometryT<D> &); \
  template void mapPosition<D>(const ElementTypeT<D> &, const double[][D], const double[D], double[D]);        \
  template void strainMatrix<D>(const PointGeometryT<D> &, int, double[][D]);                                  \
  template void velocityGradient<D>(const PointGeometryT<D> &, int, const double[][D], double[][D]);           \
  template void scalarGradient<D>(const PointGeometryT<D> &, int, const double[], double[D]);                  \
  template void strainRate<D>(const PointGeometryT<D> &, int, const double[][D], double[]);
LAMINA_MAP_FOR(2)
LAMINA_MAP_FOR(3)
#undef LAMINA_MAP_FOR

} // namespace kernels
} // namespace lamina
