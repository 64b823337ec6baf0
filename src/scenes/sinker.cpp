// Sinker: a square block of viscosity eta1 and density contrast drho in a fluid of viscosity
// eta0, free slip, gravity down. A solver-robustness test; diagnostic vrms. In 3-D (-mz > 0) a
// cube in the unit cube, gravity along -z.
#include <cmath>

#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class SinkerScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "sinker"; }
  PetscErrorCode setDimension(MPI_Comm, int dim) override {
    dim_ = dim;
    return 0;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.buoyancy = drho_ * gravity_ != 0;
    return n;
  }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "sinker_", "Sinker options", NULL);
    PetscCall(LaminaOptionsReal("-eta0", "Viscosity of the surrounding fluid", NULL, eta0_, &eta0_, NULL));
    PetscCall(LaminaOptionsReal("-eta1", "Viscosity of the block", NULL, eta1_, &eta1_, NULL));
    PetscCall(LaminaOptionsReal("-drho", "Density excess of the block", NULL, drho_, &drho_, NULL));
    PetscCall(LaminaOptionsReal("-size", "Side of the square block (centred in the box)", NULL, size_, &size_, NULL));
    PetscCall(LaminaOptionsReal("-gravity", "Gravity (acts in -y; 3-D: -z)", NULL, gravity_, &gravity_, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-sinker_eta0", eta0_));
    PetscCall(requirePositive(comm, "-sinker_eta1", eta1_));
    PetscCall(requireFinite(comm, "-sinker_drho", drho_));
    PetscCall(requireFinite(comm, "-sinker_gravity", gravity_));
    PetscCheck(size_ > 0 && size_ < 1, comm, kInputError, "option -sinker_size must lie in (0, 1), got %g", (double)size_);
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override { return BoundaryConditions{}; }
  bool inside(const double x[]) const {
    for (int d = 0; d < dim_; ++d)
      if (!(std::fabs(x[d] - 0.5) < 0.5 * size_)) return false;
    return true;
  }
  void pointInput(const MaterialPointT<3> &p, Material &scratch, PointInput3 &in) const override {
    const bool block = inside(p.x);
    scratch.eta = scratch.etaS = block ? eta1_ : eta0_;
    scratch.density = block ? drho_ : 0.0;
    in.material = &scratch;
    in.gravity = gravity_;
  }
  void pointInput(const MaterialPoint &p, Material &scratch, PointInput &in) const override {
    const bool block = inside(p.x);
    scratch.eta = scratch.etaS = block ? eta1_ : eta0_;
    scratch.density = block ? drho_ : 0.0;
    in.material = &scratch;
    in.gravity = gravity_;
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    const StokesSystem &stokes = *state.stokes;
    PetscReal uL2, pL2;
    PetscFunctionBeginUser;
    // Norms of the solution itself: the error against zero.
    PetscCall(stokes.errorNorms(
        [dim = dim_](const double *, double u[], double *p) {
          for (int c = 0; c < dim; ++c) u[c] = 0;
          *p = 0;
        },
        &uL2, &pL2));
    const Box &b = stokes.mesh().box();
    const double volume = (b.x1 - b.x0) * (b.y1 - b.y0) * (dim_ == 3 ? b.z1 - b.z0 : 1.0);
    out.set("vrms", uL2 / std::sqrt(volume));
    PetscFunctionReturn(0);
  }

private:
  int dim_ = 2;
  PetscReal eta0_ = 1.0, eta1_ = 100.0, drho_ = 1.0, size_ = 0.25, gravity_ = 1.0;
};

} // namespace
LAMINA_REGISTER_SCENE(SinkerScene, "sinker", "Square sinker, viscosity and density contrast");
} // namespace lamina
