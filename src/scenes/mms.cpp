// Donea-Huerta manufactured solution with a smoothly varying viscosity eta = R^((x + y)/2):
// Dirichlet velocity on all walls; diagnostics u_L2, p_L2.
#include <cmath>

#include "lamina/donea_huerta.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class MmsScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "mms"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "mms_", "Manufactured solution (Donea-Huerta) options", NULL);
    PetscCall(LaminaOptionsReal("-eta_ratio", "Viscosity ratio across the box, eta = R^((x+y)/2)", NULL, ratio_, &ratio_, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-mms_eta_ratio", ratio_));
    beta_ = 0.5 * std::log(ratio_);
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override { return doneaHuertaWalls(); }
  static void exact(const double x[2], double u[2], double *p) { doneaHuertaExact(x, u, p); }
  double viscosity(const double x[2]) const { return std::exp(beta_ * (x[0] + x[1])); }
  // f = -div(2 eta D(u)) + grad p, with div(2 eta D) = 2 D grad(eta) + eta lap(u) as div u = 0.
  void pointInput(const MaterialPoint &p, Material &scratch, PointInput &in) const override {
    scratch.eta = scratch.etaS = viscosity(p.x);
    in.material = &scratch;
    bodyForce(p.x, in.force);
  }
  void bodyForce(const double x[2], double f[2]) const {
    double Fx[4], Fy[4];
    doneaHuertaPolynomial(x[0], Fx);
    doneaHuertaPolynomial(x[1], Fy);
    const double eta = viscosity(x), ex = beta_ * eta, ey = beta_ * eta;
    const double D11 = Fx[1] * Fy[1], D22 = -Fx[1] * Fy[1];
    const double D12 = 0.5 * (Fx[0] * Fy[2] - Fx[2] * Fy[0]);
    const double lapU = Fx[2] * Fy[1] + Fx[0] * Fy[3], lapV = -Fx[3] * Fy[0] - Fx[1] * Fy[2];
    f[0] = -(2 * (ex * D11 + ey * D12) + eta * lapU) + (1 - 2 * x[0]);
    f[1] = -(2 * (ex * D12 + ey * D22) + eta * lapV);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    const StokesSystem &stokes = *state.stokes;
    PetscReal uL2, pL2;
    PetscFunctionBeginUser;
    PetscCall(stokes.errorNorms(exact, &uL2, &pL2));
    out.set("u_L2", uL2);
    out.set("p_L2", pL2);
    PetscFunctionReturn(0);
  }

private:
  PetscReal ratio_ = 100.0, beta_ = 0.5 * std::log(100.0);
};

} // namespace
LAMINA_REGISTER_SCENE(MmsScene, "mms", "Donea-Huerta manufactured solution, variable viscosity");
} // namespace lamina
