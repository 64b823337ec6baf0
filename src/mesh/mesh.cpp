#include "lamina/mesh.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/archive.hpp"
#include "lamina/options.hpp"

namespace lamina {

PetscErrorCode MeshOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Mesh options", NULL);
  PetscCall(LaminaOptionsString("-element", "Element type (q1p0)", NULL, element, element, sizeof element, NULL));
  PetscCall(LaminaOptionsInt("-mx", "Elements in x", NULL, mx, &mx, NULL));
  PetscCall(LaminaOptionsInt("-my", "Elements in y", NULL, my, &my, NULL));
  PetscCall(LaminaOptionsReal("-x0", "Box left", NULL, box.x0, &box.x0, NULL));
  PetscCall(LaminaOptionsReal("-x1", "Box right", NULL, box.x1, &box.x1, NULL));
  PetscCall(LaminaOptionsReal("-y0", "Box bottom", NULL, box.y0, &box.y0, NULL));
  PetscCall(LaminaOptionsReal("-y1", "Box top", NULL, box.y1, &box.y1, NULL));
  PetscCall(LaminaOptionsBool("-periodic_x", "Periodic in x", NULL, periodicX, &periodicX, NULL));
  PetscCall(LaminaOptionsReal("-grid_ratio_x", "Last / first element width (geometric grading; 1 = uniform)", NULL, grading.ratioX, &grading.ratioX, NULL));
  {  // read again where the DMDA is made (processGrid); listed here for -help
    PetscInt rx = PETSC_DECIDE, ry = PETSC_DECIDE;
    PetscCall(LaminaOptionsInt("-nodal_da_processors_x", "Ranks along x of the mesh's process grid (default: PETSc's choice)", NULL, rx, &rx, NULL));
    PetscCall(LaminaOptionsInt("-nodal_da_processors_y", "Ranks along y of the mesh's process grid (default: PETSc's choice)", NULL, ry, &ry, NULL));
  }
  PetscCall(LaminaOptionsReal("-grid_ratio_y", "Last / first element height (geometric grading; 1 = uniform)", NULL, grading.ratioY, &grading.ratioY, NULL));
  PetscOptionsEnd();
  PetscCall(requireAtLeast(comm, "-mx", mx, 1));
  PetscCall(requireAtLeast(comm, "-my", my, 1));
  PetscCall(requirePositive(comm, "-grid_ratio_x", grading.ratioX));
  PetscCall(requirePositive(comm, "-grid_ratio_y", grading.ratioY));
  for (const auto &[name, v] : {std::pair{"-x0", box.x0}, {"-x1", box.x1}, {"-y0", box.y0}, {"-y1", box.y1}})
    PetscCall(requireFinite(comm, name, v));
  PetscCheck(box.x1 > box.x0, comm, kInputError, "options -x0/-x1: need x1 > x0, got %g, %g", (double)box.x0, (double)box.x1);
  PetscCheck(box.y1 > box.y0, comm, kInputError, "options -y0/-y1: need y1 > y0, got %g, %g", (double)box.y0, (double)box.y1);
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

PetscErrorCode Mesh::archive(Archive &ar) {
  PetscFunctionBeginUser;
  if (deformed_) PetscFunctionReturn(0);
  PetscCall(ar.reals("mesh/x_lines", &xLines_, true));
  PetscCall(ar.reals("mesh/y_lines", &yLines_, true));
  PetscCall(ar.real("mesh/box/x0", &box_.x0));
  PetscCall(ar.real("mesh/box/x1", &box_.x1));
  PetscCall(ar.real("mesh/box/y0", &box_.y0));
  PetscCall(ar.real("mesh/box/y1", &box_.y1));
  if (ar.reading()) {
    PetscCheck((PetscInt)xLines_.size() == mx_ + 1 && (PetscInt)yLines_.size() == my_ + 1, comm_, kInputError,
               "option -restart: the checkpoint's mesh is %zu x %zu elements, this run's %" PetscInt_FMT " x %" PetscInt_FMT,
               xLines_.size() - 1, yLines_.size() - 1, mx_, my_);
    PetscCall(refreshCoordinates());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "mesh: %s, %" PetscInt_FMT " x %" PetscInt_FMT " elements, box [%g, %g] x [%g, %g]%s, %" PetscInt_FMT
                                   " nodal dofs, %" PetscInt_FMT " cell dofs, %" PetscInt_FMT " unknowns, process grid %" PetscInt_FMT " x %" PetscInt_FMT "\n",
                                   element_->name(), mx_, my_, box_.x0, box_.x1, box_.y0, box_.y1, periodicX_ ? ", periodic x" : "",
                                   layout_.nodalDofs(), layout_.cellDofs(), globalSize_, ranksX_, ranksY_));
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
               "the mesh is too coarse for this many ranks: a rank owns no element (raise -mx/-my)");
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

