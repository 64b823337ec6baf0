#include "lamina/particle_stress.hpp"

#include "lamina/voigt.hpp"

namespace lamina {

namespace {
const double kUp[2] = {0, 1};

// The particle fields the Maxwell update reads and writes, held for one pass.
struct ElasticFields {
  const Particles &particles;
  double *pos = nullptr, *stress = nullptr, *history = nullptr, *director = nullptr, *couple = nullptr, *spin = nullptr;
  PetscInt *material = nullptr, *cell = nullptr;
  PetscErrorCode get() {
    PetscFunctionBeginUser;
    PetscCall(particles.get(Particles::kPosition, &pos));
    PetscCall(particles.get(Particles::kStress, &stress));
    PetscCall(particles.get(Particles::kHistory, &history));
    PetscCall(particles.get(Particles::kMaterial, &material));
    if (particles.hasField(Particles::kDirector)) PetscCall(particles.get(Particles::kDirector, &director));
    if (particles.hasField(Particles::kCoupleStress)) PetscCall(particles.get(Particles::kCoupleStress, &couple));
    if (particles.hasField(Particles::kSpinStress)) PetscCall(particles.get(Particles::kSpinStress, &spin));
    PetscCall(particles.get(Particles::kCell, &cell));
    PetscFunctionReturn(0);
  }
  PetscErrorCode restore() {
    PetscFunctionBeginUser;
    PetscCall(particles.restore(Particles::kPosition, &pos));
    PetscCall(particles.restore(Particles::kStress, &stress));
    PetscCall(particles.restore(Particles::kHistory, &history));
    PetscCall(particles.restore(Particles::kMaterial, &material));
    if (director) PetscCall(particles.restore(Particles::kDirector, &director));
    if (couple) PetscCall(particles.restore(Particles::kCoupleStress, &couple));
    if (spin) PetscCall(particles.restore(Particles::kSpinStress, &spin));
    PetscCall(particles.restore(Particles::kCell, &cell));
    PetscFunctionReturn(0);
  }
};
// The velocity gradient L_ij = dv_i/dx_j at a 3-D particle (zero without a velocity yet).
void gradient3d(const Particles &particles, const PetscScalar *velocityLocal, const double x[3], double L[3][3]) {
  double v[3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) L[i][j] = 0;
  if (velocityLocal) interpolateVelocity(particles.mesh(), velocityLocal, x, v, L);
}

// The spin the stress corotates with: the continuum spin, or the director's (-stress_rate).
void spin3d(const MaterialModel &model, const double L[3][3], const double *director, double W[3][3]) {
  if (model.stressRate() == StressRate::Jaumann || !director) rheology::Voigt<3>::continuumSpin(L, W);
  else rheology::Voigt<3>::directorSpin(L, director, W);
}

// 3-D: the same two halves with the Voigt<3> algebra (6 components); the fixed-point coupling
// only, and no couple stresses (refused in 3-D).
PetscErrorCode carryParticleStress3d(const MaterialModel &model, Particles &particles, const PetscScalar *velocityLocal, PetscReal dt) {
  PetscFunctionBeginUser;
  ElasticFields f{particles};
  PetscCall(f.get());
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    double L[3][3], W[3][3];
    gradient3d(particles, velocityLocal, &f.pos[3 * k], L);
    spin3d(model, L, f.director ? &f.director[3 * k] : nullptr, W);
    carryStress3d(&f.stress[6 * k], W, dt, &f.history[6 * k]);
  }
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}

PetscErrorCode updateParticleStress3d(const MaterialModel &model, const MaterialLookup &materials, Particles &particles, const PetscScalar *velocityLocal,
                                      PetscReal dt) {
  PetscFunctionBeginUser;
  static const double up[3] = {0, 0, 1};
  ElasticFields f{particles};
  PetscCall(f.get());
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    double L[3][3], D[3][3], Dv[6], target[6];
    gradient3d(particles, velocityLocal, &f.pos[3 * k], L);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) D[i][j] = 0.5 * (L[i][j] + L[j][i]);
    rheology::Voigt<3>::fromTensor(D, true, Dv);
    const Material &m = materials(f.material[k]);
    pointStress3d(m, f.director ? &f.director[3 * k] : up, &f.history[6 * k], Dv, model.dtElastic(), target);
    blendStress3d(target, &f.history[6 * k], dt, model.dtElastic(), &f.stress[6 * k]);
  }
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}
} // namespace

