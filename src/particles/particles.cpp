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
  const int dim = mesh.dim();
  PetscCall(DMSetDimension(swarm_, dim));
  // Basic type: DMSwarmMigrate sends each point to the rank in its DMSwarm_rank field, any rank.
  PetscCall(DMSwarmSetType(swarm_, DMSWARM_BASIC));
  PetscCall(DMSwarmInitializeFieldRegister(swarm_));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, kPosition, dim, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm_, kXi, dim, PETSC_REAL));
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

PetscErrorCode Particles::populate(const ParticleLayout &layout) {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const int dim = m.dim();
  const PetscInt p = layout.perCellDim, perElement = dim == 2 ? p * p : p * p * p, n = m.ownedElements() * perElement;
  PetscCall(DMSwarmSetLocalSizes(swarm_, n, 64));
  double *pos;
  PetscInt *material;
  PetscCall(get(kPosition, &pos));
  PetscCall(get(kMaterial, &material));
  PetscInt k = 0;
  m.forOwnedElements([&](const PetscInt e[3]) {
    // Seeded by the global element index: the layout does not depend on the rank count.
    std::mt19937_64 rng((std::uint64_t)layout.seed * 1000003u + (std::uint64_t)m.elementIndex(e));
    std::uniform_real_distribution<double> jitter(-1.0, 1.0);
    for (PetscInt s = 0; s < perElement; ++s, ++k) {  // sub-cell (a, b[, c]), x fastest
      const PetscInt sub[3] = {s % p, (s / p) % p, s / (p * p)};
      double xi[3], shift[3];
      for (int d = 0; d < dim; ++d) xi[d] = -1 + (2 * sub[d] + 1.0) / p;
      if (layout.jitter > 0) {
        for (int d = 0; d < dim; ++d) shift[d] = jitter(rng);
        for (int d = 0; d < dim; ++d) xi[d] += layout.jitter * shift[d] / p;
      }
      m.pointAt(e, xi, &pos[dim * k]);
      material[k] = 0;
    }
  });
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
  const int dim = m.dim();
  for (PetscInt k = 0; k < n; ++k) {
    double *x = &pos[dim * k];
    // A closed wall cannot be crossed; a point pushed through it by the time integrator is put
    // back on the wall and counted (reported as particles_clamped).
    bool moved = false;
    for (int d = m.periodicX() ? 1 : 0; d < dim; ++d) {
      if (x[d] < box.lo(d)) x[d] = box.lo(d), moved = true;
      if (x[d] > box.hi(d)) x[d] = box.hi(d), moved = true;
    }
    clamped += moved;
    PetscInt e[3];
    m.locate(x, e, &xi[dim * k]);
    cell[k] = m.elementIndex(e);
    rank[k] = m.elementOwner(e);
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
    PetscInt e[3];
    m.elementOfIndex(cell[k], e);
    PetscCheck(m.ownsElement(e), m.comm(), PETSC_ERR_PLIB, "a particle arrived on a rank that does not own its element");
    local[k] = m.cellLocalIndex(e[0], e[1], e[2]);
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
// equal (least squares) that integrate 1 and each coordinate exactly on the element (about its
// centroid, scaled by the element's half sizes: the reference coordinates on a tensor-product
// element): they sum to the element's volume and integrate linear functions exactly, on the
// quadrilaterals of a layer-following mesh too. With fewer than dim + 1 points, points on one plane or a negative
// weight the element falls back to equal weights (volume exact), counted in
// WeightReport::fallbacks. Derivation: doc/theory.md.
namespace {
// The 3 x 3 system by Cramer's rule (2-D; as it always was, so 2-D weights keep their bits);
// false when singular.
bool solveMoments(const double M[3][3], const double rhs[3], double det, double lambda[3]) {
  for (int c = 0; c < 3; ++c) {
    double Mc[3][3];
    std::memcpy(Mc, M, sizeof Mc);
    for (int i = 0; i < 3; ++i) Mc[i][c] = rhs[i];
    lambda[c] = (Mc[0][0] * (Mc[1][1] * Mc[2][2] - Mc[1][2] * Mc[2][1]) - Mc[0][1] * (Mc[1][0] * Mc[2][2] - Mc[1][2] * Mc[2][0]) +
                 Mc[0][2] * (Mc[1][0] * Mc[2][1] - Mc[1][1] * Mc[2][0])) /
                det;
  }
  return true;
}
double det3(const double M[3][3]) {
  return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
         M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
}
// The 4 x 4 system (3-D) by Gaussian elimination with partial pivoting; its determinant in *det.
void solveMoments(double M[4][4], double rhs[4], double *det, double lambda[4]) {
  *det = 1;
  for (int c = 0; c < 4; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(M[r][c]) > std::fabs(M[pivot][c])) pivot = r;
    if (pivot != c) {
      for (int j = 0; j < 4; ++j) std::swap(M[c][j], M[pivot][j]);
      std::swap(rhs[c], rhs[pivot]);
      *det = -*det;
    }
    *det *= M[c][c];
    if (M[c][c] == 0) return;
    for (int r = c + 1; r < 4; ++r) {
      const double f = M[r][c] / M[c][c];
      for (int j = c; j < 4; ++j) M[r][j] -= f * M[c][j];
      rhs[r] -= f * rhs[c];
    }
  }
  for (int c = 3; c >= 0; --c) {
    double v = rhs[c];
    for (int j = c + 1; j < 4; ++j) v -= M[c][j] * lambda[j];
    lambda[c] = v / M[c][c];
  }
}
} // namespace

PetscErrorCode Particles::computeWeights() {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const int dim = m.dim(), nc = dim + 1;
  const double reference = dim == 2 ? 4.0 : 8.0;  // the reference element's volume
  PetscCall(PetscLogEventBegin(logEvents().weights, 0, 0, 0, 0));
  double *xi, *w, *pos;
  PetscCall(get(kXi, &xi));
  PetscCall(get(kWeight, &w));
  PetscCall(get(kPosition, &pos));
  WeightReport r;
  r.minPerElement = PETSC_MAX_INT;
  m.forOwnedElements([&](const PetscInt e[3]) {
    PetscInt n;
    const PetscInt *pts = elementPoints(e[0], e[1], &n, e[2]);
    r.minPerElement = std::min(r.minPerElement, n);
    r.maxPerElement = std::max(r.maxPerElement, n);
    if (n == 0) return;
    const double area = m.elementVolume(e);
    const double w0 = reference / n;
    double centroid[3], half[3];
    m.elementCentroid(e, centroid);
    for (int d = 0; d < dim; ++d) half[d] = 0.5 * m.elementSize(d, e[d]);
    // The centred, scaled coordinates of point k (xi itself on a tensor-product element).
    auto coordinate = [&](PetscInt k, int d) { return (pos[dim * k + d] - centroid[d]) / half[d]; };
    // M = A A^T with A = [1; X; Y(; Z)]; rhs = b - A w0 with b = (reference, 0, ...).
    double M[4][4] = {{0}}, rhs[4] = {reference, 0, 0, 0};
    for (PetscInt q = 0; q < n; ++q) {
      double a[4] = {1, 0, 0, 0};
      for (int d = 0; d < dim; ++d) a[d + 1] = coordinate(pts[q], d);
      for (int i = 0; i < nc; ++i) {
        rhs[i] -= a[i] * w0;
        for (int j = 0; j < nc; ++j) M[i][j] += a[i] * a[j];
      }
    }
    double lambda[4] = {0, 0, 0, 0};
    bool ok;
    if (dim == 2) {
      const double M3[3][3] = {{M[0][0], M[0][1], M[0][2]}, {M[1][0], M[1][1], M[1][2]}, {M[2][0], M[2][1], M[2][2]}};
      const double det = det3(M3);
      ok = n >= 3 && std::fabs(det) > 1e-12 * n * n * n;
      if (ok) solveMoments(M3, rhs, det, lambda);
    } else {
      double det;
      solveMoments(M, rhs, &det, lambda);
      ok = n >= 4 && std::fabs(det) > 1e-12 * n * n * n * n;
    }
    auto weight = [&](PetscInt k) {  // w0 + lambda . a(xi_k)
      double v = w0 + lambda[0];
      for (int d = 0; d < dim; ++d) v += lambda[d + 1] * coordinate(k, d);
      return v;
    };
    for (PetscInt q = 0; q < n && ok; ++q) ok = weight(pts[q]) > 0;
    if (!ok) {
      for (double &l : lambda) l = 0;
      ++r.fallbacks;
    }
    double sum = 0, moment[3] = {0, 0, 0};
    for (PetscInt q = 0; q < n; ++q) {
      const PetscInt k = pts[q];
      w[k] = weight(k) * area / reference;
      sum += w[k];
      for (int d = 0; d < dim; ++d) moment[d] += w[k] * pos[dim * k + d];
    }
    double h = 0, error = 0;
    for (int d = 0; d < dim; ++d) h = std::max(h, m.elementSize(d, e[d]));
    for (int d = 0; d < dim; ++d) error = std::max(error, std::fabs(moment[d] - area * centroid[d]));
    r.areaError = std::max(r.areaError, std::fabs(sum - area) / area);
    if (ok) r.momentError = std::max(r.momentError, error / (area * h));
  });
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

namespace {
// The velocity (and L, grad phi3) at x through the element's shape functions and the one map.
template <int dim>
bool interpolateAt(const Mesh &m, const PetscScalar *localVelocity, const double x[dim], double v[dim], double (*L)[dim], double *rotationGradient) {
  const Box &box = m.box();
  double p[dim], xi[dim];
  for (int d = 0; d < dim; ++d) p[d] = (d == 0 && m.periodicX()) ? x[d] : std::min(std::max(x[d], box.lo(d)), box.hi(d));
  PetscInt e[3];
  m.locate(p, e, xi);
  e[0] = m.haloElementX(e[0]);
  if (!m.elementInHalo(e)) return false;
  const ElementTypeT<dim> &el = m.elementType<dim>();
  PetscInt nodes[kMaxNodes<dim>];
  double X[kMaxNodes<dim>][dim], vel[kMaxNodes<dim>][dim];
  m.elementGeometry<dim>(e, nodes, X);
  const int nen = el.nodesPerElement();
  const PetscInt dofs = m.nodalDofs();
  for (int a = 0; a < nen; ++a)
    for (int d = 0; d < dim; ++d) vel[a][d] = PetscRealPart(localVelocity[dofs * nodes[a] + d]);
  for (int d = 0; d < dim; ++d) v[d] = 0;
  if (!L && !rotationGradient) {  // the shape functions alone
    double N[kMaxNodes<dim>], dN[kMaxNodes<dim>][dim];
    el.shape(xi, N, dN);
    for (int a = 0; a < nen; ++a)
      for (int d = 0; d < dim; ++d) v[d] += N[a] * vel[a][d];
    return true;
  }
  // The gradients through the one element map (kernels::mapPoint), as the assembly's.
  kernels::PointGeometryT<dim> g;
  kernels::mapPoint(el, X, xi, g);
  for (int a = 0; a < nen; ++a)
    for (int d = 0; d < dim; ++d) v[d] += g.N[a] * vel[a][d];
  if (L) kernels::velocityGradient(g, nen, vel, L);
  if (rotationGradient) {  // grad phi3, the rotation dof (couple stresses)
    double phi[kMaxNodes<dim>];
    for (int a = 0; a < nen; ++a) phi[a] = PetscRealPart(localVelocity[dofs * nodes[a] + m.layout().rotationComponent()]);
    kernels::scalarGradient(g, nen, phi, rotationGradient);
  }
  return true;
}
} // namespace

bool interpolateVelocity(const Mesh &m, const PetscScalar *localVelocity, const double x[2], double v[2], double (*L)[2], double *rotationGradient) {
  return interpolateAt<2>(m, localVelocity, x, v, L, rotationGradient);
}

bool interpolateVelocity(const Mesh &m, const PetscScalar *localVelocity, const double x[3], double v[3], double (*L)[3]) {
  return interpolateAt<3>(m, localVelocity, x, v, L, nullptr);
}

// One explicit Runge-Kutta step of positions and (optionally) material normals through a frozen
// velocity field. Stages: RK2 = midpoint, RK4 = classical.
RungeKutta rungeKutta(AdvectionScheme scheme) {
  static const double a2[2] = {0, 0.5}, b2[2] = {0, 1}, a4[4] = {0, 0.5, 0.5, 1}, b4[4] = {1. / 6, 1. / 3, 1. / 3, 1. / 6};
  return scheme == AdvectionScheme::RK2 ? RungeKutta{2, a2, b2} : RungeKutta{4, a4, b4};
}

namespace {
// The director's rate and finish in dimension dim (CarriedRate holds both forms).
template <int dim> struct Carried;
template <> struct Carried<2> {
  static bool has(const CarriedRate &c) { return c.rate; }
  static void rate(const CarriedRate &c, const double L[2][2], const double y[2], double ydot[2]) { c.rate(L, y, ydot); }
  static void finish(const CarriedRate &c, double y[2]) {
    if (c.finish) c.finish(y);
  }
};
template <> struct Carried<3> {
  static bool has(const CarriedRate &c) { return c.rate3; }
  static void rate(const CarriedRate &c, const double L[3][3], const double y[3], double ydot[3]) { c.rate3(L, y, ydot); }
  static void finish(const CarriedRate &c, double y[3]) {
    if (c.finish3) c.finish3(y);
  }
};
} // namespace

PetscErrorCode Particles::move(const PetscScalar *localVelocity, const AdvanceStep &move, PetscInt step, const CarriedRate &carried) {
  return dim() == 2 ? moveIn<2>(localVelocity, move, step, carried) : moveIn<3>(localVelocity, move, step, carried);
}

template <int dim> PetscErrorCode Particles::moveIn(const PetscScalar *localVelocity, const AdvanceStep &move, PetscInt step, const CarriedRate &carried) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(logEvents().advect, 0, 0, 0, 0));
  using C = Carried<dim>;
  const PetscInt n = localCount();
  const bool director = hasField(kDirector) && !directorFrozen_ && C::has(carried), split = move.stage != AdvanceStage::Whole;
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
  auto at = [&](const double y[dim], double v[dim], double (*L)[dim]) {
    if constexpr (dim == 2) return interpolate(localVelocity, y, v, L);
    else return interpolateVelocity(*mesh_, localVelocity, y, v, L);
  };
  PetscInt failed = 0;
  for (PetscInt k = 0; k < n && !failed; ++k) {
    double *x = &pos[dim * k], *m = director ? &dir[dim * k] : nullptr;
    if (move.stage == AdvanceStage::Corrector) {  // from the start, with the midpoint's velocity
      double L[dim][dim], v[dim], mdot[dim];
      if (!at(x, v, director ? L : nullptr)) {
        failed = 1;
        break;
      }
      for (int d = 0; d < dim; ++d) x[d] = startPos[dim * k + d] + dt * v[d];
      if (director) {
        C::rate(carried, L, m, mdot);
        for (int d = 0; d < dim; ++d) m[d] = startDir[dim * k + d] + dt * mdot[d];
      }
    } else {
      if (move.stage == AdvanceStage::Predictor) {
        for (int d = 0; d < dim; ++d) startPos[dim * k + d] = x[d];
        if (director)
          for (int d = 0; d < dim; ++d) startDir[dim * k + d] = m[d];
      }
      double kx[dim] = {}, km[dim] = {}, dx[dim] = {}, dm[dim] = {};
      for (int s = 0; s < rk.stages && !failed; ++s) {
        // Stage point from the previous stage's slope (a[s] = 0 for the first stage).
        double y[dim], L[dim][dim], v[dim];
        for (int d = 0; d < dim; ++d) y[d] = x[d] + rk.a[s] * dt * kx[d];
        if (!at(y, v, director ? L : nullptr)) {
          failed = 1;
          break;
        }
        for (int d = 0; d < dim; ++d) kx[d] = v[d];
        for (int d = 0; d < dim; ++d) dx[d] += rk.b[s] * dt * kx[d];
        if (director) {
          double ym[dim];
          for (int d = 0; d < dim; ++d) ym[d] = m[d] + rk.a[s] * dt * km[d];
          C::rate(carried, L, ym, km);
          for (int d = 0; d < dim; ++d) dm[d] += rk.b[s] * dt * km[d];
        }
      }
      if (failed) break;
      for (int d = 0; d < dim; ++d) x[d] += dx[d];
      if (director)
        for (int d = 0; d < dim; ++d) m[d] += dm[d];
    }
    if (director) C::finish(carried, m);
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
  for (PetscInt k = 0; k < localCount(); ++k) material[k] = materialAt(&pos[dim() * k]);
  PetscCall(restore(kPosition, &pos));
  PetscCall(restore(kMaterial, &material));
  PetscFunctionReturn(0);
}

PetscErrorCode Particles::assignDirector(const std::function<void(const double x[2], double n[2])> &directorAt) {
  PetscFunctionBeginUser;
  double *pos, *n;
  PetscCall(get(kPosition, &pos));
  PetscCall(get(kDirector, &n));
  for (PetscInt k = 0; k < localCount(); ++k) directorAt(&pos[dim() * k], &n[dim() * k]);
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
    if (drop(&pos[dim() * k])) victims.push_back(k);  // descending: see controlPopulation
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
  const int dim = m.dim();
  PetscCall(PetscLogEventBegin(logEvents().population, 0, 0, 0, 0));
  struct NewPoint {
    PetscInt source;
    double x[3];
  };
  std::vector<NewPoint> added;
  std::vector<PetscInt> removed;
  double *pos, *xiAt;  // the reference coordinates are current: the points were just relocated
  PetscCall(get(kPosition, &pos));
  PetscCall(get(kXi, &xiAt));
  auto dist2 = [&](PetscInt k, const double *x) {
    double d2 = 0;
    for (int d = 0; d < dim; ++d) d2 += (pos[dim * k + d] - x[d]) * (pos[dim * k + d] - x[d]);
    return d2;
  };
  // Sub-cells per axis of a refill: the fewest q with q^dim >= minimum.
  PetscInt q = 1;
  while ((dim == 2 ? q * q : q * q * q) < minimum) ++q;
  const PetscInt cells = dim == 2 ? q * q : q * q * q;
  PetscInt orphan = -1;
  m.forOwnedElements([&](const PetscInt e[3]) {
    if (orphan >= 0) return;
    PetscInt n;
    const PetscInt *pts = elementPoints(e[0], e[1], &n, e[2]);
    if (minimum > 0 && n < minimum) {
      // New points at the centres of the emptiest sub-cells of a q^dim grid.
      std::vector<std::pair<PetscInt, PetscInt>> occupancy;  // (points in sub-cell, sub-cell)
      for (PetscInt s = 0; s < cells; ++s) occupancy.push_back({0, s});
      for (PetscInt t = 0; t < n; ++t) {
        const PetscInt k = pts[t];
        PetscInt sub = 0;
        for (int d = dim - 1; d >= 0; --d) {
          const double f = 0.5 * (1 + xiAt[dim * k + d]);
          sub = q * sub + std::min<PetscInt>(q - 1, (PetscInt)(f * q));
        }
        ++occupancy[sub].first;
      }
      std::stable_sort(occupancy.begin(), occupancy.end());
      for (PetscInt t = 0; t < minimum - n; ++t) {
        const PetscInt s = occupancy[t % cells].second, sub[3] = {s % q, (s / q) % q, s / (q * q)};
        NewPoint np{-1, {0, 0, 0}};
        double xiNew[3];
        for (int d = 0; d < dim; ++d) xiNew[d] = -1 + (2 * sub[d] + 1.0) / q;
        m.pointAt(e, xiNew, np.x);
        // Copy the nearest point of this element, else of the owned neighbours.
        double best = PETSC_MAX_REAL;
        const PetscInt reach = dim == 3 ? 1 : 0;
        for (PetscInt dk = -reach; dk <= reach; ++dk)
          for (PetscInt dj = -1; dj <= 1; ++dj)
            for (PetscInt di = -1; di <= 1; ++di) {
              if (n > 0 && (di || dj || dk)) continue;
              const PetscInt nb[3] = {e[0] + di, e[1] + dj, e[2] + dk};
              if (!m.ownsElement(nb)) continue;
              PetscInt nn;
              const PetscInt *near = elementPoints(nb[0], nb[1], &nn, nb[2]);
              for (PetscInt u = 0; u < nn; ++u)
                if (dist2(near[u], np.x) < best) best = dist2(near[u], np.x), np.source = near[u];
            }
        if (np.source < 0) {
          orphan = m.elementIndex(e);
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
            if (a != b && dist2(keep[a], &pos[dim * keep[b]]) < worstD) worstD = dist2(keep[a], &pos[dim * keep[b]]), worst = a;
        removed.push_back(keep[worst]);
        keep.erase(keep.begin() + worst);
      }
    }
  });
  PetscCall(restore(kPosition, &pos));
  PetscCall(restore(kXi, &xiAt));
  PetscInt orphanAny;
  PetscCall(MPIU_Allreduce(&orphan, &orphanAny, 1, MPIU_INT, MPI_MAX, m.comm()));
  PetscCheck(orphanAny < 0, m.comm(), PETSC_ERR_PLIB,
             "step %" PetscInt_FMT ": element %" PetscInt_FMT " and its neighbours on this rank hold no particle to refill it from",
             step, orphanAny);
  const PetscInt first = localCount();
  PetscCall(DMSwarmAddNPoints(swarm_, (PetscInt)added.size()));
  for (size_t a = 0; a < added.size(); ++a) PetscCall(DMSwarmCopyPoint(swarm_, added[a].source, first + (PetscInt)a));
  PetscCall(get(kPosition, &pos));
  for (size_t a = 0; a < added.size(); ++a)
    for (int d = 0; d < dim; ++d) pos[dim * (first + a) + d] = added[a].x[d];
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
