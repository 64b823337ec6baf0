// The visco-elastic state the particles carry (doc/theory.md §8), updated with the material
// model's per-point functions: the Maxwell step's two halves over every local particle, the
// second by each part of the particle's law (ConstitutivePart::closeStep). Owns no state; the
// fields are the particles' (stress, history, couple stress, spin stress).
#pragma once
#include "lamina/material_model.hpp"
#include "lamina/particles.hpp"

namespace lamina {

// Before each solve: the old stress carried over the advection step dt, rotated exactly by
// the spin of velocityLocal (null: no spin yet, the first step's predictor), deviatoric.
PetscErrorCode carryParticleStress(const MaterialModel &model, Particles &particles, const PetscScalar *velocityLocal, PetscReal dt);
// After the step's last solve: stress = dev(C D + history), blended over dt / dt_e when the
// advection step dt is shorter than dt_e; likewise the bending moment where it is carried, and
// the Maxwell spin constraint's multiplier, 2 P omega + chi_P lambda_old with the point's own
// P and the relative spin omega of its element (relativeSpin: per owned element, in
// cellLocalIndex order; null without the Maxwell spin constraint). The element's own multiplier
// is the volume average over its points: a point that took it would dilute its memory by the
// material's fraction of the element at every step.
PetscErrorCode updateParticleStress(const MaterialModel &model, const MaterialLookup &materials, Particles &particles,
                                    const PetscScalar *velocityLocal, const double *relativeSpin, PetscReal dt);

} // namespace lamina
