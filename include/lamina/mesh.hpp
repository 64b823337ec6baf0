// The structured mesh: a nodal DMDA (velocity, later + Cosserat rotation) and an element-centred
// DMDA (pressure) on the same process grid, packed in a DMComposite.
#pragma once
#include <petscdmcomposite.h>
#include <petscdmda.h>

#include <functional>
#include <vector>

#include "lamina/element.hpp"
#include "lamina/field_layout.hpp"

namespace lamina {

struct Box {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
};

// Tensor-product spacing: element sizes grow geometrically so that the last element is `ratio`
// times the first along that axis (1 = uniform).
struct Grading {
  double ratioX = 1, ratioY = 1;
  std::vector<double> linesY;  // explicit y lines (my + 1, increasing), e.g. fitted to layers; empty: ratioY
};

// Element lines 0..m of [y0, y1] with the layer [a, b] meshed by `inside` equal elements and
// (m - inside) / 2 on each side, growing geometrically from the layer's element size h / inside
// at the interface to the wall (shrinking, if the elements outside are more than uniform ones
// would need): a and b are element lines, and the shear boundary layers at the interfaces are
// resolved at the layer's spacing. m - inside must be even and positive.
std::vector<double> layerFittedLines(double y0, double y1, double a, double b, PetscInt m, PetscInt inside);

// Element lines 0..m of [a, b] with geometric grading (last / first element size = ratio).
std::vector<double> gradedLines(double a, double b, PetscInt m, double ratio);

enum Wall { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };

// The mesh module's options: -element, -mx, -my, -x0, -x1, -y0, -y1, -periodic_x,
// -grid_ratio_x, -grid_ratio_y. setFromOptions starts from the values set (the scene's defaults).
struct MeshOptions {
  char element[32] = "q1p0";
  PetscInt mx = 32, my = 32;
  Box box;
  PetscBool periodicX = PETSC_FALSE;
  Grading grading;
  PetscErrorCode setFromOptions(MPI_Comm comm);
};

class Archive;

// Whether a DMDA of M x N nodes with this ghost width can be split over the communicator's
// ranks; one line naming -mx/-my when not.
PetscErrorCode checkDecomposition(MPI_Comm comm, PetscInt M, PetscInt N, PetscInt width, bool periodicX);

class Mesh {
public:
  Mesh() = default;
  Mesh(const Mesh &) = delete;
  Mesh &operator=(const Mesh &) = delete;
  ~Mesh();

  // layout: the fields per node and per element (its pressureDofs is set from the element).
  // periodicX wraps the mesh in x.
  PetscErrorCode create(MPI_Comm comm, const ElementType &element, PetscInt mx, PetscInt my,
                        const Box &box, FieldLayout layout, bool periodicX = false,
                        const Grading &grading = Grading{});
  // Element lines and box (they move with a shortening box's walls); deformed meshes are
  // rebuilt by their scene instead.
  PetscErrorCode archive(Archive &ar);
  PetscErrorCode view(PetscViewer viewer) const;
  const FieldLayout &layout() const { return layout_; }
  // Dofs per element in the cell DMDA: the element's pressure dofs, then the multiplier if any.
  PetscInt cellDofs() const { return layout_.cellDofs(); }

  const ElementType &element() const { return *element_; }
  MPI_Comm comm() const { return comm_; }
  PetscInt mx() const { return mx_; }
  PetscInt my() const { return my_; }
  PetscInt nodalDofs() const { return layout_.nodalDofs(); }
  const Box &box() const { return box_; }
  DM nodal() const { return nodal_; }
  DM cells() const { return cells_; }
  DM pack() const { return pack_; }
  IS velocityIS() const { return isNodal_; }
  IS pressureIS() const { return isPressure_; }
  PetscInt globalSize() const { return globalSize_; }
  bool periodicX() const { return periodicX_; }
  // Nodes per direction of the global grid (periodic x: the last column is the first).
  PetscInt nodesX() const { return element_->order() * mx_ + (periodicX_ ? 0 : 1); }
  PetscInt nodesY() const { return element_->order() * my_ + 1; }

  // Owned element range [ex0, ex1) x [ey0, ey1).
  PetscInt ex0() const { return ex0_; }
  PetscInt ex1() const { return ex1_; }
  PetscInt ey0() const { return ey0_; }
  PetscInt ey1() const { return ey1_; }
  PetscInt ownedElements() const { return (ex1_ - ex0_) * (ey1_ - ey0_); }

  // Ghosted-local node indices of element (ei, ej), in the element type's node order. With
  // periodic x, ei may lie one period outside [0, mx) to name the copy in this rank's halo.
  void elementNodes(PetscInt ei, PetscInt ej, PetscInt nodes[]) const;
  // The nodes of element (ei, ej) and their coordinates X[a] (what every element kernel reads).
  void elementGeometry(PetscInt ei, PetscInt ej, PetscInt nodes[], double X[][2]) const {
    elementNodes(ei, ej, nodes);
    for (int a = 0; a < element_->nodesPerElement(); ++a)
      for (int d = 0; d < 2; ++d) X[a][d] = coords_[2 * nodes[a] + d];
  }
  // True when every node of element (ei, ej) (unwrapped index) is in the ghosted local range:
  // values there can be interpolated on this rank.
  bool elementInHalo(PetscInt ei, PetscInt ej) const;

