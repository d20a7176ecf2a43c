// The degradations applied to simulated scans: the paper's (uniform noise per coordinate,
// occlusion by a percentile cut along an axis) and realistic ones (noise along the sensor ray,
// random dropout; voxel downsampling is geometry::VoxelDownsample). Each works on double-precision
// points in the scene frame.
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "scene/random.h"

namespace evorec::scene {

using Points = std::vector<Eigen::Vector3d>;

/// Indices to keep after removing the round(fraction * n) points with the highest coordinate
/// along `axis` (0, 1, 2): "every point above the (1 - fraction) percentile". Ties go by index.
std::vector<size_t> OcclusionKeep(const Points& points, int axis, double fraction);
/// Indices kept when each point is dropped independently with probability `fraction`.
std::vector<size_t> DropoutKeep(size_t count, double fraction, Rng& rng);
/// Adds an independent U(-range, range) value to every coordinate (the paper's noise).
void AddUniformNoise(Points& points, double range, Rng& rng);
/// Moves every point along its ray from `origin` by N(0, sigma^2) (range-sensor noise).
void AddRayNoise(Points& points, const Eigen::Vector3d& origin, double sigma, Rng& rng);
/// Keeps the elements of `v` at `keep` (in that order).
template <typename T>
std::vector<T> Select(const std::vector<T>& v, const std::vector<size_t>& keep) {
  std::vector<T> out;
  out.reserve(keep.size());
  for (size_t i : keep) out.push_back(v[i]);
  return out;
}

}  // namespace evorec::scene
