// Manufactured solution with the layered tensor of paper eq. (8) and a smoothly varying
// director n = (sin phi, cos phi), phi = pi/6 + 0.6 sin(pi x) sin(pi y) (not mesh aligned):
// the Donea-Huerta velocity and pressure of `mms`, eta = 1, eta_s = eta / ratio, Dirichlet
// velocity on all walls. f = -div(C(n(x)) D(u)) + grad p, with the x-derivatives of C through
// dLambda/dphi (doc/theory.md §7). Diagnostics u_L2, p_L2.
#include <cmath>

#include "lamina/donea_huerta.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class AnisoMmsScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "aniso_mms"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "aniso_mms_", "Layered manufactured solution options", NULL);
    PetscCall(LaminaOptionsReal("-ratio", "eta / eta_s", NULL, ratio_, &ratio_, NULL));
    PetscOptionsEnd();
    PetscCheck(!PetscIsInfOrNanReal(ratio_) && ratio_ >= 1, comm, kInputError, "option -aniso_mms_ratio must be >= 1, got %g", (double)ratio_);
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override { return doneaHuertaWalls(); }
  static void exact(const double x[2], double u[2], double *p) { doneaHuertaExact(x, u, p); }
  // Director angle from the y axis and its gradient.
  static void angle(const double x[2], double *phi, double grad[2]) {
    const double sx = std::sin(M_PI * x[0]), sy = std::sin(M_PI * x[1]);
    *phi = M_PI / 6 + 0.6 * sx * sy;
    grad[0] = 0.6 * M_PI * std::cos(M_PI * x[0]) * sy;
    grad[1] = 0.6 * M_PI * sx * std::cos(M_PI * x[1]);
  }
  // The analytic layering, the manufactured force, and the mean of the two viscosities for the
  // Schur preconditioner.
  void pointInput(const MaterialPoint &p, Material &scratch, PointInput &in) const override {
    const double eta = 1.0, etaS = eta / ratio_;
    scratch.eta = eta;
    scratch.etaS = etaS;
    in.material = &scratch;
    double phi, g[2];
    angle(p.x, &phi, g);
    in.director = true;
    in.n[0] = std::sin(phi), in.n[1] = std::cos(phi);
    bodyForce(p.x, in.force);
    in.schurViscosity = 0.5 * (eta + etaS);
  }
  // The manufactured force needs the law's C(n(x)) (asked of the material model, the one law
  // path) and its derivative along x (test_aniso_mms_forcing.cpp checks it against the tensor form).
  void bodyForce(const double x[2], double f[2]) const {
    const double eta = 1.0, etaS = eta / ratio_;
    double phi, g[2];
    angle(x, &phi, g);
    const double n[2] = {std::sin(phi), std::cos(phi)};
    Material layered;
    layered.eta = eta, layered.etaS = etaS;
    MaterialPoint point{{x[0], x[1]}, 0};
    point.director = n;
    const MaterialResponse response = evaluateMaterial(layered, point, nullptr, 0.0, 0.0);
    const auto &C = response.C;
    // Strain rates (Voigt) and their x and y derivatives.
    double Fx[4], Fy[4];
    doneaHuertaPolynomial(x[0], Fx);
    doneaHuertaPolynomial(x[1], Fy);
    const double Dv[3] = {Fx[1] * Fy[1], -Fx[1] * Fy[1], Fx[0] * Fy[2] - Fx[2] * Fy[0]};
    const double dDx[3] = {Fx[2] * Fy[1], -Fx[2] * Fy[1], Fx[1] * Fy[2] - Fx[3] * Fy[0]};
    const double dDy[3] = {Fx[1] * Fy[2], -Fx[1] * Fy[2], Fx[0] * Fy[3] - Fx[2] * Fy[1]};
    // dC/dphi = -2 (eta - eta_s) dLambda/dphi; d0 = sin^2(2 phi)/2, d1 = sin(4 phi)/4.
    const double s4 = std::sin(4 * phi), c4 = std::cos(4 * phi), k = -2 * (eta - etaS);
    const double dC[3][3] = {{k * s4, -k * s4, k * c4}, {-k * s4, k * s4, -k * c4}, {k * c4, -k * c4, -k * s4}};
    double dsx[3], dsy[3];  // d sigma / dx, d sigma / dy
    for (int i = 0; i < 3; ++i) {
      dsx[i] = dsy[i] = 0;
      for (int j = 0; j < 3; ++j) {
        dsx[i] += dC[i][j] * g[0] * Dv[j] + C[i][j] * dDx[j];
        dsy[i] += dC[i][j] * g[1] * Dv[j] + C[i][j] * dDy[j];
      }
    }
    f[0] = -(dsx[0] + dsy[2]) + (1 - 2 * x[0]);
    f[1] = -(dsx[2] + dsy[1]);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscReal uL2, pL2;
    PetscFunctionBeginUser;
    PetscCall(state.stokes->errorNorms(exact, &uL2, &pL2));
    out.set("u_L2", uL2);
    out.set("p_L2", pL2);
    PetscFunctionReturn(0);
  }

private:
  PetscReal ratio_ = 10;
};

} // namespace
LAMINA_REGISTER_SCENE(AnisoMmsScene, "aniso_mms", "Manufactured solution with the layered tensor and a varying director");
} // namespace lamina
