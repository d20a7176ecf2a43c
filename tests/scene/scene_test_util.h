// Shared helpers of the scene tests: built-in models as SceneModels.
#pragma once
#include <string>
#include <vector>

#include "scene/models.h"
#include "scene/target.h"

namespace evorec::scene {

inline SceneModel Builtin(const std::string& name) {
  for (auto& m : BuiltinModels())
    if (m.name == name) return {m.name, m.symmetric, m.mesh};
  return {};
}

inline std::vector<SceneModel> AllBuiltins() {
  std::vector<SceneModel> out;
  for (auto& m : BuiltinModels()) out.push_back({m.name, m.symmetric, m.mesh});
  return out;
}

inline Pose TruthPose(const nlohmann::ordered_json& object) {
  Pose p;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.R(r, c) = object["R"][r * 3 + c].get<double>();
  for (int k = 0; k < 3; ++k) p.t[k] = object["t"][k].get<double>();
  return p;
}

}  // namespace evorec::scene
