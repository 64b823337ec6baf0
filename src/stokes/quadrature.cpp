#include "lamina/quadrature.hpp"

#include "lamina/options.hpp"

#include <cmath>

namespace lamina {

PetscErrorCode QuadratureOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  const char *kinds[] = {"gauss", "particles"}, *properties[] = {"average", "nearest"};
  // Gauss points with the element average of the particles' properties by default: the
  // particles as quadrature points need LSC on the Schur block (doc/performance.md).
  PetscInt k = kind == QuadratureKind::Particles ? 1 : 0, p = property == GaussProperty::Nearest ? 1 : 0;
  PetscOptionsBegin(comm, NULL, "Assembly quadrature options", NULL);
  PetscCall(LaminaOptionsEList("-quadrature", "Assembly quadrature: Gauss points or the particles", NULL, kinds, 2, kinds[k], &k, NULL));
  PetscCall(LaminaOptionsEList("-gauss_property", "With -quadrature gauss and particles: element average or nearest particle", NULL, properties, 2,
                              properties[p], &p, NULL));
  PetscOptionsEnd();
  kind = k == 1 ? QuadratureKind::Particles : QuadratureKind::Gauss;
  property = p == 1 ? GaussProperty::Nearest : GaussProperty::Average;
  PetscFunctionReturn(0);
}

ElementMap::ElementMap(const Mesh &mesh, PetscInt ei, PetscInt ej) : element_(mesh.element()) {
  PetscInt nodes[kMaxElementNodes];
  mesh.elementGeometry(ei, ej, nodes, X_);
}

void ElementMap::operator()(const double xi[2], double x[2]) const {
  double N[kMaxElementNodes], dN[kMaxElementNodes][2];
  element_.shape(xi, N, dN);
  x[0] = x[1] = 0;
  for (int a = 0; a < element_.nodesPerElement(); ++a) x[0] += N[a] * X_[a][0], x[1] += N[a] * X_[a][1];
}

void FunctionQuadrature::points(PetscInt ei, PetscInt ej, std::vector<QuadraturePoint> &out) const {
  out.clear();
  const ElementMap map(mesh_, ei, ej);
  for (const ReferencePoint &r : mesh_.element().assemblyRule()) {
    QuadraturePoint q{{r.xi[0], r.xi[1]}, r.weight, {}};
    MaterialPoint mp{{0, 0}, 0};
    map(r.xi, mp.x);
    coefficient_(mp, q.c);
    out.push_back(q);
  }
}

ParticleQuadrature::ParticleQuadrature(const Particles &particles, CoefficientFunction coefficient,
                                       const QuadratureOptions &options)
    : particles_(particles), coefficient_(std::move(coefficient)), kind_(options.kind), property_(options.property) {
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kPosition, &pos_));
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kXi, &xi_));
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kWeight, &weight_));
  PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kMaterial, &material_));
  if (particles.hasField(Particles::kDirector)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kDirector, &director_));
  if (particles.hasField(Particles::kHistory)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kHistory, &history_));
  if (particles.hasField(Particles::kCoupleStress)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kCoupleStress, &couple_));
  if (particles.hasField(Particles::kCorotation)) PetscCallAbort(PETSC_COMM_SELF, particles.get(Particles::kCorotation, &corotation_));
}

MaterialPoint ParticleQuadrature::materialPoint(PetscInt k, const double x[2]) const {
  MaterialPoint p{{x[0], x[1]}, material_[k]};
  p.director = director_ ? &director_[2 * k] : nullptr;
  p.history = history_ ? &history_[3 * k] : nullptr;
  p.coupleStress = couple_ ? &couple_[k] : nullptr;
  p.corotation = corotation_ ? &corotation_[3 * k] : nullptr;
  return p;
}

ParticleQuadrature::~ParticleQuadrature() {
  particles_.restore(Particles::kPosition, &pos_);
  particles_.restore(Particles::kXi, &xi_);
  particles_.restore(Particles::kWeight, &weight_);
  particles_.restore(Particles::kMaterial, &material_);
  if (director_) particles_.restore(Particles::kDirector, &director_);
  if (history_) particles_.restore(Particles::kHistory, &history_);
  if (couple_) particles_.restore(Particles::kCoupleStress, &couple_);
  if (corotation_) particles_.restore(Particles::kCorotation, &corotation_);
}

// Weighted sum of coefficients (the element average of the particles' properties).
static void accumulate(Coefficient &sum, const Coefficient &c, double w) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) sum.C[i][j] += w * c.C[i][j];
  sum.eta += w * c.eta;
  sum.f[0] += w * c.f[0];
  sum.f[1] += w * c.f[1];
  sum.invKappa += w * c.invKappa;  // volume average of the compliance
  for (int i = 0; i < 3; ++i) sum.history[i] += w * c.history[i];
  sum.coupleHistory += w * c.coupleHistory;
  for (int i = 0; i < 3; ++i) sum.corotation[i] += w * c.corotation[i];
  sum.continuumSpin = c.continuumSpin;
  sum.penalty += w * c.penalty;
  sum.bending += w * c.bending;
  sum.n[0] += w * c.n[0];  // averaged directors are renormalised where they are used
  sum.n[1] += w * c.n[1];
}

void ParticleQuadrature::points(PetscInt ei, PetscInt ej, std::vector<QuadraturePoint> &out) const {
  out.clear();
  const Mesh &m = particles_.mesh();
  PetscInt n;
  const PetscInt *pts = particles_.elementPoints(ei, ej, &n);
  const double toReference = 4.0 / (m.elementWidth(ei) * m.elementHeight(ej));
  if (kind_ == QuadratureKind::Particles) {
    // The material points are the quadrature points (paper eq. 13).
    for (PetscInt t = 0; t < n; ++t) {
      const PetscInt k = pts[t];
      QuadraturePoint q{{xi_[2 * k], xi_[2 * k + 1]}, weight_[k] * toReference, {}};
      coefficient_(materialPoint(k, &pos_[2 * k]), q.c);
      out.push_back(q);
    }
    return;
  }
  // Gauss points carrying the particles' properties (material) at the Gauss point's position:
  // the weighted average over the element's particles, or the nearest particle's.
  const ElementMap map(m, ei, ej);
  for (const ReferencePoint &r : m.element().assemblyRule()) {
    QuadraturePoint q{{r.xi[0], r.xi[1]}, r.weight, {}};
    double x[2];
    map(r.xi, x);
    if (property_ == GaussProperty::Nearest) {
      double best = PETSC_MAX_REAL;
      PetscInt nearest = pts[0];
      for (PetscInt t = 0; t < n; ++t) {
        const PetscInt k = pts[t];
        const double d = std::pow(xi_[2 * k] - r.xi[0], 2) + std::pow(xi_[2 * k + 1] - r.xi[1], 2);
        if (d < best) best = d, nearest = k;
      }
      coefficient_(materialPoint(nearest, x), q.c);
    } else {
      Coefficient sum{};
      double total = 0;
      for (PetscInt t = 0; t < n; ++t) {
        const PetscInt k = pts[t];
        Coefficient c{};
        coefficient_(materialPoint(k, x), c);
        accumulate(sum, c, weight_[k]);
        total += weight_[k];
      }
      accumulate(q.c, sum, 1.0 / total);
    }
    out.push_back(q);
  }
}

} // namespace lamina
