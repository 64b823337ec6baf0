// Material points: a DMSwarm (basic type) whose points carry position, material and quadrature
// weight, located on the tensor-product mesh and migrated by Lamina itself (PETSc's own cell-DM
// migration silently deletes points; see doc/design.md). Positions, reference coordinates and
// directors have the mesh's dimension of components (2 or 3).
#pragma once
#include <petscdmswarm.h>

#include <functional>
#include <string>
#include <vector>

#include "lamina/constitutive.hpp"
#include "lamina/mesh.hpp"

namespace lamina {

struct ParticleLayout {
  PetscInt perCellDim = 4;  // p x p per element
  PetscReal jitter = 0;     // random displacement as a fraction of the sub-cell, in [0, 1)
  PetscInt seed = 0;
};

enum class AdvectionScheme { RK2, RK4 };

// A point state of dim components carried by the flow at a rate set by the velocity gradient L:
// the layered law's director (material_model.hpp directorEvolutionRate, finishDirector).
// Particles integrate it with the same Runge-Kutta stages as the position and then apply finish;
// which ODE it is belongs to the law. rate3 / finish3: its 3-D form.
struct CarriedRate {
  void (*rate)(const double L[2][2], const double y[2], double ydot[2]) = nullptr;
  void (*finish)(double y[2]) = nullptr;
  void (*rate3)(const double L[3][3], const double y[3], double ydot[3]) = nullptr;
  void (*finish3)(double y[3]) = nullptr;
};

// The particle module's options: -particles_per_cell_dim, -particles_jitter, -particles_seed,
// -particles_min, -particles_max, -advection, -director_fixed (starting from the values set).
struct ParticleOptions {
  ParticleLayout layout;
  PetscInt minimum = 0, maximum = 0;  // population control (0: off)
  AdvectionScheme advection = AdvectionScheme::RK2;
  PetscBool directorFixed = PETSC_FALSE;
  PetscErrorCode setFromOptions(MPI_Comm comm);
};

class Archive;

// Explicit Runge-Kutta tableau: stage s is evaluated at x + a[s] dt k_{s-1}, the step is
// sum_s b[s] dt k_s (the midpoint rule for RK2, the classical rule for RK4).
struct RungeKutta {
  int stages;
  const double *a, *b;
};
RungeKutta rungeKutta(AdvectionScheme scheme);

// One move of the particles (and of a scene's tracers). Whole: over dt through the frozen
// velocity with the Runge-Kutta scheme (first order in time when the flow changes). With
// -time_order 2 a step is the explicit midpoint rule in time: Predictor saves every point's
// start and moves it over dt/2 (the scheme's way); after the re-solve there, Corrector moves it
// from its start over the whole dt with the velocity where it is now, the midpoint's:
// x = x_start + dt v(x_mid), m = m_start + dt m_dot(L(x_mid), m_mid), renormalised.
enum class AdvanceStage { Whole, Predictor, Corrector };
struct AdvanceStep {
  PetscReal dt;  // the move's length in time (half the step for a predictor)
  AdvectionScheme scheme;
  AdvanceStage stage = AdvanceStage::Whole;
};

// Global particle bookkeeping; a point is never lost silently.
struct ParticleCounts {
  PetscInt initial = 0, added = 0, removed = 0, clamped = 0;
  PetscInt64 migrated = 0;  // rank changes over the run
  PetscInt expected() const { return initial + added - removed; }
};

// Quality of the current quadrature weights, over all elements.
struct WeightReport {
  PetscReal areaError = 0;    // max |sum w - area| / area
  PetscReal momentError = 0;  // max |sum w x - int x| / (area h), same for y
  PetscInt fallbacks = 0;     // elements with too few or badly placed points: equal weights
  PetscInt minPerElement = 0, maxPerElement = 0;
};

// Velocity (and, if L is given, its gradient L_ij = dv_i/dx_j; if rotationGradient is given,
// grad phi3 of the couple-stress rotation, the third dof) of a ghosted-local nodal field
// (`nodalDofs` per node, velocity first) at a point, clamped into the box; false when the point's
// element is outside this rank's halo. Tensor-product meshes only.
bool interpolateVelocity(const Mesh &mesh, const PetscScalar *localVelocity, const double x[2], double v[2],
                         double (*L)[2] = nullptr, double *rotationGradient = nullptr);
// The same on a 3-D mesh (no rotation dof there).
bool interpolateVelocity(const Mesh &mesh, const PetscScalar *localVelocity, const double x[3], double v[3], double (*L)[3]);

class Particles {
public:
  Particles() = default;
  Particles(const Particles &) = delete;
  Particles &operator=(const Particles &) = delete;
  ~Particles();

