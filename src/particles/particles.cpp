#include "lamina/particles.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "lamina/archive.hpp"
#include "lamina/element_map.hpp"
#include "lamina/fault.hpp"
#include "lamina/log.hpp"
#include "lamina/options.hpp"

namespace lamina {

Particles::~Particles() { DMDestroy(&swarm_); }

PetscErrorCode Particles::create(const Mesh &mesh, const std::vector<ParticleField> &extra) {
  PetscFunctionBeginUser;
  PetscCheck(!mesh.deformed(), mesh.comm(), PETSC_ERR_ARG_WRONGSTATE, "particles need a tensor-product mesh (this one is deformed)");
  mesh_ = &mesh;
  PetscCall(DMCreate(mesh.comm(), &swarm_));
  PetscCall(DMSetType(swarm_, DMSWARM));
  PetscCall(PetscObjectSetName((PetscObject)swarm_, "particles"));
  PetscCall(DMSetDimension(swarm_, 2));
  // Basic type: DMSwarmMigrate sends each point to the rank in its DMSwarm_rank field, any rank.
  PetscCall(DMSwarmSetType(swarm_, DMSWARM_BASIC));
  PetscCall(DMSwarmInitializeFieldRegister(swarm_));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, kPosition, 2, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, kXi, 2, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, kCell, 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, kMaterial, 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, kWeight, 1, PETSC_REAL));
  for (const ParticleField &f : extra) {
    PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, f.name.c_str(), f.blockSize, f.type));
    extraFields_.push_back(f.name);
  }
  PetscCall(DMSwarmFinalizeFieldRegister(swarm_));
  PetscCall(DMSwarmSetLocalSizes(swarm_, 0, 64));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticleOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  const char *schemes[] = {"rk2", "rk4"};
  PetscInt scheme = advection == AdvectionScheme::RK4 ? 1 : 0;
  PetscOptionsBegin(comm, NULL, "Particle options", NULL);
  PetscCall(LaminaOptionsInt("-particles_per_cell_dim", "Particles per element per direction", NULL, layout.perCellDim, &layout.perCellDim, NULL));
  PetscCall(LaminaOptionsReal("-particles_jitter", "Random displacement of the initial particles (fraction of a sub-cell)", NULL, layout.jitter, &layout.jitter, NULL));
  PetscCall(LaminaOptionsInt("-particles_seed", "Seed of the jitter", NULL, layout.seed, &layout.seed, NULL));
  PetscCall(LaminaOptionsInt("-particles_min", "Refill elements with fewer particles (0: off)", NULL, minimum, &minimum, NULL));
  PetscCall(LaminaOptionsInt("-particles_max", "Thin elements with more particles (0: off)", NULL, maximum, &maximum, NULL));
  PetscCall(LaminaOptionsEList("-advection", "Particle advection scheme", NULL, schemes, 2, schemes[scheme], &scheme, NULL));
  PetscCall(LaminaOptionsBool("-director_fixed", "Freeze the particles' directors (no evolution, paper eq. 1)", NULL, directorFixed, &directorFixed, NULL));
  PetscOptionsEnd();
  advection = scheme == 1 ? AdvectionScheme::RK4 : AdvectionScheme::RK2;
  PetscCall(requireAtLeast(comm, "-particles_per_cell_dim", layout.perCellDim, 1));
  PetscCall(requireAtLeast(comm, "-particles_min", minimum, 0));
  PetscCall(requireAtLeast(comm, "-particles_max", maximum, 0));
  PetscCheck(maximum == 0 || maximum >= minimum, comm, kInputError,
             "options -particles_min/-particles_max: need max >= min, got %" PetscInt_FMT ", %" PetscInt_FMT, minimum, maximum);
  PetscCheck(layout.jitter >= 0 && layout.jitter < 1, comm, kInputError, "option -particles_jitter must lie in [0, 1), got %g", (double)layout.jitter);
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::archive(Archive &ar) {
  PetscFunctionBeginUser;
  const MPI_Comm comm = mesh_->comm();
  PetscMPIInt size, rank;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  ParticleCounts c = counts_;
  PetscCall(ar.integer("particles/counts/initial", &c.initial));
  PetscCall(ar.integer("particles/counts/added", &c.added));
  PetscCall(ar.integer("particles/counts/removed", &c.removed));
  PetscCall(ar.integer("particles/counts/clamped", &c.clamped));
  PetscCall(ar.integer("particles/counts/migrated", &c.migrated));
  // Per-rank counts: the same rank count takes back its own block (bit-identical continuation),
  // any other splits the points evenly and lets relocate() send them to their owners.
  std::vector<long> perRank(size);
  const long mine = (long)localCount();
  PetscCallMPI(MPI_Allgather(&mine, 1, MPI_LONG, perRank.data(), 1, MPI_LONG, comm));
  PetscCall(ar.integers("particles/rank_counts", &perRank));
  PetscInt rows = localCount();
  if (ar.reading()) {
    long total = 0;
    for (long n : perRank) total += n;
    rows = (PetscInt)perRank.size() == size ? (PetscInt)perRank[rank] : (PetscInt)(total / size + (rank < total % size ? 1 : 0));
    PetscCall(DMSwarmSetLocalSizes(swarm_, rows, 64));
  }
  std::vector<std::string> names = {kPosition, kXi, kCell, kMaterial, kWeight};
  names.insert(names.end(), extraFields_.begin(), extraFields_.end());
  for (const std::string &name : names) {
    PetscInt bs;
    PetscDataType type;
    void *data;
    PetscCall(DMSwarmGetField(swarm_, name.c_str(), &bs, &type, &data));
    std::vector<double> values(rows * bs);
    for (PetscInt k = 0; !ar.reading() && k < rows * bs; ++k)
      values[k] = type == PETSC_INT ? (double)((PetscInt *)data)[k] : ((PetscReal *)data)[k];
    PetscCall(ar.block("particles/" + name, bs, rows, &values));
    if (ar.reading() && type == PETSC_INT) {  // an element or material id: a small non-negative integer
      int bad = 0;
      for (PetscInt k = 0; k < rows * bs && !bad; ++k) bad = !(values[k] >= 0 && values[k] < PETSC_MAX_INT && values[k] == std::floor(values[k]));
      PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, comm));
      PetscCheck(!bad, comm, kInputError, "checkpoint: dataset 'particles/%s' holds a value that is not a valid id", name.c_str());
    }
    for (PetscInt k = 0; ar.reading() && k < rows * bs; ++k) {
      if (type == PETSC_INT) ((PetscInt *)data)[k] = (PetscInt)values[k];
      else ((PetscReal *)data)[k] = values[k];
    }
    PetscCall(DMSwarmRestoreField(swarm_, name.c_str(), &bs, &type, &data));
  }
  if (ar.reading()) {
    counts_ = c;
    PetscCall(relocate(0));
    counts_ = c;  // moving the points onto this run's ranks is not part of the physics
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::requireMaterialsBelow(PetscInt count) const {
  PetscFunctionBeginUser;
  const PetscInt *material;
  PetscCall(DMSwarmGetField(swarm_, kMaterial, NULL, NULL, (void **)&material));
  PetscInt largest = -1;
  for (PetscInt k = 0; k < localCount(); ++k) largest = std::max(largest, material[k]);
  PetscCall(DMSwarmRestoreField(swarm_, kMaterial, NULL, NULL, (void **)&material));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &largest, 1, MPIU_INT, MPI_MAX, mesh_->comm()));
  PetscCheck(largest < count, mesh_->comm(), kInputError, "checkpoint: a particle has material %" PetscInt_FMT ", the scene has %" PetscInt_FMT " materials",
             largest, count);
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::checkFinite(PetscInt step) const {
  PetscFunctionBeginUser;
  std::vector<std::string> names = {kPosition, kXi, kWeight};
  names.insert(names.end(), extraFields_.begin(), extraFields_.end());
  int bad = -1;  // the first field holding a non-finite value
  for (size_t f = 0; f < names.size() && bad < 0; ++f) {
    PetscInt bs;
    PetscDataType type;
    void *data;
    PetscCall(DMSwarmGetField(swarm_, names[f].c_str(), &bs, &type, &data));
    if (type == PETSC_REAL)
      for (PetscInt k = 0; k < localCount() * bs; ++k)
        if (!std::isfinite(((PetscReal *)data)[k])) {
          bad = (int)f;
          break;
        }
    PetscCall(DMSwarmRestoreField(swarm_, names[f].c_str(), &bs, &type, &data));
  }
  int first = bad < 0 ? (int)names.size() : bad, global;
  PetscCallMPI(MPI_Allreduce(&first, &global, 1, MPI_INT, MPI_MIN, mesh_->comm()));
  PetscCheck(global == (int)names.size(), mesh_->comm(), PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT ": particle field '%s' holds NaN or Inf", step,
             names[global].c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  PetscInt n;
  PetscCall(globalCount(&n));
  PetscCall(PetscViewerASCIIPrintf(viewer, "particles: %" PetscInt_FMT " points, %zu scene fields%s\n", n, extraFields_.size(),
                                   directorFrozen_ ? ", directors frozen" : ""));
  PetscFunctionReturn(0);
}

bool Particles::hasField(const std::string &name) const {
  return std::find(extraFields_.begin(), extraFields_.end(), name) != extraFields_.end();
}

PetscInt Particles::localCount() const {
  PetscInt n = 0;
  DMSwarmGetLocalSize(swarm_, &n);
  return n;
}

PetscErrorCode Particles::globalCount(PetscInt *n) const {
  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetSize(swarm_, n));
  PetscFunctionReturn(0);
}

