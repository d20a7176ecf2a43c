// A uniform hash grid over a point set for radius, nearest-neighbour and k-NN queries; shared by
// the preprocessing filters, clustering, ICP and hypothesis verification.
#pragma once
#include <cstdint>
#include <climits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/cloud.h"

namespace evorec::detect {

/// Grid over `points` (kept by reference: they must outlive the index). Cell coordinates are
/// computed in double relative to the cloud's minimum corner; a cell size that would give more
/// than 2^20 cells per axis is enlarged so keys never overflow.
class GridIndex {
 public:
  GridIndex(const std::vector<Point>& points, double cell);

  double cell() const { return cell_; }
  /// Nearest point within `max_dist` (<= cell(), else only the 27 surrounding cells are
  /// searched); returns -1 when none, and the squared distance in `dist2`.
  int Nearest(const Eigen::Vector3d& q, double max_dist, double* dist2 = nullptr) const;
  /// Every point within `radius` of q (any radius; cost grows with radius / cell).
  void Radius(const Eigen::Vector3d& q, double radius, std::vector<int>& out) const;
  /// The k nearest points (exact), nearest first, searching rings of cells out to `max_ring`;
  /// fewer than k when the cloud is smaller or they lie beyond max_ring cells.
  void Knn(const Eigen::Vector3d& q, int k, std::vector<std::pair<double, int>>& out,
           int max_ring = 4) const;

 private:
  bool CellOf(const Eigen::Vector3d& q, int64_t c[3]) const;
  const std::pair<uint32_t, uint32_t>* Cell(int64_t x, int64_t y, int64_t z) const;
  static uint64_t Key(int64_t x, int64_t y, int64_t z);

  const std::vector<Point>& points_;
  double cell_;
  Eigen::Vector3d origin_;
  int64_t lo_[3] = {INT64_MAX, INT64_MAX, INT64_MAX};  ///< occupied cell range per axis
  int64_t hi_[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  std::vector<int> order_;  ///< point indices grouped by cell
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> cells_;  ///< key -> [begin, end)
};

/// Median nearest-neighbour distance over a deterministic sample of up to `samples` points
/// (0 for fewer than 2 points).
double MedianSpacing(const std::vector<Point>& points, size_t samples = 2000);

}  // namespace evorec::detect
