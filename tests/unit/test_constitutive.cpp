// The constitutive parts' registry (include/lamina/constitutive.hpp): which parts a material's
// parameters select, what they declare of the run, and that a part registered outside the
// library reaches the one law path (evaluateMaterial) like the built-in ones.
#include <gtest/gtest.h>

#include "lamina/material_model.hpp"

using namespace lamina;

namespace {
std::string parts(const Material &m) {
  return std::string(m.law.viscous->name()) + "/" + m.law.memory->name() + "/" + m.law.coupleStress->name();
}

// A test plug-in: a viscous law that doubles both viscosities of the materials named "doubled".
struct DoubledViscous final : ViscousPart {
  static const DoubledViscous &instance() {
    static const DoubledViscous part;
    return part;
  }
  const char *name() const override { return "doubled"; }
  bool selects(const Material &m) const override { return m.name == "doubled"; }
  void viscosities(const Material &m, const MaterialPoint &, double *eta, double *etaS) const override { *eta = 2 * m.eta, *etaS = 2 * m.etaS; }
};
LAMINA_REGISTER_LAW_PART(DoubledViscous);
} // namespace

TEST(ConstitutiveParts, ParametersSelectTheParts) {
  EXPECT_EQ(LawRegistry::instance().list(LawRole::Memory), "maxwell, none");
  EXPECT_EQ(LawRegistry::instance().list(LawRole::CoupleStress), "cosserat, none");
  Material m;
  EXPECT_EQ(parts(m), "linear/none/none");  // the default law, before any composition
  m.stressExponent = 3;
  selectLaw(m);
  EXPECT_EQ(parts(m), "power_law/none/none");
  m.stressExponent = 1, m.mu = 10, m.thickness = 0.1;
  selectLaw(m);
  EXPECT_EQ(parts(m), "linear/maxwell/cosserat");
  m.mu = 0, m.muS = 5;  // a layer-shear modulus alone is elastic too
  selectLaw(m);
  EXPECT_EQ(parts(m), "linear/maxwell/cosserat");
}

TEST(ConstitutiveParts, PartsDeclareWhatTheRunNeeds) {
  Material m;
  m.eta = 100, m.etaS = 10, m.mu = 100, m.thickness = 0.024;
  selectLaw(m);
  LawNeeds needs;
  needs.monolithicCorotation = true;
  m.law.addNeeds(m, needs);
  EXPECT_TRUE(needs.elastic && needs.cosserat && needs.spinHistory);
  EXPECT_FALSE(needs.nonlinear || needs.exactSpinConstraint);
  std::string names;
  for (const ParticleField &f : needs.fields) names += f.name + ":" + std::to_string(f.blockSize) + " ";
  EXPECT_EQ(names, "stress:3 history:3 corotation:3 couple_stress:1 spin_stress:1 ");
  // The same law twice adds no field twice; a viscous power law needs only the nonlinear solve.
  m.law.addNeeds(m, needs);
  EXPECT_EQ(needs.fields.size(), 5u);
  Material p;
  p.stressExponent = 3;
  selectLaw(p);
  LawNeeds viscous;
  p.law.addNeeds(p, viscous);
  EXPECT_TRUE(viscous.nonlinear);
  EXPECT_FALSE(viscous.elastic || viscous.cosserat);
  EXPECT_TRUE(viscous.fields.empty());
  // Exact spin constraint, viscous: no carried multiplier, no stored moment.
  Material exact = m;
  exact.mu = 0, exact.spinConstraint = SpinConstraint::Exact;
  selectLaw(exact);
  LawNeeds e;
  exact.law.addNeeds(exact, e);
  EXPECT_TRUE(e.cosserat && e.exactSpinConstraint);
  EXPECT_FALSE(e.elastic || e.spinHistory);
  EXPECT_TRUE(e.fields.empty());
}

TEST(ConstitutiveParts, APluginReachesTheOneLawPath) {
  Material m;
  m.name = "doubled", m.eta = 3, m.etaS = 1;
  selectLaw(m);
  EXPECT_EQ(parts(m), "doubled/none/none");
  const double n[2] = {0, 1}, D[3] = {0.2, -0.2, 0.5};
  MaterialPoint p{{0, 0}, 0};
  p.director = n;
  const MaterialResponse r = evaluateMaterial(m, p, D, 0.0, 0.0);
  rheology::Matrix3 C;
  rheology::layeredViscous(6, 2, n, C);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(r.C[i][j], C[i][j]);
  EXPECT_EQ(r.stress[2], 2 * 0.5);  // s12 = eta_s 2 D12 with the doubled eta_s
  // Two parts of one role that both select a material: the registry refuses to choose.
  m.stressExponent = 3;
  MaterialLaw law;
  EXPECT_FALSE(LawRegistry::instance().select(m, law));
}
