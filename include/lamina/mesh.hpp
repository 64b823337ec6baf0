// The structured mesh, in 2-D or 3-D (the dimension is a runtime value here: the PETSc objects
// take it; the element and kernels above take it as a template argument): a nodal DMDA
// (velocity, + Cosserat rotation in 2-D) and an element-centred DMDA (pressure, + the spin
// multiplier) on the same process grid, packed in a DMComposite. Every axis is stored alike
// (element lines, ownership, ghost range); the 2-D accessors (mx, ex0, lineX, ...) name axes 0
// and 1, and a 2-D mesh has one element and one node along its z axis so that the generic loops
// run once there.
#pragma once
#include <petscdmcomposite.h>
#include <petscdmda.h>

#include <functional>
#include <vector>

#include "lamina/element.hpp"
#include "lamina/field_layout.hpp"

namespace lamina {

struct Box {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1, z0 = 0, z1 = 1;  // z: 3-D only
  double lo(int axis) const { return axis == 0 ? x0 : axis == 1 ? y0 : z0; }
  double hi(int axis) const { return axis == 0 ? x1 : axis == 1 ? y1 : z1; }
};

// Tensor-product spacing: element sizes grow geometrically so that the last element is `ratio`
// times the first along that axis (1 = uniform).
struct Grading {
  double ratioX = 1, ratioY = 1, ratioZ = 1;
  // Explicit lines of the vertical axis (y in 2-D, z in 3-D; count + 1, increasing), e.g.
  // fitted to layers; empty: that axis's ratio.
  std::vector<double> linesVertical;
};

// Element lines 0..m of [y0, y1] with the layer [a, b] meshed by `inside` equal elements and
// (m - inside) / 2 on each side, growing geometrically from the layer's element size h / inside
// at the interface to the wall (shrinking, if the elements outside are more than uniform ones
// would need): a and b are element lines, and the shear boundary layers at the interfaces are
// resolved at the layer's spacing. m - inside must be even and positive. outer > 0: one more
// line on each side at that distance from the layer (the matrix's outer interfaces), each band
// graded on its own.
std::vector<double> layerFittedLines(double y0, double y1, double a, double b, PetscInt m, PetscInt inside, double outer = 0);

// The lines of one column of a layer-following mesh: the reference lines (from y0 to y1) moved
// so that line interfaces[k] lies at heights[k] (increasing), each interval between walls and
// interfaces stretched linearly: the grading and the element counts of each interval are kept.
std::vector<double> followingColumn(const std::vector<double> &reference, const std::vector<PetscInt> &interfaces, const std::vector<double> &heights);

// Element lines 0..m of [a, b] with geometric grading (last / first element size = ratio).
std::vector<double> gradedLines(double a, double b, PetscInt m, double ratio);

// The walls of the box: x0, x1, y0, y1 and, in 3-D, z0 (back), z1 (front); wall 2 a + s is the
// side s (0: low, 1: high) of axis a.
enum Wall { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3, kBack = 4, kFront = 5 };
constexpr int kMaxWalls = 6;

// The mesh module's options: -element, -mx, -my, -mz, -x0, -x1, -y0, -y1, -z0, -z1, -periodic_x,
// -grid_ratio_x, -grid_ratio_y, -grid_ratio_z. A positive -mz makes the mesh 3-D (0: 2-D).
// setFromOptions starts from the values set (the scene's defaults).
struct MeshOptions {
  char element[32] = "q1p0";
  PetscInt mx = 32, my = 32, mz = 0;
  int dim() const { return mz > 0 ? 3 : 2; }
  Box box;
  PetscBool periodicX = PETSC_FALSE;
  Grading grading;
  PetscErrorCode setFromOptions(MPI_Comm comm);
};

class Archive;

// Whether a DMDA of M x N nodes with this ghost width can be split over the communicator's
// ranks; one line naming -mx/-my when not.
PetscErrorCode checkDecomposition(MPI_Comm comm, PetscInt M, PetscInt N, PetscInt width, bool periodicX);
// The 3-D process grid for M x N x P nodes: the -nodal_da_processors_x/_y/_z given, the rest
// chosen by Lamina (the factorisation of the rank count with the least interface area among
// those that leave every rank at least `width` nodes along each split axis); one line naming
// -mx/-my/-mz when none does.
PetscErrorCode processGrid3d(MPI_Comm comm, const PetscInt nodes[3], PetscInt width, PetscInt ranks[3]);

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
  // The 3-D mesh of mx x my x mz hexahedra (layout.dim 3; no rotation dof, not periodic).
  PetscErrorCode create(MPI_Comm comm, const ElementTypeT<3> &element, const PetscInt m[3], const Box &box,
                        FieldLayout layout, const Grading &grading = Grading{});
  int dim() const { return dim_; }
  // The element type of a mesh of this dimension (dim must be dim()).
  template <int dim> const ElementTypeT<dim> &elementType() const;
  // Element lines and box (they move with a shortening box's walls); deformed meshes are
  // rebuilt by their scene instead.
  PetscErrorCode archive(Archive &ar);
  PetscErrorCode view(PetscViewer viewer) const;
  const FieldLayout &layout() const { return layout_; }
  // Dofs per element in the cell DMDA: the element's pressure dofs, then the multiplier if any.
  PetscInt cellDofs() const { return layout_.cellDofs(); }

