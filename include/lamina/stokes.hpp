// The Stokes saddle-point system: one assembly path (element kernels over quadrature points whose
// coefficients a scene supplies), boundary conditions by element-level elimination, and the
// PCFIELDSPLIT solver under the -stokes_ prefix.
#pragma once
#include <petscksp.h>

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "lamina/bfbt.hpp"
#include "lamina/coefficient.hpp"
#include "lamina/mesh.hpp"
#include "lamina/rotation_schur.hpp"
#include "lamina/strips.hpp"

namespace lamina {

// One quadrature point of an element: reference coordinates, reference weight (the weights of
// an element sum to 2^dim, the volume of [-1, 1]^dim) and the material coefficients there.
template <int dim> struct QuadraturePointT {
  double xi[dim];
  double weight;
  CoefficientT<dim> c;
};
using QuadraturePoint = QuadraturePointT<2>;

// The assembly asks a source for each owned element's points (src/stokes/quadrature.cpp);
// e = (ei, ej, ek), ek = 0 in 2-D.
template <int dim> class QuadratureSourceT {
public:
  virtual ~QuadratureSourceT() = default;
  virtual void points(const PetscInt e[3], std::vector<QuadraturePointT<dim>> &out) const = 0;
};
using QuadratureSource = QuadratureSourceT<2>;

// Per wall (Wall: 4 in 2-D, 6 in 3-D): which velocity components are prescribed. The values come
// from `velocity` (zero when it is empty), so a moving free-slip wall is a FreeSlip wall with a
// velocity. Positions, velocities and tractions have the mesh's dimension of components.
enum class WallType { FreeSlip, NoSlip, Velocity, Open };
const char *wallTypeName(WallType t);

struct BoundaryConditions {
  std::array<WallType, kMaxWalls> wall{WallType::FreeSlip, WallType::FreeSlip, WallType::FreeSlip,
                                      WallType::FreeSlip, WallType::FreeSlip, WallType::FreeSlip};
  std::function<void(const double x[2], double v[2])> velocity;
  // Traction (t_x, t_y[, t_z]) on the free components of a wall (natural condition), per wall.
  std::array<std::function<void(const double x[2], double t[2])>, kMaxWalls> traction;
  // Cosserat rotation phi3 = 0 on these walls (the rotation dof only).
  std::array<bool, kMaxWalls> rotationFixed{false, false, false, false, false, false};
};

// How the Cosserat penalty terms are integrated (paper Fig. 7): at the element centre with the
// element-average coefficients, or with the assembly's own points.
enum class PenaltyQuadrature { OnePoint, Full };
// The one-point penalty as a stiffness 2P r r^T, or in mixed form with a multiplier per element
// (the mesh then carries one more cell dof; doc/theory.md §9).
enum class PenaltyForm { Mixed, Penalty };
// Where the Cosserat rotation goes in the outer Schur fieldsplit (mixed form only): into the
// Schur block with the pressure and the multiplier (splits "u" = velocity, "phi_p"; the
// default, RotationSchurPC), or into the first block with the velocity ("u" = velocity and
// rotation, "p" = pressure and multiplier; the earlier default).
enum class RotationBlock { Schur, Velocity };
// Schur-complement preconditioner of the "p" split: Jacobi on the viscosity-scaled mass matrix
// (user matrix -M/eta), PCLSC with diag(A) scaling (the least-squares commutator, i.e. BFBt
// weighted by diag(A)), which also sees Q1-P0's near-singular pressure modes that element-scale
// forcing (particle quadrature, sharp inclusions) excites, or the weighted BFBt with the
// sqrt(eta)-weighted lumped velocity mass (bfbt.hpp), robust in the contrast (doc/performance.md).
enum class SchurPre { Mass, Lsc, WBFBt };

// -cosserat_penalty_quadrature one_point|full, -cosserat_penalty_form mixed|penalty (the solver
// itself: -stokes_*, read in StokesSystem::setup).
struct StokesOptions {
  PenaltyQuadrature penaltyQuadrature = PenaltyQuadrature::OnePoint;
  PenaltyForm penaltyForm = PenaltyForm::Mixed;
  PetscErrorCode setFromOptions(MPI_Comm comm);
  // The mixed one-point penalty carries a multiplier per element.
  bool multiplier() const { return penaltyQuadrature == PenaltyQuadrature::OnePoint && penaltyForm == PenaltyForm::Mixed; }
};

class Archive;

struct SolveReport {
  PetscInt iterations = 0;
  PetscReal residual = 0;
  KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
  // Judged by Lamina, whatever the KSP says: the true residual |b - A x| / |b| (|b - A x| when
  // b = 0), the tolerance it must meet, and whether x is finite.
  PetscReal trueResidual = 0, tolerance = 0;
  bool finite = true;
  bool accurate() const { return finite && trueResidual <= 10 * tolerance; }
};

class StokesSystem {
public:
  StokesSystem() = default;
  StokesSystem(const StokesSystem &) = delete;
  StokesSystem &operator=(const StokesSystem &) = delete;
  ~StokesSystem();

