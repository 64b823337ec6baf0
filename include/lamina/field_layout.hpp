// What the unknowns of the Stokes system are, stated once: per node the velocity components and,
// with couple stresses, the Cosserat rotation; per element the pressure dofs and, in the mixed
// penalty form, the spin-constraint multiplier. Mesh, Stokes, its splits and the output read
// this instead of inferring the physics from dof counts.
#pragma once
#include <petscsys.h>

namespace lamina {

struct FieldLayout {
  PetscInt dim = 2;           // velocity components per node
  bool rotation = false;      // a rotation dof per node (couple stresses)
  bool multiplier = false;    // a spin-constraint multiplier per element (mixed penalty form)
  PetscInt pressureDofs = 1;  // per element (the element type's)

  PetscInt nodalDofs() const { return dim + (rotation ? 1 : 0); }
  PetscInt cellDofs() const { return pressureDofs + (multiplier ? 1 : 0); }
  PetscInt rotationComponent() const { return dim; }             // nodal: after the velocity
  PetscInt multiplierComponent() const { return pressureDofs; }  // cell: after the pressure
};

} // namespace lamina
