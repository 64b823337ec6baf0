#include "lamina/constitutive.hpp"

#include "lamina/material.hpp"
#include "lamina/options.hpp"

namespace lamina {

void LawNeeds::addField(const char *name, PetscInt size) {
  for (const ParticleField &f : fields)
    if (f.name == name) return;
  fields.push_back({name, size, PETSC_REAL});
}

void MaterialLaw::addNeeds(const Material &m, LawNeeds &needs) const {
  viscous->addNeeds(m, needs);
  memory->addNeeds(m, needs);
  coupleStress->addNeeds(m, needs);
}

LawRegistry &LawRegistry::instance() {
  static LawRegistry registry;
  return registry;
}

bool LawRegistry::add(const ConstitutivePart &part) {
  parts_[(int)part.role()][part.name()] = &part;
  return true;
}

bool LawRegistry::select(const Material &m, MaterialLaw &law) const {
  const ConstitutivePart *chosen[3] = {nullptr, nullptr, nullptr};
  for (int role = 0; role < 3; ++role) {
    const ConstitutivePart *fallback = nullptr;
    for (const auto &[name, part] : parts_[role]) {
      if (part->fallback()) fallback = part;
      else if (part->selects(m)) {
        if (chosen[role]) return false;  // two parts claim the material
        chosen[role] = part;
      }
    }
    if (!chosen[role]) chosen[role] = fallback;
    if (!chosen[role]) return false;
  }
  law.viscous = static_cast<const ViscousPart *>(chosen[0]);
  law.memory = static_cast<const MemoryPart *>(chosen[1]);
  law.coupleStress = static_cast<const CoupleStressPart *>(chosen[2]);
  law.linear = chosen[0]->fallback(), law.noMemory = chosen[1]->fallback(), law.noCoupleStress = chosen[2]->fallback();
  return true;
}

std::string LawRegistry::list(LawRole role) const {
  std::string s;
  for (const auto &e : parts_[(int)role]) s += (s.empty() ? "" : ", ") + e.first;
  return s;
}

PetscErrorCode composeLaw(MPI_Comm comm, const char *optionPrefix, Material &m) {
  PetscFunctionBeginUser;
  MaterialLaw law;
  PetscCheck(LawRegistry::instance().select(m, law), comm, PETSC_ERR_PLIB, "material %s: the law registry has no single part per role for it", m.name.c_str());
  const ConstitutivePart *parts[3] = {law.viscous, law.memory, law.coupleStress};
  for (const ConstitutivePart *a : parts)
    for (const ConstitutivePart *b : parts)
      PetscCheck(a == b || a->combinesWith(*b), comm, kInputError, "option %s%s: the %s %s law cannot be combined with the %s %s part yet (%s%s is set)", optionPrefix,
                 a->selectingOption(), a->name(), kLawRoleNames[(int)a->role()], b->name(), kLawRoleNames[(int)b->role()], optionPrefix, b->selectingOption());
  m.law = law;
  PetscFunctionReturn(0);
}

} // namespace lamina