  // compressible: some material has a finite bulk viscosity (the pressure is then unique).
  PetscErrorCode setup(const Mesh &mesh, const BoundaryConditions &bc, bool compressible = false);
  void setPenaltyQuadrature(PenaltyQuadrature q) { penaltyQuadrature_ = q; }
  // Default of -stokes_schur_pre (call before setup).
  void setSchurPreDefault(SchurPre p) { schurPre_ = p; }
  // The next solve's matrix equals the previous one's (fixed-point correctors): keep the
  // preconditioner.
  void setReusePreconditioner(bool reuse) { reusePreconditioner_ = reuse; }
  // Every solve starts from this state (copied; null: from zero) and converges relative to its
  // initial residual (KSPConvergedDefaultSetUIRNorm): the tolerance acts on the perturbation.
  PetscErrorCode setInitialGuess(Vec guess);
  // Monolithic corotation: the assembly linearises the history about the current solution.
  void setLinearisedCorotation(bool on) { linearisedCorotation_ = on; }
  PetscErrorCode assemble(const QuadratureSource &quadrature);
  PetscErrorCode assemble(const QuadratureSourceT<3> &quadrature);
  // Newton's Jacobian: a matrix of the assembled A's pattern and null space (the caller destroys it), and the
  // operator alone assembled into it (the quadrature's coefficients are the tangents; the
  // right-hand side, the Schur preconditioner and the spin multipliers stay those of assemble()).
  PetscErrorCode createJacobian(Mat *J) const;
  PetscErrorCode assembleJacobian(const QuadratureSource &quadrature, Mat J);
  PetscErrorCode assembleJacobian(const QuadratureSourceT<3> &quadrature, Mat J);
  // Solves; a solve that did not converge is reported (report->reason <= 0), not raised, so
  // that the caller can say which step failed.
  PetscErrorCode solve(SolveReport *report);
  // The solution (velocity, pressure and the other dofs) in natural ordering.
  PetscErrorCode archive(Archive &ar);
  PetscErrorCode view(PetscViewer viewer) const;

  const Mesh &mesh() const { return *mesh_; }
  Vec solution() const { return x_; }
  // The one-point relative spin W^n_12 + phi3 of each owned element (cellLocalIndex order) in the
  // last solve: (lambda - history) / (2 P) from its multiplier, 0 where it has no penalty or an
  // exact constraint. The Maxwell spin constraint's particles update their own multiplier with it.
  PetscErrorCode relativeSpin(std::vector<double> *spin) const;
  Mat matrix() const { return A_; }
  Vec rhs() const { return b_; }
  KSP ksp() const { return ksp_; }
  // For a nonlinear solver (SNES) that drives this system's KSP: configure the splits and the
  // null space once the matrix is assembled, and after the solve remove the constant pressure
  // of a closed box from x, as solve() does.
  PetscErrorCode prepareSolver();
  PetscErrorCode fixPressureConstant(Vec x) const;
  // Inside a nonlinear solve: every linear solve (a Newton or Picard update) leaves without the
  // pressure modes. Right-preconditioned FGMRES never projects them, so an update could carry a
  // constant that the next residual cannot see. (Not for the linear solve, which removes them
  // after measuring its residual: with particles as the 3-D quadrature the constant is a null
  // mode only to the quadrature's accuracy.)
  PetscErrorCode projectUpdates(bool on);

