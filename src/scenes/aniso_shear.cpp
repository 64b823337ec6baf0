// A homogeneous layered slab in simple shear (periodic x, bottom fixed, top moving at
// rate * height), director n = (sin theta, cos theta) from the y axis. Diagnostics: the
// homogeneous stress sigma_xy, sigma_xx (= C(n) D(u_h) averaged over the particles, weighted),
// and with an evolving director theta_final and the largest error of cot(theta) against the
// material-line solution cot(theta) = cot(theta0) - strain (doc/theory.md §7).
#include <cmath>

#include "lamina/materials.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class AnisoShearScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "aniso_shear"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "aniso_shear_", "Layered simple shear options", NULL);
    PetscCall(LaminaOptionsReal("-rate", "Shear rate (top velocity / height)", NULL, rate_, &rate_, NULL));
    PetscCall(LaminaOptionsReal("-theta", "Director angle from the y axis [degrees]", NULL, thetaDeg_, &thetaDeg_, NULL));
    PetscCall(LaminaOptionsReal("-eta", "Normal viscosity", NULL, eta_, &eta_, NULL));
    PetscCall(LaminaOptionsReal("-eta_s", "Layer-parallel shear viscosity", NULL, etaS_, &etaS_, NULL));
    PetscCall(LaminaOptionsReal("-height", "Slab height", NULL, height_, &height_, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-aniso_shear_rate", rate_));
    PetscCall(requireFinite(comm, "-aniso_shear_theta", thetaDeg_));
    PetscCall(requirePositive(comm, "-aniso_shear_eta", eta_));
    PetscCall(requirePositive(comm, "-aniso_shear_eta_s", etaS_));
    PetscCheck(etaS_ <= eta_, comm, kInputError, "option -aniso_shear_eta_s must not exceed -aniso_shear_eta (%g > %g)", (double)etaS_, (double)eta_);
    PetscCall(requirePositive(comm, "-aniso_shear_height", height_));
    material_.eta = eta_;
    material_.etaS = etaS_;
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.box = Box{0, 1, 0, height_};
    d.periodicX = true;
    d.particlesMin = 0;  // homogeneous: nothing to refill
    return d;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.particles = true;
    n.layered = material_.layered();
    n.particleFields = {{Particles::kDirector, 2, PETSC_REAL}, {"director0", 2, PETSC_REAL}};
    return n;
  }
  const Material &material(PetscInt) const override { return material_; }
  bool pointInputReadsPosition() const override { return false; }
  PetscErrorCode initialiseParticles(Particles &particles) const override {
    PetscFunctionBeginUser;
    double *n, *n0;
    PetscCall(particles.get(Particles::kDirector, &n));
    PetscCall(particles.get("director0", &n0));
    const double t = thetaDeg_ * M_PI / 180;
    for (PetscInt k = 0; k < particles.localCount(); ++k) {
      n[2 * k] = n0[2 * k] = std::sin(t);
      n[2 * k + 1] = n0[2 * k + 1] = std::cos(t);
    }
    PetscCall(particles.restore(Particles::kDirector, &n));
    PetscCall(particles.restore("director0", &n0));
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;
    bc.wall = {WallType::Open, WallType::Open, WallType::NoSlip, WallType::Velocity};  // sides: periodic
    const double top = rate_ * height_, h = height_;
    bc.velocity = [top, h](const double x[2], double v[2]) {
      v[0] = x[1] > 0.5 * h ? top : 0.0;
      v[1] = 0;
    };
    return bc;
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    const Particles &particles = *state.particles;
    double *pos, *w, *n, *n0;
    PetscCall(particles.get(Particles::kPosition, &pos));
    PetscCall(particles.get(Particles::kWeight, &w));
    PetscCall(particles.get(Particles::kDirector, &n));
    PetscCall(particles.get("director0", &n0));
    const double strain = rate_ * state.time;
    double local[5] = {0, 0, 0, 0, 0}, cotError = 0;  // w sxy, w sxx, w, theta sum, count
    for (PetscInt k = 0; k < particles.localCount(); ++k) {
      double v[2], L[2][2];
      particles.interpolate(state.velocityLocal, &pos[2 * k], v, L);
      const double D[3] = {L[0][0], L[1][1], L[0][1] + L[1][0]};
      MaterialPoint point{{pos[2 * k], pos[2 * k + 1]}, 0};
      point.director = &n[2 * k];
      const MaterialResponse r = evaluateMaterial(material_, point, D, 0.0, 0.0);  // viscous: the stress C D
      local[0] += w[k] * r.stress[2];
      local[1] += w[k] * r.stress[0];
      local[2] += w[k];
      double theta = std::atan2(n[2 * k], n[2 * k + 1]) * 180 / M_PI;  // from the y axis
      if (theta < 0) theta += 180;
      local[3] += theta;
      local[4] += 1;
      // The normal of a material line: cot(theta) = n_y / n_x = cot(theta0) - strain.
      const double expected = n0[2 * k + 1] / n0[2 * k] - strain;
      cotError = std::fmax(cotError, std::fabs(n[2 * k + 1] / n[2 * k] - expected) / std::fmax(1.0, std::fabs(expected)));
    }
    PetscCall(particles.restore(Particles::kPosition, &pos));
    PetscCall(particles.restore(Particles::kWeight, &w));
    PetscCall(particles.restore(Particles::kDirector, &n));
    PetscCall(particles.restore("director0", &n0));
    double global[5], gcot;
    PetscCall(MPIU_Allreduce(local, global, 5, MPI_DOUBLE, MPI_SUM, state.mesh.comm()));
    PetscCall(MPIU_Allreduce(&cotError, &gcot, 1, MPI_DOUBLE, MPI_MAX, state.mesh.comm()));
    out.set("sigma_xy", global[0] / global[2]);
    out.set("sigma_xx", global[1] / global[2]);
    out.set("theta_final", global[3] / global[4]);
    out.set("strain", strain);
    out.set("cot_theta_error", gcot);  // relative, largest over the particles
    PetscFunctionReturn(0);
  }

private:
  PetscReal rate_ = 1, thetaDeg_ = 30, eta_ = 10, etaS_ = 1, height_ = 1;
  Material material_;
};

} // namespace
LAMINA_REGISTER_SCENE(AnisoShearScene, "aniso_shear", "Layered slab in simple shear (periodic x)");
} // namespace lamina
