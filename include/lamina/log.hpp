// PETSc log events of Lamina's own phases (shown by -log_view beside PETSc's).
#pragma once
#include <petscsys.h>

namespace lamina {

struct LogEvents {
  PetscLogEvent preallocate, assemble, errorNorms, output;
  PetscLogEvent advect, migrate, weights, population, followLayers;
};
// Registered on first use.
const LogEvents &logEvents();

} // namespace lamina
