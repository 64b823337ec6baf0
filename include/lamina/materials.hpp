// Materials from options: -materials N, then per material k -mat_<k>_name, _eta (normal
// viscosity), _eta_s (layer-parallel shear viscosity; = eta: isotropic), _density,
// _bulk_viscosity (0: incompressible), and the slots of later physics (_mu, _mu_s, _thickness).
#pragma once
#include <string>
#include <vector>

#include "lamina/material.hpp"
#include "lamina/scene.hpp"

namespace lamina {

class MaterialTable {
public:
  // Reads the table, starting from the scene's defaults (whose size is the default N).
  PetscErrorCode setFromOptions(MPI_Comm comm, const std::vector<Material> &defaults);
  PetscInt size() const { return (PetscInt)materials_.size(); }
  const Material &operator[](PetscInt k) const { return materials_[k]; }
  // Sets material k's shear modulus (a scene's Deborah-number option); mu_s follows eta_s/eta.
  void setModulus(PetscInt k, double mu) { materials_[k].mu = mu, materials_[k].muS = 0; }
  bool compressible() const;
  bool layered() const;

private:
  std::vector<Material> materials_;
};

// Coefficients of one material at a point: layered C with the local director (isotropic
// materials skip the anisotropic term), the Schur scaling viscosity, gravity body force
// (gravity acts in -y) and the compressibility.
// Maxwell modes of a material over the elastic step: effective normal and layer-parallel shear
// viscosities and their history factors. mu_s absent: the same relaxation time as the normal
// mode (the paper's eta/eta_s = mu/mu_s). Viscous material: (eta, eta_s, 0, 0).
struct MaxwellModes {
  double eta, etaS, chiN, chiS;
};
MaxwellModes maxwellModes(const Material &m, double dtElastic);

// With dtElastic > 0 and a shear modulus, the viscosities are the Maxwell effective ones and
// `history` (may be null) is the particle's history stress (doc/theory.md §8).
void materialCoefficient(const Material &m, const double *director, double gravity, Coefficient &c,
                         double dtElastic = 0, const double *history = nullptr);

} // namespace lamina
