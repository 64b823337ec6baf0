// Scenes: named problem set-ups. A scene reads its own -<name>_ options, builds geometry,
// materials and boundary conditions, declares which physics and particle fields it needs, and
// computes its diagnostics.
#pragma once
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lamina/archive.hpp"
#include "lamina/material.hpp"
#include "lamina/material_model.hpp"
#include "lamina/options.hpp"
#include "lamina/output.hpp"
#include "lamina/particles.hpp"
#include "lamina/stokes.hpp"
#include "lamina/summary.hpp"

namespace lamina {

// Geometry of a scene's initial layering (the fold's and fletcher's directors): the unit normal
// of a line y(x) of slope dy/dx, n ∝ (-dy/dx, 1), and of y = y0 + A cos(q x) at x.
inline void layerNormal(double slope, double n[2]) {
  const double len = std::hypot(slope, 1.0);
  n[0] = -slope / len;
  n[1] = 1.0 / len;
}
inline void perturbedLayerNormal(double x, double amplitude, double q, double n[2]) { layerNormal(-amplitude * q * std::sin(q * x), n); }

// The same in 3-D for z = z0 + A cos(q x) cos(q_y y) at (x, y): n ∝ (-dz/dx, -dz/dy, 1).
inline void perturbedLayerNormal3(double x, double y, double amplitude, double q, double qY, double n[3]) {
  const double g[3] = {amplitude * q * std::sin(q * x) * std::cos(qY * y), amplitude * qY * std::cos(q * x) * std::sin(qY * y), 1.0};
  const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + 1.0);
  for (int d = 0; d < 3; ++d) n[d] = g[d] / len;
}

// Run controls a scene may preset; command-line options override them.
struct SceneDefaults {
  Box box;
  bool periodicX = false;
  PetscInt maxSteps = 0;           // advection steps after the first solve
  PetscReal maxTime = PETSC_MAX_REAL;
  PetscReal dtMax = PETSC_MAX_REAL;
  PetscInt particlesMin = 4;       // population control: refill elements below this
  PetscReal dtElastic = 0;         // visco-elastic scenes: the elastic time step
  // Shortening box: the side walls close at this total velocity (half on each side; 0: fixed
  // walls) and the mesh follows them; the run ends at maxShortening = 1 - L / L0.
  PetscReal closingVelocity = 0;
  PetscReal closingVelocityY = 0;  // 3-D: the y walls close at this total velocity too (< 0: they part)
  PetscReal maxShortening = 0;
};

// Everything a scene may look at when it observes a step or reports.
struct SceneState {
  const Mesh &mesh;
  const StokesSystem *stokes;   // null when the scene prescribes the velocity
  const Particles *particles;   // null without particles
  PetscInt step;
  PetscReal time;
  const PetscScalar *velocityLocal = nullptr;  // ghosted nodal velocity of this step
  PetscReal shortening = 0;                    // 1 - L / L0 of a shortening box
  double roughness = 0;                        // grid-scale monitor of this step (0: not measured)
  const MaterialModel *model = nullptr;
  double loadRatio = 0;                        // elastic internal-buckling load ratio (0: not measured)
};

// Physics and fields a scene needs (nothing else is created: no rotation dof without couple
// stresses, no stress history when purely viscous). What its materials' laws need (stress
// history, rotation dof, spin multiplier, a nonlinear solve) their parts declare (LawNeeds,
// constitutive.hpp): the Simulation collects it from material(0 .. materialCount() - 1).
struct SceneNeeds {
  bool particles = false;     // material points
  bool stokes = true;         // a Stokes solve (else the scene prescribes the velocity)
  bool compressible = false;  // some material has a finite bulk viscosity (no pressure null space)
  bool layered = false;       // some material is layered (eta_s != eta): grid-scale monitor
  bool buoyancy = false;      // a body force from the materials' densities (the Schur default, below)
  std::vector<ParticleField> particleFields;  // the scene's own particle fields
};

