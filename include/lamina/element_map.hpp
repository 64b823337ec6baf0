// The one reference-to-physical map of an element (shape functions, x, dN/dx, det J), the
// strain matrix B_a and the velocity gradient, for any dimension: what the Stokes kernels, the
// quadrature sources and the particles' interpolation all read (doc/design.md, "Assembly").
// On the mesh floor, beside the element types it maps.
#pragma once
#include "lamina/element.hpp"

namespace lamina {
namespace kernels {

template <int dim> constexpr int kVoigt = dim * (dim + 1) / 2;

// Isoparametric map at one reference point: physical point, shape functions, their physical
// gradients and the Jacobian determinant.
template <int dim> struct PointGeometryT {
  double N[kMaxNodes<dim>], dNdx[kMaxNodes<dim>][dim], x[dim], detJ;
};
using PointGeometry = PointGeometryT<2>;
template <int dim> void mapPoint(const ElementTypeT<dim> &el, const double X[][dim], const double xi[dim], PointGeometryT<dim> &g);
// Only the physical point of that map (the quadrature's positions: no Jacobian needed).
template <int dim> void mapPosition(const ElementTypeT<dim> &el, const double X[][dim], const double xi[dim], double x[dim]);
// Node a's strain matrix at g, so that the Voigt strain rate (engineering shears) is
// sum_a B_a v_a: 2-D B_a = [[dN/dx, 0], [0, dN/dy], [dN/dy, dN/dx]]; a shear row (i, j) has
// dN/dx_j in column i and dN/dx_i in column j.
template <int dim> void strainMatrix(const PointGeometryT<dim> &g, int a, double B[][dim]);
// The velocity gradient L_ij = dv_i/dx_j at g of the element's nodal velocities, and the
// gradient of one nodal scalar (values[a]).
template <int dim> void velocityGradient(const PointGeometryT<dim> &g, int nen, const double velocity[][dim], double L[][dim]);
template <int dim> void scalarGradient(const PointGeometryT<dim> &g, int nen, const double values[], double grad[dim]);
// The strain rate (D11, D22, 2 D12; 3-D: D11, D22, D33, 2 D23, 2 D13, 2 D12) at g of the
// element's nodal velocities.
template <int dim> void strainRate(const PointGeometryT<dim> &g, int nen, const double velocity[][dim], double D[]);

} // namespace kernels
} // namespace lamina
