#include "lamina/mesh.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/archive.hpp"
#include "lamina/options.hpp"

namespace lamina {

PetscErrorCode MeshOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Mesh options", NULL);
  PetscCall(LaminaOptionsString("-element", "Element type: q1p0 or q2p1 (biquadratic velocity, discontinuous linear pressure)", NULL, element, element, sizeof element, NULL));
  PetscCall(LaminaOptionsInt("-mx", "Elements in x", NULL, mx, &mx, NULL));
  PetscCall(LaminaOptionsInt("-my", "Elements in y", NULL, my, &my, NULL));
  PetscCall(LaminaOptionsInt("-mz", "Elements in z (0: a 2-D mesh)", NULL, mz, &mz, NULL));
  PetscCall(LaminaOptionsReal("-x0", "Box left", NULL, box.x0, &box.x0, NULL));
  PetscCall(LaminaOptionsReal("-x1", "Box right", NULL, box.x1, &box.x1, NULL));
  PetscCall(LaminaOptionsReal("-y0", "Box bottom", NULL, box.y0, &box.y0, NULL));
  PetscCall(LaminaOptionsReal("-y1", "Box top", NULL, box.y1, &box.y1, NULL));
  PetscCall(LaminaOptionsReal("-z0", "Box back (3-D)", NULL, box.z0, &box.z0, NULL));
  PetscCall(LaminaOptionsReal("-z1", "Box front (3-D)", NULL, box.z1, &box.z1, NULL));
  PetscCall(LaminaOptionsBool("-periodic_x", "Periodic in x", NULL, periodicX, &periodicX, NULL));
  PetscCall(LaminaOptionsReal("-grid_ratio_x", "Last / first element width (geometric grading; 1 = uniform)", NULL, grading.ratioX, &grading.ratioX, NULL));
  {  // read again where the DMDA is made (processGrid); listed here for -help
    PetscInt rx = PETSC_DECIDE, ry = PETSC_DECIDE;
    PetscCall(LaminaOptionsInt("-nodal_da_processors_x", "Ranks along x of the mesh's process grid (default: PETSc's choice)", NULL, rx, &rx, NULL));
    PetscCall(LaminaOptionsInt("-nodal_da_processors_y", "Ranks along y of the mesh's process grid (default: PETSc's choice)", NULL, ry, &ry, NULL));
    PetscInt rz = PETSC_DECIDE;
    PetscCall(LaminaOptionsInt("-nodal_da_processors_z", "Ranks along z of a 3-D mesh's process grid (default: the least interface area)", NULL, rz, &rz, NULL));
  }
  PetscCall(LaminaOptionsReal("-grid_ratio_y", "Last / first element height (geometric grading; 1 = uniform)", NULL, grading.ratioY, &grading.ratioY, NULL));
  PetscCall(LaminaOptionsReal("-grid_ratio_z", "Last / first element depth (3-D; geometric grading; 1 = uniform)", NULL, grading.ratioZ, &grading.ratioZ, NULL));
  PetscOptionsEnd();
  PetscCall(requireAtLeast(comm, "-mx", mx, 1));
  PetscCall(requireAtLeast(comm, "-my", my, 1));
  PetscCall(requireAtLeast(comm, "-mz", mz, 0));
  // A grading past 1e4 leaves elements 1e4 times thinner than their neighbours' run: a Courant
  // step of round-off size (the time loop would crawl at dt ~ 1e-11).
  for (const auto &[name, r] : {std::pair{"-grid_ratio_x", grading.ratioX}, {"-grid_ratio_y", grading.ratioY}, {"-grid_ratio_z", grading.ratioZ}}) {
    PetscCall(requirePositive(comm, name, r));
    PetscCheck(r >= 1e-4 && r <= 1e4, comm, kInputError, "option %s: %g lies outside [1e-4, 1e4] (the last over the first element's size)", name, (double)r);
  }
  {  // a z process count in 2-D would be ignored
    PetscBool zGiven;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-nodal_da_processors_z", &zGiven));
    PetscCheck(mz > 0 || !zGiven, comm, kInputError, "option -nodal_da_processors_z: a 2-D run (-mz 0) has no z direction");
  }
  for (const auto &[name, v] : {std::pair{"-x0", box.x0}, {"-x1", box.x1}, {"-y0", box.y0}, {"-y1", box.y1}, {"-z0", box.z0}, {"-z1", box.z1}})
    PetscCall(requireFinite(comm, name, v));
  PetscCheck(box.x1 > box.x0, comm, kInputError, "options -x0/-x1: need x1 > x0, got %g, %g", (double)box.x0, (double)box.x1);
  PetscCheck(box.y1 > box.y0, comm, kInputError, "options -y0/-y1: need y1 > y0, got %g, %g", (double)box.y0, (double)box.y1);
  PetscCheck(mz == 0 || box.z1 > box.z0, comm, kInputError, "options -z0/-z1: need z1 > z0, got %g, %g", (double)box.z0, (double)box.z1);
  PetscCheck(mz == 0 || !periodicX, comm, kInputError, "option -periodic_x: not available for a 3-D mesh (-mz %" PetscInt_FMT ") yet", mz);
  PetscFunctionReturn(0);
}

