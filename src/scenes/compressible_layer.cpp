// Uniaxial shortening of a compressible layer (bulk viscosity) under an incompressible one:
// unit box, the left wall pushes in at -compressible_layer_V, the right wall is fixed, top and bottom are
// free slip, so the box loses area that only the compressible layer can give up. Materials from
// -materials / -mat_<k>_* (defaults: 0 compressible below y = 1/2, 1 incompressible above).
// Diagnostics: per element, the continuity residual |int div v + int p / kappa| in the
// compressible layer and |int div v| in the incompressible one, both relative to V * area.
#include <cmath>

#include "lamina/materials.hpp"
#include "lamina/options.hpp"
#include "lamina/scene.hpp"

namespace lamina {
namespace {

class CompressibleLayerScene final : public Scene, public SceneObserver {
public:
  SceneObserver &observer() override { return *this; }
  const char *name() const override { return "compressible_layer"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(comm, "compressible_layer_", "Compressible layer options", NULL);
    PetscCall(LaminaOptionsReal("-V", "Inward velocity of the left wall", NULL, V_, &V_, NULL));
    PetscCall(LaminaOptionsReal("-interface", "Height of the layer interface", NULL, interface_, &interface_, NULL));
    PetscOptionsEnd();
    PetscCall(requirePositive(comm, "-compressible_layer_V", V_));
    PetscCheck(interface_ > 0 && interface_ < 1, comm, kInputError, "option -compressible_layer_interface must lie in (0, 1), got %g", (double)interface_);
    Material lower, upper;
    lower.name = "compressible";
    lower.bulkViscosity = 1.0;
    upper.name = "incompressible";
    PetscCall(materials_.setFromOptions(comm, {lower, upper}));
    PetscCall(materials_.requireNoDensity(comm, "compressible_layer"));
    PetscFunctionReturn(0);
  }
  SceneNeeds needs() const override {
    SceneNeeds n;
    n.particles = true;
    n.compressible = materials_.compressible();
    return n;
  }
  PetscErrorCode initialiseParticles(Particles &particles) const override {
    const PetscInt upper = std::min<PetscInt>(1, materials_.size() - 1);
    const double y = interface_;
    return particles.assignMaterial([y, upper](const double x[2]) { return x[1] < y ? PetscInt(0) : upper; });
  }
  BoundaryConditions boundaryConditions() const override {
    BoundaryConditions bc;  // free slip everywhere; the left wall moves in
    const double V = V_;
    bc.velocity = [V](const double x[2], double v[2]) {
      v[0] = x[0] < 0.5 ? V : 0.0;
      v[1] = 0;
    };
    return bc;
  }
  const Material &material(PetscInt id) const override { return materials_[id]; }
  PetscInt materialCount() const override { return materials_.size(); }
  bool pointInputReadsPosition() const override { return false; }
  PetscErrorCode diagnostics(const SceneState &state, JsonObject &out) const override {
    PetscFunctionBeginUser;
    std::vector<double> div, pre, area;
    PetscCall(state.stokes->elementBalance(&div, &pre, &area));
    const Mesh &m = state.mesh;
    const double yInterface = interface_;
    double local[3] = {0, 0, 0}, global[3];  // compressible residual, incompressible residual, mean div in layer
    double layerArea = 0, layerDiv = 0;
    for (PetscInt ej = m.ey0(); ej < m.ey1(); ++ej)
      for (PetscInt ei = m.ex0(); ei < m.ex1(); ++ei) {
        const PetscInt e = m.cellLocalIndex(ei, ej);
        const bool lower = m.lineY(ej + 1) <= yInterface + 1e-12;
        const double kappa = materials_[lower ? 0 : 1].bulkViscosity;
        const double scale = V_ * area[e];
        if (kappa > 0) {
          local[0] = std::fmax(local[0], std::fabs(div[e] + pre[e] / kappa) / scale);
          layerArea += area[e];
          layerDiv += div[e];
        } else {
          local[1] = std::fmax(local[1], std::fabs(div[e]) / scale);
        }
      }
    PetscCall(MPIU_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, m.comm()));
    double sums[2] = {layerDiv, layerArea}, gsums[2];
    PetscCall(MPIU_Allreduce(sums, gsums, 2, MPI_DOUBLE, MPI_SUM, m.comm()));
    out.set("compressible_residual", global[0]);
    out.set("incompressible_divergence", global[1]);
    out.set("layer_mean_divergence", gsums[0] / gsums[1]);
    PetscFunctionReturn(0);
  }

private:
  PetscReal V_ = 1, interface_ = 0.5;
  MaterialTable materials_;
};

} // namespace
LAMINA_REGISTER_SCENE(CompressibleLayerScene, "compressible_layer", "Compressible layer under uniaxial shortening");
} // namespace lamina
