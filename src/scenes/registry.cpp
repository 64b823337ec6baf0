#include "lamina/scene.hpp"

namespace lamina {


SceneRegistry &SceneRegistry::instance() {
  static SceneRegistry registry;
  return registry;
}

bool SceneRegistry::add(const std::string &name, const std::string &description, SceneFactory factory) {
  entries_[name] = {description, std::move(factory)};
  return true;
}

std::unique_ptr<Scene> SceneRegistry::create(const std::string &name) const {
  auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : it->second.second();
}

std::string SceneRegistry::list() const {
  std::string s;
  for (const auto &e : entries_) s += (s.empty() ? "" : ", ") + e.first;
  return s;
}

} // namespace lamina
