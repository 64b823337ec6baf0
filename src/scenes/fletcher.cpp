// Growth rate of a viscous single-layer fold (Fletcher 1977 thick plate; benchmarks.md §5): an
// isotropic layer of thickness H = 1 and viscosity R in matrix of viscosity 1, one solve in
// pure shear (shortening rate 1 along x, free-slip walls moving with the background flow) on
// [0, lambda/2] x [-D, D]. The mesh conforms to the perturbed interfaces y = ±H/2 + A cos(k x)
// (A = 1e-3 H): uniform in x, -fletcher_layer_elements across the layer and geometric growth
// outwards, the perturbation fading linearly to the flat top and bottom walls. Diagnostic q:
// the interface vertical velocity with the background removed, projected onto cos(k x) (like
// LaMEM), over A and the shortening rate; averaged over both interfaces.
#include <algorithm>
#include <cmath>

#include "lamina/fletcher.hpp"
#include "lamina/materials.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {

// Thick-plate growth rate of benchmarks.md §5, R = eta_L / eta_M, k = 2 pi H / lambda.
double fletcherGrowthRate(double R, double lambdaOverH) {
  const double k = 2 * M_PI / lambdaOverH;
  return 4 * k * R * (1 - R) / (2 * k * (R * R - 1) - (R + 1) * (R + 1) * std::exp(k) + (R - 1) * (R - 1) * std::exp(-k));
}

