#include "lamina/material_model.hpp"

#include <petscviewer.h>

#include <algorithm>
#include <cmath>

#include "lamina/constitutive.hpp"
#include "lamina/options.hpp"
#include "lamina/voigt.hpp"

namespace lamina {

namespace {
const double kUp[2] = {0, 1};
} // namespace

LawModes lawModes(const Material &m, const MaterialPoint &p, double dtElastic) {
  // The fallback parts (linear, none, none) inline: what LinearViscous, NoMemory and
  // NoCoupleStress do, without their virtual calls.
  const MaterialLaw &law = m.law;
  LawModes mm{m.eta, m.etaS, 0, 0, 0, 0, 0, 0};
  if (!law.linear) law.viscous->viscosities(m, p, &mm.eta, &mm.etaS);
  const double eta = mm.eta, etaS = mm.etaS;  // the bending mode's (eta - eta_s) is the viscous part's
  if (!law.noMemory) law.memory->relaxModes(m, dtElastic, mm);
  if (!law.noCoupleStress) law.coupleStress->coupleModes(m, eta, etaS, *law.memory, dtElastic, mm);
  return mm;
}

MaterialResponse evaluateMaterial(const Material &m, const MaterialPoint &p, const double *strainRate, double curvatureRate, double dtElastic) {
  MaterialResponse r;
  const LawModes mm = lawModes(m, p, dtElastic);
  const double *n = p.director ? p.director : kUp;
  // Equal viscosities give the isotropic matrix whatever the director.
  rheology::layeredViscous(mm.eta, mm.etaS, n, r.C);
  r.eta = mm.eta, r.etaShear = mm.etaS;
  if (p.history) rheology::historyStress(p.history, n, mm.chiN, mm.chiS, r.history);
  else r.history[0] = r.history[1] = r.history[2] = 0;
  if (p.corotation) rheology::historyStress(p.corotation, n, mm.chiN, mm.chiS, r.corotation);  // linear: the same split
  else r.corotation[0] = r.corotation[1] = r.corotation[2] = 0;
  const double coupleStress = p.coupleStress ? *p.coupleStress : 0.0;
  for (int i = 0; i < 3; ++i) {
    const double viscous = strainRate ? r.C[i][0] * strainRate[0] + r.C[i][1] * strainRate[1] + r.C[i][2] * strainRate[2] : 0.0;
    r.stress[i] = viscous + r.history[i];
  }
  // Newton's Jacobian (after the stress, which is the secant's): the viscous part's tangent.
  if (p.tangent) m.law.viscous->addTangent(m, p, r.C);
  // A Kelvin-Voigt viscosity beside the Maxwell element: it stiffens the step (C, the Schur
  // scale) but has no memory, so the stored stress (r.stress) is the Maxwell element's alone.
  if (m.etaParallel > 0) {
    rheology::Matrix3 parallel;
    rheology::isotropicViscous(m.etaParallel, parallel);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.C[i][j] += parallel[i][j];
    r.eta += m.etaParallel, r.etaShear += m.etaParallel;
  }
  r.bending = mm.bending;
  r.coupleHistory = mm.chiB * coupleStress;
  r.coupleStress = r.bending * curvatureRate + r.coupleHistory;
  r.penalty = mm.penalty;
  r.penaltyHistory = p.spinStress ? mm.chiP * *p.spinStress : 0.0;
  r.exactConstraint = m.exactSpinConstraint();
  return r;
}

void directorEvolutionRate(const double L[2][2], const double m[2], double mdot[2]) { rheology::materialNormalRate(L, m, mdot); }

void directorEvolutionRate3(const double L[3][3], const double m[3], double mdot[3]) { rheology::Voigt<3>::materialNormalRate(L, m, mdot); }

void finishDirector3(double m[3]) {
  const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
  for (int d = 0; d < 3; ++d) m[d] /= len;
}

void finishDirector(double m[2]) {
  // The normal of a material line, renormalised: the director of paper eq. (1).
  const double len = std::hypot(m[0], m[1]);
  m[0] /= len, m[1] /= len;
}

void carryStress(const double stress[3], double spin, double dt, double carried[3]) {
  double rotated[3];
  rheology::rotateStress(stress, spin * dt, rotated);
  rheology::deviator(rotated, carried);
}

void blendStress(const MaterialResponse &r, const double carried[3], double dt, double dtElastic, double stress[3]) {
  // The discrete divergence leaves D with a small trace: the deviator is kept. The rotation is
  // already exact over dt, so the blend only shortens the relaxation (frame-indifferent).
  const double blend = std::min(1.0, dt / dtElastic);
  double target[3];
  rheology::deviator(r.stress, target);
  for (int i = 0; i < 3; ++i) stress[i] = carried[i] + blend * (target[i] - carried[i]);
}

void carryStress3d(const double stress[6], const double W[3][3], double dt, double carried[6]) {
  double rotated[6];
  rheology::Voigt<3>::rotateStress(stress, W, dt, rotated);
  rheology::Voigt<3>::deviator(rotated, carried);
}

void blendStress3d(const double target[6], const double carried[6], double dt, double dtElastic, double stress[6]) {
  const double blend = std::min(1.0, dt / dtElastic);
  double dev[6];
  rheology::Voigt<3>::deviator(target, dev);
  for (int i = 0; i < 6; ++i) stress[i] = carried[i] + blend * (dev[i] - carried[i]);
}

double blendScalar(double updated, double old, double dt, double dtElastic) {
  return old + std::min(1.0, dt / dtElastic) * (updated - old);
}

PetscErrorCode MaterialModel::setFromOptions(MPI_Comm comm, PetscReal dtElasticDefault, bool elastic) {
  PetscFunctionBeginUser;
  dtElastic_ = dtElasticDefault;
  const char *rates[] = {"director", "jaumann"}, *couplings[] = {"fixed_point", "monolithic"};
  PetscInt rate = stressRate_ == StressRate::Jaumann ? 1 : 0, coupling = coupling_ == CorotationCoupling::Monolithic ? 1 : 0;
  PetscOptionsBegin(comm, NULL, "Material model (visco-elasticity) options", NULL);
  PetscCall(LaminaOptionsReal("-dt_elastic", "Elastic time step of the Maxwell update (visco-elastic scenes)", NULL, dtElastic_, &dtElastic_, NULL));
  PetscCall(LaminaOptionsEList("-stress_rate", "Corotational stress rate: director spin W^n or continuum spin W", NULL, rates, 2, rates[rate], &rate, NULL));
  PetscCall(LaminaOptionsEList("-corotation_coupling", "Spin of the new velocity in the carried stress: previous iterate's (fixed point) or linearised into the matrix (monolithic)",
                               NULL, couplings, 2, couplings[coupling], &coupling, NULL));
  PetscOptionsEnd();
  stressRate_ = rate == 1 ? StressRate::Jaumann : StressRate::Director;
  coupling_ = coupling == 1 ? CorotationCoupling::Monolithic : CorotationCoupling::FixedPoint;
  if (elastic) PetscCall(requirePositive(comm, "-dt_elastic", dtElastic_));
  else dtElastic_ = 0;  // purely viscous: no Maxwell factors anywhere
  PetscFunctionReturn(0);
}

PetscErrorCode MaterialModel::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  if (dtElastic_ > 0)
    PetscCall(PetscViewerASCIIPrintf(viewer, "material model: Maxwell, dt_elastic %g, stress rate %s, corotation %s\n", (double)dtElastic_,
                                     stressRate_ == StressRate::Jaumann ? "jaumann" : "director",
                                     coupling_ == CorotationCoupling::Monolithic ? "monolithic" : "fixed point"));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "material model: viscous\n"));
  PetscFunctionReturn(0);
}

