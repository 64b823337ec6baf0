// The paper's Cosserat benchmark (section 6, Appendix D, Fig. 7): simple shear of an infinite
// layered layer of height h, periodic x; bottom v = 0, phi3 = 0; top shear traction tau with
// sigma_yy = 0 and phi3 = 0. Layered viscosity eta/eta_s, layer thickness t (bending stiffness
// B = (eta - eta_s) t^2 / 3), penalty P on the relative spin; optionally Maxwell visco-elastic
// (-cosserat_shear_mu, mu_s = mu eta_s / eta). Diagnostic V_bar = V eta_s/(tau h), V the top
// velocity, beside the viscous closed form of benchmarks.md section 4.
#include <cmath>

#include "lamina/materials.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class CosseratShearScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "cosserat_shear"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscInt constraint = (PetscInt)layer_.spinConstraint;
    PetscOptionsBegin(comm, "cosserat_shear_", "Cosserat simple shear options", NULL);
    PetscCall(LaminaOptionsReal("-tau", "Shear traction on the top", NULL, tau_, &tau_, NULL));
    PetscCall(LaminaOptionsReal("-eta_ratio", "eta / eta_s", NULL, ratio_, &ratio_, NULL));
    PetscCall(LaminaOptionsReal("-thickness_ratio", "Layer thickness / height, t / h", NULL, thickness_, &thickness_, NULL));
    PetscCall(LaminaOptionsReal("-penalty_bar", "Penalty P / eta_s", NULL, penaltyBar_, &penaltyBar_, NULL));
    PetscCall(LaminaOptionsReal("-director_angle", "Initial director angle from the x axis [degrees]", NULL, angle_, &angle_, NULL));
    PetscCall(LaminaOptionsReal("-mu", "Shear modulus of the layer (0: viscous)", NULL, mu_, &mu_, NULL));
    PetscCall(LaminaOptionsEList("-spin_constraint", "Rotation tied to the director spin: Maxwell element, the step's viscous penalty, or exactly", NULL,
                                 kSpinConstraintNames, 3, kSpinConstraintNames[constraint], &constraint, NULL));
    PetscOptionsEnd();
    layer_.spinConstraint = (SpinConstraint)constraint;
    PetscCall(requirePositive(comm, "-cosserat_shear_tau", tau_));
    PetscCheck(!PetscIsInfOrNanReal(ratio_) && ratio_ >= 1, comm, kInputError, "option -cosserat_shear_eta_ratio must be >= 1, got %g", (double)ratio_);
    PetscCall(requirePositive(comm, "-cosserat_shear_thickness_ratio", thickness_));
    PetscCall(requirePositive(comm, "-cosserat_shear_penalty_bar", penaltyBar_));
    PetscCall(requireFinite(comm, "-cosserat_shear_director_angle", angle_));
    PetscCheck(!PetscIsInfOrNanReal(mu_) && mu_ >= 0, comm, kInputError, "option -cosserat_shear_mu must be >= 0 and finite, got %g", (double)mu_);
    layer_.name = "layer";
    layer_.etaS = 1;  // eta_s = h = 1 units
    layer_.eta = ratio_;
    layer_.thickness = thickness_;
    layer_.mu = mu_;
    layer_.penalty = penaltyBar_;
    PetscCall(composeLaw(comm, "-cosserat_shear_", layer_));
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.periodicX = true;
    d.particlesMin = 0;
    d.dtElastic = 0.1;
    return d;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.particles = true;
    n.layered = layer_.layered();
    n.particleFields = {{Particles::kDirector, 2, PETSC_REAL}};
    return n;
  }
  PetscErrorCode initialiseParticles(Particles &particles) const override {
    const double a = angle_ * M_PI / 180;
    return particles.assignDirector([a](const double *, double n[2]) { n[0] = std::cos(a), n[1] = std::sin(a); });
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;
    bc.wall = {WallType::Open, WallType::Open, WallType::NoSlip, WallType::Open};  // sides periodic
    const double tau = tau_;
    bc.traction[kTop] = [tau](const double *, double t[2]) { t[0] = tau, t[1] = 0; };
    bc.rotationFixed = {false, false, true, true};
    return bc;
  }
  const Material &material(PetscInt) const override { return layer_; }
  // The layer's C, bending B = (eta - eta_s) t^2 / 3 and spin penalty come from the material
  // model (effective when elastic); the Schur scaling is the mean of the two viscosities.
  void pointInput(const MaterialPoint &, Material &, PointInput &in) const override {
    in.material = &layer_;
    in.meanSchurViscosity = true;
  }
  bool pointInputReadsPosition() const override { return false; }
  // benchmarks.md section 4: V_bar, and phi_bar = phi3(h/2) eta_s / tau.
  double kh() const {
    const double Bbar = (ratio_ - 1) * thickness_ * thickness_ / 3, P = penaltyBar_;
    return std::sqrt(2 * P / ((1 + 2 * P) * Bbar));
  }
  double closedForm() const {
    const double P = penaltyBar_;
    return 1 - (2 * P / (1 + 2 * P)) * (2 / kh()) * std::tanh(kh() / 2);
  }
  double closedFormPhi() const { return -(1 - 1 / std::cosh(kh() / 2)); }
  // Uniform-director approximation (benchmarks.md section 4, eq. D.5) at director angle phi.
  double uniformVbar(double phi) const {
    const double etaS = 1, eta = ratio_, t = thickness_, n1 = std::cos(phi), n2 = std::sin(phi);
    const double e = etaS + (eta - etaS) * 4 * n1 * n1 * n2 * n2;
    const double k = std::sqrt(3 * e / ((eta - etaS) * t * t * std::pow(n1, 6)));
    return etaS / e * (1 - 2 / k * std::tanh(k / 2));
  }
  PetscErrorCode observe(const SceneState &state) override {
    PetscFunctionBeginUser;
    double V, phi;
    PetscCall(measure(state, &V, &phi));
    // Director angle at the layer centre: mean over the particles within half an element of h/2.
    const Particles &particles = *state.particles;
    double *pos, *n, local[3] = {0, 0, 0}, global[3];
    PetscCall(particles.get(Particles::kPosition, &pos));
    PetscCall(particles.get(Particles::kDirector, &n));
    const double band = 0.5 * state.mesh.elementHeight(state.mesh.my() / 2);
    for (PetscInt k = 0; k < particles.localCount(); ++k)
      if (std::fabs(pos[2 * k + 1] - 0.5) < band) local[0] += n[2 * k], local[1] += n[2 * k + 1], local[2] += 1;
    PetscCall(particles.restore(Particles::kPosition, &pos));
    PetscCall(particles.restore(Particles::kDirector, &n));
    PetscCall(MPIU_Allreduce(local, global, 3, MPI_DOUBLE, MPI_SUM, state.mesh.comm()));
    const double angle = std::atan2(global[1], global[0]);
    if (!times_.empty()) strain_ += (state.time - times_.back()) * lastV_;  // shear strain of the layer, V / h
    lastV_ = V;
    times_.push_back(state.time);
    strains_.push_back(strain_);
    vbar_.push_back(V / tau_);
    phibar_.push_back(phi / tau_);
    sinPhi0_.push_back(std::sin(angle));
    uniform_.push_back(uniformVbar(angle));
    PetscFunctionReturn(0);
  }
  PetscErrorCode archive(Archive &ar) override {
    PetscFunctionBeginUser;
    PetscCall(ar.real("cosserat_shear/strain", &strain_));
    PetscCall(ar.real("cosserat_shear/last_V", &lastV_));
    PetscCall(ar.reals("cosserat_shear/time", &times_));
    PetscCall(ar.reals("cosserat_shear/strains", &strains_));
    PetscCall(ar.reals("cosserat_shear/V_bar", &vbar_));
    PetscCall(ar.reals("cosserat_shear/phi_bar", &phibar_));
    PetscCall(ar.reals("cosserat_shear/sin_phi0", &sinPhi0_));
    PetscCall(ar.reals("cosserat_shear/V_bar_uniform", &uniform_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    double V, phi;
    PetscCall(measure(state, &V, &phi));
    out.set("V_bar", V / tau_);  // eta_s = h = 1
    out.set("V_bar_closed_form", closedForm());
    out.set("phi_bar", phi / tau_);
    out.set("phi_bar_closed_form", closedFormPhi());
    if (times_.size() > 1) {
      out.set("time", times_);
      out.set("strain", strains_);
      out.set("V_bar_series", vbar_);
      out.set("phi_bar_series", phibar_);
      out.set("sin_phi0", sinPhi0_);
      out.set("V_bar_uniform_director", uniform_);
    }
    PetscFunctionReturn(0);
  }

private:
  // Mean top velocity and the rotation at mid-height.
  PetscErrorCode measure(const SceneState &state, double *V, double *phi) const {
    PetscFunctionBeginUser;
    const Mesh &m = state.mesh;
    PetscInt xs, nx, ys, ny;
    m.ownedNodes(&xs, &nx, &ys, &ny);
    // Node rows: the top (velocity) and the middle (rotation; my even puts a row at h/2).
    const PetscInt top = m.nodesY() - 1, mid = top / 2;
    double local[4] = {0, 0, 0, 0}, global[4];
    for (PetscInt i = xs; i < xs + nx; ++i) {
      if (ys + ny == m.nodesY()) {
        local[0] += PetscRealPart(state.velocityLocal[m.nodalDofs() * m.localNodeIndex(i, top)]);
        local[1] += 1;
      }
      if (mid >= ys && mid < ys + ny) {
        local[2] += PetscRealPart(state.velocityLocal[m.nodalDofs() * m.localNodeIndex(i, mid) + 2]);
        local[3] += 1;
      }
    }
    PetscCall(MPIU_Allreduce(local, global, 4, MPI_DOUBLE, MPI_SUM, m.comm()));
    *V = global[0] / global[1];
    *phi = global[2] / global[3];
    PetscFunctionReturn(0);
  }

  std::vector<double> times_, strains_, vbar_, phibar_, sinPhi0_, uniform_;
  double strain_ = 0, lastV_ = 0;
  PetscReal tau_ = 1, ratio_ = 2, thickness_ = 0.2, penaltyBar_ = 1, angle_ = 0, mu_ = 0;
  Material layer_;
};

} // namespace
LAMINA_REGISTER_SCENE(CosseratShearScene, "cosserat_shear", "Cosserat simple shear of a layered layer (paper Fig. 7)");
} // namespace lamina