PetscErrorCode carryParticleStress(const MaterialModel &model, Particles &particles, const PetscScalar *velocityLocal, PetscReal dt) {
  PetscFunctionBeginUser;
  if (particles.dim() == 3) PetscFunctionReturn(carryParticleStress3d(model, particles, velocityLocal, dt));
  ElasticFields f{particles};
  PetscCall(f.get());
  double *corotation = nullptr;
  if (model.coupling() == CorotationCoupling::Monolithic) PetscCall(particles.get(Particles::kCorotation, &corotation));
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    double w = 0;
    if (velocityLocal) {
      double v[2], L[2][2];
      particles.interpolate(velocityLocal, &f.pos[2 * k], v, L);
      w = model.spin(L, f.director ? &f.director[2 * k] : nullptr);
    }
    carryStress(&f.stress[3 * k], w, dt, &f.history[3 * k]);
    if (!corotation) continue;
    // Newton for the spin: carried(w) ~ carried(w_k) + G (w - w_k), G = dt d(R s R^T)/d angle.
    double dR[3], *G = &corotation[3 * k];
    rheology::rotateStressDerivative(&f.stress[3 * k], w * dt, dR);
    rheology::deviator(dR, G);
    for (int i = 0; i < 3; ++i) G[i] *= dt;
  }
  if (corotation) PetscCall(particles.restore(Particles::kCorotation, &corotation));
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}

PetscErrorCode updateParticleStress(const MaterialModel &model, const MaterialLookup &materials, Particles &particles,
                                    const PetscScalar *velocityLocal, const double *relativeSpin, PetscReal dt) {
  PetscFunctionBeginUser;
  if (particles.dim() == 3) PetscFunctionReturn(updateParticleStress3d(model, materials, particles, velocityLocal, dt));
  ElasticFields f{particles};
  PetscCall(f.get());
  const Mesh &mesh = particles.mesh();
  const PetscReal dtElastic = model.dtElastic();
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    double v[2], L[2][2], gradPhi[2] = {0, 0};
    particles.interpolate(velocityLocal, &f.pos[2 * k], v, L, f.couple ? gradPhi : nullptr);
    const double D[3] = {L[0][0], L[1][1], L[0][1] + L[1][0]};
    const double *n = f.director ? &f.director[2 * k] : kUp;
    const double curvatureRate = -n[1] * gradPhi[0] + n[0] * gradPhi[1];  // t . grad phi3, t = (-n2, n1)
    const double *carried = &f.history[3 * k];
    MaterialPoint p{{f.pos[2 * k], f.pos[2 * k + 1]}, f.material[k]};
    p.director = n;
    p.history = carried;
    p.coupleStress = f.couple ? &f.couple[k] : nullptr;
    p.spinStress = f.spin ? &f.spin[k] : nullptr;
    const Material &m = materials(f.material[k]);
    const MaterialResponse r = evaluateMaterial(m, p, D, curvatureRate, dtElastic);
    // Each part of the point's law updates the state it carries.
    const StepClose step{dt, dtElastic, relativeSpin ? &relativeSpin[mesh.cellLocalIndex(f.cell[k] % mesh.mx(), f.cell[k] / mesh.mx())] : nullptr};
    CarriedState state;
    state.stress = &f.stress[3 * k], state.history = &f.history[3 * k];
    state.coupleStress = f.couple ? &f.couple[k] : nullptr;
    state.spinStress = f.spin ? &f.spin[k] : nullptr;
    m.law.memory->closeStep(m, r, step, state);
    m.law.coupleStress->closeStep(m, r, step, state);
  }
  PetscCall(f.restore());
  PetscFunctionReturn(0);
}

} // namespace lamina
