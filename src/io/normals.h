// Surface normals for clouds that come without them: PCA over the k nearest neighbours, found
// with a uniform grid; orientation away from a given point (a model's centroid).
#pragma once
#include <cstdint>
#include <vector>

#include "core/cloud.h"

namespace evorec::io {

/// k-nearest-neighbour search over a fixed point set on a uniform hash grid whose cell size
/// adapts to the density (robust to a few far outliers, which share border cells).
class NeighbourGrid {
 public:
  /// `points` must outlive the grid and be finite; ~`per_cell` points land in an occupied cell.
  explicit NeighbourGrid(const std::vector<Point>& points, double per_cell = 8.0);
  /// Indices of the (up to) k points nearest to q, nearest first; searches at most
  /// `max_rings` cell rings around q, so isolated points get fewer than k.
  void KNearest(const Point& q, size_t k, std::vector<uint32_t>* out, int max_rings = 4) const;
  double cell_size() const { return cell_; }

 private:
  uint64_t KeyOf(const Eigen::Vector3d& p, int64_t* ijk) const;
  const std::vector<Point>& points_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  std::vector<uint32_t> order_;                  // point indices grouped by cell
  std::vector<std::pair<uint64_t, uint32_t>> cells_;  // (key, first index into order_), sorted
};

/// What EstimateNormals could not do well.
struct NormalStats {
  size_t duplicates = 0;  ///< points identical to an earlier point (they share its normal)
  size_t degenerate = 0;  ///< points with < 3 distinct neighbours: normal points away from `away_from`
};

/// Fills cloud.normals with unit normals (PCA over k nearest distinct neighbours), each
/// oriented so that dot(n, p - away_from) >= 0. Never yields NaN; identical points are
/// handled once, so 10k copies of one point cost no more than one. Non-finite points get +z.
NormalStats EstimateNormals(Cloud& cloud, const Eigen::Vector3d& away_from, size_t k = 16);

}  // namespace evorec::io
