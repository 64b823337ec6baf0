// SolCx: viscosity jump at x = xc, free slip, single-mode forcing; exact reference in
// solcx_reference.cpp. Diagnostics u_L2, p_L2.
#include <memory>

#include "lamina/options.hpp"
#include "lamina/scene.hpp"
#include "lamina/solcx.hpp"

namespace lamina {
namespace {

class SolCxScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "solcx"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "solcx_", "SolCx options", NULL);
    PetscCall(LaminaOptionsReal("-eta0", "Viscosity for x < xc", NULL, eta0_, &eta0_, NULL));
    PetscCall(LaminaOptionsReal("-eta1", "Viscosity for x >= xc", NULL, eta1_, &eta1_, NULL));
    PetscCall(LaminaOptionsReal("-xc", "Position of the viscosity jump", NULL, xc_, &xc_, NULL));
    PetscCall(LaminaOptionsInt("-nz", "Vertical wavenumber of the forcing sin(nz pi y) cos(pi x)", NULL, nz_, &nz_, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-solcx_eta0", eta0_));
    PetscCall(requirePositive(comm, "-solcx_eta1", eta1_));
    PetscCheck(xc_ > 0 && xc_ < 1, comm, kInputError, "option -solcx_xc must lie in (0, 1), got %g", (double)xc_);
    PetscCall(requireAtLeast(comm, "-solcx_nz", nz_, 1));
    reference_ = std::make_unique<SolCxReference>(eta0_, eta1_, xc_, (int)nz_);
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override { return BoundaryConditions{}; }
  void pointInput(const MaterialPoint &p, Material &scratch, PointInput &in) const override {
    scratch.eta = scratch.etaS = p.x[0] < xc_ ? eta0_ : eta1_;
    in.material = &scratch;
    in.force[1] = std::sin(nz_ * M_PI * p.x[1]) * std::cos(M_PI * p.x[0]);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    const StokesSystem &stokes = *state.stokes;
    PetscReal uL2, pL2;
    PetscFunctionBeginUser;
    PetscCall(stokes.errorNorms([this](const double x[2], double u[2], double *p) { reference_->evaluate(x, u, p); },
                                &uL2, &pL2));
    out.set("u_L2", uL2);
    out.set("p_L2", pL2);
    PetscFunctionReturn(0);
  }

private:
  PetscReal eta0_ = 1.0, eta1_ = 1e6, xc_ = 0.5;
  PetscInt nz_ = 2;
  std::unique_ptr<SolCxReference> reference_;
};

} // namespace
LAMINA_REGISTER_SCENE(SolCxScene, "solcx", "SolCx viscosity jump benchmark (exact reference)");
} // namespace lamina
