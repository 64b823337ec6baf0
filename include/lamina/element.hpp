// Finite element types behind one interface: physics code asks for shape functions, pressure
// basis and quadrature rules and never names Q1-P0 itself, so Q2-P1disc can be added here. The
// dimension is a template argument (doc/design.md, "The dimension as a parameter"): ElementType
// is the 2-D instantiation the 2-D code uses, ElementTypeT<3> the hexahedral one.
#pragma once
#include <memory>
#include <string>
#include <vector>

namespace lamina {

template <int dim> struct ReferencePointT {
  double xi[dim];  // reference coordinates in [-1, 1]^dim
  double weight;
};
using ReferencePoint = ReferencePointT<2>;

// Largest values any element type may use; sizes of stack arrays in kernels (Q2: 3^dim nodes,
// P1disc: dim + 1 pressure dofs).
template <int dim> constexpr int kMaxNodes = dim == 2 ? 9 : 27;
template <int dim> constexpr int kMaxPressure = dim + 1;
constexpr int kMaxElementNodes = kMaxNodes<2>;
constexpr int kMaxPressureDofs = kMaxPressure<2>;

template <int dim> class ElementTypeT {
public:
  static constexpr int kDim = dim;
  virtual ~ElementTypeT() = default;
  virtual const char *name() const = 0;
  // Velocity nodes along one element edge minus one; the nodal grid has order*m + 1 nodes.
  virtual int order() const = 0;
  int nodesPerEdge() const { return order() + 1; }
  int nodesPerElement() const {
    int n = 1;
    for (int d = 0; d < dim; ++d) n *= nodesPerEdge();
    return n;
  }
  virtual int pressureDofsPerElement() const = 0;
  // Shape functions N[a] and their reference derivatives dN[a][d]; node a = ia + ja*nodesPerEdge
  // (+ ka*nodesPerEdge^2 in 3-D): x fastest.
  virtual void shape(const double xi[dim], double N[], double dN[][dim]) const = 0;
  virtual void pressureBasis(const double xi[dim], double Np[]) const = 0;
  // Rule used for assembly when coefficients come from functions.
  virtual const std::vector<ReferencePointT<dim>> &assemblyRule() const = 0;
  // A rule exact beyond the squared error of the element (degree 5 for Q1), for error norms.
  virtual const std::vector<ReferencePointT<dim>> &errorRule() const = 0;
};
using ElementType = ElementTypeT<2>;

// Gauss-Legendre tensor rule with n points per direction (n = 1..5), x fastest.
template <int dim = 2> std::vector<ReferencePointT<dim>> gaussRule(int n);

// Creates an element type by name ("q1p0"); returns nullptr for an unknown name.
template <int dim = 2> std::unique_ptr<ElementTypeT<dim>> createElementType(const std::string &name);

extern template std::vector<ReferencePointT<2>> gaussRule<2>(int);
extern template std::vector<ReferencePointT<3>> gaussRule<3>(int);
extern template std::unique_ptr<ElementTypeT<2>> createElementType<2>(const std::string &);
extern template std::unique_ptr<ElementTypeT<3>> createElementType<3>(const std::string &);

} // namespace lamina
