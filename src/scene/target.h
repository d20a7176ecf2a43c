// Simulated scans: one model under a random or given pose with the paper's and realistic
// degradations (target), and several models resting on a plane, seen with mutual occlusion
// (clutter). Both return the cloud and its ground-truth JSON (interface.md).
#pragma once
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "scene/sensor.h"

namespace evorec::scene {

/// A model the generator can place: its name, symmetry flag and surface mesh (model frame).
struct SceneModel {
  std::string name;
  bool symmetric = false;
  Mesh mesh;
};

/// How noise is drawn: uniform per coordinate in [-noise, noise] (the paper), or Gaussian
/// with standard deviation `noise` along the ray from the sensor origin.
enum class NoiseKind { kUniform, kGaussian };

/// How --occlusion removes points: the paper's slab (the top fraction along occlusion_axis), or
/// a board between the sensor and the object hiding what lies behind it along the sensor's rays
/// (RayCutKeep; its edge turned by a seeded angle).
enum class OcclusionModel { kSlab, kRay };

/// A generated scan and its ground truth.
struct Scene {
  Cloud cloud;
  nlohmann::ordered_json truth;
  size_t width = 0, height = 0;  ///< organized layout (row-major, NaN where missing), else 0
};

/// Options of `evorec-scene target`.
struct TargetOptions {
  uint64_t seed = 1;
  size_t points = 4000;                  ///< surface samples before any removal
  double noise = 0.0;                    ///< metres (uniform half-range or Gaussian sigma)
  NoiseKind noise_kind = NoiseKind::kUniform;
  double occlusion = 0.0;                ///< fraction removed from the top along occlusion_axis
  int occlusion_axis = 2;                ///< 0 x, 1 y, 2 z (scene frame)
  OcclusionModel occlusion_model = OcclusionModel::kSlab;
  double translation = 0.1;              ///< random translation up to +-this per axis
  std::optional<Pose> pose;              ///< fixed pose instead of a random one
  bool sensor = false;                   ///< keep only what a range sensor sees
  bool range_image = false;              ///< with the sensor: only the nearest point per bin
  RangeSensor sensor_params;             ///< fov and resolution; origin/look_at as below
  std::optional<Eigen::Vector3d> sensor_origin;  ///< default: centroid + (0, 0, sensor_distance)
  double sensor_distance = 0.6;
  double dropout = 0.0;                  ///< probability of removing each remaining point
  double voxel = 0.0;                    ///< voxel edge for downsampling (0 = off)
  std::string cloud_name;                ///< recorded as "cloud" in the truth
  std::string models_ref;                ///< recorded as "models" (folder relative to the truth)
};

/// Options of `evorec-scene clutter`.
struct ClutterOptions {
  uint64_t seed = 1;
  size_t objects = 5;
  size_t points = 4000;        ///< surface samples per instance; other surfaces at that density
  bool plane = false;          ///< include the support plane's visible points
  bool range_image = false;    ///< only the nearest point per sensor bin (resolution limit)
  size_t distractors = 0;      ///< spheres and cylinders that are not in the database
  double noise = 0.0;
  NoiseKind noise_kind = NoiseKind::kGaussian;
  double dropout = 0.0;
  double voxel = 0.0;
  double clearance = 0.005;    ///< minimum gap between footprints (metres)
  double elevation_deg = 45.0; ///< sensor elevation above the plane
  RangeSensor sensor_params;   ///< fov and resolution; the origin is placed automatically
  std::optional<Eigen::Vector3d> sensor_origin;
  std::string cloud_name;
  std::string models_ref;
};

/// The area-weighted centroid of a mesh surface.
Eigen::Vector3d SurfaceCentroid(const Mesh& mesh);
/// Row-major R, t and 4x4 T as JSON fields.
void PutPose(nlohmann::ordered_json& j, const Pose& pose);

Scene MakeTarget(const SceneModel& model, const TargetOptions& options);
Scene MakeClutter(const std::vector<SceneModel>& models, const ClutterOptions& options);

}  // namespace evorec::scene
