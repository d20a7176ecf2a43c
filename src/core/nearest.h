// Exact nearest-neighbour queries over a point set through a kd-tree (nanoflann): logarithmic
// for queries near the surface and far from it alike, for ICP, inlier counts and exact scoring.
#pragma once
#include <memory>
#include <vector>

#include "core/cloud.h"

namespace evorec {

class NearestIndex {
 public:
  /// Indexes `points` (copied, in double); non-finite points are left out.
  explicit NearestIndex(const std::vector<Point>& points);
  ~NearestIndex();
  NearestIndex(NearestIndex&&) noexcept;
  NearestIndex& operator=(NearestIndex&&) noexcept;

  /// Index (into the constructor's `points`) of the nearest point and its squared distance;
  /// -1 and an infinite distance when the set is empty or no point lies within `max_dist`,
  /// a bound that prunes the search and keeps such queries cheap.
  int Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist = 1e300) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace evorec