// DMDA refuses a process grid that leaves a rank fewer nodes than the ghost width, from the rank
// concerned alone and with a traceback. Its choice for PETSC_DECIDE is known (the squarest
// m x n = size with m rounded from sqrt(M size / N), then the larger count along the longer
// axis; M/m or M/m + 1 nodes per rank), so the mesh checks it first, on every rank at once.
// The process grid given on the command line (-nodal_da_processors_x/_y; PETSC_DECIDE where
// not), checked against the rank count.
PetscErrorCode processGrid(MPI_Comm comm, PetscInt *mSet, PetscInt *nSet) {
  PetscFunctionBeginUser;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  *mSet = *nSet = PETSC_DECIDE;
  PetscCall(PetscOptionsGetInt(NULL, "nodal_", "-da_processors_x", mSet, NULL));
  PetscCall(PetscOptionsGetInt(NULL, "nodal_", "-da_processors_y", nSet, NULL));
  for (const auto &[name, v] : {std::pair{"-nodal_da_processors_x", *mSet}, {"-nodal_da_processors_y", *nSet}})
    PetscCheck(v == PETSC_DECIDE || (v >= 1 && size % v == 0), comm, kInputError, "option %s must divide the %d ranks, got %" PetscInt_FMT, name, size, v);
  PetscCheck(*mSet == PETSC_DECIDE || *nSet == PETSC_DECIDE || *mSet * *nSet == size, comm, kInputError,
             "options -nodal_da_processors_x/_y: %" PetscInt_FMT " x %" PetscInt_FMT " is not the %d ranks", *mSet, *nSet, size);
  if (*mSet != PETSC_DECIDE && *nSet == PETSC_DECIDE) *nSet = size / *mSet;
  if (*nSet != PETSC_DECIDE && *mSet == PETSC_DECIDE) *mSet = size / *nSet;
  PetscFunctionReturn(0);
}

PetscErrorCode checkDecomposition(MPI_Comm comm, PetscInt M, PetscInt N, PetscInt width, bool periodicX) {
  PetscFunctionBeginUser;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscInt m = (PetscInt)(0.5 + std::sqrt((double)M * size / (double)N)), n = 1, mSet, nSet;
  PetscCall(processGrid(comm, &mSet, &nSet));
  if (mSet > 0) {
    m = mSet;
    n = nSet;
  } else {
    if (m < 1) m = 1;
    for (; m > 0; --m) {
      n = size / m;
      if (m * n == size) break;
    }
    if (M > N && m < n) std::swap(m, n);
  }
  const bool xTooFine = (m > 1 || periodicX) && M / m < width, yTooFine = n > 1 && N / n < width;
  PetscCheck(!xTooFine && !yTooFine, comm, kInputError,
             "options -mx/-my: the mesh cannot be split over %d ranks (a %" PetscInt_FMT " x %" PetscInt_FMT " process grid leaves a rank fewer than %" PetscInt_FMT
             " node %s); use fewer ranks or more elements",
             size, m, n, width, xTooFine ? "columns" : "rows");
  PetscFunctionReturn(0);
}