  // Registers position, reference coordinates, element, material, weight and `extra` fields.
  PetscErrorCode create(const Mesh &mesh, const std::vector<ParticleField> &extra);
  // Fills every owned element with perCellDim^dim points (regular sub-cell centres, jittered).
  PetscErrorCode populate(const ParticleLayout &layout);
  // Wraps / clamps positions, finds each point's element and owner, migrates, checks the global
  // count against the bookkeeping (error naming the step on a mismatch), sorts by element and
  // recomputes the weights.
  PetscErrorCode relocate(PetscInt step);
  // Refills elements with fewer than `minimum` points (copies of the nearest point) and thins
  // those with more than `maximum` (0 disables either); then re-sorts and re-weights.
  PetscErrorCode controlPopulation(PetscInt minimum, PetscInt maximum, PetscInt step);
  // Sets every point's material from its position (scenes assign materials by geometry;
  // positions and directors below have dim() components).
  PetscErrorCode assignMaterial(const std::function<PetscInt(const double x[2])> &materialAt);
  // Every point's material id lies in [0, count) (a checkpoint read back); collective.
  PetscErrorCode requireMaterialsBelow(PetscInt count) const;
  // Sets every point's director from its position (the scene's initial layering).
  PetscErrorCode assignDirector(const std::function<void(const double x[2], double n[2])> &directorAt);
  // Deletes the points at which drop(x) holds (deliberately: counted as removed), re-sorts.
  PetscErrorCode removeWhere(const std::function<bool(const double x[2])> &drop, PetscInt step);
  // Moves positions through the nodal velocity field (ghosted local array, `dofs` per node,
  // velocity in the first two) as `move` says, and the directors by `director`'s rate (where the
  // points carry one, it is not fixed and a rate is given); relocate() follows (a moving mesh is
  // remapped in between). A predictor or corrector needs the kStart* fields.
  PetscErrorCode move(const PetscScalar *localVelocity, const AdvanceStep &move, PetscInt step, const CarriedRate &director);

  // Velocity (and, if L is given, its gradient L_ij = dv_i/dx_j) interpolated at a point on
  // this rank (false when the point is outside the halo).
  bool interpolate(const PetscScalar *localVelocity, const double x[2], double v[2], double (*L)[2] = nullptr,
                   double *rotationGradient = nullptr) const;

  // Every field of every point, the bookkeeping counts; reading relocates the points onto this
  // run's ranks (any rank count) and keeps the checkpoint's counts.
  PetscErrorCode archive(Archive &ar);
  PetscErrorCode view(PetscViewer viewer) const;
  // Every real field of every point finite; else one line naming the step and the field.
  PetscErrorCode checkFinite(PetscInt step) const;

  DM swarm() const { return swarm_; }
  const Mesh &mesh() const { return *mesh_; }
  PetscInt localCount() const;
  PetscErrorCode globalCount(PetscInt *n) const;
  const ParticleCounts &counts() const { return counts_; }
  const WeightReport &weights() const { return weightReport_; }
  // Points of owned element (ei, ej) (or (ei, ej, ek)) after relocate(): indices into the
  // swarm's local arrays.
  const PetscInt *elementPoints(PetscInt ei, PetscInt ej, PetscInt *n, PetscInt ek = 0) const {
    const PetscInt e = mesh_->cellLocalIndex(ei, ej, ek);
    *n = cellStart_[e + 1] - cellStart_[e];
    return order_.data() + cellStart_[e];
  }
  int dim() const { return mesh_->dim(); }
  // Typed access to a registered field (wrappers of DMSwarmGetField/RestoreField).
  template <typename T> PetscErrorCode get(const char *name, T **data) const {
    return DMSwarmGetField(swarm_, name, NULL, NULL, (void **)data);
  }
  template <typename T> PetscErrorCode restore(const char *name, T **data) const {
    return DMSwarmRestoreField(swarm_, name, NULL, NULL, (void **)data);
  }

  static constexpr const char *kPosition = "position", *kXi = "xi", *kCell = "cell", *kMaterial = "material",
                              *kWeight = "weight", *kDirector = "director", *kStartPosition = "start_position",
                              *kStartDirector = "start_director";  // -time_order 2: the step's start
  // The fields the laws carry (constitutive.hpp declares them).
  static constexpr const char *kStress = law_fields::kStress, *kHistory = law_fields::kHistory, *kCoupleStress = law_fields::kCoupleStress,
                              *kSpinStress = law_fields::kSpinStress, *kCorotation = law_fields::kCorotation;
  bool hasField(const std::string &name) const;
  // Director evolution (paper eq. 1) during advect(); off with -director_fixed.
  void setDirectorFrozen(bool frozen) { directorFrozen_ = frozen; }

private:
  template <int dim> PetscErrorCode moveIn(const PetscScalar *localVelocity, const AdvanceStep &move, PetscInt step, const CarriedRate &director);
  PetscErrorCode sortAndWeigh();
  PetscErrorCode computeWeights();

  const Mesh *mesh_ = nullptr;
  DM swarm_ = nullptr;
  ParticleCounts counts_;
  WeightReport weightReport_;
  std::vector<PetscInt> cellStart_, order_;
  std::vector<std::string> extraFields_;
  bool directorFrozen_ = false;
};

} // namespace lamina