  // Velocity and pressure of the solution at reference point xi of element (ei, ej), and of
  // element e of a mesh of dimension dim.
  void evaluate(const PetscScalar *localVelocity, const PetscScalar *cellPressure, PetscInt ei,
                PetscInt ej, const double xi[2], double x[2], double u[2], double *p,
                double *detJ = nullptr) const {
    const PetscInt e[3] = {ei, ej, 0};
    evaluate<2>(localVelocity, cellPressure, e, xi, x, u, p, detJ);
  }
  template <int dim>
  void evaluate(const PetscScalar *localVelocity, const PetscScalar *cellPressure, const PetscInt e[3], const double xi[dim], double x[dim],
                double u[dim], double *p, double *detJ = nullptr) const;
  bool closed() const { return closed_; }
  // L2 errors against an exact solution (pressure compared up to its area-weighted mean when
  // the box is closed).
  using ExactFn = std::function<void(const double x[2], double u[2], double *p)>;
  // Per owned element (cell-local order): the integrals of div u_h and of p_h, and the area.
  PetscErrorCode elementBalance(std::vector<double> *divergence, std::vector<double> *pressure,
                                std::vector<double> *area) const;
  PetscErrorCode errorNorms(const ExactFn &exact, PetscReal *uL2, PetscReal *pL2) const;

private:
  PetscErrorCode markDirichlet();
  PetscErrorCode createPressureNullSpace();
  template <int dim> PetscErrorCode assemblyLoop(Mat A, Vec b, Mat Sp, const QuadratureSourceT<dim> &quadrature);
  template <int dim> PetscErrorCode assembleWith(const QuadratureSourceT<dim> &quadrature);
  template <int dim> PetscErrorCode assembleJacobianWith(const QuadratureSourceT<dim> &quadrature, Mat J);
  template <int dim> PetscErrorCode pressureMean(const PetscScalar *pa, double sums[2]) const;
  template <int dim> PetscErrorCode errorSums(const ExactFn &exact, const PetscScalar *ua, const PetscScalar *pa, double sums[4]) const;
  PetscErrorCode holdUnsupportedRotation(Mat A);
  PetscErrorCode detectNullPivots(PC pc);
  static PetscErrorCode projectPressureModes(KSP, Vec, Vec x, void *ctx);
  PetscErrorCode configureSolver();
  PetscErrorCode createSplitISs();
  bool rotationInSchur() const;
  PetscErrorCode setUpRotationSchur();
  // -stokes_schur_pre wbfbt: the shell on the "p" split and the assembly's weights C.
  bool weightedBFBt() const { return schurPre_ == SchurPre::WBFBt; }
  WeightedBFBtPC bfbt_;
  Vec bfbtMass_ = nullptr;  // sqrt(eta)-weighted lumped velocity mass, in x_'s layout
  PetscErrorCode setUpBFBt();
  PetscErrorCode removePressureMean(Vec x) const;
  PetscErrorCode withSolution(const std::function<PetscErrorCode(const PetscScalar *, const PetscScalar *)> &body) const;

  const Mesh *mesh_ = nullptr;
  BoundaryConditions bc_;
  Mat A_ = nullptr, Sp_ = nullptr;
  Vec x_ = nullptr, b_ = nullptr, r_ = nullptr;  // r_: the true residual of each solve
  KSP ksp_ = nullptr;
  MatNullSpace nullspace_ = nullptr;
  bool solverConfigured_ = false;
  bool mumpsNullPivots_ = false;               // MUMPS detects the pressure modes' null pivots
  PetscReal mumpsNullPivotThreshold_ = 1e-10;  // CNTL(3), relative to |A|
  RotationBlock rotationBlock_ = RotationBlock::Schur;
  SchurPre schurPre_ = SchurPre::Mass;
  PetscBool schurPreSet_ = PETSC_FALSE;  // -stokes_schur_pre given
  IS isVelocity_ = nullptr, isSchur_ = nullptr;  // splits of the rotation-in-Schur layout
  RotationSchurPC rotationSchur_;
  // -stokes_velocity_strips: stiff-strip subdomains in the velocity preconditioner (strips.hpp),
  // from the element viscosities of the last assembly.
  PetscBool velocityStrips_ = PETSC_FALSE;
  PetscReal stripContrast_ = 10;
  std::vector<double> elementViscosity_;
  StiffStrips strips_;
  PetscErrorCode setUpStrips();
  // -stokes_velocity_mg_levels L: geometric multigrid (PCMG, Galerkin coarse operators) on the
  // velocity split, its interpolation the DMDA hierarchy's restricted to the velocity dofs
  // (set once, before the split's first PCSetUp). Q1 only.
  PetscInt velocityMGLevels_ = 0;
  bool velocityMGSet_ = false;
  PetscErrorCode setUpVelocityMG();
  // Dofs per node in the velocity split: the rotation goes with the pressure in the Schur layout.
  PetscInt velocitySplitDofs() const { return rotationInSchur() ? mesh_->layout().dim : mesh_->nodalDofs(); }
  bool rotationSchurStale_ = true;  // the matrices changed since its last update
  bool linearisedCorotation_ = false;
  std::vector<double> spinPenalty_, spinHistory_;  // per owned element: the one-point penalty and its history (mixed form)
  bool reusePreconditioner_ = false;
  Vec guess_ = nullptr;
  bool closed_ = false;  // pressure defined up to a constant
  PenaltyQuadrature penaltyQuadrature_ = PenaltyQuadrature::OnePoint;
  // Per ghosted-local nodal dof: prescribed (1) or free (0), and the prescribed value.
  std::vector<char> fixed_;
  std::vector<double> fixedValue_;
};

} // namespace lamina
