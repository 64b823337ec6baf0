// Constitutive relations as small pure functions (no PETSc objects), unit-tested without MPI.
// Voigt convention throughout: strain rate (D11, D22, 2 D12), stress (s11, s22, s12).
// Director n = unit normal of the layering. Derivations: doc/theory.md §7.
#pragma once
#include "lamina/voigt.hpp"

namespace lamina {
namespace rheology {

using Matrix3 = double[3][3];

// The 2-D viscous algebra is Voigt<2>'s (voigt.hpp): one implementation for both dimensions.
// C_iso = 2 eta diag(1, 1, 1/2): the isotropic viscous matrix in the mixed Voigt form.
inline void isotropicViscous(double eta, Matrix3 C) { Voigt<2>::isotropicViscous(eta, C); }

// [Lambda(n)] of paper eq. (4) in the mixed Voigt form:
// [[d0, -d0, d1], [-d0, d0, -d1], [d1, -d1, 1/2 - d0]], d0 = 2 n1^2 n2^2, d1 = n1 n2^3 - n1^3 n2.
inline void layerProjector(const double n[2], Matrix3 L) { Voigt<2>::layerProjector(n, L); }

// Paper eq. (8): C = C_iso - 2 (eta - eta_s) [Lambda(n)]; eta_s = eta gives C_iso.
inline void layeredViscous(double eta, double etaS, const double n[2], Matrix3 C) { Voigt<2>::layeredViscous(eta, etaS, n, C); }
// Viscosity against shear along the layering with unit normal n: v^T C v, v the Voigt vector
// (D11, D22, 2 D12) of D = (n t^T + t n^T) / 2 (D:D = 1/2). eta_s for layeredViscous, eta for an
// isotropic C, whatever n is.
double layerShearViscosity(const Matrix3 C, const double n[2]);

// Director rate of paper eq. (1): n_dot = W^n n = -L^T n + (n . D n) n, with L_ij = dv_i/dx_j.
void directorRate(const double L[2][2], const double n[2], double ndot[2]);

// The part of the director rate that is linear in n: m_dot = -L^T m, the rate of the normal of a
// material line. Integrated and then normalised it gives the director exactly (the omitted
// term only changes the length), and RK4 integrates it exactly when L^T is nilpotent.
inline void materialNormalRate(const double L[2][2], const double m[2], double mdot[2]) { Voigt<2>::materialNormalRate(L, m, mdot); }


// Second invariant of the deviatoric strain rate (D11, D22, 2 D12): e_II = sqrt(d^2 + D12^2),
// d = (D11 - D22) / 2 (simple shear at rate g: g / 2; pure shear D11 = -D22 = e: e).
inline double strainRateInvariant(const double D[3]) { return Voigt<2>::strainRateInvariant(D); }
// Power law (doc/theory.md §13): the factor f = (e / eRef)^(1/n - 1) on the viscosities at the
// reference rate, of the regularised rate e = sqrt(e_II^2 + eMin^2) (smooth: it bounds f by
// (eMin / eRef)^(1/n - 1) without a kink; eMin = 0: e = e_II, floored at 1e-12 eRef for a point at
// rest), then clipped to [fMin, fMax] (the cut-offs eta_min / eta, eta_max / eta; 0: no bound).
struct PowerLaw {
  double n = 1, eRef = 1, eMin = 0, fMin = 0, fMax = 0;
  double rate(double eII) const;  // the regularised e
};
double powerLawFactor(const PowerLaw &law, double eII);
// d ln f / d ln e of that factor: 1/n - 1 where the power law acts, 0 where a cut-off or the rest
// floor holds f (n = 1: 0).
double powerLawSlope(const PowerLaw &law, double eII);
// The consistent tangent of s = f(e(D)) C D (C: the secant, f already in it): adds
// (C D) (x) d f/dD / f = slope (C D) (x) d ln e / dD to C, which becomes d s / d D. Not symmetric
// for a layered C; for an isotropic C it is Newton's 2 eta (I + slope d (x) d / e^2).
void addPowerLawTangent(const PowerLaw &law, const double D[3], Matrix3 C);
// The same tangent in dim (voigt.hpp components), with d ln e / dD_I = d_I / (2 e^2), d the
// deviator of D (its shears d_ij = D_I / 2). The 2-D function above is its dim = 2 form, written
// out (they agree to round-off, test_voigt.cpp); the 3-D runs will use this one.
template <int dim> void addPowerLawTangentDim(const PowerLaw &law, const double D[], double C[][Voigt<dim>::size]);

// True when value is finite and strictly positive.
bool isPositiveFinite(double value);

} // namespace rheology
} // namespace lamina

