// The paper's folding experiment (section 5, Fig. 1): a shortening box [0, L] x [0, height]
// whose side walls close at total velocity -fold_V (free slip, top and bottom fixed free slip),
// holding, from the middle out, the anisotropic layer (material 2, thickness h), incompressible
// isotropic matrix (material 1, -fold_matrix_thickness per side) and compressible matrix
// (material 0, bulk viscosity) that absorbs the lost area. The interfaces and/or the internal
// layering carry the perturbation delta y = A cos(q x); tracer lines follow the layer's two
// interfaces and its mid-line. Choices the paper leaves open are in doc/paper-comparison.md.
// In 3-D (-mz > 0) the box is [0, L] x [0, -fold_width] x [0, height], z vertical, the y walls
// fixed (plane strain); the perturbation is A cos(q x) cos(q_y y) (-fold_q_y, 0: cylindrical)
// and tracer surfaces replace the lines, with a cosine spectrum in x and y.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lamina/materials.hpp"
#include "lamina/mesh.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"
#include "lamina/tracers.hpp"

namespace lamina {
namespace {

enum Perturb { kInterfaces = 0, kDirector = 1, kBoth = 2 };

class FoldScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "fold"; }
  PetscErrorCode setDimension(MPI_Comm, int dim) override {
    dim_ = dim;
    return 0;
  }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    const char *perturbNames[] = {"interfaces", "director", "both"}, *velocityNames[] = {"total", "wall"}, *meshNames[] = {"flat", "following"};
    PetscInt layerMesh = dim_ == 3 ? 0 : 1;
    PetscBool layerMeshSet = PETSC_FALSE;
    PetscInt perturb = perturb_, deVelocity = 0;
    PetscReal De = 0;
    char csv[PETSC_MAX_PATH_LEN] = "";
    PetscBool widthSet = PETSC_FALSE, qYSet = PETSC_FALSE, pointsYSet = PETSC_FALSE, modesYSet = PETSC_FALSE, VYSet = PETSC_FALSE;
    PetscOptionsBegin(comm, "fold_", "Folding experiment options (paper Fig. 1)", NULL);
    PetscCall(LaminaOptionsReal("-V", "Total closing velocity of the side walls (half on each side)", NULL, V_, &V_, NULL));
    PetscCall(LaminaOptionsReal("-length", "Initial box length L", NULL, length_, &length_, NULL));
    PetscCall(LaminaOptionsReal("-height", "Box height", NULL, height_, &height_, NULL));
    PetscCall(LaminaOptionsReal("-h", "Thickness of the anisotropic layer (material 2)", NULL, h_, &h_, NULL));
    PetscCall(LaminaOptionsReal("-matrix_thickness", "Incompressible matrix (material 1) on each side of the layer", NULL, matrix_, &matrix_, NULL));
    PetscCall(LaminaOptionsReal("-q", "Perturbation wavenumber in units of pi", NULL, qOverPi_, &qOverPi_, NULL));
    PetscCall(LaminaOptionsReal("-width", "3-D: box width along y (the fold axis of a cylindrical fold)", NULL, width_, &width_, &widthSet));
    PetscCall(LaminaOptionsReal("-q_y", "3-D: perturbation wavenumber along y in units of pi (0: cylindrical)", NULL, qYOverPi_, &qYOverPi_, &qYSet));
    PetscCall(LaminaOptionsReal("-V_y", "3-D: total closing velocity of the y walls (0: plane strain; > 0 constriction; < 0 the walls part)", NULL, VY_, &VY_, &VYSet));
    PetscCall(LaminaOptionsInt("-tracer_points_y", "3-D: points of each tracer surface along y", NULL, tracerPointsY_, &tracerPointsY_, &pointsYSet));
    PetscCall(LaminaOptionsInt("-modes_y", "3-D: cosine modes along y of the mid-surface spectrum (besides mode 0)", NULL, modesY_, &modesY_, &modesYSet));
    PetscCall(LaminaOptionsReal("-amplitude", "Perturbation amplitude in units of h", NULL, amplitude_, &amplitude_, NULL));
    PetscCall(LaminaOptionsEList("-perturb", "What carries the perturbation", NULL, perturbNames, 3, perturbNames[perturb], &perturb, NULL));
    PetscCall(LaminaOptionsReal("-long_wave_seed",
                                "2-D: every cosine mode below the seeded one, cos(k pi x / L) for k = 1 ... m - 1, seeded too at this fraction of -fold_amplitude (0: only the seeded mode)",
                                NULL, longWaveSeed_, &longWaveSeed_, NULL));
    PetscCall(LaminaOptionsReal("-De", "Deborah number eta V / (mu L) of the layer: sets -mat_2_mu (0: keep it)", NULL, De, &De, NULL));
    PetscCall(LaminaOptionsEList("-De_velocity", "The V of -fold_De: the total closing velocity -fold_V or the speed of one wall, -fold_V / 2", NULL,
                                 velocityNames, 2, velocityNames[deVelocity], &deVelocity, NULL));
    PetscCall(LaminaOptionsReal("-penalty", "Couple stresses: penalty P_bar = P / eta_s on the relative spin (-mat_<k>_spin_constraint says how it acts)", NULL, penalty_, &penalty_, NULL));
    PetscCall(LaminaOptionsInt("-layer_elements", "Elements across the layer with its interfaces on element lines, the rest graded geometrically away from them (0: -grid_ratio_y's lines)", NULL,
                               layerElements_, &layerElements_, NULL));
    PetscCall(LaminaOptionsReal("-layer_share", "Elements across the layer as a share of -my (-mz in 3-D), rounded so that the rest is even: the fitted lines of -fold_layer_elements for any mesh (0: off)",
                                NULL, layerShare_, &layerShare_, NULL));
    PetscCall(LaminaOptionsEList("-layer_mesh",
                                 "With -fold_layer_elements: the interface lines follow the interfaces as the layer folds and thickens (and carry the seed), or stay flat (the paper's seed is then sub-element)",
                                 NULL, meshNames, 2, meshNames[layerMesh], &layerMesh, &layerMeshSet));
    PetscCall(LaminaOptionsInt("-tracer_points", "Points per tracer line", NULL, tracerPoints_, &tracerPoints_, NULL));
    PetscCall(LaminaOptionsInt("-modes", "Cosine modes of the mid-line spectrum", NULL, modes_, &modes_, NULL));
    PetscCall(LaminaOptionsString("-csv", "Series CSV (default: <output_dir>/fold_series.csv when output is on)", NULL, csv, csv, sizeof csv, NULL));
    PetscOptionsEnd();
    perturb_ = (Perturb)perturb;
    following_ = layerMesh == 1;
    PetscCheck(!(following_ && dim_ == 3), comm, kInputError, "option -fold_layer_mesh following: the layer-following mesh is 2-D; use flat with -mz");
    for (const auto &[opt, v] : {std::pair{"-fold_V", V_}, {"-fold_length", length_}, {"-fold_height", height_}, {"-fold_h", h_},
                                 {"-fold_matrix_thickness", matrix_}, {"-fold_q", qOverPi_}, {"-fold_penalty", penalty_}})
      PetscCall(requirePositive(comm, opt, v));
    PetscCheck(qOverPi_ * length_ <= 1e6, comm, kInputError, "option -fold_q must be at most %g (1e6 half-wavelengths along the box), got %g",
               1e6 / (double)length_, (double)qOverPi_);
    PetscCheck(amplitude_ >= 0 && amplitude_ < 1, comm, kInputError, "option -fold_amplitude must lie in [0, 1), got %g", (double)amplitude_);
    PetscCheck(std::isfinite(longWaveSeed_) && longWaveSeed_ >= 0 && longWaveSeed_ <= 1, comm, kInputError, "option -fold_long_wave_seed must lie in [0, 1], got %g",
               (double)longWaveSeed_);
    PetscCheck(dim_ == 2 || longWaveSeed_ == 0, comm, kInputError, "option -fold_long_wave_seed: 2-D only (the 3-D seed is one mode)");
    PetscCheck(!PetscIsInfOrNanReal(De) && De >= 0, comm, kInputError, "option -fold_De must be >= 0 and finite, got %g", (double)De);
    PetscCheck(h_ + 2 * matrix_ < height_, comm, kInputError, "options -fold_h/-fold_matrix_thickness: the layers (%g) do not fit in -fold_height %g",
               (double)(h_ + 2 * matrix_), (double)height_);
    PetscCall(requireAtLeast(comm, "-fold_layer_elements", layerElements_, 0));
    PetscCheck(std::isfinite(layerShare_) && layerShare_ >= 0 && layerShare_ < 1, comm, kInputError, "option -fold_layer_share must lie in [0, 1), got %g", (double)layerShare_);
    PetscCheck(!(layerShare_ > 0 && layerElements_ > 0), comm, kInputError, "options -fold_layer_elements/-fold_layer_share: give one or the other");
    PetscCall(requireAtLeast(comm, "-fold_tracer_points", tracerPoints_, 3));
    PetscCall(requireAtLeast(comm, "-fold_modes", modes_, 1));
    PetscCheck(dim_ == 3 || !(widthSet || qYSet || pointsYSet || modesYSet || VYSet), comm, kInputError,
               "options -fold_width/-fold_q_y/-fold_V_y/-fold_tracer_points_y/-fold_modes_y: 3-D only (give -mz)");
    PetscCall(requirePositive(comm, "-fold_width", width_));
    PetscCall(requireFinite(comm, "-fold_V_y", VY_));
    // The y walls must not meet before the x walls reach the end (-max_shortening <= 0.9).
    PetscCheck(VY_ * length_ < V_ * width_, comm, kInputError,
               "option -fold_V_y: the y walls (closing at %g on width %g) would meet before the x walls (%g on length %g)", (double)VY_, (double)width_, (double)V_,
               (double)length_);
    PetscCheck(std::isfinite(qYOverPi_) && qYOverPi_ >= 0 && qYOverPi_ * width_ <= 1e6, comm, kInputError, "option -fold_q_y must lie in [0, 1e6 / width], got %g", (double)qYOverPi_);
    PetscCall(requireAtLeast(comm, "-fold_tracer_points_y", tracerPointsY_, 2));
    PetscCall(requireAtLeast(comm, "-fold_modes_y", modesY_, 0));
    csv_ = csv;  // empty: fold_series.csv beside the HDF5 output, when there is output
    // Defaults: case 1 of the paper (eta/eta_M = 10, eta/eta_s = 10, viscous).
    Material outer, matrix, layer;
    outer.name = "compressible_matrix";
    outer.bulkViscosity = 1;
    matrix.name = "matrix";
    layer.name = "layer";
    layer.eta = 10;
    layer.etaS = 1;
    // A power law's viscosities are given at the background shortening rate V / L (its e_II), so
    // the viscosity ratios keep their meaning at the start.
    for (Material *m : {&outer, &matrix, &layer}) m->strainRateRef = V_ / length_;
    PetscCall(materials_.setFromOptions(comm, {outer, matrix, layer}));
    PetscCall(materials_.requireNoDensity(comm, "fold"));
    PetscCheck(materials_.size() == 3, comm, kInputError, "option -materials: the fold scene has exactly 3 materials, got %" PetscInt_FMT, materials_.size());
    // The paper's De = eta V / (mu L) does not say whether V closes the box or moves one wall
    // (doc/paper-comparison.md): "wall" reads it per wall, giving half the modulus.
    const double deV = deVelocity == 1 ? 0.5 * V_ : V_;
    if (De > 0) PetscCall(materials_.setModulus(comm, 2, materials_[2].eta * deV / (De * length_)));
    materials_.setPenalty(penalty_);
    PetscCall(materials_.checkModuli(comm, 2));
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.box = dim_ == 3 ? Box{0, length_, 0, width_, 0, height_} : Box{0, length_, 0, height_};
    d.maxSteps = 100000;
    d.closingVelocity = V_;
    d.closingVelocityY = dim_ == 3 ? VY_ : 0.0;
    d.maxShortening = 0.4;
    d.dtMax = 0.002 * length_ / V_;  // 0.2 % shortening per step
    d.dtElastic = d.dtMax;
    d.particlesMin = 4;
    return d;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.particles = true;
    n.compressible = materials_.compressible();
    n.layered = materials_.layered();
    n.buoyancy = materials_.buoyant();
    n.particleFields = {{Particles::kDirector, dim_, PETSC_REAL}};
    return n;
  }
  // Each point's own material (sceneCoefficient). Couple stresses where the material has them
  // (doc/theory.md §9): its bending stiffness and the spin constraint that ties the rotation to
  // the director spin; elsewhere the rotation has no stiffness and the Stokes system holds it at 0.
  const Material &material(PetscInt id) const override { return materials_[id]; }
  PetscInt materialCount() const override { return materials_.size(); }
  // The default's table entry without its second virtual call (material()): the fold's
  // assembly evaluates about 64 particle points per element.
  void pointInput(const MaterialPoint &p, Material &, PointInput &in) const override { in.material = &materials_[p.material]; }
  void pointInput(const MaterialPointT<3> &p, Material &, PointInput3 &in) const override { in.material = &materials_[p.material]; }
  // -fold_layer_elements: the layer's flat interfaces (the mean of a seeded cosine) on element
  // lines, the shear boundary layers beside them at the layer's spacing (issue 26).
  PetscErrorCode elementLinesVertical(MPI_Comm comm, PetscInt count, double lo, double hi, std::vector<double> *lines) const override {
    PetscFunctionBeginUser;
    if (!fitted()) PetscFunctionReturn(0);
    const char *axis = dim_ == 3 ? "-mz" : "-my";
    PetscInt inside = layerElements_;
    if (layerShare_ > 0) {  // the nearest count that leaves an even, positive rest
      inside = std::max<PetscInt>(1, (PetscInt)std::lround(layerShare_ * count));
      if ((count - inside) % 2) inside += inside + 1 < count - 1 ? 1 : -1;
    }
    PetscCheck(inside > 0 && count - inside >= 2 && (count - inside) % 2 == 0, comm, kInputError,
               "options %s/-fold_layer_elements: %s minus the layer's elements must be even and positive (got %" PetscInt_FMT ", %" PetscInt_FMT ")", axis, axis, count, inside);
    // Following: the matrix's outer interfaces on lines too (they follow as well).
    *lines = layerFittedLines(lo, hi, centre() - 0.5 * h_, centre() + 0.5 * h_, count, inside, following_ ? matrix_ : 0.0);
    PetscFunctionReturn(0);
  }
  bool fitted() const { return layerElements_ > 0 || layerShare_ > 0; }
  bool followsLayers() const { return fitted() && following_; }
  // -fold_layer_mesh following: the four interface lines of every corner column (the matrix's
  // outer interfaces, the layer's) at the interfaces' height there (the seeded cosine at the
  // start, the advected tracer lines after), the lines between graded as at the start
  // (followingColumn).
  PetscErrorCode followLayers(Mesh &mesh) const override {
    PetscFunctionBeginUser;
    if (!followsLayers()) PetscFunctionReturn(0);
    const PetscInt mx = mesh.mx(), my = mesh.my();
    std::vector<double> reference(my + 1), columns;
    for (PetscInt j = 0; j <= my; ++j) reference[j] = mesh.line(1, j);
    // The interfaces' offsets from the centre, bottom to top, and their tracer lines.
    const double offsets[4] = {-0.5 * h_ - matrix_, -0.5 * h_, 0.5 * h_, 0.5 * h_ + matrix_};
    const int traces[4] = {3, 0, 2, 4};
    std::vector<PetscInt> interfaces(4);
    for (int k = 0; k < 4; ++k)
      interfaces[k] = std::min_element(reference.begin(), reference.end(), [&](double p, double q) {
                        return std::fabs(p - centre() - offsets[k]) < std::fabs(q - centre() - offsets[k]);
                      }) - reference.begin();
    columns.reserve((mx + 1) * (my + 1));
    const bool traced = !tracers_.lines().empty();
    for (PetscInt i = 0; i <= mx; ++i) {
      const double x[2] = {mesh.lineX(i), 0};
      std::vector<double> heights(4);
      for (int k = 0; k < 4; ++k) heights[k] = traced ? heightAt(tracers_.lines()[traces[k]], x[0]) : centre() + offsets[k] + interfaceShift(x);
      const std::vector<double> column = followingColumn(reference, interfaces, heights);
      columns.insert(columns.end(), column.begin(), column.end());
    }
    PetscCall(mesh.setColumnLines(columns));
    PetscFunctionReturn(0);
  }
  // A tracer line's height at x (linear between its points, which stay in x order; constant
  // beyond its ends).
  static double heightAt(const TracerLine &line, double x) {
    const std::vector<double> &X = line.x, &Y = line.y;
    if (x <= X.front()) return Y.front();
    if (x >= X.back()) return Y.back();
    const size_t k = std::upper_bound(X.begin(), X.end(), x) - X.begin();
    const double t = (x - X[k - 1]) / (X[k] - X[k - 1]);
    return (1 - t) * Y[k - 1] + t * Y[k];
  }
  bool pointInputReadsPosition() const override { return false; }
  // The incompressible layer keeps its area h L: its mean thickness grows as the box shortens.
  double layerThickness(PetscInt material, const Box &box) const override { return material == 2 ? h_ * length_ / (box.x1 - box.x0) : 0.0; }

  double centre() const { return 0.5 * height_; }
  double q() const { return qOverPi_ * M_PI; }
  double seedAmplitude() const { return amplitude_ * h_; }
  double qY() const { return qYOverPi_ * M_PI; }
  // The seed's shape: cos(q x) [cos(q_y y)], and with -fold_long_wave_seed s in 2-D
  // s sum_k cos(k pi x / L) over the modes below the seeded one. Couple stresses make those long
  // waves grow an order of magnitude faster than the seeded mode (doc/paper-comparison.md, "The
  // long waves of Fig. 6b"): unseeded, they start from the discretisation's error, and the fold
  // at 40% then depends on the mesh and the time step.
  double seedShape(const double x[]) const {
    double shape = std::cos(q() * x[0]) * (dim_ == 3 ? std::cos(qY() * x[1]) : 1.0);
    for (int k = 1; longWaveSeed_ > 0 && k < seedModeNumber(); ++k) shape += longWaveSeed_ * std::cos(k * M_PI * x[0] / length_);
    return shape;
  }
  // The seeded cosine's number k (cos(k pi x / L)), whatever -fold_modes the spectrum keeps.
  long seedModeNumber() const { return std::lround(qOverPi_ * length_); }
  // d(seedShape)/dx in 2-D.
  double seedSlope(double x) const {
    double slope = -q() * std::sin(q() * x);
    for (int k = 1; longWaveSeed_ > 0 && k < seedModeNumber(); ++k) slope -= longWaveSeed_ * (k * M_PI / length_) * std::sin(k * M_PI * x / length_);
    return slope;
  }
  double interfaceShift(const double x[]) const { return perturb_ == kDirector ? 0.0 : seedAmplitude() * seedShape(x); }

  PetscErrorCode initialiseParticles(Particles &particles) const override {
    PetscFunctionBeginUser;
    const double yc = centre(), half = 0.5 * h_, m = matrix_;
    const int v = dim_ - 1;  // the vertical axis
    PetscCall(particles.assignMaterial([&](const double x[]) {
      const double d = std::fabs(x[v] - yc - interfaceShift(x));
      return PetscInt(d < half ? 2 : d < half + m ? 1 : 0);
    }));
    // The internal layering: normals of the seeded line y = y0 + A seedShape(x) when the director
    // is perturbed (3-D: of z = z0 + A cos(q x) cos(q_y y), n ∝ (-dz/dx, -dz/dy, 1)).
    const double A = perturb_ == kInterfaces ? 0.0 : seedAmplitude(), wavenumber = q(), wavenumberY = qY();
    if (dim_ == 2) PetscCall(particles.assignDirector([this, A](const double x[2], double n[2]) { layerNormal(A * seedSlope(x[0]), n); }));
    else
      PetscCall(particles.assignDirector(
          [A, wavenumber, wavenumberY](const double x[], double n[]) { perturbedLayerNormal3(x[0], x[1], A, wavenumber, wavenumberY, n); }));
    // The layer's interfaces and mid-line; with a layer-following mesh the matrix's outer
    // interfaces too (lines 3 and 4), which the mesh follows.
    const char *names[5] = {"bottom", "mid", "top", "matrix_bottom", "matrix_top"};
    for (int l = 0; l < (followsLayers() ? 5 : 3); ++l) {
      const double offset = l < 3 ? (l - 1) * half : (l == 3 ? -1 : 1) * (half + m);
      if (dim_ == 2) tracers_.add(names[l], 0, length_, tracerPoints_, [this, yc, offset](double x) {
        const double p[2] = {x, 0};
        return yc + offset + interfaceShift(p);
      });
      else
        tracers_.addSurface(names[l], 0, length_, tracerPoints_, 0, width_, tracerPointsY_, [this, yc, offset](double x, double y) {
          const double p[2] = {x, y};
          return yc + offset + interfaceShift(p);
        });
    }
    PetscFunctionReturn(0);
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;  // free slip everywhere; the side walls move in at V/2 each
    const double V = V_, xc = 0.5 * length_, VY = VY_, yc = 0.5 * width_;
    bc.velocity = [V, xc, VY, yc, dim = dim_](const double x[], double v[]) {
      v[0] = x[0] < xc ? 0.5 * V : -0.5 * V;
      for (int d = 1; d < dim; ++d) v[d] = 0;
      if (dim == 3) v[1] = x[1] < yc ? 0.5 * VY : -0.5 * VY;  // the y walls (3-D), at rest in plane strain
    };
    // The fold is mirror-symmetric about each free-slip side wall and the rotation is odd under
    // the mirror: phi3 = 0 there. This also fixes the constant phi3 of each matrix row, where
    // the bending term only couples along the layering and there is no penalty.
    bc.rotationFixed = {true, true, false, false};
    return bc;
  }
  PetscErrorCode advance(const SceneState &state, const AdvanceStep &move) override {
    PetscFunctionBeginUser;
    // The walls after this move: a corrector starts at the midpoint's walls, half a step in.
    const Box &b = state.mesh.box();
    const double dt = move.stage == AdvanceStage::Corrector ? 0.5 * move.dt : move.dt, half = 0.5 * V_ * dt, halfY = dim_ == 3 ? 0.5 * VY_ * dt : 0.0;
    PetscCall(tracers_.advect(state.mesh, state.velocityLocal, move, Box{b.x0 + half, b.x1 - half, b.y0 + halfY, b.y1 - halfY, b.z0, b.z1}));
    PetscFunctionReturn(0);
  }
  PetscErrorCode observe(const SceneState &state) override {
    PetscFunctionBeginUser;
    const Box &b = state.mesh.box();
    const double L = b.x1 - b.x0;
    shortening_.push_back(state.shortening);
    times_.push_back(state.time);
    roughness_.push_back(state.roughness);
    loadRatio_.push_back(state.loadRatio);
    for (size_t l = 0; l < 3; ++l) amplitude_series_[l].push_back(lineAmplitude(tracers_.lines()[l]));
    const TracerLine &mid = tracers_.lines()[1];
    if (dim_ == 3) {
      // The same on the mid-surface: its spectrum in x and y, and the seeded mode's rate.
      spectrum_.push_back(cosineSpectrum2(mid, b, (int)modes_, (int)modesY_));
      const int m = seededMode(), n = seededModeY();
      std::vector<double> pts, v;
      for (size_t i = 0; i < mid.x.size(); ++i) pts.insert(pts.end(), {mid.x[i], mid.y[i], mid.z[i]});
      PetscCall(tracers_.velocity(state.mesh, state.velocityLocal, pts, &v));
      TracerLine rate{"vz", mid.x, mid.y, {}, mid.nx};
      for (size_t i = 0; i < mid.x.size(); ++i) rate.z.push_back(v[3 * i + 2]);
      const double va = cosineSpectrum2(rate, b, m, n)[n * m + m - 1], am = spectrum_.back()[n * modes_ + m - 1];
      growth_.push_back(std::fabs(am) > 0 ? va / (am * V_ / L) : 0.0);
      seedResponse_.push_back(seedAmplitude() > 0 ? va / (seedAmplitude() * V_ / L) : 0.0);
      PetscFunctionReturn(0);
    }
    std::vector<double> a = cosineSpectrum(mid, b.x0, b.x1, (int)modes_);
    spectrum_.push_back(a);
    const int seeded = seededMode();
    // The short waves beside the seeded mode: the rms of the modes from twice its number up,
    // over its own coefficient (grid-scale noise on the layer grows here first).
    double shortWaves = 0;
    for (int m = 2 * seeded; m <= (int)modes_; ++m) shortWaves += a[m - 1] * a[m - 1];
    shortWave_.push_back(std::fabs(a[seeded - 1]) > 0 ? std::sqrt(shortWaves) / std::fabs(a[seeded - 1]) : 0.0);
    // Growth rate of the seeded mode now: the mid-line's vertical velocity projected onto its
    // cosine, over the mode amplitude and the shortening rate V / L.
    std::vector<double> pts, v;
    for (size_t i = 0; i < mid.x.size(); ++i) pts.push_back(mid.x[i]), pts.push_back(mid.y[i]);
    PetscCall(tracers_.velocity(state.mesh, state.velocityLocal, pts, &v));
    TracerLine rate{"vy", mid.x, {}, {}, 0};
    for (size_t i = 0; i < mid.x.size(); ++i) rate.y.push_back(v[2 * i + 1]);
    const std::vector<double> va = cosineSpectrum(rate, b.x0, b.x1, seeded);
    const double am = a[seeded - 1];
    growth_.push_back(std::fabs(am) > 0 ? va[seeded - 1] / (am * V_ / L) : 0.0);
    // The same velocity over the seed amplitude: defined for every -fold_perturb (with the
    // director alone the lines start flat), the linear response scripts/growth_rate.py predicts.
    seedResponse_.push_back(seedAmplitude() > 0 ? va[seeded - 1] / (seedAmplitude() * V_ / L) : 0.0);
    PetscFunctionReturn(0);
  }
  int seededMode() const { return std::max(1, std::min((int)modes_, (int)std::lround(qOverPi_ * length_))); }
  int seededModeY() const { return std::max(0, std::min((int)modesY_, (int)std::lround(qYOverPi_ * width_))); }
  // The name of spectrum entry k: mode_m in 2-D, mode_m_n in 3-D (m along x, n along y).
  std::string modeName(size_t k) const {
    return dim_ == 2 ? "mode_" + std::to_string(k + 1) : "mode_" + std::to_string(k % modes_ + 1) + "_" + std::to_string(k / modes_);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    const char *names[3] = {"bottom", "mid", "top"};
    JsonObject amplitude, spectrum;
    for (int l = 0; l < 3; ++l) amplitude.set(names[l], amplitude_series_[l]);
    std::vector<double> dominant, dominantY;  // 3-D: m along x and n along y
    for (const auto &a : spectrum_) {
      const int k = dominantMode(a) - 1;
      dominant.push_back(dim_ == 2 ? k + 1 : k % modes_ + 1);
      dominantY.push_back(k / modes_);
    }
    // Dominant wavenumbers: the five largest modes of the final mid-line, their whole series.
    const int count = (int)modes_ * (dim_ == 3 ? (int)modesY_ + 1 : 1);
    std::vector<int> order(count);
    for (int m = 0; m < count; ++m) order[m] = m;
    std::vector<double> top;  // none when the first solve failed (a "failed" summary)
    if (!spectrum_.empty()) {
      const auto &last = spectrum_.back();
      std::sort(order.begin(), order.end(), [&](int i, int j) { return std::fabs(last[i]) > std::fabs(last[j]); });
      for (int r = 0; r < std::min(5, count); ++r) top.push_back(order[r] + 1);
    }
    for (double m : top) {
      std::vector<double> series;
      for (const auto &a : spectrum_) series.push_back(a[(int)m - 1]);
      spectrum.set(modeName((size_t)m - 1), series);
    }
    out.set("shortening", shortening_);
    out.set("time", times_);
    out.set("amplitude", amplitude);
    out.set("seed_amplitude", seedAmplitude());
    out.set("seeded_mode", (long)seededMode());
    out.set("dominant_mode", dominant);
    if (dim_ == 3) {
      out.set("dominant_mode_y", dominantY);
      out.set("seeded_mode_y", (long)seededModeY());
    }
    out.set("dominant_modes_final", top);
    out.set("spectrum", spectrum);
    out.set("growth_rate", growth_);
    out.set("seed_response", seedResponse_);
    if (dim_ == 2) out.set("short_wave", shortWave_);
    out.set("csv", csv_.empty() ? std::string("fold_series.csv") : csv_);
    PetscFunctionReturn(0);
  }
  std::vector<SeriesFile> seriesFiles() const override {
    return {{"fold_series.csv", csv_, csvText(), "-fold_csv", "step,time,shortening,amplitude_bottom,"}};
  }
  PetscErrorCode archive(Archive &ar) override {
    PetscFunctionBeginUser;
    PetscCall(tracers_.archive(ar, "fold/tracers"));
    PetscCall(ar.reals("fold/shortening", &shortening_));
    PetscCall(ar.reals("fold/time", &times_));
    PetscCall(ar.reals("fold/growth_rate", &growth_));
    PetscCall(ar.reals("fold/seed_response", &seedResponse_));
    bool shortWaves = dim_ == 2;
    if (ar.reading() && shortWaves) PetscCall(ar.has("fold/short_wave", &shortWaves));
    if (shortWaves) PetscCall(ar.reals("fold/short_wave", &shortWave_));
    PetscCall(ar.reals("fold/roughness", &roughness_));
    PetscCall(ar.reals("fold/load_ratio", &loadRatio_));
    const char *names[3] = {"bottom", "mid", "top"};
    for (int l = 0; l < 3; ++l) PetscCall(ar.reals(std::string("fold/amplitude_") + names[l], &amplitude_series_[l]));
    PetscCall(ar.table("fold/spectrum", &spectrum_));
    PetscFunctionReturn(0);
  }

