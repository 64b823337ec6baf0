// The material model: one entry point from a material and the state at a point (director,
// history stress, strain rate) to the constitutive response. The Stokes assembly (through the
// scenes' coefficients) and the Maxwell stress update both call it, so they cannot disagree on
// C. Its per-point halves of the visco-elastic step (carryStress, blendStress) are applied to the
// particles by include/lamina/particle_stress.hpp, a floor above: the material model knows
// points, not particles. Options: -dt_elastic, -stress_rate, -corotation_coupling.
#pragma once
#include <petscsys.h>

#include <functional>

#include "lamina/coefficient.hpp"
#include "lamina/material.hpp"
#include "lamina/rheology.hpp"

namespace lamina {

// What the material laws see at one quadrature point (a particle, or a Gauss point carrying a
// particle's properties); the vectors and Voigt tensors have dim (kVoigt<dim>) components.
template <int dim> struct MaterialPointT {
  double x[dim];
  PetscInt material;
  const double *director = nullptr;  // unit layer normal, when the scene carries one
  // Visco-elastic: the old stress carried to this step's frame.
  const double *history = nullptr;
  const double *corotation = nullptr;    // monolithic corotation: d(carried stress)/d(spin)
  const double *coupleStress = nullptr;  // visco-elastic couple stresses: the old bending moment
  const double *spinStress = nullptr;    // and the old multiplier of the Maxwell spin constraint
  // The strain rate (D11, D22, 2 D12) of the current velocity iterate, for strain-rate dependent
  // laws (power law); null: none yet, the law takes its reference viscosities.
  const double *strainRate = nullptr;
  // Newton's Jacobian: C is the consistent tangent d s / d D at strainRate, not the secant.
  bool tangent = false;
};
using MaterialPoint = MaterialPointT<2>;

// The modes of m's law at p over the elastic step (LawModes, constitutive.hpp), from its parts in
// role order: the viscous part's viscosities at p's strain rate, relaxed by the memory part, and
// the couple-stress part's bending and spin penalty. mu_s absent: the same relaxation time as
// the normal mode (the paper's eta/eta_s = mu/mu_s). The spin constraint (SpinConstraint):
// penalty P_bar eta_s,eff with the history factor chi_s of the layer-shear mode (Maxwell; the
// element's modulus P_bar mu_s has that mode's relaxation time) or 0 (viscous law, or no
// elasticity); exact: no penalty.
LawModes lawModes(const Material &m, const MaterialPoint &p, double dtElastic);

// The response at one point: effective viscous matrix (Maxwell effective viscosities over dt_e
// when the material is elastic and dt_e > 0, plus the Kelvin-Voigt viscosity beside it, whose
// stress is not stored), the scalar viscosity of the Schur preconditioner,
// the history stress (the carried old stress relaxed per mode) whose force goes to the
// right-hand side, and, when a strain rate (D11, D22, 2 D12) is given, the stress C D + history.
// With couple stresses also the bending stiffness, the history moment chi_B m_old and, for a
// curvature rate kappa = t . grad phi3, the moment B kappa + history; the spin penalty P and its
// history multiplier chi_P lambda_old (the constraint's multiplier is lambda = 2 P (W^n_12 + phi3)
// + chi_P lambda_old), or an exact constraint. Monolithic corotation: the history's derivative
// with respect to the spin.
struct MaterialResponse {
  rheology::Matrix3 C;
  double eta, etaShear;  // the normal (Schur) and layer-parallel shear viscosities of C
  double history[3];
  double stress[3];
  double bending, coupleHistory, coupleStress;
  double penalty, penaltyHistory;
  bool exactConstraint;
  double corotation[3];
};
// The state is p's (director null: layer normal (0, 1); the others null: none); strainRate
// (D11, D22, 2 D12) may be null.
MaterialResponse evaluateMaterial(const Material &m, const MaterialPoint &p, const double *strainRate, double curvatureRate, double dtElastic);

// The two halves of the Maxwell step at one point (doc/theory.md §8), pure so the unit tests
// drive the same code as the particles. carryStress: the old stress rotated by the angle
// spin * dt (exactly) and made deviatoric. blendStress: the stored stress after the step,
// carried + min(1, dt/dt_e) (dev(r.stress) - carried), r the response to the carried stress.
void carryStress(const double stress[3], double spin, double dt, double carried[3]);
void blendStress(const MaterialResponse &r, const double carried[3], double dt, double dtElastic, double stress[3]);
// The same blend for a scalar of the director frame (no rotation to carry): the bending moment,
// the spin constraint's multiplier: old + min(1, dt/dt_e) (updated - old).
double blendScalar(double updated, double old, double dt, double dtElastic);
// The same three steps in 3-D (Voigt order xx, yy, zz, yz, xz, xy; shear strain rates
// engineering, 2 D_ij). carryStress3d: R s R^T with R = exp(W dt) for the spin tensor W,
// deviatoric. pointStress3d: C D + history of m's linear law along n with its memory's modes
// over dt_e (3-D takes linear viscous laws with or without Maxwell memory: refuse3d).
// blendStress3d: carried + min(1, dt/dt_e) (dev(stress) - carried).
void carryStress3d(const double stress[6], const double W[3][3], double dt, double carried[6]);
void pointStress3d(const Material &m, const double n[3], const double *history, const double D[6], double dtElastic, double stress[6]);
void blendStress3d(const double target[6], const double carried[6], double dt, double dtElastic, double stress[6]);

// The layered law's director evolution (paper eq. 1, theory §7), the state the law carries on
// its points: the normal m of a material line, m_dot = -L^T m (L_ij = dv_i/dx_j), integrated with
// the positions and renormalised after the step. The particles integrate whatever rate they are
// handed (Particles::move): the ODE is the law's.
void directorEvolutionRate(const double L[2][2], const double m[2], double mdot[2]);
void finishDirector(double m[2]);
// The same in 3-D (rheology::Voigt<3>::materialNormalRate).
void directorEvolutionRate3(const double L[3][3], const double m[3], double mdot[3]);
void finishDirector3(double m[3]);

enum class StressRate { Director, Jaumann };
// How the corrector treats the spin of the new velocity in the carried stress: fixed point (the
// previous iterate's spin; the matrix stays symmetric) or monolithic (its linearisation in the
// matrix: Newton for the corotation).
enum class CorotationCoupling { FixedPoint, Monolithic };
using MaterialLookup = std::function<const Material &(PetscInt id)>;

class MaterialModel {
public:
  // -dt_elastic (default: the scene's), -stress_rate, -corotation_coupling; elastic: dt_e must be positive.
  PetscErrorCode setFromOptions(MPI_Comm comm, PetscReal dtElasticDefault, bool elastic);
  PetscReal dtElastic() const { return dtElastic_; }
  StressRate stressRate() const { return stressRate_; }
  CorotationCoupling coupling() const { return coupling_; }
  PetscErrorCode view(PetscViewer viewer) const;

  // The assembly's coefficients of material m at point p (gravity acts in -y).
  void coefficient(const Material &m, const MaterialPoint &p, double gravity, Coefficient &c) const;
  // In 3-D (gravity acts in -z, the last axis; the layer normal defaults to z): the viscous law
  // alone, linear and layered (C of rheology::Voigt<3>). What is not built in 3-D yet (Maxwell
  // memory, couple stresses, the power law) is refused before any assembly (refuse3d).
  void coefficient(const Material &m, const MaterialPointT<3> &p, double gravity, CoefficientT<3> &c) const;
  // One line naming the option of a material whose law a 3-D run cannot use yet.
  static PetscErrorCode refuse3d(MPI_Comm comm, PetscInt id, const Material &m);
  // The spin the stress corotates with (director or continuum; continuum without a director).
  double spin(const double L[2][2], const double *director) const;

private:
  PetscReal dtElastic_ = 0;
  StressRate stressRate_ = StressRate::Director;
  CorotationCoupling coupling_ = CorotationCoupling::FixedPoint;
};

} // namespace lamina