PetscErrorCode processGrid3d(MPI_Comm comm, const PetscInt nodes[3], PetscInt width, PetscInt ranks[3]) {
  PetscFunctionBeginUser;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscInt given[3] = {PETSC_DECIDE, PETSC_DECIDE, PETSC_DECIDE};
  const char *names[3] = {"-da_processors_x", "-da_processors_y", "-da_processors_z"};
  for (int a = 0; a < 3; ++a) {
    PetscCall(PetscOptionsGetInt(NULL, "nodal_", names[a], &given[a], NULL));
    PetscCheck(given[a] == PETSC_DECIDE || (given[a] >= 1 && size % given[a] == 0), comm, kInputError,
               "option -nodal%s must divide the %d ranks, got %" PetscInt_FMT, names[a], size, given[a]);
  }
  // Every factorisation m n p = size that agrees with the given counts and leaves each split axis
  // at least `width` nodes per rank; the least interface area (m - 1) N P + ... wins.
  double best = -1;
  for (PetscInt m = 1; m <= size; ++m)
    for (PetscInt n = 1; m * n <= size; ++n) {
      if (size % (m * n)) continue;
      const PetscInt p = size / (m * n), r[3] = {m, n, p};
      bool ok = true;
      for (int a = 0; a < 3; ++a) ok = ok && (given[a] == PETSC_DECIDE || given[a] == r[a]) && (r[a] == 1 || nodes[a] / r[a] >= width);
      if (!ok) continue;
      const double area = (double)(m - 1) * nodes[1] * nodes[2] + (double)(n - 1) * nodes[0] * nodes[2] + (double)(p - 1) * nodes[0] * nodes[1];
      if (best < 0 || area < best) best = area, ranks[0] = m, ranks[1] = n, ranks[2] = p;
    }
  PetscCheck(best >= 0, comm, kInputError,
             "options -mx/-my/-mz: the %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " node mesh cannot be split over %d ranks "
             "(every process grid leaves a rank fewer than %" PetscInt_FMT " nodes along an axis); use fewer ranks or more elements",
             nodes[0], nodes[1], nodes[2], size, width);
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::archive(Archive &ar) {
  PetscFunctionBeginUser;
  if (deformed_) PetscFunctionReturn(0);
  PetscCall(ar.reals("mesh/x_lines", &lines_[0], true));
  PetscCall(ar.reals("mesh/y_lines", &lines_[1], true));
  if (dim_ == 3) PetscCall(ar.reals("mesh/z_lines", &lines_[2], true));
  PetscCall(ar.real("mesh/box/x0", &box_.x0));
  PetscCall(ar.real("mesh/box/x1", &box_.x1));
  PetscCall(ar.real("mesh/box/y0", &box_.y0));
  PetscCall(ar.real("mesh/box/y1", &box_.y1));
  if (dim_ == 3) {
    PetscCall(ar.real("mesh/box/z0", &box_.z0));
    PetscCall(ar.real("mesh/box/z1", &box_.z1));
  }
  bool columnar = !columns_.empty();
  if (ar.reading()) PetscCall(ar.has("mesh/column_lines", &columnar));
  std::vector<double> columns = columns_;
  if (columnar) PetscCall(ar.reals("mesh/column_lines", &columns, true));
  if (ar.reading()) {
    const bool same = (PetscInt)lines_[0].size() == m_[0] + 1 && (PetscInt)lines_[1].size() == m_[1] + 1 && (dim_ == 2 || (PetscInt)lines_[2].size() == m_[2] + 1);
    PetscCheck(same, comm_, kInputError,
               "option -restart: the checkpoint's mesh is %zu x %zu elements, this run's %" PetscInt_FMT " x %" PetscInt_FMT,
               lines_[0].size() - 1, lines_[1].size() - 1, m_[0], m_[1]);
    PetscCheck(!columnar || (PetscInt)columns.size() == (m_[0] + 1) * (m_[1] + 1), comm_, kInputError, "option -restart: the checkpoint's layer-following mesh has %zu corners, this run's %" PetscInt_FMT,
               columns.size(), (m_[0] + 1) * (m_[1] + 1));
    if (columnar) PetscCall(setColumnLines(columns));
    else columns_.clear();
    PetscCall(refreshCoordinates());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  if (dim_ == 3) {
    PetscCall(PetscViewerASCIIPrintf(viewer, "mesh: %s (3-D), %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " elements, box [%g, %g] x [%g, %g] x [%g, %g], %" PetscInt_FMT
                                     " nodal dofs, %" PetscInt_FMT " cell dofs, %" PetscInt_FMT " unknowns, process grid %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT "\n",
                                     element3_->name(), m_[0], m_[1], m_[2], box_.x0, box_.x1, box_.y0, box_.y1, box_.z0, box_.z1, layout_.nodalDofs(),
                                     layout_.cellDofs(), globalSize_, ranks_[0], ranks_[1], ranks_[2]));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscViewerASCIIPrintf(viewer, "mesh: %s, %" PetscInt_FMT " x %" PetscInt_FMT " elements, box [%g, %g] x [%g, %g]%s, %" PetscInt_FMT
                                   " nodal dofs, %" PetscInt_FMT " cell dofs, %" PetscInt_FMT " unknowns, process grid %" PetscInt_FMT " x %" PetscInt_FMT "\n",
                                   element_->name(), m_[0], m_[1], box_.x0, box_.x1, box_.y0, box_.y1, periodicX_ ? ", periodic x" : "",
                                   layout_.nodalDofs(), layout_.cellDofs(), globalSize_, ranks_[0], ranks_[1]));
  PetscFunctionReturn(0);
}

Mesh::~Mesh() {
  ISDestroy(&isNodal_);
  ISDestroy(&isPressure_);
  DMDestroy(&pack_);
  DMDestroy(&cells_);
  DMDestroy(&nodal_);
}

// Element e spans nodes order*e .. order*e + order. On a bounded axis it belongs to the rank that
// owns its last node; on a periodic axis (where the last node of the last element is node 0) to
// the rank that owns its first node. Either way every node an owned element touches lies within
// `order` ghost nodes of the rank's own.
static PetscErrorCode cellOwnership(MPI_Comm comm, PetscInt ranks, const PetscInt *nodeRange, PetscInt order,
                                    PetscInt elements, bool periodic, std::vector<PetscInt> *cells,
                                    std::vector<PetscInt> *rankOf) {
  PetscFunctionBeginUser;
  cells->assign(ranks, 0);
  rankOf->assign(elements, 0);
  PetscInt start = 0;
  for (PetscInt r = 0; r < ranks; ++r) {
    const PetscInt end = start + nodeRange[r];
    for (PetscInt e = 0; e < elements; ++e) {
      const PetscInt node = periodic ? order * e : order * e + order;
      if (node >= start && node < end) {
        ++(*cells)[r];
        (*rankOf)[e] = r;
      }
    }
    PetscCheck((*cells)[r] > 0, comm, kInputError,
               "the mesh is too coarse for this many ranks: a rank owns no element (raise -mx/-my/-mz)");
    start = end;
  }
  PetscFunctionReturn(0);
}

std::vector<double> gradedLines(double a, double b, PetscInt m, double ratio) {
  std::vector<double> lines(m + 1);
  const double q = m > 1 ? std::pow(ratio, 1.0 / (m - 1)) : 1.0;  // size ratio of neighbours
  double total = 0, size = 1;
  for (PetscInt i = 0; i < m; ++i, size *= q) total += size;
  lines[0] = a;
  size = 1;
  for (PetscInt i = 1; i <= m; ++i, size *= q) lines[i] = lines[i - 1] + (b - a) * size / total;
  lines[m] = b;
  return lines;
}

namespace {
// Distances 0, first, ..., span of `count` elements growing geometrically from `first` (ratio
// by bisection so that the last line lies at span).
std::vector<double> geometricSide(double first, double span, PetscInt count) {
  auto covered = [&](double r, PetscInt k) { return std::fabs(r - 1) < 1e-12 ? first * k : first * (std::pow(r, k) - 1) / (r - 1); };
  double lo = 1e-3, hi = 1e3;
  for (int it = 0; it < 200; ++it) {
    const double mid = std::sqrt(lo * hi);
    (covered(mid, count) < span ? lo : hi) = mid;
  }
  const double r = std::sqrt(lo * hi);
  std::vector<double> d(count + 1);
  for (PetscInt k = 0; k <= count; ++k) d[k] = k == count ? span : covered(r, k);
  return d;
}
} // namespace

std::vector<double> layerFittedLines(double y0, double y1, double a, double b, PetscInt m, PetscInt inside, double outer) {
  const PetscInt outside = (m - inside) / 2;
  const double first = (b - a) / inside;
  // One side: lines at growing distances from the interface to the wall at `span`; with an
  // outer interface at distance `outer`, the line nearest it moves there and each of the two
  // bands is graded on its own (the second starting from the first's last size).
  auto side = [&](double span) {
    std::vector<double> d = geometricSide(first, span, outside);
    if (outer <= 0 || outer >= span || outside < 2) return d;
    PetscInt k = 1;
    for (PetscInt j = 1; j < outside; ++j)
      if (std::fabs(d[j] - outer) < std::fabs(d[k] - outer)) k = j;
    const std::vector<double> near = geometricSide(first, outer, k);
    const std::vector<double> far = geometricSide(near[k] - near[k - 1], span - outer, outside - k);
    for (PetscInt j = 0; j <= k; ++j) d[j] = near[j];
    for (PetscInt j = 1; j <= outside - k; ++j) d[k + j] = outer + far[j];
    return d;
  };
  const std::vector<double> below = side(a - y0), above = side(y1 - b);
  std::vector<double> lines;
  for (PetscInt k = outside; k > 0; --k) lines.push_back(a - below[k]);
  for (PetscInt k = 0; k <= inside; ++k) lines.push_back(k == inside ? b : a + k * (b - a) / inside);
  for (PetscInt k = 1; k <= outside; ++k) lines.push_back(b + above[k]);
  lines.front() = y0, lines.back() = y1;
  return lines;
}

std::vector<double> followingColumn(const std::vector<double> &reference, const std::vector<PetscInt> &interfaces, const std::vector<double> &heights) {
  std::vector<double> lines(reference);
  const PetscInt last = (PetscInt)reference.size() - 1;
  // Anchors: the walls and the interfaces, from (reference index, new height).
  std::vector<std::pair<PetscInt, double>> anchors = {{0, reference.front()}};
  for (size_t k = 0; k < interfaces.size(); ++k) anchors.push_back({interfaces[k], heights[k]});
  anchors.push_back({last, reference.back()});
  for (size_t a = 0; a + 1 < anchors.size(); ++a) {
    const auto [j0, y0] = anchors[a];
    const auto [j1, y1] = anchors[a + 1];
    const double r0 = reference[j0], scale = (y1 - y0) / (reference[j1] - r0);
    for (PetscInt j = j0; j < j1; ++j) lines[j] = y0 + (reference[j] - r0) * scale;
    lines[j1] = y1;  // exactly: the walls' lines must stay on the walls
  }
  return lines;
}

template <int Dim> void Mesh::adopt(MPI_Comm comm, const ElementTypeT<Dim> &element, const Box &box, FieldLayout layout) {
  comm_ = comm;
  dim_ = Dim;
  order_ = element.order(), nodesPerElement_ = element.nodesPerElement(), pressureDofs_ = element.pressureDofsPerElement();
  box_ = box;
  layout.dim = Dim;
  layout.pressureDofs = element.pressureDofsPerElement();
  layout_ = layout;
}

PetscErrorCode Mesh::create(MPI_Comm comm, const ElementType &element, PetscInt mx, PetscInt my,
                            const Box &box, FieldLayout layout, bool periodicX, const Grading &grading) {
  PetscFunctionBeginUser;
  element_ = &element;
  adopt(comm, element, box, layout);
  periodicX_ = periodicX;
  PetscCheck(!periodicX || mx >= 3, comm, kInputError, "option -mx must be >= 3 with -periodic_x, got %" PetscInt_FMT, mx);
  std::vector<double> lines[3];
  lines[0] = gradedLines(box.x0, box.x1, mx, grading.ratioX);
  lines[1] = grading.linesVertical.empty() ? gradedLines(box.y0, box.y1, my, grading.ratioY) : grading.linesVertical;
  const bool increasing = std::adjacent_find(lines[1].begin(), lines[1].end(), [](double p, double q) { return q <= p; }) == lines[1].end();
  PetscCheck((PetscInt)lines[1].size() == my + 1 && lines[1].front() == box.y0 && lines[1].back() == box.y1 && increasing, comm, PETSC_ERR_PLIB, "mesh: %zu y lines for -my %" PetscInt_FMT " (need my + 1, strictly increasing, from y0 to y1)", lines[1].size(), my);
  const PetscInt m[3] = {mx, my, 1};
  PetscCall(createDMs(m, lines));
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::create(MPI_Comm comm, const ElementTypeT<3> &element, const PetscInt m[3], const Box &box, FieldLayout layout, const Grading &grading) {
  PetscFunctionBeginUser;
  PetscCheck(!layout.rotation, comm, PETSC_ERR_SUP, "a 3-D mesh carries no rotation dof (couple stresses are 2-D)");
  element3_ = &element;
  adopt(comm, element, box, layout);
  periodicX_ = false;
  std::vector<double> lines[3] = {gradedLines(box.x0, box.x1, m[0], grading.ratioX), gradedLines(box.y0, box.y1, m[1], grading.ratioY),
                                  grading.linesVertical.empty() ? gradedLines(box.z0, box.z1, m[2], grading.ratioZ) : grading.linesVertical};
  const bool increasing = std::adjacent_find(lines[2].begin(), lines[2].end(), [](double p, double q) { return q <= p; }) == lines[2].end();
  PetscCheck((PetscInt)lines[2].size() == m[2] + 1 && lines[2].front() == box.z0 && lines[2].back() == box.z1 && increasing, comm, PETSC_ERR_PLIB,
             "mesh: %zu z lines for -mz %" PetscInt_FMT " (need mz + 1, strictly increasing, from z0 to z1)", lines[2].size(), m[2]);
  PetscCall(createDMs(m, lines));
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::createDMs(const PetscInt m[3], const std::vector<double> lines[3]) {
  PetscFunctionBeginUser;
  MPI_Comm comm = comm_;
  const PetscInt p = order_, nodalDofs = layout_.nodalDofs();
  for (int a = 0; a < 3; ++a) m_[a] = m[a], lines_[a] = lines[a];
  if (dim_ == 2) m_[2] = 1, lines_[2] = {0.0, 1.0};

  // Ghost width 2 * order: the elements an owned element touches plus one more layer, so that
  // particles that leave the owned elements within a step can still be interpolated.
  const DMBoundaryType bx = periodicX_ ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE;
  if (dim_ == 2) {
    PetscCall(checkDecomposition(comm, nodesX(), nodesY(), 2 * p, periodicX_));
    PetscInt ranksX, ranksY;
    PetscCall(processGrid(comm, &ranksX, &ranksY));
    PetscCall(DMDACreate2d(comm, bx, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, nodesX(), nodesY(), ranksX, ranksY, nodalDofs, 2 * p, NULL, NULL, &nodal_));
  } else {
    const PetscInt nodes3[3] = {nodes(0), nodes(1), nodes(2)};
    PetscInt r[3];
    PetscCall(processGrid3d(comm, nodes3, 2 * p, r));
    PetscCall(DMDACreate3d(comm, bx, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, nodes3[0], nodes3[1], nodes3[2], r[0], r[1], r[2], nodalDofs, 2 * p,
                           NULL, NULL, NULL, &nodal_));
  }
  PetscCall(DMSetOptionsPrefix(nodal_, "nodal_"));
  PetscCall(DMSetUp(nodal_));
  const char *velocityNames[3] = {"vx", "vy", "vz"};
  for (int d = 0; d < dim_; ++d) PetscCall(DMDASetFieldName(nodal_, d, velocityNames[d]));
  if (layout_.rotation) PetscCall(DMDASetFieldName(nodal_, layout_.rotationComponent(), "rotation"));

  const PetscInt *range[3] = {NULL, NULL, NULL};
  PetscCall(DMDAGetInfo(nodal_, NULL, NULL, NULL, NULL, &ranks_[0], &ranks_[1], &ranks_[2], NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCall(DMDAGetOwnershipRanges(nodal_, &range[0], &range[1], dim_ == 3 ? &range[2] : NULL));
  if (dim_ == 2) ranks_[2] = 1;
  std::vector<PetscInt> cellsPerRank[3];
  for (int a = 0; a < dim_; ++a) PetscCall(cellOwnership(comm, ranks_[a], range[a], p, m_[a], a == 0 && periodicX_, &cellsPerRank[a], &cellRank_[a]));
  if (dim_ == 2) {
    cellRank_[2].assign(1, 0);
    PetscCall(DMDACreate2d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, m_[0], m_[1], ranks_[0], ranks_[1], layout_.cellDofs(), 0,
                           cellsPerRank[0].data(), cellsPerRank[1].data(), &cells_));
  } else {
    PetscCall(DMDACreate3d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, m_[0], m_[1], m_[2], ranks_[0], ranks_[1], ranks_[2],
                           layout_.cellDofs(), 0, cellsPerRank[0].data(), cellsPerRank[1].data(), cellsPerRank[2].data(), &cells_));
  }
  PetscCall(DMSetOptionsPrefix(cells_, "cells_"));
  PetscCall(DMSetUp(cells_));
  PetscCall(DMDASetFieldName(cells_, 0, "pressure"));

  PetscCall(DMCompositeCreate(comm, &pack_));
  PetscCall(DMCompositeAddDM(pack_, nodal_));
  PetscCall(DMCompositeAddDM(pack_, cells_));
  PetscCall(DMSetUp(pack_));

  IS *is;
  PetscCall(DMCompositeGetGlobalISs(pack_, &is));
  isNodal_ = is[0];
  isPressure_ = is[1];
  PetscCall(PetscFree(is));
  PetscCall(ISSetBlockSize(isNodal_, nodalDofs));  // BoomerAMG sees numfunctions = nodalDofs
  PetscCall(PetscObjectSetName((PetscObject)isNodal_, "u"));
  PetscCall(PetscObjectSetName((PetscObject)isPressure_, "p"));

  PetscInt ne[3] = {0, 0, 1};
  PetscCall(DMDAGetCorners(cells_, &e0_[0], &e0_[1], &e0_[2], &ne[0], &ne[1], &ne[2]));
  PetscCall(DMDAGetGhostCorners(nodal_, &gs_[0], &gs_[1], &gs_[2], &gn_[0], &gn_[1], &gn_[2]));
  PetscCall(DMDAGetCorners(nodal_, &s_[0], &s_[1], &s_[2], &n_[0], &n_[1], &n_[2]));
  if (dim_ == 2) e0_[2] = 0, ne[2] = 1, gs_[2] = 0, gn_[2] = 1, s_[2] = 0, n_[2] = 1;
  for (int a = 0; a < 3; ++a) e1_[a] = e0_[a] + ne[a];

  ISLocalToGlobalMapping *ltog;
  PetscCall(DMCompositeGetISLocalToGlobalMappings(pack_, &ltog));
  const PetscInt *idx;
  PetscInt n;
  PetscCall(ISLocalToGlobalMappingGetSize(ltog[0], &n));
  PetscCall(ISLocalToGlobalMappingGetIndices(ltog[0], &idx));
  nodalGlobal_.assign(idx, idx + n);
  PetscCall(ISLocalToGlobalMappingRestoreIndices(ltog[0], &idx));
  PetscCall(ISLocalToGlobalMappingGetSize(ltog[1], &n));
  PetscCall(ISLocalToGlobalMappingGetIndices(ltog[1], &idx));
  cellGlobal_.assign(idx, idx + n);
  PetscCall(ISLocalToGlobalMappingRestoreIndices(ltog[1], &idx));
  for (PetscInt k = 0; k < 2; ++k) PetscCall(ISLocalToGlobalMappingDestroy(&ltog[k]));
  PetscCall(PetscFree(ltog));
  PetscCheck((PetscInt)nodalGlobal_.size() == ghostedNodes() * nodalDofs, comm, PETSC_ERR_PLIB, "unexpected nodal local-to-global size");
  Vec g;
  PetscCall(DMCreateGlobalVector(pack_, &g));
  PetscCall(VecGetSize(g, &globalSize_));
  PetscCall(VecDestroy(&g));
  PetscCall(refreshCoordinates());
  PetscFunctionReturn(0);
}

// Ghosted-local coordinates from the element lines. Periodic ghosts beyond either end get the
// coordinate of their image shifted by the period, so every element sees a contiguous box.
PetscErrorCode Mesh::refreshCoordinates() {
  PetscFunctionBeginUser;
  const PetscInt p = order_;
  const double period = box_.x1 - box_.x0;
  auto lineAt = [p](const std::vector<double> &lines, PetscInt node) {
    const PetscInt e = std::min<PetscInt>(node / p, (PetscInt)lines.size() - 2), a = node - p * e;
    return lines[e] + (lines[e + 1] - lines[e]) * a / p;
  };
  const PetscInt count = ghostedNodes();
  coords_.resize(dim_ * count);
  const PetscInt nx = nodesX();
  for (PetscInt n = 0; n < count; ++n) {
    PetscInt g[3];
    nodeGridIndex(n, g);
    double shift = 0;
    if (periodicX_) {
      const PetscInt wraps = (g[0] >= 0) ? g[0] / nx : -((-g[0] + nx - 1) / nx);
      shift = wraps * period;
      g[0] -= wraps * nx;
    }
    coords_[dim_ * n] = lineAt(lines_[0], g[0]) + shift;
    for (int a = 1; a < dim_; ++a) coords_[dim_ * n + a] = lineAt(lines_[a], g[a]);
    if (!columns_.empty()) {  // on the element's bilinear map: Q2's mid-side nodes follow
      const PetscInt i = std::min<PetscInt>(g[0] / p, m_[0] - 1), j = std::min<PetscInt>(g[1] / p, m_[1] - 1);
      const double xi[2] = {2.0 * (g[0] - p * i) / p - 1, 2.0 * (g[1] - p * j) / p - 1};
      const PetscInt e[3] = {i, j, 0};
      coords_[dim_ * n + 1] = columnHeight(e, xi);
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::remap(int axis, double x0, double x1) {
  PetscFunctionBeginUser;
  PetscCheck(!deformed_ && !(axis == 0 && periodicX_) && axis < dim_, comm_, PETSC_ERR_ARG_WRONGSTATE, "remap needs a bounded, undeformed mesh");
  PetscCheck(x1 > x0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "remap: the walls have met (%g >= %g along axis %d)", x0, x1, axis);
  double &lo = axis == 0 ? box_.x0 : axis == 1 ? box_.y0 : box_.z0, &hi = axis == 0 ? box_.x1 : axis == 1 ? box_.y1 : box_.z1;
  const double s = (x1 - x0) / (hi - lo), a = lo;
  for (double &x : lines_[axis]) x = x0 + (x - a) * s;
  lines_[axis].front() = x0, lines_[axis].back() = x1;
  lo = x0, hi = x1;
  PetscCall(refreshCoordinates());
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::displaceNodes(const std::function<void(const double x[], double d[])> &d) {
  PetscFunctionBeginUser;
  for (PetscInt n = 0; n < ghostedNodes(); ++n) {
    double dn[3] = {0, 0, 0};
    d(&coords_[dim_ * n], dn);
    for (int a = 0; a < dim_; ++a) coords_[dim_ * n + a] += dn[a];
  }
  deformed_ = true;
  PetscFunctionReturn(0);
}


namespace {

// The dofs coupled to node i along one axis: the nodes of the elements around it, and how many
// of them (and of those elements) this rank owns. Periodic indices wrap.
struct AxisCoupling {
  PetscInt nodes, ownedNodes, elements, ownedElements;
};

AxisCoupling couple(PetscInt i, PetscInt p, PetscInt m, PetscInt n0, PetscInt n1, PetscInt e0, PetscInt e1,
                    bool periodic) {
  // Element e spans nodes [p e, p e + p], so node i touches e = ceil(i/p) - 1 ... floor(i/p).
  PetscInt lo = (i + p - 1) / p - 1, hi = i / p;
  if (!periodic) {
    lo = std::max<PetscInt>(0, lo);
    hi = std::min<PetscInt>(m - 1, hi);
  }
  const PetscInt nodesTotal = periodic ? p * m : p * m + 1;
  AxisCoupling c{0, 0, hi - lo + 1, 0};
  for (PetscInt e = lo; e <= hi; ++e) {
    const PetscInt w = (e % m + m) % m;
    c.ownedElements += (w >= e0 && w < e1);
  }
  for (PetscInt k = p * lo; k <= p * hi + p; ++k) {
    const PetscInt w = periodic ? (k % nodesTotal + nodesTotal) % nodesTotal : k;
    ++c.nodes;
    c.ownedNodes += (w >= n0 && w < n1);
  }
  return c;
}

} // namespace

void Mesh::preallocation(std::vector<PetscInt> *diag, std::vector<PetscInt> *offdiag) const {
  const PetscInt p = order_, np = layout_.cellDofs(), dofs = layout_.nodalDofs();
  diag->clear();
  offdiag->clear();
  for (PetscInt k = s_[2]; k < s_[2] + n_[2]; ++k)
    for (PetscInt j = s_[1]; j < s_[1] + n_[1]; ++j)
      for (PetscInt i = s_[0]; i < s_[0] + n_[0]; ++i) {
        const PetscInt g[3] = {i, j, k};
        PetscInt nodesTotal = 1, nodesOwned = 1, elementsTotal = 1, elementsOwned = 1;
        for (int a = 0; a < dim_; ++a) {
          const AxisCoupling c = couple(g[a], p, m_[a], s_[a], s_[a] + n_[a], e0_[a], e1_[a], a == 0 && periodicX_);
          nodesTotal *= c.nodes, nodesOwned *= c.ownedNodes, elementsTotal *= c.elements, elementsOwned *= c.ownedElements;
        }
        const PetscInt total = nodesTotal * dofs + elementsTotal * np, owned = nodesOwned * dofs + elementsOwned * np;
        for (PetscInt c = 0; c < dofs; ++c) {
          diag->push_back(owned);
          offdiag->push_back(total - owned);
        }
      }
  auto ownedNodesOf = [p](PetscInt e, PetscInt n0, PetscInt n1, PetscInt total, bool periodic) {
    PetscInt owned = 0;
    for (PetscInt k = p * e; k <= p * e + p; ++k) {
      const PetscInt w = periodic ? k % total : k;
      owned += (w >= n0 && w < n1);
    }
    return owned;
  };
  for (PetscInt ek = e0_[2]; ek < e1_[2]; ++ek)
    for (PetscInt ej = e0_[1]; ej < e1_[1]; ++ej)
      for (PetscInt ei = e0_[0]; ei < e1_[0]; ++ei) {
        const PetscInt e[3] = {ei, ej, ek};
        PetscInt owned = 1;
        for (int a = 0; a < dim_; ++a) owned *= ownedNodesOf(e[a], s_[a], s_[a] + n_[a], nodes(a), a == 0 && periodicX_);
        for (PetscInt k = 0; k < np; ++k) {
          diag->push_back(owned * dofs + np);
          offdiag->push_back((nodesPerElement_ - owned) * dofs);
        }
      }
}

void Mesh::elementNodes(const PetscInt e[3], PetscInt nodes[]) const {
  const PetscInt p = order_, q = p + 1;
  if (dim_ == 2) {
    for (PetscInt b = 0; b <= p; ++b)
      for (PetscInt a = 0; a <= p; ++a) nodes[a + q * b] = (p * e[0] + a - gs_[0]) + (p * e[1] + b - gs_[1]) * gn_[0];
    return;
  }
  for (PetscInt c = 0; c <= p; ++c)
    for (PetscInt b = 0; b <= p; ++b)
      for (PetscInt a = 0; a <= p; ++a)
        nodes[a + q * (b + q * c)] = (p * e[0] + a - gs_[0]) + gn_[0] * ((p * e[1] + b - gs_[1]) + gn_[1] * (p * e[2] + c - gs_[2]));
}

bool Mesh::elementInHalo(const PetscInt e[3]) const {
  const PetscInt p = order_;
  for (int a = 0; a < dim_; ++a)
    if (!(p * e[a] >= gs_[a] && p * e[a] + p < gs_[a] + gn_[a])) return false;
  return true;
}

PetscInt Mesh::haloElementX(PetscInt ei) const {
  if (!periodicX_) return ei;
  const PetscInt p = order_;
  for (PetscInt shift : {0, 1, -1}) {
    const PetscInt e = ei + shift * m_[0];
    if (p * e >= gs_[0] && p * e + p < gs_[0] + gn_[0]) return e;
  }
  return ei;
}

bool Mesh::locate(double x[], PetscInt e[3], double xi[]) const {
  const double period = box_.x1 - box_.x0;
  if (periodicX_) {
    x[0] = box_.x0 + std::fmod(x[0] - box_.x0, period);
    if (x[0] < box_.x0) x[0] += period;
    if (x[0] >= box_.x1) x[0] = box_.x0;  // fmod round-off at the seam
  }
  e[2] = 0;
  if (deformed_) return false;
  for (int a = 0; a < dim_; ++a)
    if (!(x[a] >= box_.lo(a) && x[a] <= box_.hi(a))) return false;
  auto find = [](const std::vector<double> &lines, double v) {
    const PetscInt m = (PetscInt)lines.size() - 1;
    PetscInt e = (PetscInt)(std::upper_bound(lines.begin(), lines.end(), v) - lines.begin()) - 1;
    return std::min<PetscInt>(std::max<PetscInt>(e, 0), m - 1);
  };
  // Tensor-product elements: the multilinear map is separable, so the inverse is exact.
  for (int a = 0; a < dim_; ++a) {
    e[a] = find(lines_[a], x[a]);
    xi[a] = 2 * (x[a] - lines_[a][e[a]]) / (lines_[a][e[a] + 1] - lines_[a][e[a]]) - 1;
  }
  if (columns_.empty()) return true;
  // Column mesh: x fixes xi; the lines at that xi are increasing in j, and y is linear in eta.
  const double s = 0.5 * (1 + xi[0]);
  auto level = [&](PetscInt j) { return (1 - s) * columnLine(e[0], j) + s * columnLine(e[0] + 1, j); };
  PetscInt lo = 0, hi = m_[1];
  while (hi - lo > 1) {
    const PetscInt mid = (lo + hi) / 2;
    (level(mid) <= x[1] ? lo : hi) = mid;
  }
  e[1] = lo;
  xi[1] = 2 * (x[1] - level(lo)) / (level(lo + 1) - level(lo)) - 1;
  return true;
}

double Mesh::columnHeight(const PetscInt e[3], const double xi[]) const {
  const double s = 0.5 * (1 + xi[0]), t = 0.5 * (1 + xi[1]);
  const PetscInt i = e[0], j = e[1];
  return (1 - s) * ((1 - t) * columnLine(i, j) + t * columnLine(i, j + 1)) + s * ((1 - t) * columnLine(i + 1, j) + t * columnLine(i + 1, j + 1));
}

PetscErrorCode Mesh::setColumnLines(const std::vector<double> &heights) {
  PetscFunctionBeginUser;
  PetscCheck(dim_ == 2 && !periodicX_ && !deformed_, comm_, PETSC_ERR_SUP, "a layer-following mesh is 2-D, bounded in x and undeformed");
  const PetscInt rows = m_[1] + 1;
  PetscCheck((PetscInt)heights.size() == (m_[0] + 1) * rows, comm_, PETSC_ERR_PLIB, "column lines: %zu heights for %" PetscInt_FMT " x %" PetscInt_FMT " corners", heights.size(),
             m_[0] + 1, rows);
  for (PetscInt i = 0; i <= m_[0]; ++i) {
    const double *c = &heights[i * rows];
    PetscCheck(c[0] == box_.y0 && c[m_[1]] == box_.y1, comm_, PETSC_ERR_PLIB, "column lines: column %" PetscInt_FMT " does not span the box", i);
    for (PetscInt j = 0; j < m_[1]; ++j)
      PetscCheck(c[j + 1] > c[j], comm_, PETSC_ERR_ARG_OUTOFRANGE, "the layer-following mesh folds over itself: column %" PetscInt_FMT ", lines %" PetscInt_FMT " and %" PetscInt_FMT " at %g and %g",
                 i, j, j + 1, c[j], c[j + 1]);
  }
  columns_ = heights;
  PetscCall(refreshCoordinates());
  PetscFunctionReturn(0);
}

void Mesh::pointAt(const PetscInt e[3], const double xi[], double x[]) const {
  for (int d = 0; d < dim_; ++d) x[d] = lines_[d][e[d]] + 0.5 * (1 + xi[d]) * (lines_[d][e[d] + 1] - lines_[d][e[d]]);
  if (!columns_.empty()) x[1] = columnHeight(e, xi);
}

double Mesh::jacobianAt(const PetscInt e[3], const double xi[]) const {
  double j = 1;
  for (int d = 0; d < dim_; ++d) j *= 0.5 * elementSize(d, e[d]);
  if (columns_.empty()) return j;
  // dy/deta is half the column's height at xi (linear in xi); x depends on xi alone.
  const double s = 0.5 * (1 + xi[0]), lower = (1 - s) * columnLine(e[0], e[1]) + s * columnLine(e[0] + 1, e[1]),
               upper = (1 - s) * columnLine(e[0], e[1] + 1) + s * columnLine(e[0] + 1, e[1] + 1);
  return 0.5 * elementSize(0, e[0]) * 0.5 * (upper - lower);
}

double Mesh::elementVolume(const PetscInt e[3]) const {
  double v = 1;
  for (int d = 0; d < dim_; ++d) v *= elementSize(d, e[d]);
  if (columns_.empty()) return v;
  const PetscInt i = e[0], j = e[1];
  return elementSize(0, i) * 0.5 * (columnLine(i, j + 1) - columnLine(i, j) + columnLine(i + 1, j + 1) - columnLine(i + 1, j));
}

void Mesh::elementCentroid(const PetscInt e[3], double c[]) const {
  double xi[3] = {0, 0, 0};
  if (columns_.empty()) return pointAt(e, xi, c);
  // 2 x 2 Gauss: exact for x det J, which is at most quadratic in each reference coordinate.
  const double g = 1 / std::sqrt(3.0);
  double sum[2] = {0, 0}, weight = 0;
  for (int q = 0; q < 4; ++q) {
    xi[0] = q & 1 ? g : -g, xi[1] = q & 2 ? g : -g;
    double x[2];
    pointAt(e, xi, x);
    const double w = jacobianAt(e, xi);
    sum[0] += w * x[0], sum[1] += w * x[1], weight += w;
  }
  c[0] = sum[0] / weight, c[1] = sum[1] / weight;
}

double Mesh::faceMeasure(const PetscInt e[3], int axis, int side) const {
  double measure = 1;
  for (int a = 0; a < dim_; ++a)
    if (a != axis) measure *= elementSize(a, e[a]);
  if (columns_.empty()) return measure;
  const PetscInt i = e[0], j = e[1];
  if (axis == 0) return columnLine(i + side, j + 1) - columnLine(i + side, j);  // a vertical side
  return std::hypot(elementSize(0, i), columnLine(i + 1, j + side) - columnLine(i, j + side));
}

double Mesh::minElementSide() const {
  double h = PETSC_MAX_REAL;
  for (int d = 0; d < dim_; ++d)
    for (PetscInt i = 0; i < m_[d]; ++i) h = std::min(h, elementSize(d, i));
  if (columns_.empty()) return h;
  for (PetscInt i = 0; i <= m_[0]; ++i)
    for (PetscInt j = 0; j < m_[1]; ++j) h = std::min(h, columnLine(i, j + 1) - columnLine(i, j));
  return h;
}

Mesh::Quality Mesh::quality() const {
  Quality q;
  if (columns_.empty()) {
    for (int a = 0; a < dim_; ++a)
      for (int b = 0; b < dim_; ++b)
        if (a != b)
          for (PetscInt i = 0; i < m_[a]; ++i)
            for (PetscInt j = 0; j < m_[b]; ++j) q.aspect = std::max(q.aspect, elementSize(a, i) / elementSize(b, j));
    return q;
  }
  for (PetscInt i = 0; i < m_[0]; ++i)
    for (PetscInt j = 0; j < m_[1]; ++j) {
      // Corners counter-clockwise from the lower left.
      const double x[4] = {lines_[0][i], lines_[0][i + 1], lines_[0][i + 1], lines_[0][i]},
                   y[4] = {columnLine(i, j), columnLine(i + 1, j), columnLine(i + 1, j + 1), columnLine(i, j + 1)};
      double shortest = PETSC_MAX_REAL, longest = 0;
      for (int k = 0; k < 4; ++k) {
        const int n = (k + 1) % 4, p = (k + 3) % 4;
        const double ax = x[n] - x[k], ay = y[n] - y[k], bx = x[p] - x[k], by = y[p] - y[k], la = std::hypot(ax, ay);
        shortest = std::min(shortest, la), longest = std::max(longest, la);
        q.angle = std::min(q.angle, std::acos(std::max(-1.0, std::min(1.0, (ax * bx + ay * by) / (la * std::hypot(bx, by))))) * 180 / M_PI);
      }
      q.aspect = std::max(q.aspect, longest / shortest);
    }
  return q;
}

} // namespace lamina
