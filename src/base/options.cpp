#include "lamina/options.hpp"

namespace lamina {

PetscErrorCode requireFinite(MPI_Comm comm, const char *option, PetscReal value) {
  PetscFunctionBeginUser;
  PetscCheck(!PetscIsInfOrNanReal(value), comm, kInputError, "option %s must be finite, got %g",
             option, (double)value);
  PetscFunctionReturn(0);
}

PetscErrorCode requirePositive(MPI_Comm comm, const char *option, PetscReal value) {
  PetscFunctionBeginUser;
  PetscCheck(!PetscIsInfOrNanReal(value) && value > 0, comm, kInputError,
             "option %s must be positive and finite, got %g", option, (double)value);
  PetscFunctionReturn(0);
}

PetscErrorCode requireAtLeast(MPI_Comm comm, const char *option, PetscInt value, PetscInt least) {
  PetscFunctionBeginUser;
  PetscCheck(value >= least, comm, kInputError, "option %s must be >= %" PetscInt_FMT ", got %" PetscInt_FMT,
             option, least, value);
  PetscFunctionReturn(0);
}

} // namespace lamina