  // Moves the side walls to [x0, x1], keeping each element's share of the length (the shortening
  // box remaps its mesh to the walls every step). Element ownership does not change.
  PetscErrorCode remapX(double x0, double x1);
  // Displaces every node by d(x) evaluated at its current position (a conforming interface
  // perturbation). The same function runs on every rank, so ghost copies agree. The mesh is then
  // no longer tensor-product: locate() refuses and particles cannot be used on it.
  PetscErrorCode displaceNodes(const std::function<void(const double x[2], double d[2])> &d);
  bool deformed() const { return deformed_; }

  // Point location on the tensor-product grid (binary search, any spacing). Returns false for a
  // point outside the box in a non-periodic direction, and on a deformed mesh. x is wrapped into
  // [x0, x1) when periodic.
  bool locate(double x[2], PetscInt *ei, PetscInt *ej, double xi[2]) const;
  // The element index (possibly one period shifted) under which element ei is in this rank's
  // halo, or the index itself when it is not.
  PetscInt haloElementX(PetscInt ei) const;
  // The process grid: ranks along x and y.
  PetscInt ranksX() const { return ranksX_; }
  PetscInt ranksY() const { return ranksY_; }
  // Rank owning element (ei, ej) (ei in [0, mx)).
  PetscMPIInt elementOwner(PetscInt ei, PetscInt ej) const {
    return (PetscMPIInt)(cellRankX_[ei] + cellRankY_[ej] * ranksX_);
  }
  bool ownsElement(PetscInt ei, PetscInt ej) const {
    return ei >= ex0_ && ei < ex1_ && ej >= ey0_ && ej < ey1_;
  }
  // Element corner lines: element i spans [lineX(i), lineX(i+1)].
  double lineX(PetscInt i) const { return xLines_[i]; }
  double lineY(PetscInt j) const { return yLines_[j]; }
  double elementWidth(PetscInt ei) const { return xLines_[ei + 1] - xLines_[ei]; }
  double elementHeight(PetscInt ej) const { return yLines_[ej + 1] - yLines_[ej]; }
  // Coordinates of a ghosted-local node.
  const double *nodeCoordinates(PetscInt localNode) const { return &coords_[2 * localNode]; }
  // Ghosted-local node index -> global (i, j) grid index.
  void nodeGridIndex(PetscInt localNode, PetscInt *i, PetscInt *j) const;
  PetscInt ghostedNodes() const { return gnx_ * gny_; }
  // Ghosted-local index of grid node (i, j) (i may lie one period beyond the end when periodic).
  PetscInt localNodeIndex(PetscInt i, PetscInt j) const { return (i - gxs_) + (j - gys_) * gnx_; }
  // Owned node range [xs, xs + nx) x [ys, ys + ny).
  void ownedNodes(PetscInt *xs, PetscInt *nx, PetscInt *ys, PetscInt *ny) const {
    *xs = xs_, *nx = nxOwned_, *ys = ys_, *ny = nyOwned_;
  }
  // Composite-global index of dof c of ghosted-local node, and of pressure dof k of an element.
  PetscInt nodalGlobalIndex(PetscInt localNode, PetscInt c) const {
    return nodalGlobal_[layout_.nodalDofs() * localNode + c];
  }
  PetscInt pressureGlobalIndex(PetscInt ei, PetscInt ej, PetscInt k) const;
  // Index of an owned element in the pressure DMDA's local vector.
  PetscInt cellLocalIndex(PetscInt ei, PetscInt ej) const {
    return (ei - ex0_) + (ej - ey0_) * (ex1_ - ex0_);
  }

  // Nonzeros per owned row of the coupled (nodal + cell) matrix, split into the diagonal and
  // off-diagonal blocks, in the composite's local row order: computed from the grid
  // connectivity (every nodal dof couples to all dofs of the elements around its node).
  void preallocation(std::vector<PetscInt> *diag, std::vector<PetscInt> *offdiag) const;

private:
  PetscErrorCode refreshCoordinates();

  MPI_Comm comm_ = MPI_COMM_NULL;
  const ElementType *element_ = nullptr;
  PetscInt mx_ = 0, my_ = 0;
  FieldLayout layout_;
  bool periodicX_ = false;
  bool deformed_ = false;
  PetscInt ranksX_ = 1, ranksY_ = 1;
  std::vector<PetscInt> cellRankX_, cellRankY_;  // owning process column / row of each element
  std::vector<double> xLines_, yLines_;            // element boundaries (mx + 1, my + 1)
  Box box_;
  DM nodal_ = nullptr, cells_ = nullptr, pack_ = nullptr;
  IS isNodal_ = nullptr, isPressure_ = nullptr;
  PetscInt globalSize_ = 0;
  PetscInt ex0_ = 0, ex1_ = 0, ey0_ = 0, ey1_ = 0;
  PetscInt gxs_ = 0, gys_ = 0, gnx_ = 0, gny_ = 0;
  PetscInt xs_ = 0, ys_ = 0, nxOwned_ = 0, nyOwned_ = 0;  // owned node range
  std::vector<double> coords_;         // ghosted-local node coordinates
  std::vector<PetscInt> nodalGlobal_;  // ghosted-local nodal dof -> composite global
  std::vector<PetscInt> cellGlobal_;   // owned cell dof -> composite global
};

} // namespace lamina
