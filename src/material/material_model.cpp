#include "lamina/material_model.hpp"

#include <algorithm>

#include "lamina/options.hpp"
#include "lamina/particles.hpp"

namespace lamina {

namespace {
const double kUp[2] = {0, 1};

// The particle fields the Maxwell update reads and writes, held for one pass.
struct ElasticFields {
  const Particles &particles;
  double *pos = nullptr, *stress = nullptr, *history = nullptr, *director = nullptr;
  PetscInt *material = nullptr;
  PetscErrorCode get() {
    PetscFunctionBeginUser;
    PetscCall(particles.get(Particles::kPosition, &pos));
    PetscCall(particles.get(Particles::kStress, &stress));
    PetscCall(particles.get(Particles::kHistory, &history));
    PetscCall(particles.get(Particles::kMaterial, &material));
    if (particles.hasField(Particles::kDirector)) PetscCall(particles.get(Particles::kDirector, &director));
    PetscFunctionReturn(0);
  }
  PetscErrorCode restore() {
    PetscFunctionBeginUser;
    PetscCall(particles.restore(Particles::kPosition, &pos));
    PetscCall(particles.restore(Particles::kStress, &stress));
    PetscCall(particles.restore(Particles::kHistory, &history));
    PetscCall(particles.restore(Particles::kMaterial, &material));
    if (director) PetscCall(particles.restore(Particles::kDirector, &director));
    PetscFunctionReturn(0);
  }
};
} // namespace

MaxwellModes maxwellModes(const Material &m, double dtElastic) {
  MaxwellModes mm{m.eta, m.etaS, 0, 0};
  if (dtElastic > 0 && m.elastic()) {
    rheology::maxwellFactors(m.eta, m.mu, dtElastic, &mm.eta, &mm.chiN);
    rheology::maxwellFactors(m.etaS, m.muS > 0 ? m.muS : m.mu * m.etaS / m.eta, dtElastic, &mm.etaS, &mm.chiS);
  }
  return mm;
}

MaterialResponse evaluateMaterial(const Material &m, const double *director, const double *carriedStress,
                                  const double *strainRate, double dtElastic) {
  MaterialResponse r;
  const MaxwellModes mm = maxwellModes(m, dtElastic);
  const double *n = director ? director : kUp;
  // Equal viscosities give the isotropic matrix whatever the director.
  rheology::layeredViscous(mm.eta, mm.etaS, n, r.C);
  r.eta = mm.eta;
  if (carriedStress) rheology::historyStress(carriedStress, n, mm.chiN, mm.chiS, r.history);
  else r.history[0] = r.history[1] = r.history[2] = 0;
  for (int i = 0; i < 3; ++i) {
    const double viscous = strainRate ? r.C[i][0] * strainRate[0] + r.C[i][1] * strainRate[1] + r.C[i][2] * strainRate[2] : 0.0;
    r.stress[i] = viscous + r.history[i];
  }
  return r;
}

void carryStress(const double stress[3], double spin, double dt, double carried[3]) {
  double rotated[3];
  rheology::rotateStress(stress, spin * dt, rotated);
  rheology::deviator(rotated, carried);
}

void blendStress(const MaterialResponse &r, const double carried[3], double dt, double dtElastic, double stress[3]) {
  // The discrete divergence leaves D with a small trace: the deviator is kept. The rotation is
  // already exact over dt, so the blend only shortens the relaxation (frame-indifferent).
  const double blend = std::min(1.0, dt / dtElastic);
  double target[3];
  rheology::deviator(r.stress, target);
  for (int i = 0; i < 3; ++i) stress[i] = carried[i] + blend * (target[i] - carried[i]);
}

PetscErrorCode MaterialModel::setFromOptions(MPI_Comm comm, PetscReal dtElasticDefault, bool elastic) {
  PetscFunctionBeginUser;
  dtElastic_ = dtElasticDefault;
  const char *rates[] = {"director", "jaumann"};
  PetscInt rate = stressRate_ == StressRate::Jaumann ? 1 : 0;
  PetscOptionsBegin(comm, NULL, "Material model (visco-elasticity) options", NULL);
  PetscCall(LaminaOptionsReal("-dt_elastic", "Elastic time step of the Maxwell update (visco-elastic scenes)", NULL, dtElastic_, &dtElastic_, NULL));
  PetscCall(LaminaOptionsEList("-stress_rate", "Corotational stress rate: director spin W^n or continuum spin W", NULL, rates, 2, rates[rate], &rate, NULL));
  PetscOptionsEnd();
  stressRate_ = rate == 1 ? StressRate::Jaumann : StressRate::Director;
  if (elastic) PetscCall(requirePositive(comm, "-dt_elastic", dtElastic_));
  else dtElastic_ = 0;  // purely viscous: no Maxwell factors anywhere
  PetscFunctionReturn(0);
}

PetscErrorCode MaterialModel::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  if (dtElastic_ > 0)
    PetscCall(PetscViewerASCIIPrintf(viewer, "material model: Maxwell, dt_elastic %g, stress rate %s\n", (double)dtElastic_,
                                     stressRate_ == StressRate::Jaumann ? "jaumann" : "director"));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "material model: viscous\n"));
  PetscFunctionReturn(0);
}

void MaterialModel::coefficient(const Material &m, const MaterialPoint &p, double gravity, Coefficient &c) const {
  const MaterialResponse r = evaluateMaterial(m, p.director, p.history, nullptr, dtElastic_);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.C[i][j] = r.C[i][j];
  for (int i = 0; i < 3; ++i) c.history[i] = r.history[i];
  c.eta = r.eta;
  c.f[0] = 0;
  c.f[1] = -m.density * gravity;
  c.invKappa = m.bulkViscosity > 0 ? 1.0 / m.bulkViscosity : 0.0;
}

PetscErrorCode MaterialModel::prepareHistory(Particles &particles, const PetscScalar *velocityLocal, PetscReal dt) const {
  PetscFunctionBeginUser;
  ElasticFields f{particles};
  PetscCall(f.get());
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    double w = 0;
    if (velocityLocal) {
      double v[2], L[2][2];
      particles.interpolate(velocityLocal, &f.pos[2 * k], v, L);
      // Without a director (isotropic scene) the director rate has no frame: Jaumann.
      w = (stressRate_ == StressRate::Jaumann || !f.director) ? rheology::continuumSpin(L) : rheology::directorSpin(L, &f.director[2 * k]);
    }
    carryStress(&f.stress[3 * k], w, dt, &f.history[3 * k]);
  }
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}

PetscErrorCode MaterialModel::updateStress(const MaterialLookup &materials, Particles &particles,
                                           const PetscScalar *velocityLocal, PetscReal dt) const {
  PetscFunctionBeginUser;
  ElasticFields f{particles};
  PetscCall(f.get());
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    double v[2], L[2][2];
    particles.interpolate(velocityLocal, &f.pos[2 * k], v, L);
    const double D[3] = {L[0][0], L[1][1], L[0][1] + L[1][0]};
    const MaterialResponse r = evaluateMaterial(materials(f.material[k]), f.director ? &f.director[2 * k] : nullptr, &f.history[3 * k], D, dtElastic_);
    blendStress(r, &f.history[3 * k], dt, dtElastic_, &f.stress[3 * k]);
  }
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}

} // namespace lamina