private:
  // Mode number (1-based) of the largest |a_m|.
  static int dominantMode(const std::vector<double> &a) {
    return (int)(std::max_element(a.begin(), a.end(), [](double x, double y) { return std::fabs(x) < std::fabs(y); }) - a.begin()) + 1;
  }
  // One row per observed step; the spectrum's mode m has wavenumber m pi / L(t) (q L0 / pi = m);
  // roughness and load_ratio: the grid-scale and elastic-load monitors' (include/lamina/grid_scale.hpp).
  std::string csvText() const {
    // short_wave: the modes from twice the seeded one up, rms over the seeded mode (2-D).
    std::string text = "step,time,shortening,amplitude_bottom,amplitude_mid,amplitude_top,growth_rate,dominant_mode,roughness,load_ratio,short_wave";
    for (size_t k = 0; k < (spectrum_.empty() ? (size_t)modes_ : spectrum_[0].size()); ++k) text += ",a" + modeName(k).substr(5);
    text += "\n";
    char buf[128];
    for (size_t s = 0; s < times_.size(); ++s) {
      const auto &a = spectrum_[s];
      std::snprintf(buf, sizeof buf, "%zu,%.9e,%.9e", s, times_[s], shortening_[s]);
      text += buf;
      for (int l = 0; l < 3; ++l) std::snprintf(buf, sizeof buf, ",%.9e", amplitude_series_[l][s]), text += buf;
      std::snprintf(buf, sizeof buf, ",%.9e,%d,%.9e,%.9e,%.9e", growth_[s], dominantMode(a), roughness_[s], loadRatio_[s], s < shortWave_.size() ? shortWave_[s] : 0.0);
      text += buf;
      for (double v : a) std::snprintf(buf, sizeof buf, ",%.9e", v), text += buf;
      text += "\n";
    }
    return text;
  }

  int dim_ = 2;
  PetscReal V_ = 10, length_ = 2, height_ = 1.2, h_ = 0.12, matrix_ = 0.18, qOverPi_ = 2, amplitude_ = 0.05, longWaveSeed_ = 0;
  PetscReal width_ = 0.5, qYOverPi_ = 0, VY_ = 0;  // 3-D
  PetscInt tracerPointsY_ = 9, modesY_ = 4;
  PetscReal penalty_ = 1000;
  PetscInt layerElements_ = 0;
  PetscReal layerShare_ = 0;
  bool following_ = true;  // -fold_layer_mesh
  Perturb perturb_ = kBoth;
  PetscInt tracerPoints_ = 801, modes_ = 40;
  std::string csv_;
  MaterialTable materials_;
  mutable TracerLines tracers_;  // seeded with the particles, then advanced step by step
  std::vector<double> shortening_, times_, growth_, seedResponse_, roughness_, loadRatio_, shortWave_;
  std::vector<double> amplitude_series_[3];
  std::vector<std::vector<double>> spectrum_;
};

} // namespace
LAMINA_REGISTER_SCENE(FoldScene, "fold", "Folding of a layered beam in a shortening box (paper Figs 1-6)");
} // namespace lamina
