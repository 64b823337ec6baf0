#include "lamina/log.hpp"

namespace lamina {

const LogEvents &logEvents() {
  static LogEvents events = [] {
    LogEvents e{};
    PetscClassId id;
    PetscClassIdRegister("Lamina", &id);
    PetscLogEventRegister("LamPreallocate", id, &e.preallocate);
    PetscLogEventRegister("LamAssemble", id, &e.assemble);
    PetscLogEventRegister("LamErrorNorms", id, &e.errorNorms);
    PetscLogEventRegister("LamOutput", id, &e.output);
    return e;
  }();
  return events;
}

} // namespace lamina
