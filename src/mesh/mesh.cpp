#include "lamina/mesh.hpp"

#include <algorithm>

#include "lamina/options.hpp"

namespace lamina {

Mesh::~Mesh() {
  ISDestroy(&isNodal_);
  ISDestroy(&isPressure_);
  DMDestroy(&pack_);
  DMDestroy(&cells_);
  DMDestroy(&nodal_);
}

// Element e spans nodes order*e .. order*e + order and belongs to the rank that owns its last
// node, so every node an owned element touches lies within the nodal ghost width (= order).
static PetscErrorCode cellOwnership(MPI_Comm comm, PetscInt ranks, const PetscInt *nodeRange,
                                    PetscInt order, PetscInt elements, std::vector<PetscInt> *cells) {
  PetscFunctionBeginUser;
  cells->assign(ranks, 0);
  PetscInt start = 0;
  for (PetscInt r = 0; r < ranks; ++r) {
    const PetscInt end = start + nodeRange[r];
    for (PetscInt e = 0; e < elements; ++e)
      if (order * e + order >= start && order * e + order < end) ++(*cells)[r];
    PetscCheck((*cells)[r] > 0, comm, kInputError,
               "the mesh is too coarse for this many ranks: a rank owns no element (raise -mx/-my)");
    start = end;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::create(MPI_Comm comm, const ElementType &element, PetscInt mx, PetscInt my,
                            const Box &box, PetscInt nodalDofs) {
  PetscFunctionBeginUser;
  comm_ = comm;
  element_ = &element;
  mx_ = mx;
  my_ = my;
  box_ = box;
  nodalDofs_ = nodalDofs;
  const PetscInt p = element.order();

  PetscCall(DMDACreate2d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, p * mx + 1,
                         p * my + 1, PETSC_DECIDE, PETSC_DECIDE, nodalDofs, p, NULL, NULL, &nodal_));
  PetscCall(DMSetOptionsPrefix(nodal_, "nodal_"));
  PetscCall(DMSetUp(nodal_));
  PetscCall(DMDASetUniformCoordinates(nodal_, box.x0, box.x1, box.y0, box.y1, 0, 0));
  PetscCall(DMDASetFieldName(nodal_, 0, "vx"));
  PetscCall(DMDASetFieldName(nodal_, 1, "vy"));
  if (nodalDofs > 2) PetscCall(DMDASetFieldName(nodal_, 2, "rotation"));

  PetscInt rx, ry;
  const PetscInt *lx, *ly;
  PetscCall(DMDAGetInfo(nodal_, NULL, NULL, NULL, NULL, &rx, &ry, NULL, NULL, NULL, NULL, NULL,
                        NULL, NULL));
  PetscCall(DMDAGetOwnershipRanges(nodal_, &lx, &ly, NULL));
  std::vector<PetscInt> cx, cy;
  PetscCall(cellOwnership(comm, rx, lx, p, mx, &cx));
  PetscCall(cellOwnership(comm, ry, ly, p, my, &cy));
  PetscCall(DMDACreate2d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, mx, my, rx,
                         ry, element.pressureDofsPerElement(), 0, cx.data(), cy.data(), &cells_));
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
  PetscCall(DMCompositeGetNumberDM(pack_, &n));
  Vec g;
  PetscCall(DMCreateGlobalVector(pack_, &g));
  PetscCall(VecGetSize(g, &globalSize_));
  PetscCall(VecDestroy(&g));
  PetscCall(refreshCoordinates());
  PetscFunctionReturn(0);
}

PetscErrorCode Mesh::refreshCoordinates() {
  PetscFunctionBeginUser;
  Vec local;
  PetscCall(DMGetCoordinatesLocal(nodal_, &local));
  const PetscScalar *a;
  PetscInt n;
  PetscCall(VecGetLocalSize(local, &n));
  PetscCall(VecGetArrayRead(local, &a));
  coords_.assign(a, a + n);
  PetscCall(VecRestoreArrayRead(local, &a));
  PetscFunctionReturn(0);
}

namespace {

// Along one axis: the elements touching node i, the nodes of those elements, and how many of
// each lie in this rank's owned ranges.
struct AxisCoupling {
  PetscInt nodes, ownedNodes, elements, ownedElements;
};

AxisCoupling couple(PetscInt i, PetscInt p, PetscInt m, PetscInt n0, PetscInt n1, PetscInt e0, PetscInt e1) {
  // Element e spans nodes [p e, p e + p], so node i touches e = ceil(i/p) - 1 ... floor(i/p).
  const PetscInt lo = std::max<PetscInt>(0, (i + p - 1) / p - 1), hi = std::min<PetscInt>(m - 1, i / p);
  auto overlap = [](PetscInt a0, PetscInt a1, PetscInt b0, PetscInt b1) {
    return std::max<PetscInt>(0, std::min(a1, b1) - std::max(a0, b0));
  };
  const PetscInt nLo = p * lo, nHi = p * hi + p + 1;  // [nLo, nHi)
  return {nHi - nLo, overlap(nLo, nHi, n0, n1), hi - lo + 1, overlap(lo, hi + 1, e0, e1)};
}

} // namespace

void Mesh::preallocation(std::vector<PetscInt> *diag, std::vector<PetscInt> *offdiag) const {
  const PetscInt p = element_->order(), np = element_->pressureDofsPerElement(), dofs = nodalDofs_;
  diag->clear();
  offdiag->clear();
  for (PetscInt j = ys_; j < ys_ + nyOwned_; ++j)
    for (PetscInt i = xs_; i < xs_ + nxOwned_; ++i) {
      const AxisCoupling cx = couple(i, p, mx_, xs_, xs_ + nxOwned_, ex0_, ex1_);
      const AxisCoupling cy = couple(j, p, my_, ys_, ys_ + nyOwned_, ey0_, ey1_);
      const PetscInt total = cx.nodes * cy.nodes * dofs + cx.elements * cy.elements * np;
      const PetscInt owned = cx.ownedNodes * cy.ownedNodes * dofs + cx.ownedElements * cy.ownedElements * np;
      for (PetscInt c = 0; c < dofs; ++c) {
        diag->push_back(owned);
        offdiag->push_back(total - owned);
      }
    }
  auto ownedNodesOf = [](PetscInt e, PetscInt p, PetscInt n0, PetscInt n1) {
    return std::max<PetscInt>(0, std::min(p * e + p + 1, n1) - std::max(p * e, n0));
  };
  for (PetscInt ej = ey0_; ej < ey1_; ++ej)
    for (PetscInt ei = ex0_; ei < ex1_; ++ei) {
      const PetscInt nodes = (p + 1) * (p + 1);
      const PetscInt owned = ownedNodesOf(ei, p, xs_, xs_ + nxOwned_) * ownedNodesOf(ej, p, ys_, ys_ + nyOwned_);
      for (PetscInt k = 0; k < np; ++k) {
        diag->push_back(owned * dofs + np);
        offdiag->push_back((nodes - owned) * dofs);
      }
    }
}

void Mesh::elementNodes(PetscInt ei, PetscInt ej, PetscInt nodes[]) const {
  const PetscInt p = element_->order();
  for (PetscInt b = 0; b <= p; ++b)
    for (PetscInt a = 0; a <= p; ++a)
      nodes[a + (p + 1) * b] = (p * ei + a - gxs_) + (p * ej + b - gys_) * gnx_;
}

void Mesh::nodeGridIndex(PetscInt localNode, PetscInt *i, PetscInt *j) const {
  *i = gxs_ + localNode % gnx_;
  *j = gys_ + localNode / gnx_;
}

PetscInt Mesh::pressureGlobalIndex(PetscInt ei, PetscInt ej, PetscInt k) const {
  return cellGlobal_[cellLocalIndex(ei, ej) * element_->pressureDofsPerElement() + k];
}

} // namespace lamina
