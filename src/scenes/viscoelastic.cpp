// Maxwell visco-elastic tests (paper §2.1, §3). ve_buildup: homogeneous pure shear at constant
// rate from a stress-free start (series time, sigma_xx; with dt = dt_e the discrete stress is
// 2 eta D (1 - r^n), r = eta / (eta + mu dt_e)). ve_shear: simple shear of a slab (periodic x,
// top velocity V, height h), layered or isotropic, director frozen or evolving (series time,
// sigma_xy, sigma_xx). Stresses are the particle averages of the stored (deviatoric) stress.
// In 3-D (-mz > 0) both run in the x-z plane, z vertical, in a box with the exact velocity on all
// six walls (no periodic x in 3-D): ve_buildup v = (D (x - 1/2), 0, -D (z - 1/2)), ve_shear
// v = (V z / h, 0, 0) with the director (sin theta, 0, cos theta); sigma_xy is then s_xz.
#include <cmath>

#include "lamina/materials.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

// Weighted mean of the particles' stored stress (3 Voigt components in 2-D, 6 in 3-D).
PetscErrorCode meanStress(const Particles &particles, double mean[6]) {
  PetscFunctionBeginUser;
  const int V = particles.dim() == 3 ? 6 : 3;
  double *s, *w, local[7] = {0, 0, 0, 0, 0, 0, 0}, global[7];
  PetscCall(particles.get(Particles::kStress, &s));
  PetscCall(particles.get(Particles::kWeight, &w));
  for (PetscInt k = 0; k < particles.localCount(); ++k) {
    for (int i = 0; i < V; ++i) local[i] += w[k] * s[V * k + i];
    local[V] += w[k];
  }
  PetscCall(particles.restore(Particles::kStress, &s));
  PetscCall(particles.restore(Particles::kWeight, &w));
  PetscCall(MPIU_Allreduce(local, global, V + 1, MPI_DOUBLE, MPI_SUM, particles.mesh().comm()));
  for (int i = 0; i < V; ++i) mean[i] = global[i] / global[V];
  PetscFunctionReturn(0);
}

// What the Maxwell test scenes share: one material, its coefficients at every point, and the
// particle-mean stress series.
class MaxwellTestScene : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  PetscErrorCode setDimension(MPI_Comm, int dim) override {
    dim_ = dim;
    return 0;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.particles = true;
    n.layered = m_.layered();
    n.particleFields = fields();
    return n;
  }
  virtual std::vector<ParticleField> fields() const { return {}; }
  const Material &material(PetscInt) const override { return m_; }
  bool pointInputReadsPosition() const override { return false; }
  PetscErrorCode observe(const SceneState &state) override {
    double s[6];
    PetscFunctionBeginUser;
    PetscCall(meanStress(*state.particles, s));
    times_.push_back(state.time);
    sxx_.push_back(s[0]);
    sxy_.push_back(s[dim_ == 3 ? 4 : 2]);  // the shear of the x-(vertical) plane
    PetscFunctionReturn(0);
  }
  PetscErrorCode archive(Archive &ar) override {
    PetscFunctionBeginUser;
    PetscCall(ar.reals("maxwell/time", &times_));
    PetscCall(ar.reals("maxwell/sigma_xx", &sxx_));
    PetscCall(ar.reals("maxwell/sigma_xy", &sxy_));
    PetscFunctionReturn(0);
  }

protected:
  explicit MaxwellTestScene(const Material &m) : m_(m) {}
  int dim_ = 2;
  Material m_;
  std::vector<double> times_, sxx_, sxy_;
};

