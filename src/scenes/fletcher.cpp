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
  PetscErrorCode setDimension(MPI_Comm, int dim) override {
    dim_ = dim;
    return 0;
  }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscBool etaSSet = PETSC_FALSE, lambdaYSet = PETSC_FALSE, rateYSet = PETSC_FALSE;
    PetscOptionsBegin(comm, "fletcher_", "Fletcher single-layer growth rate options", NULL);
    PetscCall(LaminaOptionsReal("-R", "Layer / matrix viscosity", NULL, R_, &R_, NULL));
    PetscCall(LaminaOptionsReal("-lambda", "Wavelength in units of the layer thickness H (3-D: along x)", NULL, lambda_, &lambda_, NULL));
    PetscCall(LaminaOptionsReal("-lambda_y", "3-D: wavelength along y (0: a cylindrical fold, its axis along y)", NULL, lambdaY_, &lambdaY_, &lambdaYSet));
    PetscCall(LaminaOptionsReal("-strain_rate_y", "3-D: background strain rate along y (0: plane strain; -1: axisymmetric constriction; x shortens at rate 1)", NULL,
                                rateY_, &rateY_, &rateYSet));
    PetscCall(LaminaOptionsReal("-amplitude", "Interface perturbation in units of H", NULL, amplitude_, &amplitude_, NULL));
    PetscCall(LaminaOptionsReal("-depth", "Matrix above and below the layer centre, in wavelengths of the mode", NULL, depth_, &depth_, NULL));
    PetscCall(LaminaOptionsReal("-eta_s", "Layer-parallel shear viscosity of a layered layer (default R: isotropic); its layering follows the interfaces", NULL, etaS_, &etaS_, &etaSSet));
    PetscCall(LaminaOptionsReal("-n", "Power-law stress exponent of the layer (viscosities R, eta_s at the background rate 1)", NULL, n_, &n_, NULL));
    PetscCall(LaminaOptionsReal("-n_matrix", "Power-law stress exponent of the matrix (viscosity 1 at the background rate)", NULL, nMatrix_, &nMatrix_, NULL));
    PetscCall(LaminaOptionsInt("-layer_elements", "Elements across the layer, the vertical count minus these split evenly outside (0: an eighth of it, refining with the mesh)",
                               NULL, layerElements_, &layerElements_, NULL));
    PetscOptionsEnd();
    for (const auto &[opt, v] : {std::pair{"-fletcher_R", R_}, {"-fletcher_lambda", lambda_}, {"-fletcher_amplitude", amplitude_}, {"-fletcher_depth", depth_}})
      PetscCall(requirePositive(comm, opt, v));
    PetscCall(requireAtLeast(comm, "-fletcher_layer_elements", layerElements_, 0));
    PetscCall(requirePositive(comm, "-fletcher_n", n_));
    PetscCall(requirePositive(comm, "-fletcher_n_matrix", nMatrix_));
    PetscCheck(dim_ == 3 || !(lambdaYSet || rateYSet), comm, kInputError, "options -fletcher_lambda_y/-fletcher_strain_rate_y: 3-D only (give -mz)");
    PetscCheck(std::isfinite(lambdaY_) && lambdaY_ >= 0, comm, kInputError, "option -fletcher_lambda_y must be >= 0 (0: cylindrical), got %g", (double)lambdaY_);
    PetscCall(requireFinite(comm, "-fletcher_strain_rate_y", rateY_));
    PetscCheck(rateY_ < 1, comm, kInputError, "option -fletcher_strain_rate_y must be < 1 (x shortens at rate 1; the layer must thicken), got %g", (double)rateY_);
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
  // The mode's wavelength 2 pi / |k| (lambda in 2-D and for a cylindrical fold).
  double modeWavelength() const { return ky() == 0 ? lambda_ : 2 * M_PI / std::hypot(k(), ky()); }
  double halfDepth() const { return depth_ * modeWavelength(); }
  // An eighth of the vertical elements by default (the nearest count that leaves an even number
  // outside), so refining the mesh refines the layer too.
  PetscInt layerElements(PetscInt my) const {
    if (layerElements_ > 0) return layerElements_;
    const PetscInt n = std::max<PetscInt>(1, (my + 4) / 8);
    return (my - n) % 2 == 0 ? n : n + 1;
  }
  double k() const { return 2 * M_PI / lambda_; }
  double ky() const { return dim_ == 3 && lambdaY_ > 0 ? 2 * M_PI / lambdaY_ : 0.0; }
  // Along y a half wavelength, or (cylindrical) as wide as the box is long.
  double widthY() const { return ky() > 0 ? 0.5 * lambdaY_ : 0.5 * lambda_; }
  // The background strain rates (x, y, vertical): x shortens at rate 1, the vertical takes up
  // the rest (incompressible). 2-D: (-1, 1).
  double rateVertical() const { return dim_ == 3 ? 1 - rateY_ : 1.0; }
  // The interface perturbation h(x) = A cos(k x) [cos(ky y)] and its horizontal gradient.
  double perturbation(const double x[]) const { return amplitude_ * std::cos(k() * x[0]) * (dim_ == 3 ? std::cos(ky() * x[1]) : 1.0); }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    if (dim_ == 3) d.box = Box{0, 0.5 * lambda_, 0, widthY(), -halfDepth(), halfDepth()};
    else d.box = Box{0, 0.5 * lambda_, -halfDepth(), halfDepth()};
    return d;
  }
  PetscErrorCode shapeMesh(Mesh &mesh) const override {
    PetscFunctionBeginUser;
    const int v = dim_ - 1;  // the vertical axis
    const PetscInt my = mesh.elements(v), nL = layerElements(my), outside = (my - nL) / 2;
    PetscCheck(outside >= 1 && my - nL == 2 * outside, mesh.comm(), kInputError,
               "options %s/-fletcher_layer_elements: the vertical elements minus the layer elements must be even and positive (got %" PetscInt_FMT ", %" PetscInt_FMT ")",
               dim_ == 3 ? "-mz" : "-my", my, nL);
    // The flat lines: nL elements across the layer, geometric spacing outside from H/nL (the
    // fold's fitted lines, mesh.hpp); then the interface perturbation, fading to the walls.
    const double D = halfDepth();
    const std::vector<double> lines = layerFittedLines(-D, D, -0.5, 0.5, my, nL);
    const PetscInt p = mesh.order();  // node rows per element row (Q2: the mid-side row between lines)
    PetscCall(mesh.displaceNodes([&](const double x[], double d[]) {
      const PetscInt row = (PetscInt)std::lround((x[v] + D) / (2 * D) * p * my), j = row / p, a = row - p * j;  // a > 0: a mid-side row
      const double y = a == 0 ? lines[j] : lines[j] + (lines[j + 1] - lines[j]) * a / p, w = std::fabs(y) <= 0.5 ? 1.0 : (D - std::fabs(y)) / (D - 0.5);
      d[v] = y - x[v] + perturbation(x) * w;
    }));
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;  // free slip, each wall moving with the pure-shear background
    const double xc = 0.25 * lambda_, yc = 0.5 * widthY(), rateY = rateY_, rateV = rateVertical();
    if (dim_ == 3)
      bc.velocity = [xc, yc, rateY, rateV](const double x[], double v[]) {
        v[0] = -(x[0] - xc);
        v[1] = rateY * (x[1] - yc);
        v[2] = rateV * x[2];
      };
    else
      bc.velocity = [xc](const double x[2], double v[2]) {
        v[0] = -(x[0] - xc);
        v[1] = x[1];
      };
    return bc;
  }
  // Pure shear of flat layers, with the pressure that keeps the vertical stress
  // -p + 2 eta e_vertical = 0 across them: the solve then only has to find the perturbation
  // (1e-3 of it), to its own rtol.
  bool backgroundFlow(const double x[2], double v[2], double *p) const override {
    boundaryConditions().velocity(x, v);
    *p = 2 * (inLayer(x) ? R_ : 1.0) * rateVertical();
    return true;
  }
  bool inLayer(const double x[]) const { return std::fabs(x[dim_ - 1] - perturbation(x)) < 0.5; }
  // The layering parallel to the perturbed interfaces.
  void pointInput(const MaterialPoint &p, Material &, PointInput &in) const override {
    in.material = inLayer(p.x) ? &layer_ : &matrix_;
    in.director = true;
    perturbedLayerNormal(p.x[0], amplitude_, k(), in.n);
  }
  void pointInput(const MaterialPointT<3> &p, Material &, PointInput3 &in) const override {
    in.material = inLayer(p.x) ? &layer_ : &matrix_;
    in.director = true;
    perturbedLayerNormal3(p.x[0], p.x[1], amplitude_, k(), ky(), in.n);
  }
  // The dynamic rate a mode k = (kx, ky) gets from a background pure shear (doc/theory.md §10):
  // Fletcher's at |k|, scaled by the load the mode sees, (e_vertical - e_k) / 2, e_k the
  // background rate along k (-1 along x, the y rate along y; 2-D: 1).
  double predictedRate() const {
    const double q = fletcherGrowthRate(R_, modeWavelength());
    if (dim_ == 2) return q;
    const double kx2 = k() * k(), ky2 = ky() * ky(), alongK = (-kx2 + rateY_ * ky2) / (kx2 + ky2);
    return q * 0.5 * (rateVertical() - alongK);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    const Mesh &m = state.mesh;
    const int v = dim_ - 1;
    const PetscInt nx = m.nodesX(), ny = dim_ == 3 ? m.nodes(1) : 1, nL = layerElements(m.elements(v)), jb = (m.elements(v) - nL) / 2;
    const PetscInt rows[2] = {m.order() * jb, m.order() * (jb + nL)};
    // Per interface node (i, j): x, y and the vertical velocity with the background removed,
    // gathered by a sum.
    std::vector<double> local(6 * nx * ny, 0.0), global(6 * nx * ny);
    PetscInt s[3], n[3];
    for (int a = 0; a < 3; ++a) m.ownedNodes(a, &s[a], &n[a]);
    for (int r = 0; r < 2; ++r) {
      if (rows[r] < s[v] || rows[r] >= s[v] + n[v]) continue;
      for (PetscInt j = dim_ == 3 ? s[1] : 0; j < (dim_ == 3 ? s[1] + n[1] : 1); ++j)
        for (PetscInt i = s[0]; i < s[0] + n[0]; ++i) {
          const PetscInt node = dim_ == 3 ? m.localNodeIndex(i, j, rows[r]) : m.localNodeIndex(i, rows[r]);
          const double *X = m.nodeCoordinates(node);
          double *g = &local[3 * ((r * ny + j) * nx + i)];
          g[0] = X[0];
          g[1] = dim_ == 3 ? X[1] : 0.0;
          g[2] = PetscRealPart(state.velocityLocal[m.nodalDofs() * node + v]) - rateVertical() * X[v];
        }
    }
    PetscCall(MPIU_Allreduce(local.data(), global.data(), (PetscMPIInt)local.size(), MPI_DOUBLE, MPI_SUM, m.comm()));
    // Projected onto cos(k x) cos(ky y): the trapezoid in x on each node line, then in y (the
    // horizontal node positions stay on the tensor grid). Normalised by the mean of cos^2.
    const auto line = [&](PetscInt r, PetscInt j) {
      double integral = 0;
      for (PetscInt i = 1; i < nx; ++i) {
        const double *a = &global[3 * ((r * ny + j) * nx + i - 1)], *b = &global[3 * ((r * ny + j) * nx + i)];
        integral += 0.5 * (a[2] * std::cos(k() * a[0]) + b[2] * std::cos(k() * b[0])) * (b[0] - a[0]);
      }
      return integral;
    };
    double qSum = 0;
    for (int r = 0; r < 2; ++r) {
      double integral = 0;
      if (dim_ == 2) integral = line(r, 0);
      else
        for (PetscInt j = 1; j < ny; ++j) {
          const double ya = global[3 * ((r * ny + j - 1) * nx) + 1], yb = global[3 * ((r * ny + j) * nx) + 1];
          integral += 0.5 * (line(r, j - 1) * std::cos(ky() * ya) + line(r, j) * std::cos(ky() * yb)) * (yb - ya);
        }
      const double yNorm = dim_ == 2 ? 1.0 : (ky() > 0 ? 2.0 : 1.0) / widthY();
      qSum += (4 / lambda_) * integral * yNorm / amplitude_;  // shortening rate 1
    }
    const double q = 0.5 * qSum, exact = predictedRate();
    out.set("q", q);
    out.set("q_thick_plate", exact);
    out.set("q_relative_error", (q - exact) / exact);  // the formula is for an isotropic layer
    PetscFunctionReturn(0);
  }

private:
  int dim_ = 2;
  PetscReal R_ = 100, lambda_ = 20, lambdaY_ = 0, rateY_ = 0, amplitude_ = 1e-3, depth_ = 1, etaS_ = -1, n_ = 1, nMatrix_ = 1;
  Material layer_, matrix_;  // material ids 1 and 0
  PetscInt layerElements_ = 0;
};

} // namespace
LAMINA_REGISTER_SCENE(FletcherScene, "fletcher", "Single-layer fold growth rate vs Fletcher's thick-plate formula");
} // namespace lamina
