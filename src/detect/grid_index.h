// A uniform grid over a point set for radius, nearest-neighbour and k-NN queries; shared by
// the preprocessing filters, clustering, ICP and hypothesis verification.
#pragma once
#include <algorithm>
#include <immintrin.h>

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
    static const bool avx2 = __builtin_cpu_supports("avx2");
    VisitRuns(lo, hi, [&](uint32_t b, uint32_t e) {
      if (avx2) b = ScanAvx2(b, e, q, r2, fn);
      for (uint32_t k = b; k < e; ++k) Within(k, q, r2, fn);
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

  Point At(uint32_t k) const { return {xs_[k], ys_[k], zs_[k]}; }
  template <typename Fn>
  void Within(uint32_t k, const Eigen::Vector3d& q, double r2, Fn& fn) const {
    // As a cast expression, not a double vector: Eigen then sums x^2 + (y^2 + z^2), the order
    // every query of this class has always used (a double vector's packets sum another way).
    const double d = (At(k).cast<double>() - q).squaredNorm();
    if (d <= r2) fn(order_[k], d);
  }
  /// Within() for the slots of [b, e) whose distance, four at a time, is within r2 (with a
  /// margin, should the vector sums round apart from Eigen's); returns the first slot not
  /// scanned. Within() decides, so the points and their order are those of the scalar loop.
  template <typename Fn>
  __attribute__((target("avx2"))) uint32_t ScanAvx2(uint32_t b, uint32_t e,
                                                     const Eigen::Vector3d& q, double r2,
                                                     Fn& fn) const {
    const __m256d qx = _mm256_set1_pd(q[0]), qy = _mm256_set1_pd(q[1]), qz = _mm256_set1_pd(q[2]);
    const __m256d bound = _mm256_set1_pd(r2 * (1.0 + 1e-9));
    for (; b + 4 <= e; b += 4) {
      const __m256d dx = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(&xs_[b])), qx);
      const __m256d dy = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(&ys_[b])), qy);
      const __m256d dz = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(&zs_[b])), qz);
      const __m256d d = _mm256_add_pd(_mm256_mul_pd(dx, dx),
                                      _mm256_add_pd(_mm256_mul_pd(dy, dy), _mm256_mul_pd(dz, dz)));
      for (int m = _mm256_movemask_pd(_mm256_cmp_pd(d, bound, _CMP_LE_OQ)); m; m &= m - 1)
        Within(b + uint32_t(__builtin_ctz(unsigned(m))), q, r2, fn);
    }
    return b;
  }

  /// fn(begin, end) for the runs of slots of the cells in lo..hi: one per (x, y) column when
  /// dense, one per occupied cell otherwise; x, then y, then z ascending.
  template <typename Fn>
  void VisitRuns(const int64_t lo[3], const int64_t hi[3], Fn&& fn) const {
    if (dense_) {
      for (int64_t x = lo[0]; x <= hi[0]; ++x)
        for (int64_t y = lo[1]; y <= hi[1]; ++y) {
          const int64_t column = ((x - lo_[0]) * dims_[1] + (y - lo_[1])) * dims_[2] - lo_[2];
          const uint32_t b = start_[size_t(column + lo[2])], e = start_[size_t(column + hi[2] + 1)];
          if (b < e) fn(b, e);
        }
      return;
    }
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z) {
          const auto r = Range(x, y, z);
          if (r.first < r.second) fn(r.first, r.second);
        }
  }

  double cell_;
  Eigen::Vector3d origin_;
  int64_t lo_[3] = {INT64_MAX, INT64_MAX, INT64_MAX};  ///< occupied cell range per axis
  int64_t hi_[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  std::vector<float> xs_, ys_, zs_;  ///< the points grouped by cell (slot order), by axis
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
