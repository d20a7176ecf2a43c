// Exact nearest-neighbour queries over a point set through a uniform hash grid: enough for ICP
// and scoring on clouds of up to a few hundred thousand points, with no external dependency.
#pragma once
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/cloud.h"

namespace evorec {

class NearestIndex {
 public:
  /// `cell` <= 0 picks a cell holding ~4 points on average for a surface sample.
  explicit NearestIndex(const std::vector<Point>& points, double cell = 0.0);
  /// Index of the nearest point and its squared distance; -1 when the set is empty.
  /// Points farther than `max_dist` may be reported as not found (-1), which keeps queries cheap.
  int Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist = 1e300) const;
  double cell() const { return cell_; }

 private:
  int64_t Key(int64_t x, int64_t y, int64_t z) const;
  std::vector<Eigen::Vector3d> points_;
  double cell_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Ones();
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

}  // namespace evorec
