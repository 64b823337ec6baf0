// Advection test without a Stokes solve: particles in a prescribed rigid rotation about the box
// centre (a disc of them, so the flow maps it onto itself), optionally spinning up in time
// (omega (1 + a t): the step-start velocity then costs first order in time, -time_order 2 the
// second), or in a simple shear that wraps them through a periodic x. Diagnostics
// position_error: the largest distance of a particle from its exact position at the final time;
// director_error: the largest angle between a particle's director (initially vertical, a
// material normal: paper eq. 1) and its exact turn.
#include <cmath>
#include <cstring>

#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class RotationScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "rotation"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    const char *flows[] = {"rigid", "shear"};
    PetscInt flow = shear_ ? 1 : 0;
    PetscOptionsBegin(comm, "rotation_", "Rotation (advection test) options", NULL);
    PetscCall(LaminaOptionsEList("-flow", "Prescribed flow: rigid rotation or periodic simple shear", NULL, flows, 2, flows[flow], &flow, NULL));
    PetscCall(LaminaOptionsReal("-omega", "Angular velocity of the rigid rotation", NULL, omega_, &omega_, NULL));
    PetscCall(LaminaOptionsReal("-spin_up", "Rigid rotation at omega (1 + a t): the rate a (0: steady)", NULL, spinUp_, &spinUp_, NULL));
    PetscCall(LaminaOptionsReal("-radius", "Particles kept within this radius of the centre (rigid)", NULL, radius_, &radius_, NULL));
    PetscCall(LaminaOptionsReal("-rate", "Shear rate of the shear flow v_x = rate (y - 1/2)", NULL, rate_, &rate_, NULL));
    PetscCall(LaminaOptionsReal("-revolutions", "Run time in revolutions (rigid) or box-width wraps of the top particles (shear)", NULL, revolutions_, &revolutions_, NULL));
    PetscOptionsEnd();
    shear_ = flow == 1;
    PetscCall(requireFinite(comm, "-rotation_omega", omega_));
    PetscCall(requireFinite(comm, "-rotation_spin_up", spinUp_));
    PetscCheck(omega_ != 0, comm, kInputError, "option -rotation_omega must be non-zero");
    PetscCall(requirePositive(comm, "-rotation_radius", radius_));
    PetscCall(requirePositive(comm, "-rotation_rate", rate_));
    PetscCall(requirePositive(comm, "-rotation_revolutions", revolutions_));
    const double period = shear_ ? 2.0 / rate_ : 2 * M_PI / std::fabs(omega_);
    PetscCheck(std::isfinite(revolutions_ * period) && revolutions_ <= 1e6, comm, kInputError,
               "option -rotation_revolutions must be at most 1e6 (the end time is revolutions x period), got %g", (double)revolutions_);
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.periodicX = shear_;
    d.maxSteps = 1000000;
    d.particlesMin = 0;  // the empty corners outside the disc must stay empty
    // Rigid: period 2 pi / omega. Shear: the top row (y = 1) moves rate/2 per unit time.
    d.maxTime = shear_ ? revolutions_ * 2.0 / rate_ : revolutions_ * 2 * M_PI / std::fabs(omega_);
    return d;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.particles = true;
    n.stokes = false;
    n.particleFields = {{"origin", 2, PETSC_REAL}, {Particles::kDirector, 2, PETSC_REAL}};
    return n;
  }
  PetscErrorCode initialiseParticles(Particles &particles) const override {
    PetscFunctionBeginUser;
    if (!shear_) {
      const double r2 = radius_ * radius_;
      PetscCall(particles.removeWhere([r2](const double x[2]) {
        return (x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5) > r2;
      }, 0));
    }
    double *pos, *origin;
    PetscCall(particles.get(Particles::kPosition, &pos));
    PetscCall(particles.get("origin", &origin));
    std::memcpy(origin, pos, sizeof(double) * 2 * particles.localCount());
    PetscCall(particles.restore(Particles::kPosition, &pos));
    PetscCall(particles.restore("origin", &origin));
    PetscCall(particles.assignDirector([](const double *, double n[2]) { n[0] = 0, n[1] = 1; }));
    PetscFunctionReturn(0);
  }
  void prescribedVelocity(const double x[2], PetscReal t, double v[2]) const override {
    if (shear_) {
      v[0] = rate_ * (x[1] - 0.5);
      v[1] = 0;
    } else {
      const double w = omega_ * (1 + spinUp_ * t);
      v[0] = -w * (x[1] - 0.5);
      v[1] = w * (x[0] - 0.5);
    }
  }
  // The rigid rotation's angle at time t (the shear turns no material normal of a horizontal line).
  double angle(double t) const { return shear_ ? 0.0 : omega_ * (t + 0.5 * spinUp_ * t * t); }
  void exactPosition(const double x0[2], double t, double x[2]) const {
    if (shear_) {
      x[0] = x0[0] + rate_ * (x0[1] - 0.5) * t;
      x[1] = x0[1];
    } else {
      const double c = std::cos(angle(t)), s = std::sin(angle(t)), dx = x0[0] - 0.5, dy = x0[1] - 0.5;
      x[0] = 0.5 + c * dx - s * dy;
      x[1] = 0.5 + s * dx + c * dy;
    }
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    const Particles &particles = *state.particles;
    double *pos, *origin, *n;
    PetscCall(particles.get(Particles::kPosition, &pos));
    PetscCall(particles.get("origin", &origin));
    PetscCall(particles.get(Particles::kDirector, &n));
    const Box &b = state.mesh.box();
    const double period = b.x1 - b.x0, exactN[2] = {-std::sin(angle(state.time)), std::cos(angle(state.time))};
    double err[2] = {0, 0};
    for (PetscInt k = 0; k < particles.localCount(); ++k) {
      double x[2];
      exactPosition(&origin[2 * k], state.time, x);
      double dx = pos[2 * k] - x[0];
      if (state.mesh.periodicX()) dx -= period * std::round(dx / period);  // nearest image
      err[0] = std::fmax(err[0], std::hypot(dx, pos[2 * k + 1] - x[1]));
      err[1] = std::fmax(err[1], std::fabs(std::atan2(n[2 * k] * exactN[1] - n[2 * k + 1] * exactN[0], n[2 * k] * exactN[0] + n[2 * k + 1] * exactN[1])));
    }
    PetscCall(particles.restore(Particles::kPosition, &pos));
    PetscCall(particles.restore("origin", &origin));
    PetscCall(particles.restore(Particles::kDirector, &n));
    double gerr[2];
    PetscCall(MPIU_Allreduce(err, gerr, 2, MPI_DOUBLE, MPI_MAX, state.mesh.comm()));
    out.set("position_error", gerr[0]);
    out.set("position_error_per_element", gerr[0] / state.mesh.elementWidth(0));
    out.set("director_error", gerr[1]);
    PetscFunctionReturn(0);
  }

private:
  bool shear_ = false;
  PetscReal omega_ = 2 * M_PI, spinUp_ = 0, radius_ = 0.45, rate_ = 1.0, revolutions_ = 1.0;
};

} // namespace
LAMINA_REGISTER_SCENE(RotationScene, "rotation", "Particle advection in a prescribed rotation or periodic shear");
} // namespace lamina
