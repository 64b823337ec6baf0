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
    PetscLogEventRegister("LamAdvect", id, &e.advect);
    PetscLogEventRegister("LamMigrate", id, &e.migrate);
    PetscLogEventRegister("LamWeights", id, &e.weights);
    PetscLogEventRegister("LamPopulation", id, &e.population);
    PetscLogEventRegister("LamFollowLayers", id, &e.followLayers);
    return e;
  }();
  return events;
}

} // namespace lamina
