// Body-force driven flow in a channel: periodic in x, no slip at y = 0 and y = -channel_height,
// a uniform force -channel_force along x, one material (-mat_0_*, a power law with -mat_0_n; the
// layering along the channel when eta_s != eta, so the flow is layer-parallel shear). The exact
// profile (doc/theory.md §13): the shear stress is s(y) = F (h/2 - y), the shear rate
// |du/dy| = 2 e_II follows from the law inverted pointwise (power law, or Newtonian where a
// cut-off holds the viscosity), u = integral of it from the wall. Diagnostics u_L2 (against it),
// u_max and its exact value. The closed form covers n >= 1. With the rate floor
// -mat_0_strain_rate_min the law has no closed inverse: the profile is then computed to round-off
// by bisection for the rate and quadrature along the channel (an independent statement of the
// law, not Lamina's rheology functions).
#include <algorithm>
#include <cmath>
#include <vector>

#include "lamina/materials.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class ChannelScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "channel"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "channel_", "Channel flow options", NULL);
    PetscCall(LaminaOptionsReal("-force", "Body force along the channel", NULL, force_, &force_, NULL));
    PetscCall(LaminaOptionsReal("-height", "Channel height h", NULL, height_, &height_, NULL));
    PetscCall(LaminaOptionsReal("-length", "Channel length (periodic)", NULL, length_, &length_, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-channel_force", force_));
    PetscCall(requirePositive(comm, "-channel_height", height_));
    PetscCall(requirePositive(comm, "-channel_length", length_));
    Material fluid;
    fluid.name = "fluid";
    PetscCall(materials_.setFromOptions(comm, {fluid}));
    PetscCall(materials_.requireNoDensity(comm, "channel"));
    PetscCheck(materials_.size() == 1, comm, kInputError, "option -materials: the channel scene has one material, got %" PetscInt_FMT, materials_.size());
    PetscCheck(materials_[0].stressExponent >= 1, comm, kInputError, "option -mat_0_n: the channel's closed form needs n >= 1, got %g",
               (double)materials_[0].stressExponent);
    PetscCheck(!materials_[0].elastic() && !materials_[0].coupleStresses() && materials_[0].bulkViscosity == 0, comm, kInputError,
               "options -mat_0_mu/-mat_0_thickness/-mat_0_bulk_viscosity: the channel's closed form is for an incompressible viscous fluid");
    PetscFunctionReturn(0);
  }
  SceneDefaults defaults() const override {
    SceneDefaults d;
    d.box = Box{0, length_, 0, height_};
    d.periodicX = true;
    return d;
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.layered = materials_.layered();
    return n;
  }
  const Material &material(PetscInt) const override { return materials_[0]; }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;
    bc.wall = {WallType::Open, WallType::Open, WallType::NoSlip, WallType::NoSlip};  // sides periodic
    return bc;
  }
  void pointInput(const MaterialPoint &, Material &, PointInput &in) const override {
    in.material = &materials_[0];
    in.force[0] = force_;
  }

  // Shear rate |du/dy| at shear stress s >= 0: the power law s = A g^(1/n) (A = eta0 (2 e_ref)^(1 - 1/n),
  // eta0 the shear viscosity at the reference rate), Newtonian with eta0 f_max / f_min where the
  // cut-offs hold the factor (f = (g / (2 e_ref))^(1/n - 1) clipped to [eta_min, eta_max] / eta).
  // Its integral along the channel is piecewise closed: u(z) = sum over the regimes.
  double velocity(double y) const {
    const Material &m = materials_[0];
    const double n = m.stressExponent, e = m.strainRateRef, eta0 = m.etaS, F = force_, H = 0.5 * height_;
    const double z = std::fabs(H - y);  // distance from the centre line
    if (n == 1) return F / (2 * eta0) * (H * H - z * z);
    if (m.strainRateMin > 0) return tabulatedVelocity(z);
    const double A = eta0 * std::pow(2 * e, 1 - 1 / n);
    const double fmax = m.etaMax > 0 ? m.etaMax / m.eta : PETSC_MAX_REAL, fmin = m.etaMin > 0 ? m.etaMin / m.eta : 0;
    // Stresses where the power law meets the cut-offs: (s/A)^n = s / (eta0 f).
    const double sCap = fmax < PETSC_MAX_REAL ? std::pow(std::pow(A, n) / (eta0 * fmax), 1 / (n - 1)) : 0;
    const double sMin = fmin > 0 ? std::pow(std::pow(A, n) / (eta0 * fmin), 1 / (n - 1)) : PETSC_MAX_REAL;
    const double zCap = sCap / F, zMin = sMin / F;
    auto newtonian = [F](double eta, double a, double b) { return F * (b * b - a * a) / (2 * eta); };
    auto power = [F, A, n](double a, double b) { return std::pow(F / A, n) * (std::pow(b, n + 1) - std::pow(a, n + 1)) / (n + 1); };
    double u = 0;
    auto overlap = [z, H](double lo, double hi, double *a, double *b) {
      *a = std::max(z, lo), *b = std::min(H, hi);
      return *b > *a;
    };
    double a, b;
    if (overlap(0, zCap, &a, &b)) u += newtonian(eta0 * fmax, a, b);
    if (overlap(zCap, zMin, &a, &b)) u += power(a, b);
    if (overlap(zMin, PETSC_MAX_REAL, &a, &b)) u += newtonian(eta0 * fmin, a, b);
    return u;
  }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscReal uL2, pL2;
    PetscFunctionBeginUser;
    // The pressure is constant (periodic, force along x): its mean is removed, so p = 0.
    PetscCall(state.stokes->errorNorms([this](const double x[2], double u[2], double *p) { u[0] = velocity(x[1]), u[1] = 0, *p = 0; }, &uL2, &pL2));
    out.set("u_L2", uL2);
    out.set("p_L2", pL2);
    out.set("u_max_exact", velocity(0.5 * height_));
    PetscFunctionReturn(0);
  }

