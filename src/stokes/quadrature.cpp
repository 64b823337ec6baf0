#include "lamina/quadrature.hpp"

#include "lamina/kernels.hpp"
#include "lamina/options.hpp"

#include <cmath>

namespace lamina {

PetscErrorCode QuadratureOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  const char *kinds[] = {"gauss", "particles"}, *properties[] = {"average", "nearest", "laminate", "linear"};
  // Gauss points with the element average of the particles' properties by default: the
  // particles as quadrature points need LSC on the Schur block (doc/performance.md).
  PetscInt k = kind == QuadratureKind::Particles ? 1 : 0, p = (PetscInt)property;
  PetscOptionsBegin(comm, NULL, "Assembly quadrature options", NULL);
  PetscCall(LaminaOptionsEList("-quadrature", "Assembly quadrature: Gauss points or the particles", NULL, kinds, 2, kinds[k], &k, NULL));
  PetscCall(LaminaOptionsEList("-gauss_property",
                               "With -quadrature gauss and particles: element average, nearest particle, laminate (the average with the layer-shear viscosity harmonic), or linear (the particles' least-squares linear fit in the element, at the Gauss point)",
                               NULL, properties, 4, properties[p], &p, NULL));
  PetscOptionsEnd();
  kind = k == 1 ? QuadratureKind::Particles : QuadratureKind::Gauss;
  property = (GaussProperty)p;
  PetscFunctionReturn(0);
}

template <int dim>
ElementMapT<dim>::ElementMapT(const Mesh &mesh, const PetscInt e[3]) : element_(mesh.elementType<dim>()), dofs_(mesh.nodalDofs()) {
  mesh.elementGeometry<dim>(e, nodes_, X_);
}

// The one reference-to-physical map of the assembly (kernels::mapPoint): the quadrature's
// positions and strain rates are those of the element kernels.
template <int dim> void ElementMapT<dim>::strainRate(const double xi[dim], const PetscScalar *velocityLocal, double D[]) const {
  kernels::PointGeometryT<dim> g;
  kernels::mapPoint(element_, X_, xi, g);
  const int nen = element_.nodesPerElement();
  double v[kMaxNodes<dim>][dim];
  for (int a = 0; a < nen; ++a)
    for (int i = 0; i < dim; ++i) v[a][i] = PetscRealPart(velocityLocal[dofs_ * nodes_[a] + i]);
  kernels::strainRate(g, nen, v, D);
}

template <int dim> void ElementMapT<dim>::operator()(const double xi[dim], double x[dim]) const { kernels::mapPosition(element_, X_, xi, x); }

template <int dim> void FunctionQuadratureT<dim>::points(const PetscInt e[3], std::vector<QuadraturePointT<dim>> &out) const {
  out.clear();
  const ElementMapT<dim> map(mesh_, e);
  for (const ReferencePointT<dim> &r : mesh_.elementType<dim>().assemblyRule()) {
    QuadraturePointT<dim> q{{}, r.weight, {}};
    for (int d = 0; d < dim; ++d) q.xi[d] = r.xi[d];
    MaterialPointT<dim> mp{{}, 0};
    map(r.xi, mp.x);
    double D[kernels::kVoigt<dim>];
    if (velocity_) map.strainRate(r.xi, velocity_, D), mp.strainRate = D;
    coefficient_(mp, q.c);
    out.push_back(q);
  }
}

template class ElementMapT<2>;
template class ElementMapT<3>;
template class FunctionQuadratureT<2>;
template class FunctionQuadratureT<3>;

template <int dim>
ParticleQuadratureT<dim>::ParticleQuadratureT(const Particles &particles, CoefficientFunctionT<dim> coefficient, const QuadratureOptions &options,
                                              const PetscScalar *velocityLocal, bool positionFree)
    : particles_(particles), coefficient_(std::move(coefficient)), kind_(options.kind), property_(options.property), velocity_(velocityLocal),
      positionFree_(positionFree) {
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kPosition, &pos_));
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kXi, &xi_));
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kWeight, &weight_));
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kMaterial, &material_));
  if (particles.hasField(Particles::kDirector)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kDirector, &director_));
  if (particles.hasField(Particles::kHistory)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kHistory, &history_));
  if (particles.hasField(Particles::kCoupleStress)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kCoupleStress, &couple_));
  if (particles.hasField(Particles::kCorotation)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kCorotation, &corotation_));
  if (particles.hasField(Particles::kSpinStress)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kSpinStress, &spin_));
}

