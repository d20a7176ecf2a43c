// A uniform grid over a point set for radius, nearest-neighbour and k-NN queries; shared by
// the preprocessing filters, clustering, ICP and hypothesis verification.
#pragma once
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/cloud.h"

namespace evorec::detect {

/// Grid over `points` (copied in cell order; the index does not keep a reference). Cell
/// coordinates are computed in double relative to the cloud's minimum corner; a cell size that
/// would give more than 2^20 cells per axis is enlarged so keys never overflow. When the
/// occupied cells' bounding box is small enough (at most max(4M, 8 x points) cells) the cells
/// are a dense array, x-major, z-minor, so a query reads each (x, y) column's cells as one
/// contiguous run of points; otherwise a hash from cell key to point range.
///
/// Queries visit only the cells that overlap the query's box (q +- radius), x, then y, then z
/// ascending, and the points of a cell in ascending index order: results, ties included, do
/// not depend on the storage.
class GridIndex {
 public:
  GridIndex(const std::vector<Point>& points, double cell);

  double cell() const { return cell_; }
  /// Nearest point within `max_dist` (exact for any max_dist; cost grows with max_dist / cell);
  /// returns -1 when none, and the squared distance in `dist2`. Of equally near points, the
  /// last visited wins.
  int Nearest(const Eigen::Vector3d& q, double max_dist, double* dist2 = nullptr) const;
  /// Every point within `radius` of q (any radius; cost grows with radius / cell).
  void Radius(const Eigen::Vector3d& q, double radius, std::vector<int>& out) const;
  /// fn(index, squared distance) for every point within `radius` of q, in Radius's order.
  template <typename Fn>
  void ForEachWithin(const Eigen::Vector3d& q, double radius, Fn&& fn) const {
    int64_t lo[3], hi[3];
    if (!Box(q, radius, lo, hi)) return;
    const double r2 = radius * radius;
    VisitBox(lo, hi, [&](uint32_t k) {
      const double d = (sorted_[k].cast<double>() - q).squaredNorm();
      if (d <= r2) fn(order_[k], d);
    });
  }
  /// The k nearest points (exact), nearest first, searching rings of cells out to `max_ring`;
  /// fewer than k when the cloud is smaller or they lie beyond max_ring cells.
  void Knn(const Eigen::Vector3d& q, int k, std::vector<std::pair<double, int>>& out,
           int max_ring = 4) const;

 private:
  bool CellOf(const Eigen::Vector3d& q, int64_t c[3]) const;
  /// The cells overlapping q +- r, clamped to the occupied ones; false when none.
  bool Box(const Eigen::Vector3d& q, double r, int64_t lo[3], int64_t hi[3]) const;
  /// [begin, end) slots of one cell (empty when unoccupied or outside).
  std::pair<uint32_t, uint32_t> Range(int64_t x, int64_t y, int64_t z) const;
  static uint64_t Key(int64_t x, int64_t y, int64_t z);

  template <typename Fn>
  void VisitBox(const int64_t lo[3], const int64_t hi[3], Fn&& fn) const {
    if (dense_) {
      for (int64_t x = lo[0]; x <= hi[0]; ++x)
        for (int64_t y = lo[1]; y <= hi[1]; ++y) {
          const int64_t column = ((x - lo_[0]) * dims_[1] + (y - lo_[1])) * dims_[2] - lo_[2];
          const uint32_t end = start_[size_t(column + hi[2] + 1)];
          for (uint32_t k = start_[size_t(column + lo[2])]; k < end; ++k) fn(k);
        }
      return;
    }
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z) {
          const auto r = Range(x, y, z);
          for (uint32_t k = r.first; k < r.second; ++k) fn(k);
        }
  }

  double cell_;
  Eigen::Vector3d origin_;
  int64_t lo_[3] = {INT64_MAX, INT64_MAX, INT64_MAX};  ///< occupied cell range per axis
  int64_t hi_[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  std::vector<Point> sorted_;  ///< the points grouped by cell (slot order)
  std::vector<int> order_;     ///< slot -> point index
  bool dense_ = false;
  int64_t dims_[3] = {0, 0, 0};   ///< dense: hi_ - lo_ + 1
  std::vector<uint32_t> start_;   ///< dense: cell c holds slots [start_[c], start_[c + 1])
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> cells_;  ///< sparse: key -> [begin, end)
};

/// Median nearest-neighbour distance over a deterministic sample of up to `samples` points
/// (0 for fewer than 2 points).
double MedianSpacing(const std::vector<Point>& points, size_t samples = 2000);

}  // namespace evorec::detect
