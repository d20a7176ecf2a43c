// The built-in model set: ten objects modeled on the paper's (mallet, ewer, burner, toy horse,
// mug, five boxes) at real-world sizes in metres, generated procedurally and deterministically.
#pragma once
#include <string>
#include <vector>

#include "core/cloud.h"

namespace evorec::scene {

/// One built-in model in its own frame: z up, resting on z = 0, centred on the z axis.
struct BuiltinModel {
  std::string name;        ///< also the file stem (name + ".ply")
  std::string description;
  bool symmetric = false;  ///< has a proper rotational symmetry, so ADD-S applies
  Mesh mesh;
};

/// The ten models, always in the same order with the same vertices.
std::vector<BuiltinModel> BuiltinModels();
/// models.json text for `models` ("points": points_per_model, units "m").
std::string ModelsJson(const std::vector<BuiltinModel>& models, size_t points_per_model = 4000);
/// Writes every mesh as DIR/<name>.ply plus DIR/models.json (creating DIR). Refuses, before
/// writing anything, when one of the files exists and !force (Error kCantCreate).
void WriteBuiltinModels(const std::string& dir, bool force);

}  // namespace evorec::scene