template <> double CoefficientT<2>::layerShearViscosity() const { return rheology::layerShearViscosity(C, n); }

void MaterialModel::coefficient(const Material &m, const MaterialPoint &p, double gravity, Coefficient &c) const {
  const MaterialResponse r = evaluateMaterial(m, p, nullptr, 0.0, dtElastic_);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.C[i][j] = r.C[i][j];
  for (int i = 0; i < 3; ++i) c.history[i] = r.history[i], c.corotation[i] = r.corotation[i];
  c.continuumSpin = stressRate_ == StressRate::Jaumann || !p.director;
  c.eta = r.eta;
  c.etaShear = r.etaShear;
  c.bending = r.bending;
  c.coupleHistory = r.coupleHistory;
  c.penalty = r.penalty;
  c.penaltyHistory = r.penaltyHistory;
  c.exactConstraint = r.exactConstraint;
  c.n[0] = p.director ? p.director[0] : kUp[0];
  c.n[1] = p.director ? p.director[1] : kUp[1];
  c.f[0] = 0;
  c.f[1] = -m.density * gravity;
  c.invKappa = m.bulkViscosity > 0 ? 1.0 / m.bulkViscosity : 0.0;
}

PetscErrorCode MaterialModel::refuse3d(MPI_Comm comm, PetscInt id, const Material &m) {
  PetscFunctionBeginUser;
  const MaterialLaw &law = m.law;
  // Every viscous law and memory has its 3-D form (the Voigt<3> algebra; a power law and memory
  // are not combined, as in 2-D); couple stresses do not.
  PetscCheck(law.noCoupleStress, comm, kInputError,
             "option -mz: material %" PetscInt_FMT " (%s) has couple stresses (its option %s): the Cosserat layer is 2-D (one rotation phi3 and one couple stress); "
             "in 3-D it needs its own theory (a rotation vector and a couple-stress tensor), not built",
             id, m.name.c_str(), law.coupleStress->selectingOption());
  PetscCheck(m.etaParallel == 0, comm, kInputError, "option -mz: material %" PetscInt_FMT " (%s) has a Kelvin-Voigt viscosity, not available in 3-D yet", id, m.name.c_str());
  PetscFunctionReturn(0);
}