template <int dim> inline MaterialPointT<dim> ParticleQuadratureT<dim>::materialPoint(PetscInt k, const double x[dim]) const {
  constexpr int voigt = kernels::kVoigt<dim>;
  MaterialPointT<dim> p{{}, material_[k]};
  for (int d = 0; d < dim; ++d) p.x[d] = x[d];
  p.director = director_ ? &director_[dim * k] : nullptr;
  p.history = history_ ? &history_[voigt * k] : nullptr;
  p.coupleStress = couple_ ? &couple_[k] : nullptr;
  p.spinStress = spin_ ? &spin_[k] : nullptr;
  p.corotation = corotation_ ? &corotation_[voigt * k] : nullptr;
  return p;
}

template <int dim> ParticleQuadratureT<dim>::~ParticleQuadratureT() {
  particles_.restore(Particles::kPosition, &pos_);
  particles_.restore(Particles::kXi, &xi_);
  particles_.restore(Particles::kWeight, &weight_);
  particles_.restore(Particles::kMaterial, &material_);
  if (director_) particles_.restore(Particles::kDirector, &director_);
  if (history_) particles_.restore(Particles::kHistory, &history_);
  if (couple_) particles_.restore(Particles::kCoupleStress, &couple_);
  if (corotation_) particles_.restore(Particles::kCorotation, &corotation_);
  if (spin_) particles_.restore(Particles::kSpinStress, &spin_);
}

// Weighted sum of coefficients (the element average of the particles' properties).
template <int dim> static void accumulate(CoefficientT<dim> &sum, const CoefficientT<dim> &c, double w) {
  constexpr int voigt = CoefficientT<dim>::kVoigt;
  for (int i = 0; i < voigt; ++i)
    for (int j = 0; j < voigt; ++j) sum.C[i][j] += w * c.C[i][j];
  sum.eta += w * c.eta;
  sum.etaShear += w * c.etaShear;
  for (int d = 0; d < dim; ++d) sum.f[d] += w * c.f[d];
  sum.invKappa += w * c.invKappa;  // volume average of the compliance
  for (int i = 0; i < voigt; ++i) sum.history[i] += w * c.history[i];
  sum.coupleHistory += w * c.coupleHistory;
  for (int i = 0; i < voigt; ++i) sum.corotation[i] += w * c.corotation[i];
  sum.continuumSpin = c.continuumSpin;
  sum.penalty += w * c.penalty;
  sum.penaltyHistory += w * c.penaltyHistory;
  sum.exactConstraint = sum.exactConstraint || c.exactConstraint;
  sum.bending += w * c.bending;
  for (int d = 0; d < dim; ++d) sum.n[d] += w * c.n[d];  // averaged directors are renormalised where they are used
}

// The laminate average of an element cut by layer interfaces (issue 26): the arithmetic average
// of C (the normal modes, side by side; and the spread of the particles' directors, which the
// arithmetic mean represents exactly for a uniform strain rate) with the materials'
// layer-parallel shear viscosity eta_s, in series across the layers, averaged harmonically
// instead: C changes by 2 (harmonic - arithmetic mean of eta_s) Lambda(n), Lambda the
// layer-shear projector of the mean director.
void laminate(double shearChange, Coefficient &c) {
  const double len = std::hypot(c.n[0], c.n[1]);
  if (len == 0) return;
  const double n[2] = {c.n[0] / len, c.n[1] / len};
  rheology::Matrix3 L;
  rheology::layerProjector(n, L);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.C[i][j] += 2 * shearChange * L[i][j];
  c.etaShear += shearChange;
}