// Reference point -> physical point on the tensor-product element.
static void toPhysical(const Mesh &m, PetscInt ei, PetscInt ej, const double xi[2], double x[2]) {
  x[0] = m.lineX(ei) + 0.5 * (1 + xi[0]) * m.elementWidth(ei);
  x[1] = m.lineY(ej) + 0.5 * (1 + xi[1]) * m.elementHeight(ej);
}

PetscErrorCode Particles::populate(const ParticleLayout &layout) {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const PetscInt p = layout.perCellDim, n = m.ownedElements() * p * p;
  PetscCall(DMSwarmSetLocalSizes(swarm_, n, 64));
  double *pos;
  PetscInt *material;
  PetscCall(get(kPosition, &pos));
  PetscCall(get(kMaterial, &material));
  PetscInt k = 0;
  for (PetscInt ej = m.ey0(); ej < m.ey1(); ++ej)
    for (PetscInt ei = m.ex0(); ei < m.ex1(); ++ei) {
      // Seeded by the global element index: the layout does not depend on the rank count.
      std::mt19937_64 rng((std::uint64_t)layout.seed * 1000003u + (std::uint64_t)(ei + m.mx() * ej));
      std::uniform_real_distribution<double> jitter(-1.0, 1.0);
      for (PetscInt b = 0; b < p; ++b)
        for (PetscInt a = 0; a < p; ++a, ++k) {
          double xi[2] = {-1 + (2 * a + 1.0) / p, -1 + (2 * b + 1.0) / p};
          if (layout.jitter > 0) {
            const double dx = jitter(rng), dy = jitter(rng);
            xi[0] += layout.jitter * dx / p;
            xi[1] += layout.jitter * dy / p;
          }
          toPhysical(m, ei, ej, xi, &pos[2 * k]);
          material[k] = 0;
        }
    }
  PetscCall(restore(kPosition, &pos));
  PetscCall(restore(kMaterial, &material));
  PetscCall(globalCount(&counts_.initial));
  PetscCall(relocate(0));
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::relocate(PetscInt step) {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  PetscCall(PetscLogEventBegin(logEvents().migrate, 0, 0, 0, 0));
  const Box &box = m.box();
  PetscInt n = localCount(), clamped = 0, leaving = 0;
  PetscMPIInt me;
  PetscCallMPI(MPI_Comm_rank(m.comm(), &me));
  double *pos, *xi;
  PetscInt *cell, *rank;
  PetscCall(get(kPosition, &pos));
  PetscCall(get(kXi, &xi));
  PetscCall(get(kCell, &cell));
  PetscCall(get(DMSwarmField_rank, &rank));
  for (PetscInt k = 0; k < n; ++k) {
    double *x = &pos[2 * k];
    // A closed wall cannot be crossed; a point pushed through it by the time integrator is put
    // back on the wall and counted (reported as particles_clamped).
    bool moved = false;
    if (!m.periodicX()) {
      if (x[0] < box.x0) x[0] = box.x0, moved = true;
      if (x[0] > box.x1) x[0] = box.x1, moved = true;
    }
    if (x[1] < box.y0) x[1] = box.y0, moved = true;
    if (x[1] > box.y1) x[1] = box.y1, moved = true;
    clamped += moved;
    PetscInt ei, ej;
    m.locate(x, &ei, &ej, &xi[2 * k]);
    cell[k] = ei + m.mx() * ej;
    rank[k] = m.elementOwner(ei, ej);
    leaving += rank[k] != me;
  }
  PetscCall(restore(kPosition, &pos));
  PetscCall(restore(kXi, &xi));
  PetscCall(restore(kCell, &cell));
  PetscCall(restore(DMSwarmField_rank, &rank));
  PetscCall(faultPoint(m.comm(), "migration"));
  PetscCall(DMSwarmMigrate(swarm_, PETSC_TRUE));
  PetscInt total, local[2] = {clamped, leaving}, global[2];
  PetscCall(MPIU_Allreduce(local, global, 2, MPIU_INT, MPI_SUM, m.comm()));
  counts_.clamped += global[0];
  counts_.migrated += global[1];
  PetscCall(globalCount(&total));
  PetscCheck(total == counts_.expected(), m.comm(), PETSC_ERR_PLIB,
             "step %" PetscInt_FMT ": %" PetscInt_FMT " particles lost in migration (%" PetscInt_FMT " expected, %" PetscInt_FMT " present)",
             step, counts_.expected() - total, counts_.expected(), total);
  PetscCall(PetscLogEventEnd(logEvents().migrate, 0, 0, 0, 0));
  PetscCall(sortAndWeigh());
  PetscFunctionReturn(0);
}

// Counting sort of the local points by owned element, then the quadrature weights.
PetscErrorCode Particles::sortAndWeigh() {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const PetscInt n = localCount(), ne = m.ownedElements();
  PetscInt *cell;
  PetscCall(get(kCell, &cell));
  cellStart_.assign(ne + 1, 0);
  std::vector<PetscInt> local(n);
  for (PetscInt k = 0; k < n; ++k) {
    const PetscInt ei = cell[k] % m.mx(), ej = cell[k] / m.mx();
    PetscCheck(m.ownsElement(ei, ej), m.comm(), PETSC_ERR_PLIB, "a particle arrived on a rank that does not own its element");
    local[k] = m.cellLocalIndex(ei, ej);
    ++cellStart_[local[k] + 1];
  }
  PetscCall(restore(kCell, &cell));
  for (PetscInt e = 0; e < ne; ++e) cellStart_[e + 1] += cellStart_[e];
  order_.resize(n);
  std::vector<PetscInt> fill(cellStart_.begin(), cellStart_.end() - 1);
  for (PetscInt k = 0; k < n; ++k) order_[fill[local[k]]++] = k;
  PetscCall(computeWeights());
  PetscFunctionReturn(0);
}

// Moment-correcting weights (after the idea of Ellipsis/Underworld): the weights closest to
// equal (least squares) that integrate 1, xi and eta exactly on the reference square; they sum
// to the element area and integrate linear functions exactly on rectangular elements. With fewer
// than 3 points, collinear points or a negative weight the element falls back to equal weights
// (area exact), counted in WeightReport::fallbacks. Derivation: doc/theory.md.
PetscErrorCode Particles::computeWeights() {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  PetscCall(PetscLogEventBegin(logEvents().weights, 0, 0, 0, 0));
  double *xi, *w, *pos;
  PetscCall(get(kXi, &xi));
  PetscCall(get(kWeight, &w));
  PetscCall(get(kPosition, &pos));
  WeightReport r;
  r.minPerElement = PETSC_MAX_INT;
  for (PetscInt ej = m.ey0(); ej < m.ey1(); ++ej)
    for (PetscInt ei = m.ex0(); ei < m.ex1(); ++ei) {
      PetscInt n;
      const PetscInt *pts = elementPoints(ei, ej, &n);
      r.minPerElement = std::min(r.minPerElement, n);
      r.maxPerElement = std::max(r.maxPerElement, n);
      if (n == 0) continue;
      const double area = m.elementWidth(ei) * m.elementHeight(ej), w0 = 4.0 / n;
      // M = A A^T with A = [1; xi; eta]; rhs = b - A w0 with b = (4, 0, 0).
      double M[3][3] = {{0}}, rhs[3] = {4, 0, 0};
      for (PetscInt q = 0; q < n; ++q) {
        const double a[3] = {1, xi[2 * pts[q]], xi[2 * pts[q] + 1]};
        for (int i = 0; i < 3; ++i) {
          rhs[i] -= a[i] * w0;
          for (int j = 0; j < 3; ++j) M[i][j] += a[i] * a[j];
        }
      }
      const double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                         M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                         M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
      bool ok = n >= 3 && std::fabs(det) > 1e-12 * n * n * n;
      double lambda[3] = {0, 0, 0};
      if (ok) {  // Cramer's rule on the symmetric 3 x 3 system
        for (int c = 0; c < 3; ++c) {
          double Mc[3][3];
          std::memcpy(Mc, M, sizeof M);
          for (int i = 0; i < 3; ++i) Mc[i][c] = rhs[i];
          lambda[c] = (Mc[0][0] * (Mc[1][1] * Mc[2][2] - Mc[1][2] * Mc[2][1]) -
                       Mc[0][1] * (Mc[1][0] * Mc[2][2] - Mc[1][2] * Mc[2][0]) +
                       Mc[0][2] * (Mc[1][0] * Mc[2][1] - Mc[1][1] * Mc[2][0])) / det;
        }
        for (PetscInt q = 0; q < n && ok; ++q)
          ok = w0 + lambda[0] + lambda[1] * xi[2 * pts[q]] + lambda[2] * xi[2 * pts[q] + 1] > 0;
      }
      if (!ok) {
        lambda[0] = lambda[1] = lambda[2] = 0;
        ++r.fallbacks;
      }
      double sum = 0, mx = 0, my = 0;
      for (PetscInt q = 0; q < n; ++q) {
        const PetscInt k = pts[q];
        w[k] = (w0 + lambda[0] + lambda[1] * xi[2 * k] + lambda[2] * xi[2 * k + 1]) * area / 4;
        sum += w[k];
        mx += w[k] * pos[2 * k];
        my += w[k] * pos[2 * k + 1];
      }
      const double cx = m.lineX(ei) + 0.5 * m.elementWidth(ei), cy = m.lineY(ej) + 0.5 * m.elementHeight(ej);
      const double h = std::max(m.elementWidth(ei), m.elementHeight(ej));
      r.areaError = std::max(r.areaError, std::fabs(sum - area) / area);
      if (ok) r.momentError = std::max(r.momentError, std::max(std::fabs(mx - area * cx), std::fabs(my - area * cy)) / (area * h));
    }
  PetscCall(restore(kXi, &xi));
  PetscCall(restore(kWeight, &w));
  PetscCall(restore(kPosition, &pos));
  double local[3] = {r.areaError, r.momentError, (double)r.maxPerElement}, global[3];
  PetscCall(MPIU_Allreduce(local, global, 3, MPI_DOUBLE, MPI_MAX, m.comm()));
  PetscInt counts[2] = {r.fallbacks, -r.minPerElement}, gcounts[2];
  PetscCall(MPIU_Allreduce(&counts[0], &gcounts[0], 1, MPIU_INT, MPI_SUM, m.comm()));
  PetscCall(MPIU_Allreduce(&counts[1], &gcounts[1], 1, MPIU_INT, MPI_MAX, m.comm()));
  weightReport_ = {global[0], global[1], gcounts[0], -gcounts[1], (PetscInt)global[2]};
  PetscCall(PetscLogEventEnd(logEvents().weights, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

bool Particles::interpolate(const PetscScalar *localVelocity, const double x[2], double v[2], double (*L)[2], double *rotationGradient) const {
  return interpolateVelocity(*mesh_, localVelocity, x, v, L, rotationGradient);
}

bool interpolateVelocity(const Mesh &m, const PetscScalar *localVelocity, const double x[2], double v[2], double (*L)[2], double *rotationGradient) {
  const Box &box = m.box();
  double p[2] = {x[0], x[1]}, xi[2];
  if (!m.periodicX()) p[0] = std::min(std::max(p[0], box.x0), box.x1);
  p[1] = std::min(std::max(p[1], box.y0), box.y1);
  PetscInt ei, ej;
  m.locate(p, &ei, &ej, xi);
  ei = m.haloElementX(ei);
  if (!m.elementInHalo(ei, ej)) return false;
  PetscInt nodes[kMaxElementNodes];
  double X[kMaxElementNodes][2], vel[kMaxElementNodes][2];
  m.elementGeometry(ei, ej, nodes, X);
  const int nen = m.element().nodesPerElement();
  const PetscInt dofs = m.nodalDofs();
  for (int a = 0; a < nen; ++a)
    for (int d = 0; d < 2; ++d) vel[a][d] = PetscRealPart(localVelocity[dofs * nodes[a] + d]);
  if (!L && !rotationGradient) {  // the shape functions alone
    double N[kMaxElementNodes], dN[kMaxElementNodes][2];
    m.element().shape(xi, N, dN);
    v[0] = v[1] = 0;
    for (int a = 0; a < nen; ++a)
      for (int d = 0; d < 2; ++d) v[d] += N[a] * vel[a][d];
    return true;
  }
  // The gradients through the one element map (kernels::mapPoint), as the assembly's.
  kernels::PointGeometry g;
  kernels::mapPoint(m.element(), X, xi, g);
  v[0] = v[1] = 0;
  for (int a = 0; a < nen; ++a)
    for (int d = 0; d < 2; ++d) v[d] += g.N[a] * vel[a][d];
  if (L) kernels::velocityGradient(g, nen, vel, L);
  if (rotationGradient) {  // grad phi3, the rotation dof (couple stresses)
    double phi[kMaxElementNodes];
    for (int a = 0; a < nen; ++a) phi[a] = PetscRealPart(localVelocity[dofs * nodes[a] + m.layout().rotationComponent()]);
    kernels::scalarGradient(g, nen, phi, rotationGradient);
  }
  return true;
}

// One explicit Runge-Kutta step of positions and (optionally) material normals through a frozen
// velocity field. Stages: RK2 = midpoint, RK4 = classical.
RungeKutta rungeKutta(AdvectionScheme scheme) {
  static const double a2[2] = {0, 0.5}, b2[2] = {0, 1}, a4[4] = {0, 0.5, 0.5, 1}, b4[4] = {1. / 6, 1. / 3, 1. / 3, 1. / 6};
  return scheme == AdvectionScheme::RK2 ? RungeKutta{2, a2, b2} : RungeKutta{4, a4, b4};
}

PetscErrorCode Particles::move(const PetscScalar *localVelocity, const AdvanceStep &move, PetscInt step, const CarriedRate &carried) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(logEvents().advect, 0, 0, 0, 0));
  const PetscInt n = localCount();
  const bool director = hasField(kDirector) && !directorFrozen_ && carried.rate, split = move.stage != AdvanceStage::Whole;
  double *pos, *dir = nullptr, *startPos = nullptr, *startDir = nullptr;
  PetscCall(get(kPosition, &pos));
  if (director) PetscCall(get(kDirector, &dir));
  if (split) {
    PetscCheck(hasField(kStartPosition) && (!director || hasField(kStartDirector)), mesh_->comm(), PETSC_ERR_PLIB, "a split step needs the start fields");
    PetscCall(get(kStartPosition, &startPos));
    if (director) PetscCall(get(kStartDirector, &startDir));
  }
  const double dt = move.dt;
  const RungeKutta rk = rungeKutta(move.scheme);
  PetscInt failed = 0;
  for (PetscInt k = 0; k < n && !failed; ++k) {
    double *x = &pos[2 * k], *m = director ? &dir[2 * k] : nullptr;
    if (move.stage == AdvanceStage::Corrector) {  // from the start, with the midpoint's velocity
      double L[2][2], v[2], mdot[2];
      if (!interpolate(localVelocity, x, v, director ? L : nullptr)) {
        failed = 1;
        break;
      }
      x[0] = startPos[2 * k] + dt * v[0], x[1] = startPos[2 * k + 1] + dt * v[1];
      if (director) {
        carried.rate(L, m, mdot);
        m[0] = startDir[2 * k] + dt * mdot[0], m[1] = startDir[2 * k + 1] + dt * mdot[1];
      }
    } else {
      if (move.stage == AdvanceStage::Predictor) {
        startPos[2 * k] = x[0], startPos[2 * k + 1] = x[1];
        if (director) startDir[2 * k] = m[0], startDir[2 * k + 1] = m[1];
      }
      double kx[2] = {0, 0}, km[2] = {0, 0}, dx[2] = {0, 0}, dm[2] = {0, 0};
      for (int s = 0; s < rk.stages && !failed; ++s) {
        // Stage point from the previous stage's slope (a[s] = 0 for the first stage).
        const double y[2] = {x[0] + rk.a[s] * dt * kx[0], x[1] + rk.a[s] * dt * kx[1]};
        double L[2][2], v[2];
        if (!interpolate(localVelocity, y, v, director ? L : nullptr)) {
          failed = 1;
          break;
        }
        kx[0] = v[0], kx[1] = v[1];
        dx[0] += rk.b[s] * dt * kx[0], dx[1] += rk.b[s] * dt * kx[1];
        if (director) {
          const double ym[2] = {m[0] + rk.a[s] * dt * km[0], m[1] + rk.a[s] * dt * km[1]};
          carried.rate(L, ym, km);
          dm[0] += rk.b[s] * dt * km[0], dm[1] += rk.b[s] * dt * km[1];
        }
      }
      if (failed) break;
      x[0] += dx[0], x[1] += dx[1];
      if (director) m[0] += dm[0], m[1] += dm[1];
    }
    if (director && carried.finish) carried.finish(m);
  }
  PetscCall(restore(kPosition, &pos));
  if (director) PetscCall(restore(kDirector, &dir));
  if (startPos) PetscCall(restore(kStartPosition, &startPos));
  if (startDir) PetscCall(restore(kStartDirector, &startDir));
  PetscInt anyFailed;
  PetscCall(MPIU_Allreduce(&failed, &anyFailed, 1, MPIU_INT, MPI_MAX, mesh_->comm()));
  PetscCheck(!anyFailed, mesh_->comm(), kInputError,
             "step %" PetscInt_FMT ": a particle moved more than one element in one time step; lower -courant or -dt", step);
  PetscCall(PetscLogEventEnd(logEvents().advect, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::assignMaterial(const std::function<PetscInt(const double x[2])> &materialAt) {
  PetscFunctionBeginUser;
  double *pos;
  PetscInt *material;
  PetscCall(get(kPosition, &pos));
  PetscCall(get(kMaterial, &material));
  for (PetscInt k = 0; k < localCount(); ++k) material[k] = materialAt(&pos[2 * k]);
  PetscCall(restore(kPosition, &pos));
  PetscCall(restore(kMaterial, &material));
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::assignDirector(const std::function<void(const double x[2], double n[2])> &directorAt) {
  PetscFunctionBeginUser;
  double *pos, *n;
  PetscCall(get(kPosition, &pos));
  PetscCall(get(kDirector, &n));
  for (PetscInt k = 0; k < localCount(); ++k) directorAt(&pos[2 * k], &n[2 * k]);
  PetscCall(restore(kPosition, &pos));
  PetscCall(restore(kDirector, &n));
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::removeWhere(const std::function<bool(const double x[2])> &drop, PetscInt step) {
  PetscFunctionBeginUser;
  double *pos;
  PetscCall(get(kPosition, &pos));
  std::vector<PetscInt> victims;
  for (PetscInt k = localCount() - 1; k >= 0; --k)
    if (drop(&pos[2 * k])) victims.push_back(k);  // descending: see controlPopulation
  PetscCall(restore(kPosition, &pos));
  for (PetscInt k : victims) PetscCall(DMSwarmRemovePointAtIndex(swarm_, k));
  PetscInt n = (PetscInt)victims.size(), total;
  PetscCall(MPIU_Allreduce(&n, &total, 1, MPIU_INT, MPI_SUM, mesh_->comm()));
  counts_.removed += total;
  PetscCall(relocate(step));
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::controlPopulation(PetscInt minimum, PetscInt maximum, PetscInt step) {
  PetscFunctionBeginUser;
  if (minimum <= 0 && maximum <= 0) PetscFunctionReturn(0);
  const Mesh &m = *mesh_;
  PetscCall(PetscLogEventBegin(logEvents().population, 0, 0, 0, 0));
  struct NewPoint {
    PetscInt source;
    double x[2];
  };
  std::vector<NewPoint> added;
  std::vector<PetscInt> removed;
  double *pos;
  PetscCall(get(kPosition, &pos));
  auto dist2 = [&](PetscInt k, const double *x) {
    return (pos[2 * k] - x[0]) * (pos[2 * k] - x[0]) + (pos[2 * k + 1] - x[1]) * (pos[2 * k + 1] - x[1]);
  };
  PetscInt orphan = -1;
  for (PetscInt ej = m.ey0(); ej < m.ey1() && orphan < 0; ++ej)
    for (PetscInt ei = m.ex0(); ei < m.ex1() && orphan < 0; ++ei) {
      PetscInt n;
      const PetscInt *pts = elementPoints(ei, ej, &n);
      if (minimum > 0 && n < minimum) {
        // New points at the centres of the emptiest sub-cells of a q x q grid.
        const PetscInt q = (PetscInt)std::ceil(std::sqrt((double)minimum));
        std::vector<std::pair<PetscInt, PetscInt>> occupancy;  // (points in sub-cell, sub-cell)
        for (PetscInt s = 0; s < q * q; ++s) occupancy.push_back({0, s});
        for (PetscInt t = 0; t < n; ++t) {
          const PetscInt k = pts[t];
          const double fx = (pos[2 * k] - m.lineX(ei)) / m.elementWidth(ei), fy = (pos[2 * k + 1] - m.lineY(ej)) / m.elementHeight(ej);
          const PetscInt sx = std::min<PetscInt>(q - 1, (PetscInt)(fx * q)), sy = std::min<PetscInt>(q - 1, (PetscInt)(fy * q));
          ++occupancy[sx + q * sy].first;
        }
        std::stable_sort(occupancy.begin(), occupancy.end());
        for (PetscInt t = 0; t < minimum - n; ++t) {
          const PetscInt s = occupancy[t % (q * q)].second;
          NewPoint np{-1, {m.lineX(ei) + (s % q + 0.5) / q * m.elementWidth(ei), m.lineY(ej) + (s / q + 0.5) / q * m.elementHeight(ej)}};
          // Copy the nearest point of this element, else of the owned neighbours.
          double best = PETSC_MAX_REAL;
          for (PetscInt dj = -1; dj <= 1; ++dj)
            for (PetscInt di = -1; di <= 1; ++di) {
              if (n > 0 && (di || dj)) continue;
              if (!m.ownsElement(ei + di, ej + dj)) continue;
              PetscInt nn;
              const PetscInt *nb = elementPoints(ei + di, ej + dj, &nn);
              for (PetscInt u = 0; u < nn; ++u)
                if (dist2(nb[u], np.x) < best) best = dist2(nb[u], np.x), np.source = nb[u];
            }
          if (np.source < 0) {
            orphan = ei + m.mx() * ej;
            break;
          }
          added.push_back(np);
        }
      }
      if (maximum > 0 && n > maximum) {
        // Thin the most crowded: repeatedly drop the point closest to another one.
        std::vector<PetscInt> keep(pts, pts + n);
        while ((PetscInt)keep.size() > maximum) {
          size_t worst = 0;
          double worstD = PETSC_MAX_REAL;
          for (size_t a = 0; a < keep.size(); ++a)
            for (size_t b = 0; b < keep.size(); ++b)
              if (a != b && dist2(keep[a], &pos[2 * keep[b]]) < worstD) worstD = dist2(keep[a], &pos[2 * keep[b]]), worst = a;
          removed.push_back(keep[worst]);
          keep.erase(keep.begin() + worst);
        }
      }
    }
  PetscCall(restore(kPosition, &pos));
  PetscInt orphanAny;
  PetscCall(MPIU_Allreduce(&orphan, &orphanAny, 1, MPIU_INT, MPI_MAX, m.comm()));
  PetscCheck(orphanAny < 0, m.comm(), PETSC_ERR_PLIB,
             "step %" PetscInt_FMT ": element %" PetscInt_FMT " and its neighbours on this rank hold no particle to refill it from",
             step, orphanAny);
  const PetscInt first = localCount();
  PetscCall(DMSwarmAddNPoints(swarm_, (PetscInt)added.size()));
  for (size_t a = 0; a < added.size(); ++a) PetscCall(DMSwarmCopyPoint(swarm_, added[a].source, first + (PetscInt)a));
  PetscCall(get(kPosition, &pos));
  for (size_t a = 0; a < added.size(); ++a) pos[2 * (first + a)] = added[a].x[0], pos[2 * (first + a) + 1] = added[a].x[1];
  PetscCall(restore(kPosition, &pos));
  // Highest index first: DMSwarmRemovePointAtIndex moves the last point into the hole.
  std::sort(removed.rbegin(), removed.rend());
  for (PetscInt k : removed) PetscCall(DMSwarmRemovePointAtIndex(swarm_, k));
  PetscInt local[2] = {(PetscInt)added.size(), (PetscInt)removed.size()}, global[2];
  PetscCall(MPIU_Allreduce(local, global, 2, MPIU_INT, MPI_SUM, m.comm()));
  counts_.added += global[0];
  counts_.removed += global[1];
  PetscCall(PetscLogEventEnd(logEvents().population, 0, 0, 0, 0));
  if (global[0] + global[1] > 0) PetscCall(relocate(step));  // nothing changed: lists and weights stand
  PetscFunctionReturn(0);
}

} // namespace lamina