namespace {
// 3-D (refuse3d): the viscous law's viscosities at the strain rate D (Voigt, engineering shear;
// null: the reference viscosities), layered along n, and its memory's modes over the elastic step.
LawModes modes3d(const Material &m, const double *D, double dtElastic) {
  LawModes mm{m.eta, m.etaS, 0, 0, 0, 0, 0, 0};
  if (!m.law.linear && D) {
    const double f = m.law.viscous->rateFactor(m, rheology::Voigt<3>::strainRateInvariant(D));
    mm.eta *= f, mm.etaS *= f;
  }
  if (!m.law.noMemory) m.law.memory->relaxModes(m, dtElastic, mm);
  return mm;
}
} // namespace

void pointStress3d(const Material &m, const double n[3], const double *history, const double D[6], double dtElastic, double stress[6]) {
  using V = rheology::Voigt<3>;
  const LawModes mm = modes3d(m, nullptr, dtElastic);  // (a power law and memory are not combined)
  V::Matrix C;
  V::layeredViscous(mm.eta, mm.etaS, n, C);
  double h[6] = {0, 0, 0, 0, 0, 0};
  if (history) V::historyStress(history, n, mm.chiN, mm.chiS, h);
  for (int i = 0; i < 6; ++i) {
    stress[i] = h[i];
    for (int j = 0; j < 6; ++j) stress[i] += C[i][j] * D[j];
  }
}

void MaterialModel::coefficient(const Material &m, const MaterialPointT<3> &p, double gravity, CoefficientT<3> &c) const {
  using V = rheology::Voigt<3>;
  static const double up[3] = {0, 0, 1};
  const double *n = p.director ? p.director : up;
  // The effective viscosities over the elastic step (the material's own without memory), layered
  // along n, and the carried stress's history force.
  const LawModes mm = modes3d(m, p.strainRate, dtElastic_);
  V::layeredViscous(mm.eta, mm.etaS, n, c.C);
  // Newton's Jacobian: the power law's consistent tangent at the point's strain rate.
  if (p.tangent && p.strainRate && !m.law.linear) rheology::addPowerLawTangentDim<3>(m.powerLaw(), p.strainRate, c.C);
  c.eta = mm.eta;
  c.etaShear = mm.etaS;
  for (int i = 0; i < V::size; ++i) c.history[i] = c.corotation[i] = 0;
  if (p.history) V::historyStress(p.history, n, mm.chiN, mm.chiS, c.history);
  c.continuumSpin = stressRate_ == StressRate::Jaumann || !p.director;
  c.penalty = c.bending = c.coupleHistory = c.penaltyHistory = 0;
  c.exactConstraint = false;
  for (int d = 0; d < 3; ++d) c.n[d] = n[d];
  c.f[0] = c.f[1] = 0;
  c.f[2] = -m.density * gravity;
  c.invKappa = m.bulkViscosity > 0 ? 1.0 / m.bulkViscosity : 0.0;
}

double MaterialModel::spin(const double L[2][2], const double *director) const {
  // Without a director (isotropic scene) the director rate has no frame: Jaumann.
  return stressRate_ == StressRate::Jaumann || !director ? rheology::continuumSpin(L) : rheology::directorSpin(L, director);
}

} // namespace lamina