namespace {
// The weighted least-squares linear fit of the particles' state in an element, in the
// reference coordinates: s(xi) = sum_k lambda_k(xi) s_k with lambda_k = w_k phi_k . M^-1 phi(xi),
// phi = (1, xi), M = sum_k w_k phi_k phi_k^T. It reproduces constants and linear fields, so a
// smoothly varying property (the director across a folding layer) reaches the Gauss points at
// second order where the element average is first order. Only for an element of one material
// whose particles fix a plane (else the element average).
template <int dim> struct LinearFit {
  double inverse[dim + 1][dim + 1], total = 0;
  bool build(const PetscInt *pts, PetscInt n, const double *xi, const double *weight, const PetscInt *material) {
    constexpr int m = dim + 1;
    if (n < m + 1) return false;
    double M[m][2 * m] = {};
    for (PetscInt t = 0; t < n; ++t) {
      const PetscInt k = pts[t];
      if (material[k] != material[pts[0]]) return false;
      double phi[m] = {1};
      for (int d = 0; d < dim; ++d) phi[d + 1] = xi[dim * k + d];
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) M[i][j] += weight[k] * phi[i] * phi[j];
      total += weight[k];
    }
    if (!(total > 0)) return false;
    for (int i = 0; i < m; ++i) M[i][m + i] = 1;
    for (int c = 0; c < m; ++c) {  // Gauss-Jordan with partial pivoting on the small SPD matrix
      int pivot = c;
      for (int i = c + 1; i < m; ++i)
        if (std::fabs(M[i][c]) > std::fabs(M[pivot][c])) pivot = i;
      if (std::fabs(M[pivot][c]) < 1e-8 * total) return false;  // the particles lie on a line
      for (int j = 0; j < 2 * m; ++j) std::swap(M[c][j], M[pivot][j]);
      const double diag = M[c][c];
      for (int j = 0; j < 2 * m; ++j) M[c][j] /= diag;
      for (int i = 0; i < m; ++i)
        if (i != c) {
          const double f = M[i][c];
          for (int j = 0; j < 2 * m; ++j) M[i][j] -= f * M[c][j];
        }
    }
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) inverse[i][j] = M[i][m + j];
    return true;
  }
  // a = M^-1 phi(xi) of a Gauss point.
  void at(const double xiGauss[dim], double a[dim + 1]) const {
    double phi[dim + 1] = {1};
    for (int d = 0; d < dim; ++d) phi[d + 1] = xiGauss[d];
    for (int i = 0; i <= dim; ++i) {
      a[i] = 0;
      for (int j = 0; j <= dim; ++j) a[i] += inverse[i][j] * phi[j];
    }
  }
  // Particle k's share lambda_k (they sum to 1 over the element; some may be negative).
  double weight(PetscInt k, const double *xi, const double *w, const double a[dim + 1]) const {
    double s = a[0];
    for (int d = 0; d < dim; ++d) s += a[d + 1] * xi[dim * k + d];
    return w[k] * s;
  }
};

// The weighted sum of the particles' state fields (the fit's shares), as one material point:
// the director renormalised, the carried stresses as summed; a field the particles lack stays
// absent.
template <int dim> struct FittedState {
  static constexpr int voigt = kernels::kVoigt<dim>;
  double director[dim] = {}, history[voigt] = {}, corotation[voigt] = {}, couple = 0, spin = 0;
  bool hasDirector = false, hasHistory = false, hasCorotation = false, hasCouple = false, hasSpin = false;
  void add(const MaterialPointT<dim> &p, double w) {
    if ((hasDirector = p.director))
      for (int d = 0; d < dim; ++d) director[d] += w * p.director[d];
    if ((hasHistory = p.history))
      for (int i = 0; i < voigt; ++i) history[i] += w * p.history[i];
    if ((hasCorotation = p.corotation))
      for (int i = 0; i < voigt; ++i) corotation[i] += w * p.corotation[i];
    if ((hasCouple = p.coupleStress)) couple += w * *p.coupleStress;
    if ((hasSpin = p.spinStress)) spin += w * *p.spinStress;
  }
  MaterialPointT<dim> point(const double x[dim], PetscInt material) {
    MaterialPointT<dim> p{{}, material};
    for (int d = 0; d < dim; ++d) p.x[d] = x[d];
    double len = 0;
    for (int d = 0; d < dim; ++d) len += director[d] * director[d];
    len = std::sqrt(len);
    if (hasDirector && len > 0) {
      for (int d = 0; d < dim; ++d) director[d] /= len;
      p.director = director;
    }
    p.history = hasHistory ? history : nullptr;
    p.corotation = hasCorotation ? corotation : nullptr;
    p.coupleStress = hasCouple ? &couple : nullptr;
    p.spinStress = hasSpin ? &spin : nullptr;
    return p;
  }
};
} // namespace

