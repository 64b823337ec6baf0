// Finite element types behind one interface: physics code asks for shape functions, pressure
// basis and quadrature rules and never names Q1-P0 itself, so Q2-P1disc can be added here.
#pragma once
#include <memory>
#include <string>
#include <vector>

namespace lamina {

struct ReferencePoint {
  double xi[2];  // reference coordinates in [-1, 1]^2
  double weight;
};

class ElementType {
public:
  virtual ~ElementType() = default;
  virtual const char *name() const = 0;
  // Velocity nodes along one element edge minus one; the nodal grid has order*m + 1 nodes.
  virtual int order() const = 0;
  int nodesPerEdge() const { return order() + 1; }
  int nodesPerElement() const { return nodesPerEdge() * nodesPerEdge(); }
  virtual int pressureDofsPerElement() const = 0;
  // Shape functions N[a] and their reference derivatives dN[a][d]; node a = ia + ja*nodesPerEdge.
  virtual void shape(const double xi[2], double N[], double dN[][2]) const = 0;
  virtual void pressureBasis(const double xi[2], double Np[]) const = 0;
  // Rule used for assembly when coefficients come from functions.
  virtual const std::vector<ReferencePoint> &assemblyRule() const = 0;
  // A rule exact beyond the squared error of the element (degree 5 for Q1), for error norms.
  virtual const std::vector<ReferencePoint> &errorRule() const = 0;
};

// Largest values any element type may use; sizes of stack arrays in kernels.
constexpr int kMaxElementNodes = 9;
constexpr int kMaxPressureDofs = 3;

// Gauss-Legendre tensor rule with n points per direction (n = 1..5).
std::vector<ReferencePoint> gaussRule(int n);

// Creates an element type by name ("q1p0"); returns nullptr for an unknown name.
std::unique_ptr<ElementType> createElementType(const std::string &name);

} // namespace lamina
