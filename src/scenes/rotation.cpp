// Advection test without a Stokes solve: particles in a prescribed rigid rotation about the box
// centre (a disc of them, so the flow maps it onto itself), optionally spinning up in time
// (omega (1 + a t): the step-start velocity then costs first order in time, -time_order 2 the
// second), or in a simple shear that wraps them through a periodic x. Diagnostics
// position_error: the largest distance of a particle from its exact position at the final time;
// director_error: the largest angle between a particle's director (initially vertical, a
// material normal: paper eq. 1) and its exact turn.
// In 3-D (-mz > 0) the rigid rotation turns a ball of particles about the cube's diagonal
// (1, 1, 1)/sqrt(3) through the centre, so that on a 2 x 2 x 2 process grid they cross rank
// faces, edges and the corner at the centre; the director starts along z and turns with the
// body (exact: R(angle) e_z, Rodrigues).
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
  PetscErrorCode setDimension(MPI_Comm, int dim) override {
    dim_ = dim;
    return 0;
  }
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
    PetscCheck(!(shear_ && dim_ == 3), comm, kInputError, "option -rotation_flow shear: 2-D only (it needs a periodic x)");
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
    n.particleFields = {{"origin", dim_, PETSC_REAL}, {Particles::kDirector, dim_, PETSC_REAL}};
    return n;
  }
  PetscErrorCode initialiseParticles(Particles &particles) const override {
    PetscFunctionBeginUser;
    if (!shear_) {
      const double r2 = radius_ * radius_;
      const int dim = dim_;
      PetscCall(particles.removeWhere([r2, dim](const double x[]) {
        double d2 = (x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5);
        if (dim == 3) d2 += (x[2] - 0.5) * (x[2] - 0.5);
        return d2 > r2;
      }, 0));
    }
    double *pos, *origin;
    PetscCall(particles.get(Particles::kPosition, &pos));
    PetscCall(particles.get("origin", &origin));
    std::memcpy(origin, pos, sizeof(double) * dim_ * particles.localCount());
    PetscCall(particles.restore(Particles::kPosition, &pos));
    PetscCall(particles.restore("origin", &origin));
    if (dim_ == 3) PetscCall(particles.assignDirector([](const double *, double n[]) { n[0] = 0, n[1] = 0, n[2] = 1; }));
    else PetscCall(particles.assignDirector([](const double *, double n[2]) { n[0] = 0, n[1] = 1; }));
    PetscFunctionReturn(0);
  }
  void prescribedVelocity(const double x[2], PetscReal t, double v[2]) const override {
    if (shear_) {
      v[0] = rate_ * (x[1] - 0.5);
      v[1] = 0;
    } else if (dim_ == 3) {  // omega a x (x - c)
      const double w = omega_ * (1 + spinUp_ * t) / std::sqrt(3.0), r[3] = {x[0] - 0.5, x[1] - 0.5, x[2] - 0.5};
      v[0] = w * (r[2] - r[1]);
      v[1] = w * (r[0] - r[2]);
      v[2] = w * (r[1] - r[0]);
    } else {
      const double w = omega_ * (1 + spinUp_ * t);
      v[0] = -w * (x[1] - 0.5);
      v[1] = w * (x[0] - 0.5);
    }
  }
  // The rotation by angle t about the diagonal axis a (Rodrigues): v cos t + (a x v) sin t + a (a.v)(1 - cos t).
  static void rotate3(const double v[3], double t, double out[3]) {
    const double a = 1 / std::sqrt(3.0), c = std::cos(t), s = std::sin(t), dot = a * (v[0] + v[1] + v[2]);
    const double cross[3] = {a * (v[2] - v[1]), a * (v[0] - v[2]), a * (v[1] - v[0])};
    for (int d = 0; d < 3; ++d) out[d] = v[d] * c + cross[d] * s + a * dot * (1 - c);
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
    double err[2] = {0, 0};  // the largest position error and director angle
    if (dim_ == 3) errors3(particles.localCount(), pos, origin, n, state.time, err);
    else errors2(state.mesh, particles.localCount(), pos, origin, n, state.time, err);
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
  void errors2(const Mesh &mesh, PetscInt count, const double *pos, const double *origin, const double *n, double t, double err[2]) const {
    const Box &b = mesh.box();
    const double period = b.x1 - b.x0, exactN[2] = {-std::sin(angle(t)), std::cos(angle(t))};
    for (PetscInt k = 0; k < count; ++k) {
      double x[2];
      exactPosition(&origin[2 * k], t, x);
      double dx = pos[2 * k] - x[0];
      if (mesh.periodicX()) dx -= period * std::round(dx / period);  // nearest image
      err[0] = std::fmax(err[0], std::hypot(dx, pos[2 * k + 1] - x[1]));
      err[1] = std::fmax(err[1], std::fabs(std::atan2(n[2 * k] * exactN[1] - n[2 * k + 1] * exactN[0], n[2 * k] * exactN[0] + n[2 * k + 1] * exactN[1])));
    }
  }
  void errors3(PetscInt count, const double *pos, const double *origin, const double *n, double t, double err[2]) const {
    const double up[3] = {0, 0, 1};
    double exactN[3];
    rotate3(up, angle(t), exactN);
    for (PetscInt k = 0; k < count; ++k) {
      const double r0[3] = {origin[3 * k] - 0.5, origin[3 * k + 1] - 0.5, origin[3 * k + 2] - 0.5}, *m = &n[3 * k];
      double r[3];
      rotate3(r0, angle(t), r);
      err[0] = std::fmax(err[0], std::sqrt(std::pow(pos[3 * k] - 0.5 - r[0], 2) + std::pow(pos[3 * k + 1] - 0.5 - r[1], 2) + std::pow(pos[3 * k + 2] - 0.5 - r[2], 2)));
      const double cross[3] = {m[1] * exactN[2] - m[2] * exactN[1], m[2] * exactN[0] - m[0] * exactN[2], m[0] * exactN[1] - m[1] * exactN[0]};
      const double sine = std::sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]), cosine = m[0] * exactN[0] + m[1] * exactN[1] + m[2] * exactN[2];
      err[1] = std::fmax(err[1], std::fabs(std::atan2(sine, cosine)));
    }
  }

private:
  int dim_ = 2;
  bool shear_ = false;
  PetscReal omega_ = 2 * M_PI, spinUp_ = 0, radius_ = 0.45, rate_ = 1.0, revolutions_ = 1.0;
};

} // namespace
LAMINA_REGISTER_SCENE(RotationScene, "rotation", "Particle advection in a prescribed rotation or periodic shear");
} // namespace lamina
