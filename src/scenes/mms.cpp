// Manufactured solutions with a smoothly varying viscosity; diagnostics u_L2, p_L2.
// 2-D: Donea-Huerta, eta = R^((x + y)/2), Dirichlet velocity on all walls.
// 3-D (-mz > 0; the unit cube): the divergence-free
//   u = (sin px cos py cos pz, cos px sin py cos pz, -2 cos px cos py sin pz), p = cos px cos py cos pz
// (p = pi x etc.), eta = R^((x + y + z)/3); its normal velocity vanishes on every face, which is
// free slip with the exact tangential traction (hexahedral Q1-P0 enclosed by prescribed
// velocities has a family of spurious pressure modes, doc/design.md).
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
  PetscErrorCode setDimension(MPI_Comm, int dim) override {
    dim_ = dim;
    return 0;
  }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "mms_", "Manufactured solution (Donea-Huerta) options", NULL);
    PetscCall(LaminaOptionsReal("-eta_ratio", "Viscosity ratio across the box, eta = R^((x+y)/2)", NULL, ratio_, &ratio_, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-mms_eta_ratio", ratio_));
    beta_ = std::log(ratio_) / dim_;
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override {
    if (dim_ == 2) return doneaHuertaWalls();
    BoundaryConditions bc;  // free slip everywhere, with the exact traction on the free components
    for (int w = 0; w < 6; ++w)
      bc.traction[w] = [this, w](const double x[], double t[]) {
        const double side = w % 2 ? 1.0 : -1.0;
        double G[3][3], p, s[3][3];
        gradient3d(x, G);
        exact3d(x, nullptr, &p);
        const double eta = std::exp(beta_ * (x[0] + x[1] + x[2]));
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) s[i][j] = eta * (G[i][j] + G[j][i]) - (i == j ? p : 0.0);
        for (int i = 0; i < 3; ++i) t[i] = side * s[i][w / 2];
      };
    return bc;
  }
  // The 3-D solution and its gradient G_ij = du_i / dx_j.
  static void exact3d(const double x[], double u[], double *p) {
    const double k = M_PI, sx = std::sin(k * x[0]), cx = std::cos(k * x[0]), sy = std::sin(k * x[1]), cy = std::cos(k * x[1]), sz = std::sin(k * x[2]),
                 cz = std::cos(k * x[2]);
    if (u) u[0] = sx * cy * cz, u[1] = cx * sy * cz, u[2] = -2 * cx * cy * sz;
    *p = cx * cy * cz;
  }
  static void gradient3d(const double x[], double G[3][3]) {
    const double k = M_PI, sx = std::sin(k * x[0]), cx = std::cos(k * x[0]), sy = std::sin(k * x[1]), cy = std::cos(k * x[1]), sz = std::sin(k * x[2]),
                 cz = std::cos(k * x[2]);
    const double g[3][3] = {{k * cx * cy * cz, -k * sx * sy * cz, -k * sx * cy * sz},
                            {-k * sx * sy * cz, k * cx * cy * cz, -k * cx * sy * sz},
                            {2 * k * sx * cy * sz, 2 * k * cx * sy * sz, -2 * k * cx * cy * cz}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) G[i][j] = g[i][j];
  }
  // f = -div(2 eta D(u)) + grad p = -2 D grad(eta) - eta lap(u) + grad p (div u = 0), with
  // grad eta = beta eta (1, 1, 1) and lap u = -3 pi^2 u.
  void pointInput(const MaterialPointT<3> &p, Material &scratch, PointInput3 &in) const override {
    const double *x = p.x, eta = std::exp(beta_ * (x[0] + x[1] + x[2])), k = M_PI;
    scratch.eta = scratch.etaS = eta;
    in.material = &scratch;
    double G[3][3], u[3], pe;
    gradient3d(x, G);
    exact3d(x, u, &pe);
    const double gradP[3] = {-k * std::sin(k * x[0]) * std::cos(k * x[1]) * std::cos(k * x[2]), -k * std::cos(k * x[0]) * std::sin(k * x[1]) * std::cos(k * x[2]),
                             -k * std::cos(k * x[0]) * std::cos(k * x[1]) * std::sin(k * x[2])};
    for (int i = 0; i < 3; ++i) {
      double rowSum = 0;  // sum_j D_ij
      for (int j = 0; j < 3; ++j) rowSum += 0.5 * (G[i][j] + G[j][i]);
      in.force[i] = -2 * beta_ * eta * rowSum + 3 * k * k * eta * u[i] + gradP[i];
    }
  }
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
    PetscCall(stokes.errorNorms(dim_ == 2 ? StokesSystem::ExactFn(exact) : StokesSystem::ExactFn(exact3d), &uL2, &pL2));
    out.set("u_L2", uL2);
    out.set("p_L2", pL2);
    PetscFunctionReturn(0);
  }

private:
  int dim_ = 2;
  PetscReal ratio_ = 100.0, beta_ = 0.5 * std::log(100.0);
};

} // namespace
LAMINA_REGISTER_SCENE(MmsScene, "mms", "Donea-Huerta manufactured solution, variable viscosity");
} // namespace lamina
