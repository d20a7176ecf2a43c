// Loads a model database folder (interface.md) as meshes the scene generator can place.
#pragma once
#include <string>
#include <vector>

#include "scene/target.h"

namespace evorec::scene {

/// Every model of the folder: meshes keep their faces; cloud-only models keep their points as
/// vertices without faces (enough for `target` without --sensor).
std::vector<SceneModel> LoadSceneModels(const std::string& dir);

}  // namespace evorec::scene
