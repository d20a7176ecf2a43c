// The scene-detector baseline: per model, FPFH correspondences between model and scene keypoints,
// grouped by PCL's GeometricConsistencyGrouping (several instances per model); each group's pose
// goes through evorec detect's own ICP, verification and cross-model selection, so the
// comparison with the swarms is of the hypothesis generation alone (`evorec detect --method fpfh`).
#pragma once
#include <cstdint>

#include "detect/detector.h"

namespace evorec::baseline {

/// Lengths in metres; 0 = derived as noted (d = the models' median diameter).
struct FpfhDetectOptions {
  double voxel = 0.0;           ///< keypoint voxel for model and scene; 0 = max(d / 40, 1.5 x scene spacing)
  double normal_radius = 0.0;   ///< 0 = 2 voxels
  double feature_radius = 0.0;  ///< 0 = 5 voxels
  int max_correspondences = 800;  ///< per model: the scene keypoints whose nearest model descriptor is closest
  double gc_size = 0.0;         ///< geometric-consistency tolerance; 0 = 2 voxels
  int gc_threshold = 6;         ///< minimum correspondences per group
  int max_hypotheses = 10;      ///< per model and round, largest groups first
  int threads = 1;              ///< OpenMP threads for normals and features
  /// std::srand(seed + round) before each round. GC's RANSAC does not draw from std::rand (PCL
  /// seeds its rejector's generator with 12345), so the hypotheses do not depend on it.
  uint64_t seed = 1;
};

/// A generator for DetectOptions::generator. Model features are computed on the first call and
/// cached (the generator must be used with one database). Error kUsage for bad options.
detect::HypothesisGenerator MakeFpfhGcGenerator(const FpfhDetectOptions& options = {});

}  // namespace evorec::baseline