  const ElementType &element() const { return *element_; }
  PetscInt order() const { return order_; }
  PetscInt nodesPerElement() const { return nodesPerElement_; }  // in any dimension
  MPI_Comm comm() const { return comm_; }
  PetscInt mx() const { return m_[0]; }
  PetscInt my() const { return m_[1]; }
  PetscInt mz() const { return dim_ == 3 ? m_[2] : 0; }
  // Elements along axis a (1 along z in 2-D).
  PetscInt elements(int a) const { return m_[a]; }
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
  PetscInt nodesX() const { return nodes(0); }
  PetscInt nodesY() const { return nodes(1); }
  // Nodes along axis a of the global grid (1 along z in 2-D).
  PetscInt nodes(int a) const { return a >= dim_ ? 1 : order_ * m_[a] + (a == 0 && periodicX_ ? 0 : 1); }

  // Owned element range [ex0, ex1) x [ey0, ey1) (x [ez0, ez1) in 3-D; [0, 1) in 2-D).
  PetscInt ex0() const { return e0_[0]; }
  PetscInt ex1() const { return e1_[0]; }
  PetscInt ey0() const { return e0_[1]; }
  PetscInt ey1() const { return e1_[1]; }
  PetscInt ez0() const { return e0_[2]; }
  PetscInt ez1() const { return e1_[2]; }
  PetscInt ownedElements() const { return (e1_[0] - e0_[0]) * (e1_[1] - e0_[1]) * (e1_[2] - e0_[2]); }

  // Calls visit(e) for every owned element e = (ei, ej, ek), x fastest (ek = 0 in 2-D).
  template <class Visit> void forOwnedElements(Visit &&visit) const {
    for (PetscInt ek = e0_[2]; ek < e1_[2]; ++ek)
      for (PetscInt ej = e0_[1]; ej < e1_[1]; ++ej)
        for (PetscInt ei = e0_[0]; ei < e1_[0]; ++ei) {
          const PetscInt e[3] = {ei, ej, ek};
          visit(e);
        }
  }
  // Ghosted-local node indices of element (ei, ej), in the element type's node order (x
  // fastest). With periodic x, ei may lie one period outside [0, mx) to name the copy in this
  // rank's halo.
  void elementNodes(PetscInt ei, PetscInt ej, PetscInt nodes[]) const {
    const PetscInt e[3] = {ei, ej, 0};
    elementNodes(e, nodes);
  }
  // The same for element e = (ei, ej, ek) of a mesh of any dimension.
  void elementNodes(const PetscInt e[3], PetscInt nodes[]) const;
  // The nodes of element (ei, ej) and their coordinates X[a] (what every element kernel reads).
  void elementGeometry(PetscInt ei, PetscInt ej, PetscInt nodes[], double X[][2]) const {
    const PetscInt e[3] = {ei, ej, 0};
    elementGeometry<2>(e, nodes, X);
  }
  template <int dim> void elementGeometry(const PetscInt e[3], PetscInt nodes[], double X[][dim]) const {
    elementNodes(e, nodes);
    for (int a = 0; a < nodesPerElement_; ++a)
      for (int d = 0; d < dim; ++d) X[a][d] = coords_[dim * nodes[a] + d];
  }
  // True when every node of element (ei, ej) (unwrapped index) is in the ghosted local range:
  // values there can be interpolated on this rank.
  bool elementInHalo(PetscInt ei, PetscInt ej) const {
    const PetscInt e[3] = {ei, ej, 0};
    return elementInHalo(e);
  }
  bool elementInHalo(const PetscInt e[3]) const;

