// What the Stokes assembly needs at one quadrature point. Its own header so that the material
// layer can fill it without depending on the Stokes system. Voigt components of dim
// (voigt.hpp): 2-D (11, 22, 12), 3-D (11, 22, 33, 23, 13, 12); Coefficient is the 2-D one.
#pragma once

namespace lamina {

template <int dim> struct CoefficientT {
  static constexpr int kVoigt = dim * (dim + 1) / 2;
  double C[kVoigt][kVoigt];  // viscous matrix, Voigt (D11, D22, 2 D12) -> (s11, s22, s12)
  double eta;      // a scalar viscosity for the Schur-complement preconditioner
  double etaShear; // the material's (effective) layer-parallel shear viscosity: the laminate average's
  double f[dim];   // body force per unit volume
  double invKappa; // 1 / bulk viscosity: div v = -p / kappa (0: incompressible)
  double history[kVoigt]; // visco-elastic history stress (s11, s22, s12): its force goes to the RHS
  // Monolithic corotation: d(history)/d(spin) and which spin (continuum or the director's, n).
  double corotation[kVoigt];
  bool continuumSpin;
  // Cosserat (2-D; only read when the mesh carries the rotation dof): penalty P on the relative
  // spin W^n_12 + phi3, bending stiffness B of the layers (0 where the material has no couple
  // stresses), its visco-elastic history moment (its force goes to the RHS), and the director n.
  // The penalty's history multiplier (Maxwell spin constraint: lambda = 2 P r.u + penaltyHistory)
  // and whether the constraint is exact (P infinite) instead.
  double penalty, bending, coupleHistory, n[dim];
  double penaltyHistory;
  bool exactConstraint;
  // The viscosity of shear along the layering n of this C (the layer-parallel shear mode; 2-D).
  double layerShearViscosity() const;
};
using Coefficient = CoefficientT<2>;
template <> double CoefficientT<2>::layerShearViscosity() const;

} // namespace lamina
