// Where the assembly's quadrature points and their coefficients come from: Gauss points with
// coefficients from the scene's functions, or the material points themselves (paper eq. 13),
// or Gauss points carrying properties of the element's particles.
#pragma once
#include <vector>

#include "lamina/scene.hpp"

namespace lamina {

enum class QuadratureKind { Gauss, Particles };
enum class GaussProperty { Average, Nearest };

class FunctionQuadrature final : public QuadratureSource {
public:
  FunctionQuadrature(const Mesh &mesh, const Scene &scene) : mesh_(mesh), scene_(scene) {}
  void points(PetscInt ei, PetscInt ej, std::vector<QuadraturePoint> &out) const override;

private:
  const Mesh &mesh_;
  const Scene &scene_;
};

class ParticleQuadrature final : public QuadratureSource {
public:
  ParticleQuadrature(const Particles &particles, const Scene &scene, QuadratureKind kind, GaussProperty property);
  ~ParticleQuadrature() override;
  void points(PetscInt ei, PetscInt ej, std::vector<QuadraturePoint> &out) const override;

private:
  const Particles &particles_;
  const Scene &scene_;
  QuadratureKind kind_;
  GaussProperty property_;
  double *pos_ = nullptr, *xi_ = nullptr, *weight_ = nullptr, *director_ = nullptr, *history_ = nullptr;
  PetscInt *material_ = nullptr;
};

// The reference-to-physical map of one element, through its nodes and shape functions (so
// deformed meshes map correctly too); the nodes are gathered once per element.
class ElementMap {
public:
  ElementMap(const Mesh &mesh, PetscInt ei, PetscInt ej);
  void operator()(const double xi[2], double x[2]) const;

private:
  const ElementType &element_;
  double X_[kMaxElementNodes][2];
};

} // namespace lamina
