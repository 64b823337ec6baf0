// Where the assembly's quadrature points and their coefficients come from: Gauss points with
// coefficients from functions of position, or the material points themselves (paper eq. 13),
// or Gauss points carrying properties of the element's particles. The coefficients at a point
// come from a callback (the scene's, through the material model), so Stokes knows no scene.
#pragma once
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
// plain average). The average stays the default: the laminate's sharper dependence on which
// particles an element holds costs the folds their second order in time (doc/paper-comparison.md,
// "Cut cells").
enum class GaussProperty { Average, Nearest, Laminate };

// -quadrature gauss|particles, -gauss_property average|nearest|laminate.
struct QuadratureOptions {
  QuadratureKind kind = QuadratureKind::Gauss;
  GaussProperty property = GaussProperty::Average;
  PetscErrorCode setFromOptions(MPI_Comm comm);
};

using CoefficientFunction = std::function<void(const MaterialPoint &, Coefficient &)>;

// The laminate average: c (an arithmetic average of the particles' coefficients, director
// unnormalised) with the materials' layer-parallel shear viscosity changed by shearChange
// (their harmonic mean minus c.etaShear, their arithmetic mean) along the mean director; the
// normal modes keep the arithmetic mean.
void laminate(double shearChange, Coefficient &c);

class FunctionQuadrature final : public QuadratureSource {
public:
  // velocityLocal (ghosted nodal, may be null): the iterate whose strain rate the points carry.
  FunctionQuadrature(const Mesh &mesh, CoefficientFunction coefficient, const PetscScalar *velocityLocal = nullptr)
      : mesh_(mesh), coefficient_(std::move(coefficient)), velocity_(velocityLocal) {}
  void points(PetscInt ei, PetscInt ej, std::vector<QuadraturePoint> &out) const override;

private:
  const Mesh &mesh_;
  CoefficientFunction coefficient_;
  const PetscScalar *velocity_;
};

class ParticleQuadrature final : public QuadratureSource {
public:
  // positionFree: the coefficients do not read the point's position (Scene::pointInputReadsPosition).
  ParticleQuadrature(const Particles &particles, CoefficientFunction coefficient, const QuadratureOptions &options,
                     const PetscScalar *velocityLocal = nullptr, bool positionFree = false);
  ~ParticleQuadrature() override;
  void points(PetscInt ei, PetscInt ej, std::vector<QuadraturePoint> &out) const override;

private:
  const Particles &particles_;
  CoefficientFunction coefficient_;
  QuadratureKind kind_;
  GaussProperty property_;
  const PetscScalar *velocity_;
  bool positionFree_;
  double *pos_ = nullptr, *xi_ = nullptr, *weight_ = nullptr, *director_ = nullptr, *history_ = nullptr, *couple_ = nullptr, *spin_ = nullptr, *corotation_ = nullptr;
  // Particle k's state as the material laws see it, at position x.
  MaterialPoint materialPoint(PetscInt k, const double x[2]) const;
  PetscInt *material_ = nullptr;
};

// The reference-to-physical map of one element, through its nodes and shape functions (so
// deformed meshes map correctly too); the nodes are gathered once per element.
class ElementMap {
public:
  ElementMap(const Mesh &mesh, PetscInt ei, PetscInt ej);
  void operator()(const double xi[2], double x[2]) const;
  // The strain rate (D11, D22, 2 D12) at xi of a ghosted nodal velocity.
  void strainRate(const double xi[2], const PetscScalar *velocityLocal, double D[3]) const;

private:
  const ElementType &element_;
  PetscInt dofs_, nodes_[kMaxElementNodes];
  double X_[kMaxElementNodes][2];
};

} // namespace lamina
