// `evorec-scene pile`: models and unmodelled distractors dropped onto a support plane and onto
// each other, settled by Bullet, and scanned from one viewpoint by a laser scanner or a
// structured-light depth camera (self- and mutual occlusion by ray casting).
#pragma once
#include <string>
#include <vector>

#include "scene/target.h"

namespace evorec::scene {

enum class PileSensor { kLaser, kDepthCamera };

struct PileOptions {
  uint64_t seed = 1;
  size_t objects = 5;      ///< modelled instances (distinct models while the database has enough)
  size_t distractors = 0;  ///< boxes, cylinders, spheres and convex blobs with no model
  PileSensor sensor = PileSensor::kDepthCamera;
  std::string cloud_name;  ///< recorded as "cloud" in the truth
  std::string models_ref;  ///< recorded as "models"
};

/// Error kUsage for out-of-range counts, kDataErr for an empty database or a model without faces.
Scene MakePile(const std::vector<SceneModel>& models, const PileOptions& options);

}  // namespace evorec::scene
