// Constitutive relations as small pure functions (no PETSc objects), unit-tested without MPI.
// Voigt convention throughout: strain rate (D11, D22, 2 D12), stress (s11, s22, s12).
#pragma once

namespace lamina {
namespace rheology {

using Matrix3 = double[3][3];

// C_iso = 2 eta diag(1, 1, 1/2): the isotropic viscous matrix in the mixed Voigt form.
void isotropicViscous(double eta, Matrix3 C);

// True when value is finite and strictly positive.
bool isPositiveFinite(double value);

} // namespace rheology
} // namespace lamina
