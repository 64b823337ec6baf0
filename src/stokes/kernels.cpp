#include "lamina/kernels.hpp"

#include <cstring>

namespace lamina {
namespace kernels {

// x = sum_a N_a X_a: the map's position (mapPoint's and mapPosition's, one sum).
static void position(int nen, const double N[], const double X[][2], double x[2]) {
  x[0] = x[1] = 0;
  for (int a = 0; a < nen; ++a)
    for (int d = 0; d < 2; ++d) x[d] += N[a] * X[a][d];
}

void mapPosition(const ElementType &el, const double X[][2], const double xi[2], double x[2]) {
  double N[kMaxElementNodes], dN[kMaxElementNodes][2];
  el.shape(xi, N, dN);
  position(el.nodesPerElement(), N, X, x);
}

void mapPoint(const ElementType &el, const double X[][2], const double xi[2], PointGeometry &g) {
  double dN[kMaxElementNodes][2];
  el.shape(xi, g.N, dN);
  const int nen = el.nodesPerElement();
  double J[2][2] = {{0, 0}, {0, 0}};
  position(nen, g.N, X, g.x);
  for (int a = 0; a < nen; ++a) {
    for (int d = 0; d < 2; ++d) {
      J[d][0] += X[a][d] * dN[a][0];
      J[d][1] += X[a][d] * dN[a][1];
    }
  }
  g.detJ = J[0][0] * J[1][1] - J[0][1] * J[1][0];
  const double inv = 1.0 / g.detJ;
  for (int a = 0; a < nen; ++a) {
    g.dNdx[a][0] = inv * (J[1][1] * dN[a][0] - J[1][0] * dN[a][1]);
    g.dNdx[a][1] = inv * (-J[0][1] * dN[a][0] + J[0][0] * dN[a][1]);
  }
}

void strainMatrix(const PointGeometry &g, int a, double B[3][2]) {
  B[0][0] = g.dNdx[a][0], B[0][1] = 0;
  B[1][0] = 0, B[1][1] = g.dNdx[a][1];
  B[2][0] = g.dNdx[a][1], B[2][1] = g.dNdx[a][0];
}

void strainRate(const PointGeometry &g, int nen, const double velocity[][2], double D[3]) {
  double L[2][2] = {{0, 0}, {0, 0}};
  for (int a = 0; a < nen; ++a)
    for (int i = 0; i < 2; ++i) L[i][0] += velocity[a][i] * g.dNdx[a][0], L[i][1] += velocity[a][i] * g.dNdx[a][1];
  D[0] = L[0][0], D[1] = L[1][1], D[2] = L[0][1] + L[1][0];
}

ElementSystem::ElementSystem(int nodes, int nodalDofs, int pressureDofs, int cellDofs)
    : nen(nodes), dofs(nodalDofs), np(pressureDofs), nc(cellDofs) {
  clear();
}

void ElementSystem::clear() {
  std::memset(E, 0, sizeof(double) * n() * n());
  std::memset(F, 0, sizeof(double) * n());
  std::memset(S, 0, sizeof(double) * nc * nc);
}

void addViscousPressure(const PointGeometry &g, const Coefficient &c, const double Np[], double w, ElementSystem &es) {
  // K_ab = B_a^T C B_b with B_a = [[dx, 0], [0, dy], [dy, dx]] (engineering shear).
  for (int a = 0; a < es.nen; ++a) {
    double Ba[3][2];
    strainMatrix(g, a, Ba);
    double CB[3][2];  // (C B_a) reused for every b by symmetry of C
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 2; ++s) CB[r][s] = c.C[r][0] * Ba[0][s] + c.C[r][1] * Ba[1][s] + c.C[r][2] * Ba[2][s];
    for (int b = 0; b < es.nen; ++b) {
      double Bb[3][2];
      strainMatrix(g, b, Bb);
      for (int s = 0; s < 2; ++s)
        for (int t = 0; t < 2; ++t) es.e(es.vel(b, t), es.vel(a, s)) += w * (Bb[0][t] * CB[0][s] + Bb[1][t] * CB[1][s] + Bb[2][t] * CB[2][s]);
    }
    // Pressure coupling: -(q, div v) in both off-diagonal blocks (symmetric system).
    for (int k = 0; k < es.np; ++k)
      for (int s = 0; s < 2; ++s) {
        const double v = -w * g.dNdx[a][s] * Np[k];
        es.e(es.vel(a, s), es.pressure(k)) += v;
        es.e(es.pressure(k), es.vel(a, s)) += v;
      }
  }
}

void addForces(const PointGeometry &g, const Coefficient &c, double w, ElementSystem &es) {
  for (int a = 0; a < es.nen; ++a) {
    double Ba[3][2];
    strainMatrix(g, a, Ba);
    es.F[es.vel(a, 0)] += w * g.N[a] * c.f[0];
    es.F[es.vel(a, 1)] += w * g.N[a] * c.f[1];
    // History force of paper eq. (12): -(D(v), sigma_history) = -B^T sigma_history.
    for (int s = 0; s < 2; ++s) es.F[es.vel(a, s)] -= w * (Ba[0][s] * c.history[0] + Ba[1][s] * c.history[1] + Ba[2][s] * c.history[2]);
  }
}

void addPressureBlock(const Coefficient &c, const double Np[], double w, ElementSystem &es) {
  // The Schur preconditioner approximates C - G^T K^-1 G by -(1/eta + 1/kappa) M_p.
  for (int k = 0; k < es.np; ++k)
    for (int l = 0; l < es.np; ++l) {
      const double m = w * Np[k] * Np[l];
      es.e(es.pressure(k), es.pressure(l)) -= m * c.invKappa;
      es.s(k, l) -= m * (1.0 / c.eta + c.invKappa);
    }
}

void spinRow(const PointGeometry &g, const double nd[2], bool continuum, const ElementSystem &es, double r[]) {
  for (int i = 0; i < es.n(); ++i) r[i] = 0;
  const double n1 = nd[0], n2 = nd[1];
  for (int a = 0; a < es.nen; ++a) {
    if (continuum) {  // W_12 = (L12 - L21) / 2
      r[es.vel(a, 0)] = 0.5 * g.dNdx[a][1];
      r[es.vel(a, 1)] = -0.5 * g.dNdx[a][0];
    } else {
      r[es.vel(a, 0)] = -n1 * n2 * g.dNdx[a][0] + n1 * n1 * g.dNdx[a][1];
      r[es.vel(a, 1)] = -n2 * n2 * g.dNdx[a][0] + n1 * n2 * g.dNdx[a][1];
    }
  }
}

void relativeSpinRow(const PointGeometry &g, const double nd[2], const ElementSystem &es, double r[]) {
  spinRow(g, nd, false, es, r);
  for (int a = 0; a < es.nen; ++a) r[es.vel(a, 2)] = g.N[a];
}

void addCorotation(const PointGeometry &g, const double G[3], const double r[], const double uk[], double w, ElementSystem &es) {
  double wk = 0;  // the spin of the iterate the history was carried with
  for (int j = 0; j < es.nu(); ++j) wk += r[j] * uk[j];
  for (int a = 0; a < es.nen; ++a) {
    double Ba[3][2];
    strainMatrix(g, a, Ba);
    for (int s = 0; s < 2; ++s) {
      const double BtG = Ba[0][s] * G[0] + Ba[1][s] * G[1] + Ba[2][s] * G[2];
      if (BtG == 0) continue;
      for (int j = 0; j < es.nu(); ++j) es.e(es.vel(a, s), j) += w * BtG * r[j];
      es.F[es.vel(a, s)] += w * BtG * wk;
    }
  }
}

void addPenalty(const double r[], const SpinPenalty &penalty, double w, bool mixed, double etaShear, ElementSystem &es) {
  const int nu = es.nu();
  const double P = penalty.P;
  if (mixed && P <= 0 && !penalty.exact) {  // no penalty here: the multiplier is simply zero
    es.e(es.multiplier(), es.multiplier()) -= w;
    es.s(es.np, es.np) -= w;
  } else if (mixed) {
    // Multiplier lambda = 2P r + history on its own row, -w/(2P) on the diagonal; eliminating
    // lambda gives back 2P w r r^T, but the (u, phi3) block stays P-free. Exact: P infinite.
    const int l = es.multiplier();
    for (int i = 0; i < nu; ++i) es.e(l, i) += w * r[i], es.e(i, l) += w * r[i];
    const double compliance = penalty.exact ? 0.0 : 1 / (2 * P);
    es.e(l, l) -= w * compliance;
    es.F[l] -= w * compliance * penalty.history;
    // The multiplier's Schur complement -(M/(2P) + R_u K^-1 R_u^T): the spin of the director
    // costs layer-parallel shear, so R_u K^-1 R_u^T ~ M / eta_shear.
    es.s(es.np, es.np) -= w * (compliance + 1 / etaShear);
  } else {
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < nu; ++j) es.e(i, j) += 2 * P * w * r[i] * r[j];
      es.F[i] -= w * r[i] * penalty.history;
    }
  }
}

