// The model database: a folder of model files plus an optional models.json (interface.md).
#pragma once
#include <string>
#include <vector>

#include "core/cloud.h"
#include "io/bop_dataset.h"

namespace evorec::io {

struct Model {
  std::string name;
  std::string file;  ///< path as loaded
  bool symmetric = false;
  double scale =
      1.0;      ///< metres per unit of the file (models.json "units"); `cloud` is already scaled
  Cloud cloud;  ///< in the model file's frame (metres; origin + points), finite points only, with
                ///< normals
  Eigen::Vector3d centroid =
      Eigen::Vector3d::Zero();  ///< in the model file's frame (cloud.origin folded in), double

  double diameter = 0.0;
  /// BOP models (a folder with models_info.json and no models.json): the object id, and the
  /// symmetries models_info.json lists (model frame, metres); symmetric is true when any is.
  int bop_obj_id = 0;  ///< 0: not a BOP model
  std::vector<Pose> symmetries_discrete;
  std::vector<BopContinuousSymmetry> symmetries_continuous;
};

struct ModelLoadOptions {
  size_t mesh_points = 4000;  ///< surface samples per mesh model (models.json "points" overrides)
  size_t max_points = 0;      ///< downsample clouds above this (0 = keep all)
  uint64_t seed = 1;
};

struct ModelDatabase {
  std::string folder;
  std::vector<Model> models;
  std::vector<std::string> warnings;
  const Model* Find(const std::string& name) const;
};

/// Every file LoadModelDatabase(folder) reads: models.json (when present) and each model file,
/// without loading them (for the output check before a run); {} when the folder is missing.
/// Error kDataErr for a malformed models.json, as the load would give.
std::vector<std::string> ModelDatabaseFiles(const std::string& folder);

/// Loads every model; Error kNoInput for a missing folder, kDataErr for an unusable model
/// (< 3 points, collinear) or a malformed models.json (naming the key).
ModelDatabase LoadModelDatabase(const std::string& folder, const ModelLoadOptions& options = {});

/// A model from a mesh in memory, sampled and finished as LoadModelDatabase loads a mesh file
/// `name` (options.mesh_points samples seeded by the name, unit normals, centroid, diameter), so
/// an in-memory set (the experiments' built-in models) equals the database the CLI reads from
/// those meshes written to a folder (`evorec-scene models`). File "builtin:<name>".
Model ModelFromMesh(const std::string& name, bool symmetric, const Mesh& mesh,
                    const ModelLoadOptions& options = {},
                    std::vector<std::string>* warnings = nullptr);

}  // namespace evorec::io