private:
  // The regularised law's shear stress at shear rate g (e_II = g / 2, e = sqrt(e_II^2 + e_min^2),
  // f = (e / e_ref)^(1/n - 1) clipped to [eta_min, eta_max] / eta), increasing in g, and its
  // inverse by bisection.
  double shearStress(double g) const {
    const Material &m = materials_[0];
    double f = std::pow(std::sqrt(0.25 * g * g + m.strainRateMin * m.strainRateMin) / m.strainRateRef, 1 / m.stressExponent - 1);
    if (m.etaMax > 0) f = std::min(f, m.etaMax / m.eta);
    if (m.etaMin > 0) f = std::max(f, m.etaMin / m.eta);
    return m.etaS * f * g;
  }
  double shearRate(double s) const {
    double lo = 0, hi = 1;
    while (shearStress(hi) < s) hi *= 2;
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (shearStress(mid) < s ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  // u(z) = integral from z to h/2 of the rate at stress F zeta: 5-point Gauss-Legendre on 4000
  // intervals, read by cubic Hermite interpolation with u'(z) = -rate(F z).
  double tabulatedVelocity(double z) const {
    const int N = 4000;
    const double H = 0.5 * height_, h = H / N;
    if (table_.empty()) {
      static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0, 0.5384693101056831, 0.9061798459386640};
      static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
      table_.assign(N + 1, 0.0), slope_.assign(N + 1, 0.0);
      for (int i = N; i >= 0; --i) {
        slope_[i] = -shearRate(force_ * i * h);
        if (i == N) continue;
        double sum = 0;
        for (int q = 0; q < 5; ++q) sum += gw[q] * shearRate(force_ * (i + 0.5 + 0.5 * gx[q]) * h);
        table_[i] = table_[i + 1] + 0.5 * h * sum;
      }
    }
    const int i = std::min(N - 1, (int)(z / h));
    const double t = z / h - i, t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * table_[i] + (t3 - 2 * t2 + t) * h * slope_[i] + (-2 * t3 + 3 * t2) * table_[i + 1] + (t3 - t2) * h * slope_[i + 1];
  }

  mutable std::vector<double> table_, slope_;  // the regularised profile, made on first use
  PetscReal force_ = 1, height_ = 1, length_ = 0.25;
  MaterialTable materials_;
};

} // namespace
LAMINA_REGISTER_SCENE(ChannelScene, "channel", "Body-force driven channel flow: power-law closed form");
} // namespace lamina