// The diagnostics side of a scene: what it measures after each solve, the tracers it carries,
// its summary entries and series, and their checkpoint (one archive() for both directions).
class SceneObserver {
public:
  virtual ~SceneObserver() = default;
  // Called after every solve (or velocity update); the time series grow here.
  virtual PetscErrorCode observe(const SceneState &state) { return 0; }
  // Called before the particles move through the state's velocity (and before a moving mesh is
  // remapped): passive tracers move here, as `move` says (include/lamina/particles.hpp).
  virtual PetscErrorCode advance(const SceneState &state, const AdvanceStep &move) { return 0; }
  // Results for the summary's "diagnostics" object (written at every output step and at the end).
  virtual PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const = 0;
  virtual std::vector<SeriesFile> seriesFiles() const { return {}; }
  // Writes (checkpoint) or reads (restart) everything observe() and advance() accumulated.
  virtual PetscErrorCode archive(Archive &ar) { return 0; }
};

// A scene's word on one quadrature point.
struct PointInput {
  const Material *material = nullptr;  // the point's material
  bool director = false;               // a layering the scene prescribes (analytic benchmarks) ...
  double n[2] = {0, 1};                // ... in place of the particles'
  double force[2] = {0, 0};            // body force per unit volume besides buoyancy (manufactured solutions)
  double gravity = 0;                  // for the materials' densities, acting in -y
  double schurViscosity = 0;           // > 0: the Schur preconditioner's viscosity here (default: the model's)
  bool meanSchurViscosity = false;     // the mean of the model's and the layer-shear viscosity
};

// The same in 3-D: the layer normal, the force and the direction of gravity (-z: the last axis
// is vertical, as y is in 2-D).
struct PointInput3 {
  const Material *material = nullptr;
  bool director = false;
  double n[3] = {0, 0, 1};
  double force[3] = {0, 0, 0};
  double gravity = 0;
  double schurViscosity = 0;
};

// The set-up side: geometry, materials, boundary conditions and which fields exist.
class Scene {
public:
  virtual ~Scene() = default;
  virtual const char *name() const = 0;
  // Registers and validates the scene's options (collective; listed by -help).
  virtual PetscErrorCode setFromOptions(MPI_Comm comm) = 0;
  virtual SceneDefaults defaults() const { return SceneDefaults{}; }
  // The run's dimension (3 when -mz > 0), told before setFromOptions. A scene that has no 3-D
  // form refuses 3 with one line naming -mz; one that has stores it.
  virtual PetscErrorCode setDimension(MPI_Comm comm, int dim) {
    PetscFunctionBeginUser;
    PetscCheck(dim == 2, comm, kInputError, "option -mz: scene %s is 2-D only (3-D scenes: fletcher, fold, mms, rotation, sinker, ve_buildup, ve_shear)", name());
    PetscFunctionReturn(0);
  }
  virtual SceneNeeds needs() const { return SceneNeeds{}; }
  virtual const Material &material(PetscInt id) const {
    static const Material viscous;
    return viscous;
  }
  // The material ids are 0 .. materialCount() - 1: every material a point can have, each with
  // its law composed (composeLaw); the run's physics follows from their laws.
  virtual PetscInt materialCount() const { return 1; }
  // Thickness of the layer that a couple-stress material forms when the box is `box` (its
  // interfaces held by a viscous matrix: the bending-aware load monitor's clamped layer,
  // doc/theory.md §12); 0: unknown, and the monitor gives the bending no credit.
  virtual double layerThickness(PetscInt material, const Box &box) const { return 0; }
  // Assigns materials (and scene fields) to freshly created particles; may delete some.
  virtual PetscErrorCode initialiseParticles(Particles &particles) const { return 0; }
  // Element lines of the vertical axis (y in 2-D, z in 3-D) fitted to the scene's layers (count
  // + 1 of them, from lo to hi; empty: the mesh's own, -grid_ratio_y or -grid_ratio_z). Bad input
  // (a layer count that does not fit the element count) is one line naming the option.
  virtual PetscErrorCode elementLinesVertical(MPI_Comm comm, PetscInt count, double lo, double hi, std::vector<double> *lines) const { return 0; }
  // Moves the freshly created mesh's nodes (conforming interface perturbations; scenes without
  // particles only, the mesh is then no longer tensor-product).
  virtual PetscErrorCode shapeMesh(Mesh &mesh) const { return 0; }
  // A layer-following mesh: the scene moves the vertical element lines of each corner column to
  // its interfaces (Mesh::setColumnLines). Called once the mesh exists, before the particles are
  // seeded (an interface seed is then in the mesh), and after every move of walls and points.
  virtual PetscErrorCode followLayers(Mesh &mesh) const { return 0; }
  virtual BoundaryConditions boundaryConditions() const { return BoundaryConditions{}; }
  // What the assembly needs of a scene at a quadrature point (PointInput); sceneCoefficient turns
  // it into the coefficients through the material model, the one path from a material law to
  // the assembly (a scene never evaluates a law itself). By default the table entry of
  // p.material. Benchmark scenes with a viscosity field fill `scratch` and point to it (setting
  // the same fields at every call: the scratch is reused over an assembly). One virtual call per
  // point: the seam's cost in the Assembly stage.
  virtual void pointInput(const MaterialPoint &p, Material &scratch, PointInput &in) const { in.material = &material(p.material); }
  // The same at a point of a 3-D run.
  virtual void pointInput(const MaterialPointT<3> &p, Material &scratch, PointInput3 &in) const { in.material = &material(p.material); }
  // Whether pointInput reads the point's position p.x. A scene whose input is its particles'
  // materials says false: the particle quadrature's element average of a linear law is then the
  // same at every Gauss point and is evaluated once per element, not once per Gauss point.
  virtual bool pointInputReadsPosition() const { return true; }
  virtual void prescribedVelocity(const double x[2], PetscReal t, double v[2]) const { v[0] = v[1] = 0; }
  // A known flow (velocity v and pressure p at x) the solution is a small perturbation of, e.g.
  // the background pure shear of a growth-rate measurement: the solves start from it and the
  // Stokes tolerance then applies to the perturbation (relative to the initial residual), not to
  // the background. False: none (solves start from zero).
  virtual bool backgroundFlow(const double x[2], double v[2], double *p) const { return false; }
  virtual SceneObserver &observer() = 0;
};

