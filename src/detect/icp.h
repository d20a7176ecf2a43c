// Point-to-point ICP in double precision with a hash-grid nearest neighbour: refines a detected
// pose against the scene, using only model points that face the sensor.
#pragma once
#include <optional>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "detect/grid_index.h"

namespace evorec::detect {

struct IcpOptions {
  int iterations = 30;          ///< maximum iterations
  double max_dist_start = 0.02; ///< correspondence distance at the first iteration (m)
  double max_dist_end = 0.01;   ///< ... shrinking linearly to this by the last
  double min_step = 1e-6;       ///< stop when the update moves points less than this (m)
  std::optional<Eigen::Vector3d> viewpoint;  ///< use only model points facing it (needs normals)
};

struct IcpResult {
  Pose pose;
  int iterations = 0;
  size_t correspondences = 0;  ///< at the last iteration
  double rmse = 0.0;           ///< of the last correspondences
};

/// Refines `init` (model -> scene) so that `model` lies on `scene`; `grid` indexes `scene` (any
/// cell; about the final correspondence distance is cheapest). Returns `init` unchanged when fewer than 6 correspondences exist.
IcpResult RefineIcp(const Cloud& model, const Pose& init, const std::vector<Point>& scene,
                    const GridIndex& grid, const IcpOptions& options);

}  // namespace evorec::detect
