#include "lamina/materials.hpp"

#include "lamina/options.hpp"

namespace lamina {

PetscErrorCode MaterialTable::setFromOptions(MPI_Comm comm, const std::vector<Material> &defaults) {
  PetscFunctionBeginUser;
  PetscInt n = (PetscInt)defaults.size();
  PetscOptionsBegin(comm, NULL, "Materials", NULL);
  PetscCall(LaminaOptionsInt("-materials", "Number of materials", NULL, n, &n, NULL));
  PetscOptionsEnd();
  PetscCall(requireAtLeast(comm, "-materials", n, 1));
  materials_.assign(n, Material{});
  for (PetscInt k = 0; k < n; ++k) {
    Material &m = materials_[k];
    if (k < (PetscInt)defaults.size()) m = defaults[k];
    else m.name = "material" + std::to_string(k);
    char prefix[32], name[64];
    PetscCall(PetscSNPrintf(prefix, sizeof prefix, "mat_%" PetscInt_FMT "_", k));
    PetscCall(PetscStrncpy(name, m.name.c_str(), sizeof name));
    PetscReal etaS = m.etaS;
    PetscBool etaSSet;
    PetscOptionsBegin(comm, prefix, "Material properties", NULL);
    PetscCall(LaminaOptionsString("-name", "Name", NULL, name, name, sizeof name, NULL));
    PetscCall(LaminaOptionsReal("-eta", "Normal viscosity", NULL, m.eta, &m.eta, NULL));
    PetscCall(LaminaOptionsReal("-eta_s", "Layer-parallel shear viscosity (= eta: isotropic)", NULL, etaS, &etaS, &etaSSet));
    PetscCall(LaminaOptionsReal("-density", "Density (gravity acts in -y)", NULL, m.density, &m.density, NULL));
    PetscCall(LaminaOptionsReal("-bulk_viscosity", "Bulk viscosity kappa: div v = -p/kappa (0: incompressible)", NULL, m.bulkViscosity, &m.bulkViscosity, NULL));
    PetscCall(LaminaOptionsReal("-mu", "Shear modulus (visco-elasticity)", NULL, m.mu, &m.mu, NULL));
    PetscCall(LaminaOptionsReal("-mu_s", "Layer-parallel shear modulus", NULL, m.muS, &m.muS, NULL));
    PetscCall(LaminaOptionsReal("-thickness", "Layer thickness of the couple-stress model", NULL, m.thickness, &m.thickness, NULL));
    PetscOptionsEnd();
    m.name = name;
    // An isotropic default follows eta unless eta_s is given.
    const bool defaultIsotropic = (size_t)k >= defaults.size() || defaults[k].etaS == defaults[k].eta;
    m.etaS = (etaSSet || !defaultIsotropic) ? etaS : m.eta;
    char opt[64];
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_eta", k));
    PetscCall(requirePositive(comm, opt, m.eta));
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_eta_s", k));
    PetscCall(requirePositive(comm, opt, m.etaS));
    PetscCheck(m.etaS <= m.eta, comm, kInputError, "option %s must not exceed -mat_%" PetscInt_FMT "_eta (%g > %g)", opt, k,
               (double)m.etaS, (double)m.eta);
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_density", k));
    PetscCall(requireFinite(comm, opt, m.density));
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_bulk_viscosity", k));
    PetscCheck(!PetscIsInfOrNanReal(m.bulkViscosity) && m.bulkViscosity >= 0, comm, kInputError,
               "option %s must be >= 0 (0: incompressible) and finite, got %g", opt, (double)m.bulkViscosity);
    for (const auto &[suffix, v] : {std::pair{"mu", m.mu}, {"mu_s", m.muS}, {"thickness", m.thickness}}) {
      PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_%s", k, suffix));
      PetscCheck(!PetscIsInfOrNanReal(v) && v >= 0, comm, kInputError, "option %s must be >= 0 and finite, got %g", opt, (double)v);
    }
    PetscCall(checkModuli(comm, k));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MaterialTable::checkModuli(MPI_Comm comm, PetscInt k) const {
  PetscFunctionBeginUser;
  const Material &m = materials_[k];  // as eta_s <= eta: the bending mode mu - mu_s must not be negative
  PetscCheck(m.muS <= 0 || m.mu <= 0 || m.muS <= m.mu, comm, kInputError, "option -mat_%" PetscInt_FMT "_mu_s must not exceed the normal modulus mu (%g > %g)", k,
             (double)m.muS, (double)m.mu);
  PetscFunctionReturn(0);
}

bool MaterialTable::compressible() const {
  for (const Material &m : materials_)
    if (m.bulkViscosity > 0) return true;
  return false;
}

bool MaterialTable::layered() const {
  for (const Material &m : materials_)
    if (m.layered()) return true;
  return false;
}

bool MaterialTable::buoyant() const {
  for (const Material &m : materials_)
    if (m.density != 0) return true;
  return false;
}

bool MaterialTable::elastic() const {
  for (const Material &m : materials_)
    if (m.elastic()) return true;
  return false;
}

} // namespace lamina
