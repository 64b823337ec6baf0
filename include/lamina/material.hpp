// One material's properties (see materials.hpp for the options that fill them).
#pragma once
#include <string>

#include "lamina/constitutive.hpp"
#include "lamina/rheology.hpp"

namespace lamina {

// How a couple-stress material ties its rotation phi3 to the director spin (doc/theory.md §9):
// Maxwell: the relative spin W^n_12 + phi3 is a Maxwell element of viscosity P_bar eta_s and
//   modulus P_bar mu_s, whose stress (the multiplier) the particles carry like the stress, so the
//   tie's strength does not fade as dt_e -> 0 (for a viscous material: the penalty P_bar eta_s);
// viscous: the penalty P_bar eta_s,eff of the step without history (before issue 22: the tie
//   weakens like dt_e in an elastic layer; kept as the regression example);
// exact: W^n_12 + phi3 = 0 per element (the multiplier of the mixed form, no penalty at all).
enum class SpinConstraint { Maxwell, Viscous, Exact };
inline const char *const kSpinConstraintNames[] = {"maxwell", "viscous", "exact"};  // option values, in enum order

struct Material {
  std::string name;
  double eta = 1, etaS = 1, density = 0, bulkViscosity = 0;
  double mu = 0, muS = 0, thickness = 0;  // Maxwell moduli (0: viscous), couple-stress thickness
  double etaParallel = 0;  // Kelvin-Voigt viscosity beside the Maxwell element, isotropic (0: none)
  // Power law (doc/theory.md §13): eta and eta_s are the viscosities at the reference strain
  // rate; both scale by (e / strainRateRef)^(1/n - 1) with e = sqrt(e_II^2 + strainRateMin^2),
  // clipped so that eta stays within [etaMin, etaMax] (0: no bound). n = 1: linear.
  double stressExponent = 1, strainRateRef = 1, strainRateMin = 0, etaMin = 0, etaMax = 0;
  rheology::PowerLaw powerLaw() const {
    return {stressExponent, strainRateRef, strainRateMin, etaMin > 0 ? etaMin / eta : 0, etaMax > 0 ? etaMax / eta : 0};
  }
  double penalty = 0;  // couple stresses: P_bar, the spin penalty over eta_s (set by the scene)
  SpinConstraint spinConstraint = SpinConstraint::Maxwell;
  bool coupleStresses() const { return thickness > 0; }
  // The Maxwell spin constraint of an elastic couple-stress material: its multiplier is carried.
  bool carriesSpinStress() const { return coupleStresses() && elastic() && spinConstraint == SpinConstraint::Maxwell; }
  bool exactSpinConstraint() const { return coupleStresses() && spinConstraint == SpinConstraint::Exact; }
  bool layered() const { return etaS != eta; }
  bool elastic() const { return mu > 0 || muS > 0; }
  bool nonlinear() const { return stressExponent != 1; }
  // mu_s, by default in the ratio of the viscosities (the paper's mu / mu_s = eta / eta_s).
  double layerShearModulus() const { return muS > 0 ? muS : mu * etaS / eta; }
  // The parts of its law (constitutive.hpp), composed from the parameters above by composeLaw
  // once they are final (default: linear, no memory, no couple stresses).
  MaterialLaw law = defaultLaw();
};

// m.law from m's parameters, without composeLaw's check of the combination (unit tests).
inline void selectLaw(Material &m) { LawRegistry::instance().select(m, m.law); }

} // namespace lamina