  // Moves the side walls to [x0, x1], keeping each element's share of the length (the shortening
  // box remaps its mesh to the walls every step). Element ownership does not change.
  PetscErrorCode remapX(double x0, double x1) { return remap(0, x0, x1); }
  // The same for the walls of axis a (y: a 3-D box closing or parting in y too).
  PetscErrorCode remap(int a, double lo, double hi);
  // Displaces every node by d(x) evaluated at its current position (a conforming interface
  // perturbation; x and d have dim() components, d starts at zero). The same function runs on
  // every rank, so ghost copies agree. The mesh is then no longer tensor-product: locate()
  // refuses and particles cannot be used on it.
  PetscErrorCode displaceNodes(const std::function<void(const double x[], double d[])> &d);
  bool deformed() const { return deformed_; }

  // A layer-following mesh (2-D, bounded in x): element line j (0..my) of corner column i
  // (0..mx) at height heights[i (my + 1) + j], each column strictly increasing from y0 to y1.
  // The elements become quadrilaterals with vertical sides and a bilinear map (Q2's mid-side
  // nodes on it), which stays exactly invertible: x depends on xi alone, so locate() still
  // works and particles can live on it. The tensor line lines_[1] stays the reference.
  PetscErrorCode setColumnLines(const std::vector<double> &heights);
  bool columnar() const { return !columns_.empty(); }
  const std::vector<double> &columnLines() const { return columns_; }
  // Height of element line j at corner column i (the tensor line when not columnar).
  double columnLine(PetscInt i, PetscInt j) const { return columns_.empty() ? lines_[1][j] : columns_[i * (m_[1] + 1) + j]; }
  // The one map of element e for any mesh this class makes: reference point -> physical point,
  // its Jacobian determinant, the element's volume and centroid (exact for the bilinear
  // elements of a column mesh), and the length of the face normal to `axis` on side `side`.
  void pointAt(const PetscInt e[3], const double xi[], double x[]) const;
  double jacobianAt(const PetscInt e[3], const double xi[]) const;
  double elementVolume(const PetscInt e[3]) const;
  void elementCentroid(const PetscInt e[3], double c[]) const;
  double faceMeasure(const PetscInt e[3], int axis, int side) const;
  // The smallest element side over the whole mesh (the Courant step's length).
  double minElementSide() const;
  // Shape quality of the column mesh (1 and 90 degrees for rectangles): the largest ratio of an
  // element's longest to shortest side and its smallest interior angle, over every element.
  struct Quality {
    double aspect = 1, angle = 90;
  };
  Quality quality() const;

