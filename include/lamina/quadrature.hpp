// Where the assembly's quadrature points and their coefficients come from: Gauss points with
// coefficients from functions of position, or the material points themselves (paper eq. 13),
// or Gauss points carrying properties of the element's particles. The coefficients at a point
// come from a callback (the scene's, through the material model), so Stokes knows no scene.
#pragma once
#include <array>
#include <functional>
#include <vector>

#include "lamina/material_model.hpp"
#include "lamina/particles.hpp"
#include "lamina/stokes.hpp"

namespace lamina {

enum class QuadratureKind { Gauss, Particles };
// How Gauss points take the element's particles' properties: their weighted average, the
// nearest particle's, or the laminate average (the average with the layer-parallel shear
// viscosity averaged harmonically: an element cut by a layer interface as a laminate; where
// the particles carry no director, no layering says which way the interfaces lie, and it is the
// plain average), or the particles' weighted least-squares linear fit in the element at the
// Gauss point (an element of one material; else the average). The average stays the default: the
// laminate's sharper dependence on which particles an element holds costs the folds their
// second order in time (doc/paper-comparison.md, "Cut cells").
enum class GaussProperty { Average, Nearest, Laminate, Linear };

// -quadrature gauss|particles, -gauss_property average|nearest|laminate|linear.
struct QuadratureOptions {
  QuadratureKind kind = QuadratureKind::Gauss;
  GaussProperty property = GaussProperty::Average;
  PetscErrorCode setFromOptions(MPI_Comm comm);
};

template <int dim> using CoefficientFunctionT = std::function<void(const MaterialPointT<dim> &, CoefficientT<dim> &)>;
using CoefficientFunction = CoefficientFunctionT<2>;

// The laminate average: c (an arithmetic average of the particles' coefficients, director
// unnormalised) with the materials' layer-parallel shear viscosity changed by shearChange
// (their harmonic mean minus c.etaShear, their arithmetic mean) along the mean director; the
// normal modes keep the arithmetic mean.
void laminate(double shearChange, Coefficient &c);

// Gauss points (the element's assembly rule) with coefficients from a function of the point.
template <int dim> class FunctionQuadratureT final : public QuadratureSourceT<dim> {
public:
  // velocityLocal (ghosted nodal, may be null): the iterate whose strain rate the points carry.
  FunctionQuadratureT(const Mesh &mesh, CoefficientFunctionT<dim> coefficient, const PetscScalar *velocityLocal = nullptr)
      : mesh_(mesh), coefficient_(std::move(coefficient)), velocity_(velocityLocal) {}
  void points(const PetscInt e[3], std::vector<QuadraturePointT<dim>> &out) const override;

private:
  const Mesh &mesh_;
  CoefficientFunctionT<dim> coefficient_;
  const PetscScalar *velocity_;
};
using FunctionQuadrature = FunctionQuadratureT<2>;

// The particles as quadrature points, or Gauss points carrying the element's particles'
// properties, in 2-D and 3-D (the laminate average is 2-D only: a 3-D run refuses it).
template <int dim> class ParticleQuadratureT final : public QuadratureSourceT<dim> {
public:
  // positionFree: the coefficients do not read the point's position (Scene::pointInputReadsPosition).
  ParticleQuadratureT(const Particles &particles, CoefficientFunctionT<dim> coefficient, const QuadratureOptions &options,
                      const PetscScalar *velocityLocal = nullptr, bool positionFree = false);
  ~ParticleQuadratureT() override;
  void points(const PetscInt e[3], std::vector<QuadraturePointT<dim>> &out) const override;

private:
  const Particles &particles_;
  CoefficientFunctionT<dim> coefficient_;
  QuadratureKind kind_;
  GaussProperty property_;
  const PetscScalar *velocity_;
  bool positionFree_;
  double *pos_ = nullptr, *xi_ = nullptr, *weight_ = nullptr, *director_ = nullptr, *history_ = nullptr, *couple_ = nullptr, *spin_ = nullptr, *corotation_ = nullptr;
  // Particle k's state as the material laws see it, at position x.
  MaterialPointT<dim> materialPoint(PetscInt k, const double x[dim]) const;
  PetscInt *material_ = nullptr;
};
using ParticleQuadrature = ParticleQuadratureT<2>;

// The reference-to-physical map of one element, through its nodes and shape functions (so
// deformed meshes map correctly too); the nodes are gathered once per element.
template <int dim> class ElementMapT {
public:
  ElementMapT(const Mesh &mesh, const PetscInt e[3]);
  void operator()(const double xi[dim], double x[dim]) const;
  // The strain rate (Voigt: D11, D22, 2 D12 in 2-D) at xi of a ghosted nodal velocity.
  void strainRate(const double xi[dim], const PetscScalar *velocityLocal, double D[]) const;

private:
  const ElementTypeT<dim> &element_;
  PetscInt dofs_, nodes_[kMaxNodes<dim>];
  double X_[kMaxNodes<dim>][dim];
};

} // namespace lamina