void addBending(const PointGeometry &g, double B, double historyMoment, const double nd[2], double w, ElementSystem &es) {
  const double t[2] = {-nd[1], nd[0]};  // layer tangent
  for (int a = 0; a < es.nen; ++a) {
    const double ta = t[0] * g.dNdx[a][0] + t[1] * g.dNdx[a][1];
    for (int b = 0; b < es.nen; ++b) es.e(es.vel(a, 2), es.vel(b, 2)) += B * w * ta * (t[0] * g.dNdx[b][0] + t[1] * g.dNdx[b][1]);
    es.F[es.vel(a, 2)] -= w * ta * historyMoment;
  }
}

void addTraction(const PointGeometry &g, const double t[2], double w, ElementSystem &es) {
  for (int a = 0; a < es.nen; ++a)
    for (int s = 0; s < 2; ++s) es.F[es.vel(a, s)] += w * g.N[a] * t[s];
}

void eliminateDirichlet(const bool fixed[], const double values[], ElementSystem &es) {
  const int n = es.n();
  for (int i = 0; i < es.nu(); ++i) {
    if (!fixed[i]) continue;
    const double gval = values[i];
    for (int r = 0; r < n; ++r) {
      if (r == i) continue;
      es.F[r] -= es.e(r, i) * gval;
      es.e(r, i) = 0;
      es.e(i, r) = 0;
    }
    es.F[i] = es.e(i, i) * gval;
  }
}

} // namespace kernels
} // namespace lamina