template <int dim> void ParticleQuadratureT<dim>::points(const PetscInt e[3], std::vector<QuadraturePointT<dim>> &out) const {
  constexpr int voigt = kernels::kVoigt<dim>;
  out.clear();
  const Mesh &m = particles_.mesh();
  PetscInt n;
  const PetscInt *pts = particles_.elementPoints(e[0], e[1], &n, dim == 3 ? e[2] : 0);
  const ElementMapT<dim> map(m, e);  // positions and the iterate's strain rate (power law)
  if (kind_ == QuadratureKind::Particles) {
    // The material points are the quadrature points (paper eq. 13).
    for (PetscInt t = 0; t < n; ++t) {
      const PetscInt k = pts[t];
      QuadraturePointT<dim> q{{}, weight_[k] / m.jacobianAt(e, &xi_[dim * k]), {}};  // the reference weight
      for (int d = 0; d < dim; ++d) q.xi[d] = xi_[dim * k + d];
      MaterialPointT<dim> mp = materialPoint(k, &pos_[dim * k]);
      double D[voigt];
      if (velocity_) map.strainRate(q.xi, velocity_, D), mp.strainRate = D;
      coefficient_(mp, q.c);
      out.push_back(q);
    }
    return;
  }
  // Gauss points carrying the particles' properties (material) at the Gauss point's position:
  // the weighted average over the element's particles, the nearest particle's, or their
  // weighted least-squares linear fit (LinearFit).
  // Without a strain rate and a position to read, the element average is the same at every
  // Gauss point: evaluated at the first, copied to the others.
  LinearFit<dim> fit;
  const bool linear = property_ == GaussProperty::Linear && fit.build(pts, n, xi_, weight_, material_);
  const bool once = (property_ == GaussProperty::Average || property_ == GaussProperty::Laminate || (property_ == GaussProperty::Linear && !linear)) && !velocity_ &&
                    positionFree_;
  for (const ReferencePointT<dim> &r : m.elementType<dim>().assemblyRule()) {
    QuadraturePointT<dim> q{{}, r.weight, {}};
    for (int d = 0; d < dim; ++d) q.xi[d] = r.xi[d];
    if (once && !out.empty()) {
      q.c = out.front().c;
      out.push_back(q);
      continue;
    }
    double x[dim], D[voigt];
    map(r.xi, x);
    if (velocity_) map.strainRate(r.xi, velocity_, D);
    const double *strainRate = velocity_ ? D : nullptr;
    if (property_ == GaussProperty::Nearest) {
      double best = PETSC_MAX_REAL;
      PetscInt nearest = pts[0];
      for (PetscInt t = 0; t < n; ++t) {
        const PetscInt k = pts[t];
        double d2 = 0;
        for (int d = 0; d < dim; ++d) d2 += std::pow(xi_[dim * k + d] - r.xi[d], 2);
        if (d2 < best) best = d2, nearest = k;
      }
      MaterialPointT<dim> mp = materialPoint(nearest, x);
      mp.strainRate = strainRate;
      coefficient_(mp, q.c);
    } else if (linear) {
      // The particles' state (director, carried stresses) fitted at the Gauss point, and the
      // law evaluated there once: fitting the coefficients instead would fit the layered C,
      // whose layer-shear entry is far from linear in the director's angle (it undershoots
      // where the layering is steepest and seeds long waves).
      double a[dim + 1];
      fit.at(r.xi, a);
      FittedState<dim> state;
      for (PetscInt t = 0; t < n; ++t) state.add(materialPoint(pts[t], x), fit.weight(pts[t], xi_, weight_, a));
      MaterialPointT<dim> mp = state.point(x, material_[pts[0]]);
      mp.strainRate = strainRate;
      coefficient_(mp, q.c);
    } else {
      CoefficientT<dim> sum{};
      double total = 0, compliance = 0, firstShear = 0;
      const bool layered = property_ == GaussProperty::Laminate && director_;
      bool uniform = true;
      for (PetscInt t = 0; t < n; ++t) {
        const PetscInt k = pts[t];
        CoefficientT<dim> c{};
        MaterialPointT<dim> mp = materialPoint(k, x);
        mp.strainRate = strainRate;
        coefficient_(mp, c);
        accumulate(sum, c, weight_[k]);
        total += weight_[k];
        if (layered) {
          compliance += weight_[k] / c.etaShear;
          uniform = uniform && (t == 0 || c.etaShear == firstShear);
          if (t == 0) firstShear = c.etaShear;
        }
      }
      accumulate(q.c, sum, 1.0 / total);
      // One material eta_s throughout (an uncut element): the laminate is the average.
      if constexpr (dim == 2)
        if (layered && !uniform) laminate(total / compliance - q.c.etaShear, q.c);
    }
    out.push_back(q);
  }
}

template class ParticleQuadratureT<2>;
template class ParticleQuadratureT<3>;

} // namespace lamina