namespace lamina {
namespace rheology {

// Maxwell visco-elasticity, backward Euler over the elastic step dt_e (paper eq. 9-11; derivation
// doc/theory.md §8). Per mode (normal: eta, mu; layer-parallel shear: eta_s, mu_s):
//   eta_eff = eta dt_e / (eta/mu + dt_e),  chi = (eta/mu) / (eta/mu + dt_e)  (history factor).
// mu = 0 means purely viscous: eta_eff = eta, chi = 0.
void maxwellFactors(double eta, double mu, double dtE, double *etaEff, double *chi);

// The old stress carried to the new configuration by the corotational rate (paper eq. 2),
// integrated exactly over the step: s_hat = R s R^T, R = exp(W dt), W = [[0, w], [-w, 0]],
// angle = w dt. A rigid rotation of the flow rotates the stress exactly (frame indifference).
void rotateStress(const double s[3], double angle, double out[3]);

// d(R s R^T)/d angle at angle: the rotated stress's linear response to a change of spin.
void rotateStressDerivative(const double s[3], double angle, double out[3]);

// In-plane deviator (s11 - p, s22 - p, s12), p = (s11 + s22)/2: the incompressible plane-strain
// stress the Maxwell law carries (paper eq. 12); the mean stress is the pressure's.
void deviator(const double s[3], double out[3]);

// History stress of the update s_new = C_eff D + history: chi_n (I - Pi) s_hat + chi_s Pi s_hat,
// where Pi = [Lambda(n)] diag(1, 1, 2) projects stresses onto the layer-parallel shear mode.
void historyStress(const double sHat[3], const double n[2], double chiN, double chiS, double out[3]);

// Spin of the director frame, W^n_12 = W_12 - (D lambda - lambda D)_12 (paper eq. 1).
double directorSpin(const double L[2][2], const double n[2]);
// Continuum spin W_12 = (dv_x/dy - dv_y/dx) / 2.
double continuumSpin(const double L[2][2]);

// Internal-buckling load ratio of an elastic layered material (doc/theory.md §12): a shear wave
// along the layering, v = (0, sin k t.x), sees the layer-parallel shear modulus mu_s minus the
// corotation of the carried stress, mu_s - (s_nn - s_tt) (director spin, which turns with the
// layers at dv_n/dt) or mu_s - (s_nn - s_tt) / 2 (continuum spin). Returns
//   (s_nn - s_tt) / mu_s   (director rate),   (s_nn - s_tt) / (2 mu_s)   (Jaumann),
// or 0 under layer-parallel tension. Above 1 the incremental elastic problem loses ellipticity:
// every wavelength along the layering grows without a length scale, and a quasi-static Maxwell
// run depends on the time step and the mesh.
double internalBucklingRatio(const double s[3], const double n[2], double muS, bool jaumann);
// The load P = s_nn - s_tt of that ratio: the compression along the layering (0 under tension).
double layerCompression(const double s[3], const double n[2]);

// Elastic moduli of a layered layer with couple stresses: normal and layer-parallel shear
// moduli, the bending modulus B = (mu - mu_s) t^2 / 3 and the spin constraint's modulus
// (P_bar mu_s; infinite: exact constraint).
struct LayerModuli {
  double mu, muS, bending, penaltyModulus;
};
// The load P = s_nn - s_tt at which a layer of thickness H whose interfaces are held (psi =
// psi' = 0: modes that move no interface, so a viscous matrix cannot bound their rate) first
// loses stiffness (doc/theory.md §12): the minimum over the wavenumber k along the layer of the
// smallest P with a clamped mode of zero energy,
//   int mu_s psi''^2 + (4 mu - 2 mu_s + P) k^2 psi'^2 + ((mu_s - P) k^4 + B_eff k^6) psi^2 dn
// (director rate; Jaumann: (mu_s + P/2) psi''^2 + (4 mu - 2 mu_s) k^2 psi'^2 + ((mu_s - P/2) k^4 +
// B_eff k^6) psi^2), B_eff = 2 G B / (2 G + B k^2). Without bending (B = 0) the long waves go at
// mu_s (2 mu_s with Jaumann), the internal-buckling load. wavenumber (may be null): the
// critical k.
double clampedLayerCriticalLoad(const LayerModuli &moduli, double H, bool jaumann, double *wavenumber);
// The same at one wavenumber k (infinite when no clamped mode at k is destabilised).
double clampedLayerCriticalLoadAt(const LayerModuli &moduli, double H, double k, bool jaumann);

} // namespace rheology
} // namespace lamina
