// Materials from options: -materials N, then per material k -mat_<k>_name, _eta (normal
// viscosity), _eta_s (layer-parallel shear viscosity; = eta: isotropic), _density,
// _bulk_viscosity (0: incompressible), and the slots of later physics (_mu, _mu_s, _thickness).
#pragma once
#include <string>
#include <vector>

#include "lamina/scene.hpp"

namespace lamina {

struct Material {
  std::string name;
  double eta = 1, etaS = 1, density = 0, bulkViscosity = 0;
  double mu = 0, muS = 0, thickness = 0;  // elasticity and couple stresses (later issues)
  bool layered() const { return etaS != eta; }
};

class MaterialTable {
public:
  // Reads the table, starting from the scene's defaults (whose size is the default N).
  PetscErrorCode setFromOptions(MPI_Comm comm, const std::vector<Material> &defaults);
  PetscInt size() const { return (PetscInt)materials_.size(); }
  const Material &operator[](PetscInt k) const { return materials_[k]; }
  bool compressible() const;
  bool layered() const;

private:
  std::vector<Material> materials_;
};

// Coefficients of one material at a point: layered C with the local director (isotropic
// materials skip the anisotropic term), the Schur scaling viscosity, gravity body force
// (gravity acts in -y) and the compressibility.
void materialCoefficient(const Material &m, const double *director, double gravity, Coefficient &c);

} // namespace lamina
