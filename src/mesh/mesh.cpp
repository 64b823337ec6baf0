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
