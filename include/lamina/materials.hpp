// Materials from options: -materials N, then per material k -mat_<k>_name, _eta (normal
// viscosity), _eta_s (layer-parallel shear viscosity; = eta: isotropic), _density,
// _bulk_viscosity (0: incompressible), the Maxwell moduli _mu, _mu_s, the couple-stress layer
// thickness _thickness and, for such a material, _spin_constraint (maxwell, viscous, exact); the
// power law _n, _strain_rate, _eta_min, _eta_max.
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
  // Composes its law again (the modulus selects the Maxwell memory).
  PetscErrorCode setModulus(MPI_Comm comm, PetscInt k, double mu);
  // mu_s <= mu where both are given (one error line naming -mat_<k>_mu_s otherwise).
  PetscErrorCode checkModuli(MPI_Comm comm, PetscInt k) const;
  // The scene's spin penalty P_bar = P / eta_s for every material with couple stresses.
  void setPenalty(double penaltyBar);
  bool compressible() const;
  bool layered() const;
  bool buoyant() const;  // some material has a density (a body force)
  // For a scene without gravity: a density would have no effect, so one error line names the
  // first -mat_<k>_density that is set.
  PetscErrorCode requireNoDensity(MPI_Comm comm, const char *scene) const;

private:
  template <class Predicate> bool any(Predicate p) const {
    for (const Material &m : materials_)
      if (p(m)) return true;
    return false;
  }
  std::vector<Material> materials_;
};

} // namespace lamina