namespace {

class FletcherScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "fletcher"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscBool etaSSet = PETSC_FALSE;
    PetscOptionsBegin(comm, "fletcher_", "Fletcher single-layer growth rate options", NULL);
    PetscCall(LaminaOptionsReal("-R", "Layer / matrix viscosity", NULL, R_, &R_, NULL));
    PetscCall(LaminaOptionsReal("-lambda", "Wavelength in units of the layer thickness H", NULL, lambda_, &lambda_, NULL));
    PetscCall(LaminaOptionsReal("-amplitude", "Interface perturbation in units of H", NULL, amplitude_, &amplitude_, NULL));
    PetscCall(LaminaOptionsReal("-depth", "Matrix above and below the layer centre, in wavelengths", NULL, depth_, &depth_, NULL));
    PetscCall(LaminaOptionsReal("-eta_s", "Layer-parallel shear viscosity of a layered layer (default R: isotropic); its layering follows the interfaces", NULL, etaS_, &etaS_, &etaSSet));
    PetscCall(LaminaOptionsReal("-n", "Power-law stress exponent of the layer (viscosities R, eta_s at the background rate 1)", NULL, n_, &n_, NULL));
    PetscCall(LaminaOptionsReal("-n_matrix", "Power-law stress exponent of the matrix (viscosity 1 at the background rate)", NULL, nMatrix_, &nMatrix_, NULL));
    PetscCall(LaminaOptionsInt("-layer_elements", "Elements across the layer, -my minus these split evenly outside (0: -my / 8, refining with the mesh)", NULL,
                               layerElements_, &layerElements_, NULL));
    PetscOptionsEnd();
    for (const auto &[opt, v] : {std::pair{"-fletcher_R", R_}, {"-fletcher_lambda", lambda_}, {"-fletcher_amplitude", amplitude_}, {"-fletcher_depth", depth_}})
      PetscCall(requirePositive(comm, opt, v));
    PetscCall(requireAtLeast(comm, "-fletcher_layer_elements", layerElements_, 0));
    PetscCall(requirePositive(comm, "-fletcher_n", n_));
    PetscCall(requirePositive(comm, "-fletcher_n_matrix", nMatrix_));
    if (!etaSSet) etaS_ = R_;
    PetscCheck(etaS_ > 0 && etaS_ <= R_, comm, kInputError, "option -fletcher_eta_s must lie in (0, R], got %g", (double)etaS_);
    // Viscosities at the background rate e_II = 1 (the default reference rate).
    layer_.name = "layer", layer_.eta = R_, layer_.etaS = etaS_, layer_.stressExponent = n_;
    matrix_.name = "matrix", matrix_.stressExponent = nMatrix_;
    PetscCall(composeLaw(comm, "-fletcher_", layer_));
    PetscCall(composeLaw(comm, "-fletcher_", matrix_));
    PetscCheck(halfDepth() > 0.5 + amplitude_, comm, kInputError, "option -fletcher_depth: the walls must lie outside the layer");
    PetscFunctionReturn(0);
  }
  const Material &material(PetscInt id) const override { return id == 1 ? layer_ : matrix_; }
  PetscInt materialCount() const override { return 2; }
  double halfDepth() const { return depth_ * lambda_; }
  // -my / 8 by default (the nearest count that leaves an even number outside), so refining
  // -mx -my refines the layer too.
  PetscInt layerElements(PetscInt my) const {
    if (layerElements_ > 0) return layerElements_;
    const PetscInt n = std::max<PetscInt>(1, (my + 4) / 8);
    return (my - n) % 2 == 0 ? n : n + 1;
  }
  double k() const { return 2 * M_PI / lambda_; }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.box = Box{0, 0.5 * lambda_, -halfDepth(), halfDepth()};
    return d;
  }
  PetscErrorCode shapeMesh(Mesh &mesh) const override {
    PetscFunctionBeginUser;
    const PetscInt my = mesh.my(), nL = layerElements(my), outside = (my - nL) / 2;
    PetscCheck(outside >= 1 && my - nL == 2 * outside, mesh.comm(), kInputError,
               "options -my/-fletcher_layer_elements: -my minus the layer elements must be even and positive (got %" PetscInt_FMT ", %" PetscInt_FMT ")", my, nL);
    // The flat lines: nL elements across the layer, geometric spacing outside from H/nL (the
    // fold's fitted lines, mesh.hpp); then the interface perturbation, fading to the walls.
    const double D = halfDepth();
    const std::vector<double> lines = layerFittedLines(-D, D, -0.5, 0.5, my, nL);
    const double A = amplitude_, kx = k();
    const PetscInt p = mesh.order();  // node rows per element row (Q2: the mid-side row between lines)
    PetscCall(mesh.displaceNodes([&](const double x[2], double d[2]) {
      const PetscInt row = (PetscInt)std::lround((x[1] + D) / (2 * D) * p * my), j = row / p, a = row - p * j;  // a > 0: a mid-side row
      const double y = a == 0 ? lines[j] : lines[j] + (lines[j + 1] - lines[j]) * a / p, w = std::fabs(y) <= 0.5 ? 1.0 : (D - std::fabs(y)) / (D - 0.5);
      d[0] = 0;
      d[1] = y - x[1] + A * std::cos(kx * x[0]) * w;
    }));
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;  // free slip, each wall moving with the pure-shear background
    const double xc = 0.25 * lambda_;
    bc.velocity = [xc](const double x[2], double v[2]) {
      v[0] = -(x[0] - xc);
      v[1] = x[1];
    };
    return bc;
  }
  // Pure shear of flat layers, with the pressure that keeps sigma_yy = -p + 2 eta = 0 across
  // them: the solve then only has to find the perturbation (1e-3 of it), to its own rtol.
  bool backgroundFlow(const double x[2], double v[2], double *p) const override {
    boundaryConditions().velocity(x, v);
    *p = 2 * (inLayer(x) ? R_ : 1.0);
    return true;
  }
  bool inLayer(const double x[2]) const { return std::fabs(x[1] - amplitude_ * std::cos(k() * x[0])) < 0.5; }
  // The layering parallel to the perturbed interfaces.
  void pointInput(const MaterialPoint &p, Material &, PointInput &in) const override {
    in.material = inLayer(p.x) ? &layer_ : &matrix_;
    in.director = true;
    perturbedLayerNormal(p.x[0], amplitude_, k(), in.n);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    const Mesh &m = state.mesh;
    const PetscInt nx = m.nodesX(), nL = layerElements(m.my()), jb = (m.my() - nL) / 2, rows[2] = {m.order() * jb, m.order() * (jb + nL)};
    // Per interface row: x and v_y - y (background removed) at every node, gathered by a sum.
    std::vector<double> local(4 * nx, 0.0), global(4 * nx);
    PetscInt xs, nxo, ys, nyo;
    m.ownedNodes(&xs, &nxo, &ys, &nyo);
    for (int r = 0; r < 2; ++r) {
      if (rows[r] < ys || rows[r] >= ys + nyo) continue;
      for (PetscInt i = xs; i < xs + nxo; ++i) {
        const PetscInt n = m.localNodeIndex(i, rows[r]);
        const double *X = m.nodeCoordinates(n);
        local[2 * (r * nx + i)] = X[0];
        local[2 * (r * nx + i) + 1] = PetscRealPart(state.velocityLocal[m.nodalDofs() * n + 1]) - X[1];
      }
    }
    PetscCall(MPIU_Allreduce(local.data(), global.data(), (PetscMPIInt)local.size(), MPI_DOUBLE, MPI_SUM, m.comm()));
    double qSum = 0;
    for (int r = 0; r < 2; ++r) {
      double integral = 0;
      for (PetscInt i = 1; i < nx; ++i) {
        const double *a = &global[2 * (r * nx + i - 1)], *b = &global[2 * (r * nx + i)];
        integral += 0.5 * (a[1] * std::cos(k() * a[0]) + b[1] * std::cos(k() * b[0])) * (b[0] - a[0]);
      }
      qSum += (4 / lambda_) * integral / amplitude_;  // shortening rate 1
    }
    const double q = 0.5 * qSum, exact = fletcherGrowthRate(R_, lambda_);
    out.set("q", q);
    out.set("q_thick_plate", exact);
    out.set("q_relative_error", (q - exact) / exact);  // the formula is for an isotropic layer
    PetscFunctionReturn(0);
  }

private:
  PetscReal R_ = 100, lambda_ = 20, amplitude_ = 1e-3, depth_ = 1, etaS_ = -1, n_ = 1, nMatrix_ = 1;
  Material layer_, matrix_;  // material ids 1 and 0
  PetscInt layerElements_ = 0;
};

} // namespace
LAMINA_REGISTER_SCENE(FletcherScene, "fletcher", "Single-layer fold growth rate vs Fletcher's thick-plate formula");
} // namespace lamina
