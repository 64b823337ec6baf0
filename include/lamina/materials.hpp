// Materials from options: -materials N, then per material k -mat_<k>_name, _eta (normal
// viscosity), _eta_s (layer-parallel shear viscosity; = eta: isotropic), _density,
// _bulk_viscosity (0: incompressible), and the slots of later physics (_mu, _mu_s, _thickness).
#pragma once
#include <petscsys.h>

#include <string>
#include <vector>

#include "lamina/material.hpp"

namespace lamina {

class MaterialTable {
public:
  // Reads the table, starting from the scene's defaults (whose size is the default N).
  PetscErrorCode setFromOptions(MPI_Comm comm, const std::vector<Material> &defaults);
  PetscInt size() const { return (PetscInt)materials_.size(); }
  const Material &operator[](PetscInt k) const { return materials_[k]; }
  // Sets material k's shear modulus (a scene's Deborah-number option); mu_s follows eta_s/eta.
  // A scene's modulus (e.g. from a Deborah number); a -mat_<k>_mu_s the user gave is kept.
  void setModulus(PetscInt k, double mu) { materials_[k].mu = mu; }
  // mu_s <= mu where both are given (one error line naming -mat_<k>_mu_s otherwise).
  PetscErrorCode checkModuli(MPI_Comm comm, PetscInt k) const;
  bool compressible() const;
  bool layered() const;
  bool buoyant() const;  // some material has a density (a body force)
  bool elastic() const;

private:
  std::vector<Material> materials_;
};

} // namespace lamina
