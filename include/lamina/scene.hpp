// Scenes: named problem set-ups. A scene reads its own -<name>_ options, builds geometry,
// materials and boundary conditions, declares which physics and particle fields it needs, and
// computes its diagnostics.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lamina/material.hpp"
#include "lamina/particles.hpp"
#include "lamina/stokes.hpp"
#include "lamina/summary.hpp"

namespace lamina {

// What the material laws see at one quadrature point (a particle, or a Gauss point carrying a
// particle's properties).
struct MaterialPoint {
  double x[2];
  PetscInt material;
  const double *director = nullptr;  // unit layer normal, when the scene carries one
  const double *history = nullptr;   // visco-elastic history stress, when the scene carries one
};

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
};

class Scene {
public:
  virtual ~Scene() = default;
  virtual const char *name() const = 0;
  // Registers and validates the scene's options (collective; listed by -help).
  virtual PetscErrorCode setFromOptions(MPI_Comm comm) = 0;
  virtual SceneDefaults defaults() const { return SceneDefaults{}; }
  // Physics the scene needs: material points, a Stokes solve (else a prescribed velocity).
  virtual bool usesParticles() const { return false; }
  virtual bool solvesStokes() const { return true; }
  // Some material has a finite bulk viscosity (pressure block, no pressure null space).
  virtual bool compressible() const { return false; }
  // Visco-elastic scenes carry stress and history on the particles and name each particle's
  // Maxwell properties; the app runs the predictor-corrector (doc/theory.md §8).
  virtual bool elastic() const { return false; }
  // Couple stresses: a Cosserat rotation dof on the nodes (otherwise none is created).
  virtual bool cosserat() const { return false; }
  virtual const Material &material(PetscInt id) const {
    static const Material viscous;
    return viscous;
  }
  void setElasticStep(PetscReal dtE) { elasticStep_ = dtE; }
  PetscReal elasticStep() const { return elasticStep_; }
  virtual std::vector<ParticleField> particleFields() const { return {}; }
  // Assigns materials (and scene fields) to freshly created particles; may delete some.
  virtual PetscErrorCode initialiseParticles(Particles &particles) const { return 0; }
  // Moves the freshly created mesh's nodes (conforming interface perturbations; scenes without
  // particles only, the mesh is then no longer tensor-product).
  virtual PetscErrorCode shapeMesh(Mesh &mesh) const { return 0; }
  virtual BoundaryConditions boundaryConditions() const { return BoundaryConditions{}; }
  virtual void coefficient(const MaterialPoint &p, Coefficient &c) const = 0;
  virtual void prescribedVelocity(const double x[2], PetscReal t, double v[2]) const { v[0] = v[1] = 0; }
  // Called after every solve (or velocity update); scenes keep their time series here.
  virtual PetscErrorCode observe(const SceneState &state) { return 0; }
  // Called before the particles move by dt through the state's velocity (and before a moving
  // mesh is remapped): scenes advect their own passive tracers here.
  virtual PetscErrorCode advance(const SceneState &state, PetscReal dt, AdvectionScheme scheme) { return 0; }
  // Scene results for the summary's "diagnostics" object.
  virtual PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const = 0;

private:
  PetscReal elasticStep_ = 0;
};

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
