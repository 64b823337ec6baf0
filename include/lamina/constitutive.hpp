// The constitutive parts a material's law is composed of, and their registry (doc/design.md,
// "Constitutive parts"). A law is one part per role:
//   viscous       the secant viscosities at a point's strain rate and, for Newton, the tangent
//                 (linear; power_law);
//   memory        how a mode of viscosity eta and modulus mu behaves over the elastic step, and
//                 the stored stress it carries (none; maxwell, with either stress rate);
//   couple stress the bending stiffness and the spin constraint of a layered Cosserat material,
//                 and the moments they carry (none; cosserat).
// Each part is a plug-in registered like the scenes (LAMINA_REGISTER_LAW_PART): it says from a
// material's parameters whether the material uses it, which other parts it cannot be combined
// with, what it needs of the run (particle fields, dofs, a nonlinear solve) and how it updates
// the state it carries after a step. The response at a point is assembled from the parts by
// evaluateMaterial (material_model.hpp), the one law path of the assembly and the stress update.
#pragma once
#include <petscsys.h>

#include <map>
#include <string>
#include <vector>

#include "lamina/rheology.hpp"

namespace lamina {

struct Material;
template <int dim> struct MaterialPointT;
using MaterialPoint = MaterialPointT<2>;
struct MaterialResponse;

// A field a law carries on the particles (or a scene asks for): name, reals per point.
struct ParticleField {
  std::string name;
  PetscInt blockSize;
  PetscDataType type;
};
// The names of the fields the built-in parts carry.
namespace law_fields {
inline constexpr const char *kStress = "stress", *kHistory = "history", *kCorotation = "corotation", *kCoupleStress = "couple_stress",
                            *kSpinStress = "spin_stress";
}

// What the laws of a run's materials need of the run: the union over its materials.
struct LawNeeds {
  bool elastic = false;              // a stored stress and its carried history on the points
  bool cosserat = false;             // the rotation dof on the nodes
  bool spinHistory = false;          // the Maxwell spin constraint's multiplier on the points
  bool exactSpinConstraint = false;  // an exact spin constraint (the mixed form's multiplier)
  bool nonlinear = false;            // a strain-rate dependent law: the solve goes through SNES
  bool monolithicCorotation = false; // in: the model's corotation coupling (the memory's derivative field)
  PetscInt voigt = 3;                // in: components of a stress (3 in 2-D, 6 in 3-D)
  std::vector<ParticleField> fields; // the particle fields the laws carry, each once
  void addField(const char *name, PetscInt size);
};

// The modes of a point's law over the elastic step: effective normal and layer-parallel shear
// viscosities and their history factors; with couple stresses the bending stiffness
// B = (eta - eta_s) t^2 / 3 (paper eq. 29), visco-elastic as the mode (eta - eta_s, mu - mu_s)
// (eq. C.6, C.7; doc/theory.md §9), and its history factor; the spin constraint's penalty and
// its multiplier's history factor. Without memory all history factors are 0.
struct LawModes {
  double eta, etaS, chiN, chiS, bending, chiB, penalty, chiP;
};

// The state one point carries, as pointers into its fields (null: not carried).
struct CarriedState {
  double *stress = nullptr, *history = nullptr, *coupleStress = nullptr, *spinStress = nullptr;
};
// The step a state update closes: the advection step, the elastic step and, for the Maxwell
// spin constraint, the relative spin W^n_12 + phi3 of the point's element (null: none).
struct StepClose {
  double dt, dtElastic;
  const double *relativeSpin;
};

enum class LawRole { Viscous, Memory, CoupleStress };
inline const char *const kLawRoleNames[] = {"viscous", "memory", "couple stress"};

class ConstitutivePart {
public:
  virtual ~ConstitutivePart() = default;
  virtual const char *name() const = 0;
  virtual LawRole role() const = 0;
  // Whether material m's parameters call for this part. The role's default part (fallback())
  // serves a material no other part of its role selects.
  virtual bool selects(const Material &m) const = 0;
  virtual bool fallback() const { return false; }
  // The material option (without -mat_<k>_) that selects this part, for error messages.
  virtual const char *selectingOption() const { return ""; }
  // Whether this part can be combined with `other` in one material (bad input otherwise).
  virtual bool combinesWith(const ConstitutivePart &other) const { return true; }
  // What the part needs of the run for material m.
  virtual void addNeeds(const Material &m, LawNeeds &needs) const {}
  // After a step: the state this part carries at one point, from its response r.
  virtual void closeStep(const Material &m, const MaterialResponse &r, const StepClose &step, CarriedState &state) const {}
};

class ViscousPart : public ConstitutivePart {
public:
  LawRole role() const final { return LawRole::Viscous; }
  // The (secant) viscosities, normal and layer-parallel shear, of m at p's strain rate.
  virtual void viscosities(const Material &m, const MaterialPoint &p, double *eta, double *etaS) const = 0;
  // Newton: turns the secant C at p's strain rate into the consistent tangent d s / d D.
  virtual void addTangent(const Material &m, const MaterialPoint &p, rheology::Matrix3 C) const {}
  // The factor that scales both viscosities at the strain-rate invariant e_II (1: linear); the
  // 3-D path reads it (its point has a 6-component strain rate).
  virtual double rateFactor(const Material &m, double eII) const { return 1.0; }
};

class MemoryPart : public ConstitutivePart {
public:
  LawRole role() const final { return LawRole::Memory; }
  // A mode of viscosity eta and modulus mu over the elastic step: its effective viscosity and
  // the factor of its history stress (none: eta and 0).
  virtual void relax(double eta, double mu, double dtElastic, double *effective, double *chi) const = 0;
  // The normal and layer-parallel shear modes of m (modes.eta, modes.etaS: the viscous part's).
  virtual void relaxModes(const Material &m, double dtElastic, LawModes &modes) const = 0;
};

class CoupleStressPart : public ConstitutivePart {
public:
  LawRole role() const final { return LawRole::CoupleStress; }
  // Bending stiffness, penalty and their history factors of m, from the viscous part's
  // viscosities eta, etaS and the material's memory (modes.etaS: the effective shear viscosity).
  virtual void coupleModes(const Material &m, double eta, double etaS, const MemoryPart &memory, double dtElastic, LawModes &modes) const = 0;
};

// A material's law: its part of each role (by default linear, none, none).
struct MaterialLaw {
  const ViscousPart *viscous;
  const MemoryPart *memory;
  const CoupleStressPart *coupleStress;
  // Which roles have their fallback (linear, none, none): lawModes does those inline, as a
  // virtual call per role and point cost 3% of the Assembly stage (doc/design.md).
  bool linear, noMemory, noCoupleStress;
  bool operator==(const MaterialLaw &o) const { return viscous == o.viscous && memory == o.memory && coupleStress == o.coupleStress; }
  bool operator!=(const MaterialLaw &o) const { return !(*this == o); }
  // Each part's needs, added to `needs`.
  void addNeeds(const Material &m, LawNeeds &needs) const;
};
MaterialLaw defaultLaw();

class LawRegistry {
public:
  static LawRegistry &instance();
  bool add(const ConstitutivePart &part);
  // The parts of each role that m's parameters select (the role's fallback where none does);
  // false if two parts of one role both select m (a registry defect).
  bool select(const Material &m, MaterialLaw &law) const;
  std::string list(LawRole role) const;  // "linear, power_law"

private:
  std::map<std::string, const ConstitutivePart *> parts_[3];
};

#define LAMINA_REGISTER_LAW_PART(Type)                                                                  \
  static const bool lamina_law_part_registered_##Type = ::lamina::LawRegistry::instance().add(Type::instance())

// Composes m.law from m's parameters (after they are final: a scene that changes a material's
// parameters composes it again). Bad input (parts that cannot be combined) is one error line
// naming the option `optionPrefix` + the selecting option (e.g. "-mat_2_" + "n").
PetscErrorCode composeLaw(MPI_Comm comm, const char *optionPrefix, Material &m);

} // namespace lamina
