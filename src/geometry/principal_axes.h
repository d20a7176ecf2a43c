// Principal axes of a point set (PCA of the scatter about the centroid).
#pragma once
#include <vector>

#include "core/cloud.h"

namespace evorec::geometry {

struct PrincipalFrame {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  /// Orthonormal columns, largest variance first (any basis when the spread is zero; the
  /// identity when the eigen-solver yields no finite one).
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  /// Eigenvalues of the scatter matrix (sum of outer products, not divided by n), in the
  /// order of `axes`: largest first.
  Eigen::Vector3d spread = Eigen::Vector3d::Zero();
};

/// The principal frame of `points` (zero centroid and spread when empty).
PrincipalFrame PrincipalAxesOf(const std::vector<Point>& points);

/// PrincipalAxesOf(points).axes.
inline Eigen::Matrix3d PrincipalAxes(const std::vector<Point>& points) {
  return PrincipalAxesOf(points).axes;
}

}  // namespace evorec::geometry
