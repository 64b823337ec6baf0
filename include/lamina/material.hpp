// One material's properties (see materials.hpp for the options that fill them).
#pragma once
#include <string>

namespace lamina {

struct Material {
  std::string name;
  double eta = 1, etaS = 1, density = 0, bulkViscosity = 0;
  double mu = 0, muS = 0, thickness = 0;  // Maxwell moduli (0: viscous), couple-stress thickness
  bool layered() const { return etaS != eta; }
  bool elastic() const { return mu > 0 || muS > 0; }
  // mu_s, by default in the ratio of the viscosities (the paper's mu / mu_s = eta / eta_s).
  double layerShearModulus() const { return muS > 0 ? muS : mu * etaS / eta; }
};

} // namespace lamina
