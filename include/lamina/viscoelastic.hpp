// The visco-elastic step on the particles (doc/theory.md §8): the history stress before each
// solve (old stress corotated by the chosen spin, then relaxed per mode) and the stress update
// after the step's last solve, blended over dt / dt_e when the advection step is shorter.
#pragma once
#include "lamina/scene.hpp"

namespace lamina {

enum class StressRate { Director, Jaumann };

// velocityLocal may be null (no spin yet: first step's predictor).
PetscErrorCode prepareHistory(const Scene &scene, Particles &particles, const PetscScalar *velocityLocal,
                              StressRate rate, PetscReal dtElastic);
PetscErrorCode updateStress(const Scene &scene, Particles &particles, const PetscScalar *velocityLocal,
                            PetscReal dt, PetscReal dtElastic);

} // namespace lamina
