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
    PetscBool etaSSet, constraintSet;
    PetscInt constraint = (PetscInt)m.spinConstraint;
    PetscOptionsBegin(comm, prefix, "Material properties", NULL);
    PetscCall(LaminaOptionsString("-name", "Name", NULL, name, name, sizeof name, NULL));
    PetscCall(LaminaOptionsReal("-eta", "Normal viscosity", NULL, m.eta, &m.eta, NULL));
    PetscCall(LaminaOptionsReal("-eta_s", "Layer-parallel shear viscosity (= eta: isotropic)", NULL, etaS, &etaS, &etaSSet));
    PetscCall(LaminaOptionsReal("-density", "Density (gravity acts in -y)", NULL, m.density, &m.density, NULL));
    PetscCall(LaminaOptionsReal("-bulk_viscosity", "Bulk viscosity kappa: div v = -p/kappa (0: incompressible)", NULL, m.bulkViscosity, &m.bulkViscosity, NULL));
    PetscCall(LaminaOptionsReal("-mu", "Shear modulus (visco-elasticity)", NULL, m.mu, &m.mu, NULL));
    PetscCall(LaminaOptionsReal("-mu_s", "Layer-parallel shear modulus", NULL, m.muS, &m.muS, NULL));
    PetscCall(LaminaOptionsReal("-eta_parallel", "Kelvin-Voigt viscosity in parallel with the Maxwell element, isotropic (0: none; bounds the growth rates past the critical load)", NULL,
                                m.etaParallel, &m.etaParallel, NULL));
    PetscCall(LaminaOptionsReal("-thickness", "Layer thickness of the couple-stress model", NULL, m.thickness, &m.thickness, NULL));
    PetscCall(LaminaOptionsReal("-n", "Power-law stress exponent (1: linear); eta, eta_s are the viscosities at -mat_<k>_strain_rate", NULL,
                                m.stressExponent, &m.stressExponent, NULL));
    PetscCall(LaminaOptionsReal("-strain_rate", "Power law: reference strain rate (second invariant) of eta and eta_s", NULL, m.strainRateRef,
                                &m.strainRateRef, NULL));
    PetscCall(LaminaOptionsReal("-strain_rate_min", "Power law: regularising rate e_min, e = sqrt(e_II^2 + e_min^2) (0: none)", NULL, m.strainRateMin,
                                &m.strainRateMin, NULL));
    PetscCall(LaminaOptionsReal("-eta_min", "Power law: lower cut-off of eta (0: none)", NULL, m.etaMin, &m.etaMin, NULL));
    PetscCall(LaminaOptionsReal("-eta_max", "Power law: upper cut-off of eta (0: none)", NULL, m.etaMax, &m.etaMax, NULL));
    PetscCall(LaminaOptionsEList("-spin_constraint",
                                 "Couple stresses: rotation tied to the director spin by a Maxwell element (P_bar eta_s, P_bar mu_s), "
                                 "the step's viscous penalty P_bar eta_s,eff without history, or exactly",
                                 NULL, kSpinConstraintNames, 3, kSpinConstraintNames[constraint], &constraint, &constraintSet));
    PetscOptionsEnd();
    m.spinConstraint = (SpinConstraint)constraint;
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
    for (const auto &[suffix, v] : {std::pair{"mu", m.mu}, {"mu_s", m.muS}, {"thickness", m.thickness}, {"eta_parallel", m.etaParallel}}) {
      PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_%s", k, suffix));
      PetscCheck(!PetscIsInfOrNanReal(v) && v >= 0, comm, kInputError, "option %s must be >= 0 and finite, got %g", opt, (double)v);
    }
    PetscCall(checkModuli(comm, k));
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_n", k));
    PetscCall(requirePositive(comm, opt, m.stressExponent));
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_strain_rate", k));
    PetscCall(requirePositive(comm, opt, m.strainRateRef));
    for (const auto &[suffix, v] : {std::pair{"eta_min", m.etaMin}, {"eta_max", m.etaMax}, {"strain_rate_min", m.strainRateMin}}) {
      PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_%s", k, suffix));
      PetscCheck(!PetscIsInfOrNanReal(v) && v >= 0, comm, kInputError, "option %s must be >= 0 (0: none) and finite, got %g", opt, (double)v);
    }
    PetscCheck(m.etaMax <= 0 || m.etaMin <= m.etaMax, comm, kInputError, "option -mat_%" PetscInt_FMT "_eta_min must not exceed -mat_%" PetscInt_FMT "_eta_max (%g > %g)", k,
               k, (double)m.etaMin, (double)m.etaMax);
    // The law's parts; the power law is viscous (its Maxwell and couple-stress forms are not
    // derived yet): composeLaw refuses the combination naming -mat_<k>_n.
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-mat_%" PetscInt_FMT "_", k));
    PetscCall(composeLaw(comm, opt, m));
    PetscCheck(!constraintSet || m.coupleStresses(), comm, kInputError,
               "option -mat_%" PetscInt_FMT "_spin_constraint: material %" PetscInt_FMT " has no couple stresses (-mat_%" PetscInt_FMT "_thickness is 0)", k, k, k);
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

void MaterialTable::setPenalty(double penaltyBar) {
  for (Material &m : materials_)
    if (m.coupleStresses()) m.penalty = penaltyBar;
}

bool MaterialTable::compressible() const {
  return any([](const Material &m) { return m.bulkViscosity > 0; });
}

bool MaterialTable::layered() const {
  return any([](const Material &m) { return m.layered(); });
}

PetscErrorCode MaterialTable::requireNoDensity(MPI_Comm comm, const char *scene) const {
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < size(); ++k)
    PetscCheck(materials_[k].density == 0, comm, kInputError,
               "option -mat_%" PetscInt_FMT "_density: the %s scene has no gravity, so a density would have no effect", k, scene);
  PetscFunctionReturn(0);
}

bool MaterialTable::buoyant() const {
  return any([](const Material &m) { return m.density != 0; });
}

PetscErrorCode MaterialTable::setModulus(MPI_Comm comm, PetscInt k, double mu) {
  PetscFunctionBeginUser;
  materials_[k].mu = mu;
  char prefix[32];
  PetscCall(PetscSNPrintf(prefix, sizeof prefix, "-mat_%" PetscInt_FMT "_", k));
  PetscCall(composeLaw(comm, prefix, materials_[k]));  // a modulus selects the Maxwell memory
  PetscFunctionReturn(0);
}

} // namespace lamina
