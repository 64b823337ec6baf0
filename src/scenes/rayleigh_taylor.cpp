// Isoviscous Rayleigh-Taylor instability of van Keken et al. (1997): box 0.9142 x 1, a light
// layer below y = 0.2 + 0.02 cos(pi x / 0.9142), dense fluid above (density contrast 1, gravity
// 1, viscosity 1), no slip top and bottom, free slip sides. Diagnostics: the vrms(t) series and
// its maximum vrms_max at t_vrms_max (reference 3.0916e-3 at 208.99).
#include <cmath>

#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

constexpr double kWidth = 0.9142;

class RayleighTaylorScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "rayleigh_taylor"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "rayleigh_taylor_", "Rayleigh-Taylor (van Keken 1997) options", NULL);
    PetscCall(LaminaOptionsReal("-amplitude", "Interface perturbation amplitude", NULL, amplitude_, &amplitude_, NULL));
    PetscCall(LaminaOptionsReal("-end_time", "Run until this time", NULL, endTime_, &endTime_, NULL));
    PetscCall(LaminaOptionsReal("-dt_max", "Largest time step", NULL, dtMax_, &dtMax_, NULL));
    PetscOptionsEnd();
    PetscCall(requireFinite(comm, "-rayleigh_taylor_amplitude", amplitude_));
    PetscCall(requirePositive(comm, "-rayleigh_taylor_end_time", endTime_));
    PetscCall(requirePositive(comm, "-rayleigh_taylor_dt_max", dtMax_));
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.box = Box{0, kWidth, 0, 1};
    d.maxSteps = 100000;
    d.maxTime = endTime_;
    d.dtMax = dtMax_;
    return d;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.particles = true;
    n.buoyancy = true;
    return n;
  }
  PetscErrorCode initialiseParticles(Particles &particles) const override {
    const double A = amplitude_;
    return particles.assignMaterial([A](const double x[2]) {
      return x[1] > 0.2 + A * std::cos(M_PI * x[0] / kWidth) ? PetscInt(1) : PetscInt(0);
    });
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;
    bc.wall = {WallType::FreeSlip, WallType::FreeSlip, WallType::NoSlip, WallType::NoSlip};
    return bc;
  }
  // Isoviscous, the dense fluid above (material 1): density contrast 1, gravity 1.
  const Material &material(PetscInt id) const override { return fluids_[id == 1 ? 1 : 0]; }
  PetscInt materialCount() const override { return 2; }
  void pointInput(const MaterialPoint &p, Material &, PointInput &in) const override {
    in.material = &material(p.material);
    in.gravity = 1.0;
  }
  bool pointInputReadsPosition() const override { return false; }
  PetscErrorCode observe(const SceneState &state) override {
    PetscReal uL2, pL2;
    PetscFunctionBeginUser;
    PetscCall(state.stokes->errorNorms([](const double *, double u[2], double *p) { u[0] = u[1] = *p = 0; }, &uL2, &pL2));
    times_.push_back(state.time);
    vrms_.push_back(uL2 / std::sqrt(kWidth));
    PetscFunctionReturn(0);
  }
  PetscErrorCode archive(Archive &ar) override {
    PetscFunctionBeginUser;
    PetscCall(ar.reals("rayleigh_taylor/time", &times_));
    PetscCall(ar.reals("rayleigh_taylor/vrms", &vrms_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    // Maximum of the series, refined by the parabola through the largest sample and its neighbours.
    size_t k = 0;
    for (size_t i = 1; i < vrms_.size(); ++i)
      if (vrms_[i] > vrms_[k]) k = i;
    double vmax = vrms_.empty() ? 0 : vrms_[k], tmax = times_.empty() ? 0 : times_[k];
    if (k > 0 && k + 1 < vrms_.size()) {
      const double t0 = times_[k - 1], t1 = times_[k], t2 = times_[k + 1];
      const double v0 = vrms_[k - 1], v1 = vrms_[k], v2 = vrms_[k + 1];
      const double d01 = (v1 - v0) / (t1 - t0), d12 = (v2 - v1) / (t2 - t1), a = (d12 - d01) / (t2 - t0);
      if (a < 0) {
        const double b = d01 - a * (t0 + t1);
        tmax = -b / (2 * a);
        vmax = v1 + d01 * (tmax - t1) + a * (tmax - t0) * (tmax - t1);
      }
    }
    out.set("vrms_max", vmax);
    out.set("t_vrms_max", tmax);
    out.set("max_is_interior", (long)(k > 0 && k + 1 < vrms_.size()));
    out.set("time", times_);
    out.set("vrms", vrms_);
    PetscFunctionReturn(0);
  }

private:
  PetscReal amplitude_ = 0.02, endTime_ = 300, dtMax_ = 2.0;
  const Material fluids_[2] = {Material{}, [] {
                                 Material dense;
                                 dense.density = 1;
                                 return dense;
                               }()};
  std::vector<double> times_, vrms_;
};

} // namespace
LAMINA_REGISTER_SCENE(RayleighTaylorScene, "rayleigh_taylor", "Isoviscous Rayleigh-Taylor instability (van Keken et al. 1997)");
} // namespace lamina
