#include "lamina/viscoelastic.hpp"

#include "lamina/materials.hpp"
#include <algorithm>

#include "lamina/rheology.hpp"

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

PetscErrorCode prepareHistory(const Scene &scene, Particles &particles, const PetscScalar *velocityLocal,
                              StressRate rate, PetscReal dtElastic) {
  PetscFunctionBeginUser;
  ElasticFields f{particles};
  PetscCall(f.get());
  double *pos = f.pos, *stress = f.stress, *history = f.history, *director = f.director;
  const PetscInt *material = f.material;
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    const Material &m = scene.material(material[k]);
    const MaxwellModes mm = maxwellModes(m, dtElastic);
    const double *n = director ? &director[2 * k] : kUp;
    double w = 0;
    if (velocityLocal) {
      double v[2], L[2][2];
      particles.interpolate(velocityLocal, &pos[2 * k], v, L);
      // Without a director (isotropic scene) the director rate has no frame: Jaumann.
      w = (rate == StressRate::Jaumann || !director) ? rheology::continuumSpin(L) : rheology::directorSpin(L, n);
    }
    double sHat[3];
    rheology::corotate(&stress[3 * k], w, dtElastic, sHat);
    rheology::historyStress(sHat, n, mm.chiN, mm.chiS, &history[3 * k]);
  }
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}

PetscErrorCode updateStress(const Scene &scene, Particles &particles, const PetscScalar *velocityLocal,
                            PetscReal dt, PetscReal dtElastic) {
  PetscFunctionBeginUser;
  ElasticFields f{particles};
  PetscCall(f.get());
  double *pos = f.pos, *stress = f.stress, *history = f.history, *director = f.director;
  const PetscInt *material = f.material;
  const double blend = std::min(1.0, (double)(dt / dtElastic));
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    const Material &m = scene.material(material[k]);
    const MaxwellModes mm = maxwellModes(m, dtElastic);
    const double *n = director ? &director[2 * k] : kUp;
    double v[2], L[2][2];
    particles.interpolate(velocityLocal, &pos[2 * k], v, L);
    const double D[3] = {L[0][0], L[1][1], L[0][1] + L[1][0]};
    rheology::Matrix3 C;
    rheology::layeredViscous(mm.eta, mm.etaS, n, C);
    for (int i = 0; i < 3; ++i) {
      const double fresh = C[i][0] * D[0] + C[i][1] * D[1] + C[i][2] * D[2] + history[3 * k + i];
      // dt < dt_e: the stored stress moves the fraction dt/dt_e towards the new one.
      stress[3 * k + i] += blend * (fresh - stress[3 * k + i]);
    }
  }
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}

} // namespace lamina