std::vector<double> layerFittedLines(double y0, double y1, double a, double b, PetscInt m, PetscInt inside) {
  const PetscInt outside = (m - inside) / 2;
  const double first = (b - a) / inside;
  // Lines at distances first (r^k - 1) / (r - 1), k = 0 .. outside, from the interface; r by
  // bisection so that the last one is the wall at distance span.
  auto side = [&](double span) {
    auto covered = [&](double r, PetscInt k) { return std::fabs(r - 1) < 1e-12 ? first * k : first * (std::pow(r, k) - 1) / (r - 1); };
    double lo = 1e-3, hi = 1e3;
    for (int it = 0; it < 200; ++it) {
      const double mid = std::sqrt(lo * hi);
      (covered(mid, outside) < span ? lo : hi) = mid;
    }
    const double r = std::sqrt(lo * hi);
    std::vector<double> d(outside + 1);
    for (PetscInt k = 0; k <= outside; ++k) d[k] = k == outside ? span : covered(r, k);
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

PetscErrorCode Mesh::create(MPI_Comm comm, const ElementType &element, PetscInt mx, PetscInt my,
                            const Box &box, FieldLayout layout, bool periodicX, const Grading &grading) {
  PetscFunctionBeginUser;
  comm_ = comm;
  element_ = &element;
  mx_ = mx;
  my_ = my;
  box_ = box;
  layout.pressureDofs = element.pressureDofsPerElement();
  layout_ = layout;
  const PetscInt nodalDofs = layout.nodalDofs();
  periodicX_ = periodicX;
  const PetscInt p = element.order();
  PetscCheck(!periodicX || mx >= 3, comm, kInputError, "option -mx must be >= 3 with -periodic_x, got %" PetscInt_FMT, mx);
  xLines_ = gradedLines(box.x0, box.x1, mx, grading.ratioX);
  yLines_ = grading.linesY.empty() ? gradedLines(box.y0, box.y1, my, grading.ratioY) : grading.linesY;
  const bool increasing = std::adjacent_find(yLines_.begin(), yLines_.end(), [](double p, double q) { return q <= p; }) == yLines_.end();
  PetscCheck((PetscInt)yLines_.size() == my + 1 && yLines_.front() == box.y0 && yLines_.back() == box.y1 && increasing, comm, PETSC_ERR_PLIB, "mesh: %zu y lines for -my %" PetscInt_FMT " (need my + 1, strictly increasing, from y0 to y1)", yLines_.size(), my);

  // Ghost width 2 * order: the elements an owned element touches plus one more layer, so that
  // particles that leave the owned elements within a step can still be interpolated.
  PetscCall(checkDecomposition(comm, nodesX(), nodesY(), 2 * p, periodicX));
  PetscInt ranksX, ranksY;
  PetscCall(processGrid(comm, &ranksX, &ranksY));
  PetscCall(DMDACreate2d(comm, periodicX ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE, DM_BOUNDARY_NONE,
                         DMDA_STENCIL_BOX, nodesX(), nodesY(), ranksX, ranksY, nodalDofs, 2 * p,
                         NULL, NULL, &nodal_));
  PetscCall(DMSetOptionsPrefix(nodal_, "nodal_"));
  PetscCall(DMSetUp(nodal_));
  PetscCall(DMDASetFieldName(nodal_, 0, "vx"));
  PetscCall(DMDASetFieldName(nodal_, 1, "vy"));
  if (layout.rotation) PetscCall(DMDASetFieldName(nodal_, layout.rotationComponent(), "rotation"));

  PetscInt rx, ry;
  const PetscInt *lx, *ly;
  PetscCall(DMDAGetInfo(nodal_, NULL, NULL, NULL, NULL, &rx, &ry, NULL, NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCall(DMDAGetOwnershipRanges(nodal_, &lx, &ly, NULL));
  ranksX_ = rx;
  ranksY_ = ry;
  std::vector<PetscInt> cx, cy;
  PetscCall(cellOwnership(comm, rx, lx, p, mx, periodicX, &cx, &cellRankX_));
  PetscCall(cellOwnership(comm, ry, ly, p, my, false, &cy, &cellRankY_));
  PetscCall(DMDACreate2d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, mx, my, rx, ry,
                         layout_.cellDofs(), 0, cx.data(), cy.data(), &cells_));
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

  PetscInt nex, ney;
  PetscCall(DMDAGetCorners(cells_, &ex0_, &ey0_, NULL, &nex, &ney, NULL));
  ex1_ = ex0_ + nex;
  ey1_ = ey0_ + ney;
  PetscCall(DMDAGetGhostCorners(nodal_, &gxs_, &gys_, NULL, &gnx_, &gny_, NULL));
  PetscCall(DMDAGetCorners(nodal_, &xs_, &ys_, NULL, &nxOwned_, &nyOwned_, NULL));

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
  PetscCheck((PetscInt)nodalGlobal_.size() == gnx_ * gny_ * nodalDofs, comm, PETSC_ERR_PLIB,
             "unexpected nodal local-to-global size");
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
  const PetscInt p = element_->order();
  const double period = box_.x1 - box_.x0;
  auto lineAt = [p](const std::vector<double> &lines, PetscInt node) {
    const PetscInt e = std::min<PetscInt>(node / p, (PetscInt)lines.size() - 2), a = node - p * e;
    return lines[e] + (lines[e + 1] - lines[e]) * a / p;
  };
  coords_.resize(2 * gnx_ * gny_);
  const PetscInt nx = nodesX();
  for (PetscInt n = 0; n < gnx_ * gny_; ++n) {
    PetscInt i, j;
    nodeGridIndex(n, &i, &j);
    double shift = 0;
    if (periodicX_) {
      const PetscInt wraps = (i >= 0) ? i / nx : -((-i + nx - 1) / nx);
      shift = wraps * period;
      i -= wraps * nx;
    }
    coords_[2 * n] = lineAt(xLines_, i) + shift;
    coords_[2 * n + 1] = lineAt(yLines_, j);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::remapX(double x0, double x1) {
  PetscFunctionBeginUser;
  PetscCheck(!deformed_ && !periodicX_, comm_, PETSC_ERR_ARG_WRONGSTATE, "remapX needs a bounded, undeformed mesh");
  PetscCheck(x1 > x0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "remapX: the walls have met (x0 %g >= x1 %g)", x0, x1);
  const double s = (x1 - x0) / (box_.x1 - box_.x0), a = box_.x0;
  for (double &x : xLines_) x = x0 + (x - a) * s;
  xLines_.front() = x0, xLines_.back() = x1;
  box_.x0 = x0, box_.x1 = x1;
  PetscCall(refreshCoordinates());
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::displaceNodes(const std::function<void(const double x[2], double d[2])> &d) {
  PetscFunctionBeginUser;
  for (PetscInt n = 0; n < gnx_ * gny_; ++n) {
    double dn[2] = {0, 0};
    d(&coords_[2 * n], dn);
    coords_[2 * n] += dn[0], coords_[2 * n + 1] += dn[1];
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
  const PetscInt p = element_->order(), np = layout_.cellDofs(), dofs = layout_.nodalDofs();
  diag->clear();
  offdiag->clear();
  for (PetscInt j = ys_; j < ys_ + nyOwned_; ++j)
    for (PetscInt i = xs_; i < xs_ + nxOwned_; ++i) {
      const AxisCoupling cx = couple(i, p, mx_, xs_, xs_ + nxOwned_, ex0_, ex1_, periodicX_);
      const AxisCoupling cy = couple(j, p, my_, ys_, ys_ + nyOwned_, ey0_, ey1_, false);
      const PetscInt total = cx.nodes * cy.nodes * dofs + cx.elements * cy.elements * np;
      const PetscInt owned = cx.ownedNodes * cy.ownedNodes * dofs + cx.ownedElements * cy.ownedElements * np;
      for (PetscInt c = 0; c < dofs; ++c) {
        diag->push_back(owned);
        offdiag->push_back(total - owned);
      }
    }
  const PetscInt nx = nodesX();
  auto ownedNodesOf = [p](PetscInt e, PetscInt n0, PetscInt n1, PetscInt total, bool periodic) {
    PetscInt owned = 0;
    for (PetscInt k = p * e; k <= p * e + p; ++k) {
      const PetscInt w = periodic ? k % total : k;
      owned += (w >= n0 && w < n1);
    }
    return owned;
  };
  for (PetscInt ej = ey0_; ej < ey1_; ++ej)
    for (PetscInt ei = ex0_; ei < ex1_; ++ei) {
      const PetscInt nodes = (p + 1) * (p + 1);
      const PetscInt owned = ownedNodesOf(ei, xs_, xs_ + nxOwned_, nx, periodicX_) *
                             ownedNodesOf(ej, ys_, ys_ + nyOwned_, nodesY(), false);
      for (PetscInt k = 0; k < np; ++k) {
        diag->push_back(owned * dofs + np);
        offdiag->push_back((nodes - owned) * dofs);
      }
    }
}

void Mesh::elementNodes(PetscInt ei, PetscInt ej, PetscInt nodes[]) const {
  const PetscInt p = element_->order();
  for (PetscInt b = 0; b <= p; ++b)
    for (PetscInt a = 0; a <= p; ++a) nodes[a + (p + 1) * b] = (p * ei + a - gxs_) + (p * ej + b - gys_) * gnx_;
}

bool Mesh::elementInHalo(PetscInt ei, PetscInt ej) const {
  const PetscInt p = element_->order();
  return p * ei >= gxs_ && p * ei + p < gxs_ + gnx_ && p * ej >= gys_ && p * ej + p < gys_ + gny_;
}

PetscInt Mesh::haloElementX(PetscInt ei) const {
  if (!periodicX_) return ei;
  const PetscInt p = element_->order();
  for (PetscInt shift : {0, 1, -1}) {
    const PetscInt e = ei + shift * mx_;
    if (p * e >= gxs_ && p * e + p < gxs_ + gnx_) return e;
  }
  return ei;
}

bool Mesh::locate(double x[2], PetscInt *ei, PetscInt *ej, double xi[2]) const {
  const double period = box_.x1 - box_.x0;
  if (periodicX_) {
    x[0] = box_.x0 + std::fmod(x[0] - box_.x0, period);
    if (x[0] < box_.x0) x[0] += period;
    if (x[0] >= box_.x1) x[0] = box_.x0;  // fmod round-off at the seam
  }
  if (deformed_) return false;
  if (!(x[0] >= box_.x0 && x[0] <= box_.x1 && x[1] >= box_.y0 && x[1] <= box_.y1)) return false;
  auto find = [](const std::vector<double> &lines, double v) {
    const PetscInt m = (PetscInt)lines.size() - 1;
    PetscInt e = (PetscInt)(std::upper_bound(lines.begin(), lines.end(), v) - lines.begin()) - 1;
    return std::min<PetscInt>(std::max<PetscInt>(e, 0), m - 1);
  };
  *ei = find(xLines_, x[0]);
  *ej = find(yLines_, x[1]);
  // Tensor-product elements: the bilinear map is separable, so the inverse is exact.
  xi[0] = 2 * (x[0] - xLines_[*ei]) / (xLines_[*ei + 1] - xLines_[*ei]) - 1;
  xi[1] = 2 * (x[1] - yLines_[*ej]) / (yLines_[*ej + 1] - yLines_[*ej]) - 1;
  return true;
}

void Mesh::nodeGridIndex(PetscInt localNode, PetscInt *i, PetscInt *j) const {
  *i = gxs_ + localNode % gnx_;
  *j = gys_ + localNode / gnx_;
}

PetscInt Mesh::pressureGlobalIndex(PetscInt ei, PetscInt ej, PetscInt k) const {
  return cellGlobal_[cellLocalIndex(ei, ej) * layout_.cellDofs() + k];
}

} // namespace lamina
