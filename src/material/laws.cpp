// The built-in constitutive parts (include/lamina/constitutive.hpp): the viscous laws linear and
// power_law, the memories none and maxwell, the couple stresses none and cosserat.
#include <algorithm>

#include "lamina/material_model.hpp"

namespace lamina {

namespace {

template <class Part> struct Single {
  static const Part &instance() {
    static const Part part;
    return part;
  }
};

// --- viscous ---------------------------------------------------------------------------------

// Newtonian: the material's eta and eta_s.
struct LinearViscous final : ViscousPart, Single<LinearViscous> {
  const char *name() const override { return "linear"; }
  bool selects(const Material &) const override { return false; }
  bool fallback() const override { return true; }
  void viscosities(const Material &m, const MaterialPoint &, double *eta, double *etaS) const override { *eta = m.eta, *etaS = m.etaS; }
};

// Power law (doc/theory.md §13): both viscosities scale by one factor of the rate invariant
// (with its floor and cut-offs); its Maxwell and couple-stress forms are not derived yet.
struct PowerLawViscous final : ViscousPart, Single<PowerLawViscous> {
  const char *name() const override { return "power_law"; }
  bool selects(const Material &m) const override { return m.nonlinear(); }
  const char *selectingOption() const override { return "n"; }
  bool combinesWith(const ConstitutivePart &other) const override { return other.role() == LawRole::Viscous || other.fallback(); }
  void addNeeds(const Material &, LawNeeds &needs) const override { needs.nonlinear = true; }
  void viscosities(const Material &m, const MaterialPoint &p, double *eta, double *etaS) const override {
    *eta = m.eta, *etaS = m.etaS;
    if (!p.strainRate) return;  // no iterate yet: the reference viscosities
    const double f = rheology::powerLawFactor(m.powerLaw(), rheology::strainRateInvariant(p.strainRate));
    *eta *= f, *etaS *= f;
  }
  void addTangent(const Material &m, const MaterialPoint &p, rheology::Matrix3 C) const override {
    if (p.strainRate) rheology::addPowerLawTangent(m.powerLaw(), p.strainRate, C);
  }
  double rateFactor(const Material &m, double eII) const override { return rheology::powerLawFactor(m.powerLaw(), eII); }
};

// --- memory ----------------------------------------------------------------------------------

// The stored stress after the step (blendStress). It exists on every point once a run has an
// elastic material: a point without memory stores its viscous stress, blended the same way.
void closeStoredStress(const MaterialResponse &r, const StepClose &step, CarriedState &state) {
  if (state.stress) blendStress(r, state.history, step.dt, step.dtElastic, state.stress);
}

struct NoMemory final : MemoryPart, Single<NoMemory> {
  const char *name() const override { return "none"; }
  bool selects(const Material &) const override { return false; }
  bool fallback() const override { return true; }
  void relax(double eta, double, double, double *effective, double *chi) const override { *effective = eta, *chi = 0; }
  void relaxModes(const Material &, double, LawModes &) const override {}
  void closeStep(const Material &, const MaterialResponse &r, const StepClose &step, CarriedState &state) const override { closeStoredStress(r, step, state); }
};

// Maxwell visco-elasticity (doc/theory.md §8): each mode relaxes over dt_e with its own time;
// mu_s by default in the ratio of the viscosities. The stress rate (director or Jaumann) is the
// model's (-stress_rate): it sets the spin the carried stress rotates with.
struct MaxwellMemory final : MemoryPart, Single<MaxwellMemory> {
  const char *name() const override { return "maxwell"; }
  bool selects(const Material &m) const override { return m.elastic(); }
  const char *selectingOption() const override { return "mu"; }
  void addNeeds(const Material &, LawNeeds &needs) const override {
    needs.elastic = true;
    needs.addField(law_fields::kStress, needs.voigt);
    needs.addField(law_fields::kHistory, needs.voigt);
    if (needs.monolithicCorotation) needs.addField(law_fields::kCorotation, needs.voigt);  // d carried / d spin (2-D only)
  }
  void relax(double eta, double mu, double dtElastic, double *effective, double *chi) const override {
    if (dtElastic > 0) rheology::maxwellFactors(eta, mu, dtElastic, effective, chi);
    else *effective = eta, *chi = 0;
  }
  void relaxModes(const Material &m, double dtElastic, LawModes &modes) const override {
    relax(modes.eta, m.mu, dtElastic, &modes.eta, &modes.chiN);
    relax(modes.etaS, m.layerShearModulus(), dtElastic, &modes.etaS, &modes.chiS);
  }
  void closeStep(const Material &, const MaterialResponse &r, const StepClose &step, CarriedState &state) const override { closeStoredStress(r, step, state); }
};

// --- couple stresses -------------------------------------------------------------------------

struct NoCoupleStress final : CoupleStressPart, Single<NoCoupleStress> {
  const char *name() const override { return "none"; }
  bool selects(const Material &) const override { return false; }
  bool fallback() const override { return true; }
  void coupleModes(const Material &, double, double, const MemoryPart &, double, LawModes &) const override {}
};

// The layered Cosserat material (doc/theory.md §9): bending stiffness B = (eta - eta_s) t^2 / 3
// with alpha = 1/3 (App. C), visco-elastic as the mode (eta - eta_s, mu - mu_s); the rotation tied
// to the director spin by the material's SpinConstraint.
struct CosseratCoupleStress final : CoupleStressPart, Single<CosseratCoupleStress> {
  const char *name() const override { return "cosserat"; }
  bool selects(const Material &m) const override { return m.coupleStresses(); }
  const char *selectingOption() const override { return "thickness"; }
  void addNeeds(const Material &m, LawNeeds &needs) const override {
    needs.cosserat = true;
    if (m.elastic()) needs.addField(law_fields::kCoupleStress, 1);  // the bending moment's history
    if (m.carriesSpinStress()) needs.spinHistory = true, needs.addField(law_fields::kSpinStress, 1);  // the constraint's multiplier
    if (m.exactSpinConstraint()) needs.exactSpinConstraint = true;
  }
  void coupleModes(const Material &m, double eta, double etaS, const MemoryPart &memory, double dtElastic, LawModes &modes) const override {
    double bendingViscosity;
    memory.relax(eta - etaS, m.mu - m.layerShearModulus(), dtElastic, &bendingViscosity, &modes.chiB);
    modes.bending = m.thickness * m.thickness / 3 * bendingViscosity;
    if (m.spinConstraint == SpinConstraint::Exact) return;  // no penalty: the multiplier is free
    modes.penalty = m.penalty * modes.etaS;
    if (m.spinConstraint == SpinConstraint::Maxwell) modes.chiP = modes.chiS;  // P_bar mu_s: the layer-shear mode's time
  }
  void closeStep(const Material &m, const MaterialResponse &r, const StepClose &step, CarriedState &state) const override {
    if (state.coupleStress) *state.coupleStress = blendScalar(r.coupleStress, *state.coupleStress, step.dt, step.dtElastic);
    // The Maxwell spin constraint: the relative spin is one value per element (the one-point
    // mixed form); each point updates its own multiplier with it, as it does its stress.
    if (state.spinStress && step.relativeSpin && m.carriesSpinStress())
      *state.spinStress = blendScalar(2 * r.penalty * *step.relativeSpin + r.penaltyHistory, *state.spinStress, step.dt, step.dtElastic);
  }
};

LAMINA_REGISTER_LAW_PART(LinearViscous);
LAMINA_REGISTER_LAW_PART(PowerLawViscous);
LAMINA_REGISTER_LAW_PART(NoMemory);
LAMINA_REGISTER_LAW_PART(MaxwellMemory);
LAMINA_REGISTER_LAW_PART(NoCoupleStress);
LAMINA_REGISTER_LAW_PART(CosseratCoupleStress);

} // namespace

MaterialLaw defaultLaw() { return {&LinearViscous::instance(), &NoMemory::instance(), &NoCoupleStress::instance(), true, true, true}; }

} // namespace lamina
