// Grid-scale growth of the flow in layered materials (issue 14): an elastic layer under
// layer-parallel compression can buckle internally at the mesh spacing (2 dx), where nothing in
// the continuum sets a length scale, and the run then measures the mesh. Every step the monitor
// takes the roughness of the vertical velocity along the mesh rows of the layered elements,
//   R = |v_y(i-1) - 2 v_y(i) + v_y(i+1)|_2 / |v_y(i)|_2   (2-norms over the nodes of elements
//   holding a layered material, eta_s != eta): 4 for a (-1)^i mode, (k dx)^2 for a smooth wave
//   of wavenumber k whatever its amplitude, so physical fold growth leaves R alone.
// When R has grown more than 10x over a run of steps each growing it by more than 10% and
// exceeds 0.25 (the R of a wave 12 elements long: the flow is no longer resolved), the run
// prints one warning line ("grid-scale growth") with the step and the node of the largest second
// difference. (The level keeps out growth from a momentary near-zero R, as in the early steps
// of case 4 at q = 2 pi.) (Case 3 grows R 1.3-1.5x per step at 128 x 64 and up to 2.2x at 256 x 128, so a
// rule of 2x per step would miss the coarser mesh; doc/verification.md, issue 14.) Series
// `roughness` in the summary and in the fold CSV.
#pragma once
#include <petscsys.h>

#include <functional>
#include <vector>

#include "lamina/material.hpp"

namespace lamina {

class Archive;
class JsonObject;
class Mesh;
class Particles;

struct GridScaleWarning {
  PetscInt step = -1;  // the step that completed the run of growing steps (-1: none)
  double x = 0, y = 0, z = 0; // where the second difference was largest (z: 3-D)
};

class GridScaleMonitor {
public:
  static constexpr double kStepGrowth = 1.1;   // every step of a growing run
  static constexpr double kTotalGrowth = 10.0; // over the run: warn ...
  static constexpr double kRough = 0.25;       // ... once R is above this

  // True when some material is layered: only then is anything measured.
  void setUp(bool layered) { active_ = layered; }
  bool active() const { return active_; }
  // The roughness of this step's velocity; warns once per run of growing steps.
  PetscErrorCode measure(const Mesh &mesh, const Particles &particles, const std::function<const Material &(PetscInt)> &materials,
                         const PetscScalar *velocityLocal, PetscInt step);
  const std::vector<double> &roughness() const { return roughness_; }
  const std::vector<GridScaleWarning> &warnings() const { return warnings_; }
  PetscErrorCode diagnostics(JsonObject &out) const;
  PetscErrorCode archive(Archive &ar);

private:
  PetscInt runLength() const;
  bool active_ = false;
  PetscReal runStart_ = 0;  // R where the current growing run began
  bool warned_ = false;     // this run has been reported
  std::vector<double> roughness_;
  std::vector<GridScaleWarning> warnings_;
};

// Internal elastic buckling of a layered Maxwell material (doc/theory.md §12). Every step the
// monitor takes, over the particles of elastic layered materials, the load ratio
//   P / P_c,   P = s_nn - s_tt (the compression along the layering),
// P_c the load at which the step's stiffness against modes that move no interface vanishes, so
// their growth rates are unbounded and the run depends on the time step and the mesh:
// - without couple stresses (or with the viscous spin constraint, whose tie has no memory of the
//   accumulated moment): P_c = mu_s (director rate), 2 mu_s (Jaumann), Lambda of
//   rheology::internalBucklingRatio, at every wavelength;
// - with couple stresses held by the Maxwell or the exact spin constraint: the bending holds the
//   short waves, and P_c is the clamped-layer load rheology::clampedLayerCriticalLoad of the
//   layer thickness the scene gives (Scene::layerThickness; 0: no credit).
// The first step above 1 prints one warning line ("elastic internal buckling"). Series
// `elastic_load_ratio` in the summary, `internal_buckling` the first step above 1.
struct InternalBuckling {
  PetscInt step = -1;        // the first step with P / P_c > 1 (-1: none)
  double ratio = 0, x = 0, y = 0;  // its ratio and where
};

class ElasticLoadMonitor {
public:
  // Active when some material is both elastic and layered and the particles carry the stress.
  void setUp(bool active, bool jaumann) { active_ = active, jaumann_ = jaumann; }
  // thickness(k): the clamped thickness of couple-stress material k's layer now (0: unknown).
  PetscErrorCode measure(const Particles &particles, const std::function<const Material &(PetscInt)> &materials,
                         const std::function<double(PetscInt)> &thickness, PetscInt step);
  const std::vector<double> &loadRatio() const { return ratio_; }
  const InternalBuckling &buckling() const { return buckling_; }
  PetscErrorCode diagnostics(JsonObject &out) const;
  PetscErrorCode archive(Archive &ar);

private:
  bool active_ = false, jaumann_ = false;
  std::vector<double> ratio_;
  InternalBuckling buckling_;
};

} // namespace lamina
