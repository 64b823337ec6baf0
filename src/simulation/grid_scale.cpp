#include "lamina/grid_scale.hpp"

#include <cmath>

#include "lamina/archive.hpp"
#include "lamina/mesh.hpp"
#include "lamina/particles.hpp"
#include "lamina/rheology.hpp"
#include "lamina/summary.hpp"

namespace lamina {

PetscErrorCode GridScaleMonitor::measure(const Mesh &mesh, const Particles &particles, const std::function<const Material &(PetscInt)> &materials,
                                         const PetscScalar *velocityLocal, PetscInt step) {
  PetscFunctionBeginUser;
  if (!active_) PetscFunctionReturn(0);
  const PetscInt order = mesh.order(), dofs = mesh.nodalDofs();
  const int dim = mesh.dim(), up = dim - 1;  // the vertical velocity component
  PetscInt *material;
  PetscCall(particles.get(Particles::kMaterial, &material));
  // Sums of (second difference of the vertical velocity)^2, of its square and of |v|^2 over the
  // nodes of layered elements (each element takes its node rows and columns but the last, so no
  // node counts twice). The differences run along x, and in 3-D along y too where both
  // neighbours exist.
  double local[3] = {0, 0, 0};
  struct {
    double value;
    int rank;
  } best = {-1, 0}, globalBest;
  double where[3] = {0, 0, 0};
  auto vel = [&](PetscInt i, PetscInt j, PetscInt l, int c) { return PetscRealPart(velocityLocal[dofs * mesh.localNodeIndex(i, j, l) + c]); };
  const PetscInt lastY = mesh.nodes(1) - 1;
  mesh.forOwnedElements([&](const PetscInt e[3]) {
    PetscInt n;
    const PetscInt *points = particles.elementPoints(e[0], e[1], &n, e[2]);
    bool layered = false;
    for (PetscInt k = 0; k < n && !layered; ++k) layered = materials(material[points[k]]).layered();
    if (!layered) return;
    for (PetscInt c = 0; c < (dim == 3 ? order : 1); ++c)
      for (PetscInt a = 0; a < order; ++a)  // (the 2-D order of the sums)
        for (PetscInt b = 0; b < order; ++b) {
          const PetscInt i = order * e[0] + a, j = order * e[1] + b, l = order * e[2] + c;
          if (i == 0 && !mesh.periodicX()) continue;  // no left neighbour at a wall
          const double vz = vel(i, j, l, up);
          double d = vel(i - 1, j, l, up) - 2 * vz + vel(i + 1, j, l, up), dd = d * d, speed = 0;
          if (dim == 3 && j > 0 && j < lastY) {
            const double dy = vel(i, j - 1, l, up) - 2 * vz + vel(i, j + 1, l, up);
            dd += dy * dy;
            d = std::sqrt(dd);
          }
          for (int k = 0; k < dim; ++k) speed += vel(i, j, l, k) * vel(i, j, l, k);
          local[0] += dd, local[1] += vz * vz, local[2] += speed;
          if (std::fabs(d) > best.value) {
            best.value = std::fabs(d);
            const double *x = mesh.nodeCoordinates(mesh.localNodeIndex(i, j, l));
            for (int k = 0; k < dim; ++k) where[k] = x[k];
          }
        }
  });
  PetscCall(particles.restore(Particles::kMaterial, &material));
  double global[3];
  PetscCallMPI(MPIU_Allreduce(local, global, 3, MPI_DOUBLE, MPI_SUM, mesh.comm()));
  PetscCallMPI(MPI_Comm_rank(mesh.comm(), &best.rank));
  PetscCallMPI(MPIU_Allreduce(&best, &globalBest, 1, MPI_DOUBLE_INT, MPI_MAXLOC, mesh.comm()));
  PetscCallMPI(MPI_Bcast(where, 3, MPI_DOUBLE, globalBest.rank, mesh.comm()));
  // Relative to v_y itself, so a smooth fold growing at any rate keeps R = (k dx)^2. A v_y at
  // round-off of the flow (a symmetric, unperturbed layer) has no meaningful roughness.
  const double R = global[1] > 1e-16 * global[2] ? std::sqrt(global[0] / global[1]) : 0.0;
  const double previous = roughness_.empty() ? 0.0 : roughness_.back();
  roughness_.push_back(R);
  if (!(previous > 0 && R > kStepGrowth * previous)) {  // the growing run ends: a new one may start here
    runStart_ = R;
    warned_ = false;
    PetscFunctionReturn(0);
  }
  if (warned_ || R <= kTotalGrowth * runStart_ || R <= kRough) PetscFunctionReturn(0);
  warned_ = true;
  warnings_.push_back({step, where[0], where[1], where[2]});
  char at[96];
  if (dim == 3) PetscCall(PetscSNPrintf(at, sizeof at, "x = %.4g, y = %.4g, z = %.4g", where[0], where[1], where[2]));
  else PetscCall(PetscSNPrintf(at, sizeof at, "x = %.4g, y = %.4g", where[0], where[1]));
  PetscCall(PetscPrintf(mesh.comm(),
                        "lamina: warning: step %" PetscInt_FMT ": grid-scale growth in the layered material: the velocity roughness grew %.0fx in %" PetscInt_FMT
                        " steps (each > %.0f%%), now %.3g, largest at %s; results depend on the mesh (doc/user-guide.md, \"Grid-scale growth\")\n",
                        step, R / runStart_, runLength(), 100 * (kStepGrowth - 1), R, at));
  PetscFunctionReturn(0);
}

PetscInt GridScaleMonitor::runLength() const {
  PetscInt n = 0;
  for (size_t k = roughness_.size() - 1; k > 0 && roughness_[k] > kStepGrowth * roughness_[k - 1]; --k) ++n;
  return n;
}

PetscErrorCode GridScaleMonitor::diagnostics(JsonObject &out) const {
  PetscFunctionBeginUser;
  if (!active_) PetscFunctionReturn(0);
  out.set("roughness", roughness_);
  std::vector<double> steps, x, y;
  for (const GridScaleWarning &w : warnings_) steps.push_back((double)w.step), x.push_back(w.x), y.push_back(w.y);
  JsonObject warnings;
  warnings.set("step", steps);
  warnings.set("x", x);
  warnings.set("y", y);
  out.set("grid_scale_warnings", warnings);
  PetscFunctionReturn(0);
}

PetscErrorCode GridScaleMonitor::archive(Archive &ar) {
  PetscFunctionBeginUser;
  if (!active_) PetscFunctionReturn(0);
  PetscCall(ar.reals("grid_scale/roughness", &roughness_));
  PetscCall(ar.real("grid_scale/run_start", &runStart_));
  PetscCall(ar.flag("grid_scale/warned", &warned_));
  std::vector<double> flat;
  for (const GridScaleWarning &w : warnings_) flat.insert(flat.end(), {(double)w.step, w.x, w.y});
  PetscCall(ar.reals("grid_scale/warnings", &flat));
  warnings_.clear();
  for (size_t k = 0; k + 2 < flat.size(); k += 3) warnings_.push_back({(PetscInt)flat[k], flat[k + 1], flat[k + 2]});
  PetscFunctionReturn(0);
}

// The load the material's layering carries before its step loses stiffness (see the header).
static double criticalLoad(const Material &m, double thickness, bool jaumann) {
  const double muS = m.layerShearModulus();
  rheology::LayerModuli moduli{m.mu, muS, 0, INFINITY};
  if (m.coupleStresses() && m.spinConstraint != SpinConstraint::Viscous) {
    moduli.bending = (m.mu - muS) * m.thickness * m.thickness / 3;  // (mu - mu_s) t^2 / 3 (eq. C.7)
    if (m.spinConstraint == SpinConstraint::Maxwell) moduli.penaltyModulus = m.penalty * muS;
  }
  return rheology::clampedLayerCriticalLoad(moduli, thickness, jaumann, nullptr);
}

PetscErrorCode ElasticLoadMonitor::measure(const Particles &particles, const std::function<const Material &(PetscInt)> &materials,
                                           const std::function<double(PetscInt)> &thickness, PetscInt step) {
  PetscFunctionBeginUser;
  if (!active_) PetscFunctionReturn(0);
  const MPI_Comm comm = particles.mesh().comm();
  static const double up[2] = {0, 1};  // layering without a director field: horizontal
  double *stress, *director = nullptr, *pos;
  PetscInt *material;
  PetscCall(particles.get(Particles::kStress, &stress));
  if (particles.hasField(Particles::kDirector)) PetscCall(particles.get(Particles::kDirector, &director));
  PetscCall(particles.get(Particles::kPosition, &pos));
  PetscCall(particles.get(Particles::kMaterial, &material));
  struct {
    double value;
    int rank;
  } best = {0, 0}, globalBest;
  double where[2] = {0, 0};
  std::vector<double> critical;  // per material, computed once per step (the thickness changes)
  for (PetscInt k = 0, n = particles.localCount(); k < n; ++k) {
    const Material &m = materials(material[k]);
    if (!m.layered() || !m.elastic()) continue;
    if ((PetscInt)critical.size() <= material[k]) critical.resize(material[k] + 1, -1);
    double &Pc = critical[material[k]];
    if (Pc < 0) Pc = criticalLoad(m, thickness(material[k]), jaumann_);
    const double ratio = rheology::layerCompression(&stress[3 * k], director ? &director[2 * k] : up) / Pc;
    if (ratio > best.value) best.value = ratio, where[0] = pos[2 * k], where[1] = pos[2 * k + 1];
  }
  PetscCall(particles.restore(Particles::kStress, &stress));
  if (director) PetscCall(particles.restore(Particles::kDirector, &director));
  PetscCall(particles.restore(Particles::kPosition, &pos));
  PetscCall(particles.restore(Particles::kMaterial, &material));
  PetscCallMPI(MPI_Comm_rank(comm, &best.rank));
  PetscCallMPI(MPIU_Allreduce(&best, &globalBest, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm));
  PetscCallMPI(MPI_Bcast(where, 2, MPI_DOUBLE, globalBest.rank, comm));
  ratio_.push_back(globalBest.value);
  if (buckling_.step >= 0 || globalBest.value <= 1) PetscFunctionReturn(0);
  buckling_ = {step, globalBest.value, where[0], where[1]};
  PetscCall(PetscPrintf(comm,
                        "lamina: warning: step %" PetscInt_FMT ": elastic internal buckling in the layered material: the layer-parallel compression exceeds "
                        "what the layering holds (load ratio %.3g at x = %.4g, y = %.4g); growth rates are unbounded, so results depend on "
                        "the time step and the mesh (doc/user-guide.md, \"Elastic internal buckling\")\n",
                        step, globalBest.value, where[0], where[1]));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticLoadMonitor::diagnostics(JsonObject &out) const {
  PetscFunctionBeginUser;
  if (!active_) PetscFunctionReturn(0);
  out.set("elastic_load_ratio", ratio_);
  JsonObject b;
  b.set("step", (long)buckling_.step);
  b.set("ratio", buckling_.ratio);
  b.set("x", buckling_.x);
  b.set("y", buckling_.y);
  out.set("internal_buckling", b);
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticLoadMonitor::archive(Archive &ar) {
  PetscFunctionBeginUser;
  if (!active_) PetscFunctionReturn(0);
  PetscCall(ar.reals("elastic_load/ratio", &ratio_));
  std::vector<double> b = {(double)buckling_.step, buckling_.ratio, buckling_.x, buckling_.y};
  PetscCall(ar.reals("elastic_load/buckling", &b));
  if (b.size() == 4) buckling_ = {(PetscInt)b[0], b[1], b[2], b[3]};
  PetscFunctionReturn(0);
}

} // namespace lamina