class VeBuildupScene final : public MaxwellTestScene {
public:
  VeBuildupScene() : MaxwellTestScene(Material{"elastic", 1, 1, 0, 0, 1, 0, 0}) {}
  const char *name() const override { return "ve_buildup"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "ve_buildup_", "Visco-elastic stress build-up options", NULL);
    PetscCall(LaminaOptionsReal("-rate", "Pure-shear rate D_xx = -D_yy", NULL, rate_, &rate_, NULL));
    PetscCall(LaminaOptionsReal("-eta", "Viscosity", NULL, m_.eta, &m_.eta, NULL));
    PetscCall(LaminaOptionsReal("-mu", "Shear modulus", NULL, m_.mu, &m_.mu, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-ve_buildup_rate", rate_));
    PetscCall(requirePositive(comm, "-ve_buildup_eta", m_.eta));
    PetscCall(requirePositive(comm, "-ve_buildup_mu", m_.mu));
    m_.etaS = m_.eta;
    PetscCall(composeLaw(comm, "-ve_buildup_", m_));
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.maxSteps = 50;
    d.dtElastic = 0.1;
    d.particlesMin = 4;
    return d;
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;
    bc.wall = {WallType::Velocity, WallType::Velocity, WallType::Velocity, WallType::Velocity, WallType::Velocity, WallType::Velocity};
    const double e = rate_;
    if (dim_ == 3)
      bc.velocity = [e](const double x[], double v[]) {
        v[0] = e * (x[0] - 0.5);
        v[1] = 0;
        v[2] = -e * (x[2] - 0.5);
      };
    else
      bc.velocity = [e](const double x[2], double v[2]) {
        v[0] = e * (x[0] - 0.5);
        v[1] = -e * (x[1] - 0.5);
      };
    return bc;
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    out.set("time", times_);
    out.set("sigma_xx", sxx_);
    out.set("viscous_limit", 2 * m_.eta * rate_);
    out.set("r", m_.eta / (m_.eta + m_.mu * state.model->dtElastic()));
    PetscFunctionReturn(0);
  }

private:
  PetscReal rate_ = 0.01;
};

class VeShearScene final : public MaxwellTestScene {
public:
  VeShearScene() : MaxwellTestScene(Material{"layer", 100, 100, 0, 0, 100, 100, 0}) {}
  const char *name() const override { return "ve_shear"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscReal etaS = -1, muS = -1;
    PetscBool phiSet = PETSC_FALSE;
    PetscOptionsBegin(comm, "ve_shear_", "Visco-elastic simple shear options", NULL);
    PetscCall(LaminaOptionsReal("-V", "Top velocity", NULL, V_, &V_, NULL));
    PetscCall(LaminaOptionsReal("-h", "Height", NULL, h_, &h_, NULL));
    PetscCall(LaminaOptionsReal("-theta", "Director angle from the y axis [degrees] (3-D: from the z axis)", NULL, thetaDeg_, &thetaDeg_, NULL));
    PetscCall(LaminaOptionsReal("-phi", "3-D: director azimuth out of the x-z shear plane, towards y [degrees]", NULL, phiDeg_, &phiDeg_, &phiSet));
    PetscCall(LaminaOptionsReal("-eta", "Normal viscosity", NULL, m_.eta, &m_.eta, NULL));
    PetscCall(LaminaOptionsReal("-eta_s", "Layer-parallel shear viscosity (default eta)", NULL, etaS, &etaS, NULL));
    PetscCall(LaminaOptionsReal("-mu", "Shear modulus", NULL, m_.mu, &m_.mu, NULL));
    PetscCall(LaminaOptionsReal("-mu_s", "Layer-parallel shear modulus (default mu eta_s / eta)", NULL, muS, &muS, NULL));
    PetscOptionsEnd();
    m_.etaS = etaS > 0 ? etaS : m_.eta;
    m_.muS = muS > 0 ? muS : m_.mu * m_.etaS / m_.eta;
    PetscCall(requirePositive(comm, "-ve_shear_V", V_));
    PetscCall(requirePositive(comm, "-ve_shear_h", h_));
    PetscCall(requireFinite(comm, "-ve_shear_theta", thetaDeg_));
    PetscCall(requireFinite(comm, "-ve_shear_phi", phiDeg_));
    PetscCheck(dim_ == 3 || !phiSet, comm, kInputError, "option -ve_shear_phi: 3-D only (give -mz)");
    PetscCall(requirePositive(comm, "-ve_shear_eta", m_.eta));
    PetscCall(requirePositive(comm, "-ve_shear_eta_s", m_.etaS));
    PetscCheck(m_.etaS <= m_.eta, comm, kInputError, "option -ve_shear_eta_s must not exceed -ve_shear_eta");
    PetscCall(requirePositive(comm, "-ve_shear_mu", m_.mu));
    PetscCall(requirePositive(comm, "-ve_shear_mu_s", m_.muS));
    PetscCall(composeLaw(comm, "-ve_shear_", m_));
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.box = dim_ == 3 ? Box{0, 1, 0, 1, 0, h_} : Box{0, 1, 0, h_};
    d.periodicX = dim_ == 2;
    d.maxSteps = 1000000;
    d.maxTime = 1;
    d.dtElastic = 0.01;
    d.particlesMin = 0;
    return d;
  }
  std::vector<ParticleField> fields() const override { return {{Particles::kDirector, dim_, PETSC_REAL}}; }
  PetscErrorCode initialiseParticles(Particles &particles) const override {
    const double t = thetaDeg_ * M_PI / 180, f = phiDeg_ * M_PI / 180;
    if (dim_ == 3)
      return particles.assignDirector([t, f](const double *, double n[]) { n[0] = std::sin(t) * std::cos(f), n[1] = std::sin(t) * std::sin(f), n[2] = std::cos(t); });
    return particles.assignDirector([t](const double *, double n[2]) { n[0] = std::sin(t), n[1] = std::cos(t); });
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;
    const double V = V_, h = h_;
    if (dim_ == 3) {  // the exact simple shear on every wall
      bc.wall = {WallType::Velocity, WallType::Velocity, WallType::Velocity, WallType::Velocity, WallType::Velocity, WallType::Velocity};
      bc.velocity = [V, h](const double x[], double v[]) {
        v[0] = V * x[2] / h;
        v[1] = v[2] = 0;
      };
      return bc;
    }
    bc.wall = {WallType::Open, WallType::Open, WallType::NoSlip, WallType::Velocity};
    bc.velocity = [V, h](const double x[2], double v[2]) {
      v[0] = x[1] > 0.5 * h ? V : 0.0;
      v[1] = 0;
    };
    return bc;
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    out.set("time", times_);
    out.set("sigma_xy", sxy_);
    out.set("sigma_xx", sxx_);
    PetscFunctionReturn(0);
  }

private:
  PetscReal V_ = 0.05, h_ = 1, thetaDeg_ = 0, phiDeg_ = 0;
};

} // namespace
LAMINA_REGISTER_SCENE(VeBuildupScene, "ve_buildup", "Maxwell stress build-up in pure shear");
LAMINA_REGISTER_SCENE(VeShearScene, "ve_shear", "Maxwell simple shear of a (layered) slab, periodic x");
} // namespace lamina