  // Point location on the tensor-product grid (binary search, any spacing). Returns false for a
  // point outside the box in a non-periodic direction, and on a deformed mesh. x is wrapped into
  // [x0, x1) when periodic.
  bool locate(double x[2], PetscInt *ei, PetscInt *ej, double xi[2]) const {
    PetscInt e[3];
    const bool found = locate(x, e, xi);
    *ei = e[0], *ej = e[1];
    return found;
  }
  // The same in any dimension: x and xi have dim() components, e three (e[2] = 0 in 2-D).
  bool locate(double x[], PetscInt e[3], double xi[]) const;
  // The element index (possibly one period shifted) under which element ei is in this rank's
  // halo, or the index itself when it is not.
  PetscInt haloElementX(PetscInt ei) const;
  // The process grid: ranks along x, y (and z).
  PetscInt ranksX() const { return ranks_[0]; }
  PetscInt ranksY() const { return ranks_[1]; }
  PetscInt ranks(int a) const { return ranks_[a]; }
  // Rank owning element (ei, ej) (ei in [0, mx)), and element e in any dimension.
  PetscMPIInt elementOwner(PetscInt ei, PetscInt ej) const {
    return (PetscMPIInt)(cellRank_[0][ei] + cellRank_[1][ej] * ranks_[0]);
  }
  PetscMPIInt elementOwner(const PetscInt e[3]) const {
    return (PetscMPIInt)(cellRank_[0][e[0]] + ranks_[0] * (cellRank_[1][e[1]] + ranks_[1] * cellRank_[2][e[2]]));
  }
  bool ownsElement(PetscInt ei, PetscInt ej) const {
    return ei >= e0_[0] && ei < e1_[0] && ej >= e0_[1] && ej < e1_[1];
  }
  bool ownsElement(const PetscInt e[3]) const {
    for (int a = 0; a < 3; ++a)
      if (e[a] < e0_[a] || e[a] >= e1_[a]) return false;
    return true;
  }
  // Element e's flat index over the global grid, x fastest, and back.
  PetscInt elementIndex(const PetscInt e[3]) const { return e[0] + m_[0] * (e[1] + m_[1] * e[2]); }
  void elementOfIndex(PetscInt index, PetscInt e[3]) const {
    e[0] = index % m_[0], e[1] = (index / m_[0]) % m_[1], e[2] = index / (m_[0] * m_[1]);
  }
  // Element corner lines: element i spans [lineX(i), lineX(i+1)] (a column mesh: along the
  // vertical, the reference lines; its elements' own lines are columnLine).
  double lineX(PetscInt i) const { return lines_[0][i]; }
  double lineY(PetscInt j) const { return lines_[1][j]; }
  double line(int a, PetscInt i) const { return lines_[a][i]; }
  double elementWidth(PetscInt ei) const { return lines_[0][ei + 1] - lines_[0][ei]; }
  double elementHeight(PetscInt ej) const { return lines_[1][ej + 1] - lines_[1][ej]; }
  double elementSize(int a, PetscInt e) const { return lines_[a][e + 1] - lines_[a][e]; }
  // Coordinates (dim() of them) of a ghosted-local node.
  const double *nodeCoordinates(PetscInt localNode) const { return &coords_[dim_ * localNode]; }
  // Ghosted-local node index -> global (i, j) grid index (and k in 3-D).
  void nodeGridIndex(PetscInt localNode, PetscInt *i, PetscInt *j) const {
    PetscInt g[3];
    nodeGridIndex(localNode, g);
    *i = g[0], *j = g[1];
  }
  void nodeGridIndex(PetscInt localNode, PetscInt g[3]) const {
    g[0] = gs_[0] + localNode % gn_[0];
    g[1] = gs_[1] + (localNode / gn_[0]) % gn_[1];
    g[2] = gs_[2] + localNode / (gn_[0] * gn_[1]);
  }
  PetscInt ghostedNodes() const { return gn_[0] * gn_[1] * gn_[2]; }
  // Ghosted-local index of grid node (i, j, k) (i may lie one period beyond the end when periodic).
  PetscInt localNodeIndex(PetscInt i, PetscInt j, PetscInt k = 0) const {
    return (i - gs_[0]) + gn_[0] * ((j - gs_[1]) + gn_[1] * (k - gs_[2]));
  }
  // Owned node range [xs, xs + nx) x [ys, ys + ny).
  void ownedNodes(PetscInt *xs, PetscInt *nx, PetscInt *ys, PetscInt *ny) const {
    *xs = s_[0], *nx = n_[0], *ys = s_[1], *ny = n_[1];
  }
  // Owned node range along axis a: [start, start + count) (z in 2-D: [0, 1)).
  void ownedNodes(int a, PetscInt *start, PetscInt *count) const { *start = s_[a], *count = n_[a]; }
  // Composite-global index of dof c of ghosted-local node, and of pressure dof k of an element.
  PetscInt nodalGlobalIndex(PetscInt localNode, PetscInt c) const {
    return nodalGlobal_[layout_.nodalDofs() * localNode + c];
  }
  PetscInt pressureGlobalIndex(PetscInt ei, PetscInt ej, PetscInt k) const {
    return cellGlobal_[cellLocalIndex(ei, ej) * layout_.cellDofs() + k];
  }
  PetscInt pressureGlobalIndex(const PetscInt e[3], PetscInt k) const {
    return cellGlobal_[cellLocalIndex(e[0], e[1], e[2]) * layout_.cellDofs() + k];
  }
  // Index of an owned element in the pressure DMDA's local vector (x fastest).
  PetscInt cellLocalIndex(PetscInt ei, PetscInt ej, PetscInt ek = 0) const {
    return (ei - e0_[0]) + (e1_[0] - e0_[0]) * ((ej - e0_[1]) + (e1_[1] - e0_[1]) * (ek - e0_[2]));
  }

