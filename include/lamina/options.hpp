// Option validation helpers: a bad value is one clear error naming the option.
#pragma once
#include <petscsys.h>

namespace lamina {

// Error code for bad user input: reported as one line by main, without a PETSc traceback.
constexpr PetscErrorCode kInputError = PETSC_ERR_USER_INPUT;

PetscErrorCode requirePositive(MPI_Comm comm, const char *option, PetscReal value);
PetscErrorCode requireFinite(MPI_Comm comm, const char *option, PetscReal value);
PetscErrorCode requireAtLeast(MPI_Comm comm, const char *option, PetscInt value, PetscInt least);

} // namespace lamina
