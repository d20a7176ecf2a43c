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
  /// The sensor's elevation above the table, drawn uniformly: a lower sensor sees more of the
  /// objects in front of one another (8-15 degrees hides about twice as many below half).
  double elevation_min_deg = 15.0;
  double elevation_max_deg = 45.0;
  std::string cloud_name;  ///< recorded as "cloud" in the truth
  std::string models_ref;  ///< recorded as "models"
};

/// Error kUsage for out-of-range counts, kDataErr for an empty database or a model without faces.
Scene MakePile(const std::vector<SceneModel>& models, const PileOptions& options);

}  // namespace evorec::scene