// The assembly's coefficients of `scene` at p: its material, director, body force and gravity,
// evaluated by `model`. scratch: the caller's, reused over an assembly (constructing a Material
// per point cost 14% of the Assembly stage), so a pointMaterial that fills it sets at every call
// each field it changes.
inline void sceneCoefficient(const Scene &scene, const MaterialModel &model, const MaterialPoint &p, Coefficient &c, Material &scratch) {
  PointInput in;
  scene.pointInput(p, scratch, in);
  if (in.director) {
    MaterialPoint q = p;
    q.director = in.n;
    model.coefficient(*in.material, q, in.gravity, c);
  } else {
    model.coefficient(*in.material, p, in.gravity, c);
  }
  c.f[0] += in.force[0];
  c.f[1] += in.force[1];
  if (in.schurViscosity > 0) c.eta = in.schurViscosity;
  else if (in.meanSchurViscosity) c.eta = 0.5 * (c.eta + c.layerShearViscosity());
}

inline void sceneCoefficient(const Scene &scene, const MaterialModel &model, const MaterialPointT<3> &p, CoefficientT<3> &c, Material &scratch) {
  PointInput3 in;
  scene.pointInput(p, scratch, in);
  if (in.director) {
    MaterialPointT<3> q = p;
    q.director = in.n;
    model.coefficient(*in.material, q, in.gravity, c);
  } else {
    model.coefficient(*in.material, p, in.gravity, c);
  }
  for (int d = 0; d < 3; ++d) c.f[d] += in.force[d];
  if (in.schurViscosity > 0) c.eta = in.schurViscosity;
}

using SceneFactory = std::function<std::unique_ptr<Scene>()>;

class SceneRegistry {
public:
  static SceneRegistry &instance();
  bool add(const std::string &name, const std::string &description, SceneFactory factory);
  std::unique_ptr<Scene> create(const std::string &name) const;
  std::string list() const;  // "a, b, c"
  const std::map<std::string, std::pair<std::string, SceneFactory>> &entries() const { return entries_; }

private:
  std::map<std::string, std::pair<std::string, SceneFactory>> entries_;
};

#define LAMINA_REGISTER_SCENE(Type, name, description)                                          \
  static const bool lamina_scene_registered_##Type =                                           \
      ::lamina::SceneRegistry::instance().add(name, description,                               \
                                              [] { return std::make_unique<Type>(); })

} // namespace lamina