  // Nonzeros per owned row of the coupled (nodal + cell) matrix, split into the diagonal and
  // off-diagonal blocks, in the composite's local row order: computed from the grid
  // connectivity (every nodal dof couples to all dofs of the elements around its node).
  void preallocation(std::vector<PetscInt> *diag, std::vector<PetscInt> *offdiag) const;

private:
  // What both creates take from their arguments: the element's numbers, the box, the layout.
  template <int Dim> void adopt(MPI_Comm comm, const ElementTypeT<Dim> &element, const Box &box, FieldLayout layout);
  PetscErrorCode createDMs(const PetscInt m[3], const std::vector<double> lines[3]);
  PetscErrorCode refreshCoordinates();
  // The vertical coordinate of a column mesh's element e at xi (bilinear in its four corners).
  double columnHeight(const PetscInt e[3], const double xi[]) const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  int dim_ = 2;
  const ElementType *element_ = nullptr;        // 2-D
  const ElementTypeT<3> *element3_ = nullptr;   // 3-D
  PetscInt order_ = 1, nodesPerElement_ = 4, pressureDofs_ = 1;
  PetscInt m_[3] = {0, 0, 1};  // elements per axis
  FieldLayout layout_;
  bool periodicX_ = false;
  bool deformed_ = false;
  PetscInt ranks_[3] = {1, 1, 1};
  std::vector<PetscInt> cellRank_[3];  // owning process index along each axis of each element
  std::vector<double> lines_[3];       // element boundaries (m + 1 per axis)
  std::vector<double> columns_;        // layer-following vertical lines per corner column (2-D)
  Box box_;
  DM nodal_ = nullptr, cells_ = nullptr, pack_ = nullptr;
  IS isNodal_ = nullptr, isPressure_ = nullptr;
  PetscInt globalSize_ = 0;
  PetscInt e0_[3] = {0, 0, 0}, e1_[3] = {0, 0, 1};  // owned elements
  PetscInt gs_[3] = {0, 0, 0}, gn_[3] = {0, 0, 1};  // ghosted node range
  PetscInt s_[3] = {0, 0, 0}, n_[3] = {0, 0, 1};    // owned node range
  std::vector<double> coords_;         // ghosted-local node coordinates, dim() per node
  std::vector<PetscInt> nodalGlobal_;  // ghosted-local nodal dof -> composite global
  std::vector<PetscInt> cellGlobal_;   // owned cell dof -> composite global
};

template <> inline const ElementTypeT<2> &Mesh::elementType<2>() const { return *element_; }
template <> inline const ElementTypeT<3> &Mesh::elementType<3>() const { return *element3_; }

} // namespace lamina
