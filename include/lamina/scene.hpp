// Scenes: named problem set-ups. A scene reads its own -<name>_ options, builds geometry,
// materials and boundary conditions, and computes its diagnostics.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "lamina/stokes.hpp"
#include "lamina/summary.hpp"

namespace lamina {

class Scene {
public:
  virtual ~Scene() = default;
  virtual const char *name() const = 0;
  // Registers and validates the scene's options (collective; listed by -help).
  virtual PetscErrorCode setFromOptions(MPI_Comm comm) = 0;
  virtual Box defaultBox() const { return Box{}; }
  virtual BoundaryConditions boundaryConditions() const = 0;
  virtual void coefficient(const double x[2], Coefficient &c) const = 0;
  // Scene results for the summary's "diagnostics" object.
  virtual PetscErrorCode diagnostics(const StokesSystem &stokes, JsonObject &out) const = 0;
};

using SceneFactory = std::function<std::unique_ptr<Scene>()>;

class SceneRegistry {
public:
  static SceneRegistry &instance();
  bool add(const std::string &name, const std::string &description, SceneFactory factory);
  std::unique_ptr<Scene> create(const std::string &name) const;
  std::string list() const;  // "a, b, c"
  const std::map<std::string, std::pair<std::string, SceneFactory>> &entries() const {
    return entries_;
  }

private:
  std::map<std::string, std::pair<std::string, SceneFactory>> entries_;
};

#define LAMINA_REGISTER_SCENE(Type, name, description)                                          \
  static const bool lamina_scene_registered_##Type =                                           \
      ::lamina::SceneRegistry::instance().add(name, description,                               \
                                              [] { return std::make_unique<Type>(); })

} // namespace lamina
